"""Every drag the browser makes, as the session reads it: press, drag_to, release.

The binding hands a drag's three phases to the session unread (docs/design/architecture.md);
these tests drive the same calls without a server: a roadmap node's move, a stroke in Sketch
mode, an LTLvis edge or move, a push of the live robot, and the drags that start nothing.
"""

from __future__ import annotations

import shutil

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import ROOT, examples
from eltlvis_web.session import Session
from eltlvis_web.session.gestures import Drag, read_press
from planner.errors import PlannerError


def line(n: int = 3) -> Session:
    s = Session()
    for x in range(n):
        s.add_node(float(x), 0.0)
    for x in range(n - 1):
        s.add_edge(f"q{x}", f"q{x + 1}")
    return s


def heard(s: Session) -> list[frozenset[str]]:
    events: list[frozenset[str]] = []
    s.subscribe(events.append)
    return events


def test_a_node_follows_the_pointer_and_moves_on_release_as_one_recorded_move() -> None:
    s = line()
    events = heard(s)
    assert s.press(7, 1.02, 0.01) == Drag("node", (1.0, 0.0), "q1")
    s.drag_to(7, 1.2, 0.4)
    assert s.moving == ("q1", 1.2, 0.4) and s.state.roadmap.node("q1").x == 1.0  # a preview: nothing moved yet
    assert events[-1] == {"moving"}
    s.drag_to(7, 1.5, 0.5)
    s.release(7, 1.5, 0.5)
    q1 = s.state.roadmap.node("q1")
    assert (q1.x, q1.y) == (1.5, 0.5) and s.drags == {} and s.moving is None
    assert {"roadmap", "moving"} <= events[-1]  # one event: the move and the end of the preview
    assert s.script().actions[-1] == {"do": "move_node", "id": "q1", "x": 1.5, "y": 0.5}
    assert Session.replay(s.script()).document() == s.document()


def test_a_node_drag_released_off_the_map_or_after_its_node_went_moves_nothing() -> None:
    s = line()
    before = s.state.roadmap
    s.press(1, 0.0, 0.0)
    s.drag_to(1, 0.3, 0.3)
    s.release(1)  # let go where the ray misses the ground
    assert s.state.roadmap == before and s.moving is None
    s.press(1, 2.0, 0.0)
    s.remove_node("q2")  # another browser deletes it meanwhile
    s.release(1, 2.5, 0.5)
    assert "q2" not in s.state.roadmap.ids and s.drags == {}


def test_a_failed_move_keeps_the_roadmap_and_ends_the_preview(tmp_path) -> None:
    shutil.copytree(ROOT / "maps" / "lab", tmp_path / "lab")
    s = Session(tmp_path / "lab" / "lab.yaml", autosave=False)
    s.set_mode("roadmap")
    q0 = s.state.roadmap.node("q0")
    before = s.state.roadmap
    events = heard(s)
    s.press(1, q0.x, q0.y)
    s.drag_to(1, -50.0, -50.0)
    with pytest.raises(PlannerError):
        s.release(1, -50.0, -50.0)  # off the map
    assert s.state.roadmap == before and s.drags == {} and "moving" in events[-1]


def test_a_press_on_empty_map_in_roadmap_mode_starts_no_drag() -> None:
    s = line()
    assert s.press(1, 0.5, 3.0) is None
    s.drag_to(1, 0.6, 3.0)
    s.release(1, 0.7, 3.0)
    assert s.drags == {} and len(s.state.roadmap.nodes) == 3 and s.script().actions[-1]["do"] == "add_edge"


def test_a_sketch_drag_starts_on_the_node_it_presses_grows_live_and_becomes_a_sketch() -> None:
    s = line()
    s.set_mode("sketch")
    events = heard(s)
    assert s.press(3, 0.02, 0.01) == Drag("stroke", (0.0, 0.0))
    assert s.stroke == ((0.0, 0.0),)
    for x in (0.5, 1.0, 1.5):
        s.drag_to(3, x, 0.05)
    assert len(s.stroke) == 4 and s.stroke_match is not None and s.stroke_match.nodes[0] == "q0"
    assert "stroke" in events[-1] and "moving" not in events[-1]
    s.release(3, 2.0, 0.0)
    assert s.stroke == () and len(s.state.sketches) == 1
    assert s.state.sketches[0].points[0] == (0.0, 0.0) and s.state.sketches[0].points[-1] == (2.0, 0.0)
    assert s.state.sketches[0].match.nodes == ("q0", "q1", "q2")
    assert s.script().actions[-1]["do"] == "sketch"
    assert Session.replay(s.script()).document() == s.document()


def test_a_sketch_drag_on_empty_map_starts_where_pressed_and_off_the_map_ends_where_it_got() -> None:
    s = line()
    s.set_mode("sketch")
    s.press(1, 0.5, 0.6)
    s.drag_to(1, 1.0, 0.6)
    s.release(1)
    assert s.state.sketches[-1].points == ((0.5, 0.6), (1.0, 0.6))


def test_an_ltl_drag_from_a_node_onto_another_adds_an_edge_and_onto_empty_map_moves_it() -> None:
    s = line()
    s.set_mode("ltl")
    a, b = s.add_spec_node(0.0, 1.0, "q0"), s.add_spec_node(2.0, 1.0, "q2")
    events = heard(s)
    assert s.press(1, 0.02, 1.0) == Drag("spec", (0.0, 1.0), a)
    s.drag_to(1, 1.0, 1.0)
    assert s.drags[1].at == (1.0, 1.0) and events[-1] == {"drags"}  # the rubber band follows
    s.release(1, 2.0, 1.02)
    assert [(e.u, e.v) for e in s.state.spec.edges] == [(a, b)] and s.drags == {}
    assert "drags" in events[-1] and s.script().actions[-1]["do"] == "drag"
    s.press(2, 2.0, 1.0)
    s.release(2, 2.0, 3.0)
    assert (s.state.spec.node(b).x, s.state.spec.node(b).y) == (2.0, 3.0)
    assert s.press(3, 1.0, 2.0) is None  # nothing under it: no drag (a click adds a node)


def test_in_a_live_run_a_drag_of_the_robot_pushes_it_and_any_other_drag_does_nothing(tmp_path) -> None:
    shutil.copytree(ROOT / "maps" / "lab", tmp_path / "lab")
    s = Session(tmp_path / "lab" / "lab.yaml", autosave=False)  # opens in Sketch mode
    s.set_formula("F q2 & G F q5")
    live = s.start_live()
    s.live_step(1.0)
    x, y, _ = live.pose
    assert s.press(1, x + 3.0, y) is None and s.stroke == ()  # not a stroke while live
    assert s.press(1, x, y) == Drag("push", (x, y))
    s.drag_to(1, x + 0.1, y + 0.2)
    assert live.replans[-1].reason.startswith("start")  # the robot is carried, put down on release
    s.release(1, 1.2, 2.5)
    assert live.replans[-1].reason.startswith("pushed to (1.20, 2.50)") and s.drags == {}


def test_drags_of_two_browsers_are_kept_apart() -> None:
    s = line()
    s.press(1, 0.0, 0.0)
    s.press(2, 2.0, 0.0)
    s.drag_to(1, 0.0, 0.5)
    s.drag_to(2, 2.0, -0.5)
    s.release(2, 2.0, -0.5)
    s.release(1, 0.0, 0.5)
    assert [(n.x, n.y) for n in s.state.roadmap.nodes] == [(0.0, 0.5), (1.0, 0.0), (2.0, -0.5)]


@settings(max_examples=examples(100), deadline=None)
@given(mode=st.sampled_from(["roadmap", "sketch", "ltl"]), live=st.sampled_from([None, False, True]),
       node=st.booleans(), spec=st.booleans())
def test_what_a_press_starts_follows_the_mode_and_what_is_under_it(mode: str, live: bool | None, node: bool, spec: bool) -> None:
    at = (0.3, 0.4)
    drag = read_press(mode, at, on_robot=live, node=("q0", (0.0, 0.0)) if node else None,
                      spec_node=("v0", (1.0, 1.0)) if spec else None)
    if live is not None:  # a live run: only the robot can be dragged
        assert drag == (Drag("push", at) if live else None)
    elif mode == "ltl":
        assert drag == (Drag("spec", (1.0, 1.0), "v0") if spec else None)
    elif mode == "sketch":  # a stroke always, snapped to the node it starts on
        assert drag == Drag("stroke", (0.0, 0.0) if node else at)
    else:
        assert drag == (Drag("node", (0.0, 0.0), "q0") if node else None)
