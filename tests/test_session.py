"""The session model: every intent, the click rule, undo/redo, events, save/replay, bad input."""

from __future__ import annotations

import io
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image

from conftest import examples
from eltlvis_web.session import shell as session_shell
from eltlvis_web.session import UNDO_LIMIT, Session, SessionError, SessionScript, edge_anchor
from planner.errors import FormulaSyntaxError, MapError, PlannerError, RoadmapError, SpecError
from planner.maps import roadmap_path
from planner.roadmap import Roadmap
from robot_sim import simulate
from robot_sim.world import map_segments

W, H, RES = 80, 120, 0.025  # a 2 m x 3 m room


def room_png() -> bytes:
    """A free room with a one-pixel wall around it, as PNG bytes."""
    pixels = np.full((H, W), 254, dtype=np.uint8)
    pixels[0, :] = pixels[-1, :] = pixels[:, 0] = pixels[:, -1] = 0
    buffer = io.BytesIO()
    Image.fromarray(pixels).save(buffer, format="PNG")
    return buffer.getvalue()


def write_map(folder: Path, stem: str = "room") -> Path:
    (folder / f"{stem}.png").write_bytes(room_png())
    yaml = folder / f"{stem}.yaml"
    yaml.write_text(
        f"image: {stem}.png\nresolution: {RES}\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return yaml


@pytest.fixture
def room(tmp_path: Path) -> Path:
    return write_map(tmp_path)


def square(s: Session) -> None:
    """Four nodes on a 1 m square, joined in a ring."""
    for x, y in ((0.5, 0.5), (1.5, 0.5), (1.5, 1.5), (0.5, 1.5)):
        s.add_node(x, y)
    for u, v in (("q0", "q1"), ("q1", "q2"), ("q2", "q3"), ("q3", "q0")):
        s.add_edge(u, v)


def edges(s: Session) -> set[frozenset[str]]:
    return {frozenset((e.u, e.v)) for e in s.state.roadmap.edges}


# ---------------------------------------------------------------------- map and modes


def test_new_map_without_roadmap_opens_roadmap_mode(room: Path) -> None:
    s = Session(room)
    assert s.state.mode == "roadmap"
    assert s.state.roadmap.nodes == ()
    assert s.bounds == pytest.approx((0, 0, W * RES, H * RES))


def test_leaving_roadmap_mode_saves_beside_the_map_and_reopening_loads_it(room: Path) -> None:
    s = Session(room)
    square(s)
    assert s.dirty and not roadmap_path(room).exists()
    s.set_mode("sketch")
    saved = Roadmap.load(roadmap_path(room))
    assert saved.ids == ("q0", "q1", "q2", "q3") and not s.dirty
    assert saved.map is not None and saved.map.resolution == RES
    again = Session(room)
    assert again.state.mode == "sketch"  # the report: a map with a roadmap opens in sketch mode
    assert again.state.roadmap.ids == saved.ids
    assert {frozenset((e.u, e.v)) for e in again.state.roadmap.edges} == edges(s)


def test_autosave_off_and_save_on_demand(room: Path) -> None:
    s = Session(room, autosave=False)
    s.add_node(1.0, 1.0)
    s.set_mode("ltl")
    assert not roadmap_path(room).exists()
    path = s.save_roadmap()
    assert Path(path) == roadmap_path(room) and Roadmap.load(path).ids == ("q0",)
    assert any("saved" in n for n in s.notices)


def test_load_map_saves_the_old_roadmap_and_a_bad_map_changes_nothing(tmp_path: Path) -> None:
    first = write_map(tmp_path, "first")
    second = write_map(tmp_path, "second")
    s = Session(first)
    s.add_node(1.0, 1.0)
    before = s.state
    with pytest.raises(MapError):
        s.load_map(str(tmp_path / "missing.yaml"))
    assert s.state is before
    s.load_map(str(second))
    assert Roadmap.load(roadmap_path(first)).ids == ("q0",)
    assert s.state.map_path == str(second) and s.state.roadmap.nodes == ()
    assert not s.can_undo  # a new map is a new document


def test_mode_names_are_checked() -> None:
    s = Session()
    with pytest.raises(SessionError, match="choose one of roadmap, sketch, ltl"):
        s.set_mode("plan")
    s.set_mode("LTL")
    assert s.state.mode == "ltl"


def test_upload_is_validated_then_stored_and_recorded_as_load_map(tmp_path: Path) -> None:
    s = Session(workdir=tmp_path / "work")
    with pytest.raises(MapError):
        s.upload_map("evil.png", b"not an image")
    assert s.state.map_path is None and not (tmp_path / "work" / "uploads" / "evil.png").exists()
    path = s.upload_map("../../room.png", room_png())
    assert Path(path).parent.parent == tmp_path / "work" / "uploads" and Path(path).name == "room.png"  # never a browser path
    assert s.map is not None and s.map.resolution == 0.01
    yaml = b"image: room.png\nresolution: 0.025\norigin: [1.0, 2.0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
    path = s.upload_map("room.png", room_png(), "room.yaml", yaml)
    assert s.map.origin == (1.0, 2.0) and path.endswith("room.yaml")
    assert [a["do"] for a in s.script().actions] == ["load_map", "load_map"]


# ---------------------------------------------------------------------- roadmap intents


def test_click_rule_of_roadmap_mode(room: Path) -> None:
    s = Session(room)
    s.click(0.5, 0.5)
    s.click(1.5, 0.5)
    assert s.state.roadmap.ids == ("q0", "q1") and s.state.selected is None
    s.click(0.51, 0.5)  # on q0: select it
    assert s.state.selected == "q0"
    s.click(1.5, 0.49)  # another node while one is selected: add the edge
    assert edges(s) == {frozenset(("q0", "q1"))} and s.state.selected == "q0"
    s.click(1.5, 0.5)  # again: remove it
    assert edges(s) == set()
    s.click(0.5, 0.5)  # the selected node again: unselect
    assert s.state.selected is None
    s.set_mode("sketch")
    s.click(1.0, 2.0)  # sketch mode: empty map = new node, a node = nothing
    s.click(1.0, 2.0)
    assert s.state.roadmap.ids == ("q0", "q1", "q2")


def test_roadmap_intents(room: Path) -> None:
    s = Session(room)
    square(s)
    s.move_node("q1", 1.6, 0.4)
    assert (s.state.roadmap.node("q1").x, s.state.roadmap.node("q1").y) == (1.6, 0.4)
    s.drag(1.6, 0.4, 1.7, 0.3)
    assert s.state.roadmap.node("q1").x == 1.7
    s.rename_node("q2", "kitchen")
    assert s.state.roadmap.node("kitchen").props == ("kitchen",)
    assert frozenset(("q1", "kitchen")) in edges(s)
    s.set_node_props("kitchen", ["kitchen", "q2"])
    assert s.state.roadmap.node("kitchen").props == ("kitchen", "q2")
    s.set_start("q3")
    assert s.state.roadmap.start == "q3"
    s.toggle_edge("q0", "kitchen")
    assert frozenset(("q0", "kitchen")) in edges(s)
    s.remove_edge("q0", "q1")
    assert frozenset(("q0", "q1")) not in edges(s)
    s.select("q3")
    s.remove_node("q3")
    assert "q3" not in s.state.roadmap.ids and s.state.selected is None
    assert s.state.roadmap.start == "q0"  # the start moved to the first node
    assert all("q3" not in (e.u, e.v) for e in s.state.roadmap.edges)
    assert s.add_node(1.0, 1.0) == "q2"  # the smallest free q<n>... after q0, q1
    assert s.add_node(1.0, 2.0) == "q3"


BAD_CALLS = [
    ("add_node", (5.0, 1.0), RoadmapError, "outside the map"),
    ("add_node", (float("nan"), 1.0), RoadmapError, "finite"),
    ("add_node", (1.0, 1.0, "q0"), RoadmapError, "exists already"),
    ("add_node", (1.0, 1.0, "9lives"), RoadmapError, "starting with a letter"),
    ("add_node", (1.0, 1.0, "G"), RoadmapError, "LTL keyword"),
    ("move_node", ("nope", 1.0, 1.0), RoadmapError, "no such node"),
    ("move_node", ("q0", 1.0, -3.0), RoadmapError, "outside the map"),
    ("remove_node", ("nope",), RoadmapError, "no such node"),
    ("rename_node", ("q0", "q1"), RoadmapError, "exists already"),
    ("rename_node", ("q0", "a b"), RoadmapError, "letters, digits"),
    ("set_node_props", ("q0", ["ok", "F"]), RoadmapError, "LTL keyword"),
    ("set_start", ("nope",), RoadmapError, "no such node"),
    ("add_edge", ("q0", "q1"), RoadmapError, "joined already"),
    ("add_edge", ("q0", "q0"), RoadmapError, "two different nodes"),
    ("add_edge", ("q0", "nope"), RoadmapError, "no such node"),
    ("remove_edge", ("q0", "q2"), RoadmapError, "no such edge"),
    ("select", ("nope",), RoadmapError, "no such node"),
    ("undo", (), SessionError, "nothing to undo"),
    ("redo", (), SessionError, "nothing to redo"),
    ("remove_sketch", (0,), PlannerError, "no such sketch"),
    ("set_sketch_settings", (-1.0,), PlannerError, "positive"),
    ("set_sketch_settings", (None, 0.0), PlannerError, "between 0 and 180"),
    ("set_formula", ("q0 U",), FormulaSyntaxError, "column"),
    ("add_spec_edge", ("n0", "n9"), SpecError, "no such node"),
    ("set_edge_ops", ("n0", "n1", "AND", None, "FUTURE", None), SpecError, "rule 2"),
    ("set_spec_node", ("n0", "q0 &"), SpecError, "not a formula"),
    ("set_spec_node", ("n0", None, "blue"), SpecError, "green"),
    ("simulate", (), SessionError, "press Plan first"),
    ("auto_roadmap", (), SessionError, "open a map first"),
]


@pytest.mark.parametrize(("name", "args", "error", "message"), BAD_CALLS, ids=[c[0] + str(i) for i, c in enumerate(BAD_CALLS)])
def test_bad_input_raises_and_leaves_everything_untouched(room: Path, name: str, args: tuple, error: type, message: str) -> None:
    if name in ("undo", "auto_roadmap"):
        s = Session(autosave=False)  # nothing done yet; no map to build a roadmap from
    else:
        s = Session(room, autosave=False)
        square(s)
        s.set_mode("ltl")
        s.add_spec_node(0.5, 0.5)
        s.add_spec_node(1.5, 0.5)
        s.add_spec_edge("n0", "n1")
        s.set_mode("roadmap")
    before, actions, heard = s.state, s.script().actions, []
    s.subscribe(heard.append)
    with pytest.raises(error, match=message):
        getattr(s, name)(*args)
    assert s.state is before
    assert s.script().actions == actions
    assert heard == []


def test_errors_say_what_where_why(room: Path) -> None:
    s = Session(room)
    with pytest.raises(RoadmapError) as caught:
        s.add_node(9.0, 9.0)
    assert caught.value.what == "node" and caught.value.where == "(9.00, 9.00)"
    assert "outside the map (0.00..2.00 m x 0.00..3.00 m)" in caught.value.why


# ---------------------------------------------------------------------- events and batching


def test_observers_hear_what_changed_once_per_intent(room: Path) -> None:
    s = Session(room)
    heard: list[frozenset[str]] = []
    unsubscribe = s.subscribe(heard.append)
    s.add_node(0.5, 0.5)
    s.add_node(1.5, 0.5)
    s.click(0.5, 0.5)
    assert heard[0] == {"roadmap", "history"}
    assert heard[2] == {"selected"}
    with s.batch():
        s.add_node(1.0, 1.0)
        s.add_node(1.0, 2.0)
        s.toggle_edge("q2", "q3")
    assert len(heard) == 4 and "roadmap" in heard[3]
    s.undo()  # the whole batch in one step
    assert s.state.roadmap.ids == ("q0", "q1")
    unsubscribe()
    s.redo()
    assert len(heard) == 5
    assert s.state.roadmap.ids == ("q0", "q1", "q2", "q3")


def test_selection_and_mode_are_not_undo_steps(room: Path) -> None:
    s = Session(room)
    s.add_node(0.5, 0.5)
    s.select("q0")
    s.set_mode("sketch")
    s.undo()
    assert s.state.roadmap.ids == () and s.state.mode == "sketch"
    assert not s.can_undo and s.can_redo


# ---------------------------------------------------------------------- undo / redo and replay

COORD = st.floats(0.05, 1.95)
IDS = st.sampled_from(["q0", "q1", "q2", "q3", "q4", "x"])
INTENTS = st.one_of(
    st.tuples(st.just("click"), st.tuples(COORD, COORD)),
    st.tuples(st.just("add_node"), st.tuples(COORD, COORD)),
    st.tuples(st.just("move_node"), st.tuples(IDS, COORD, COORD)),
    st.tuples(st.just("remove_node"), st.tuples(IDS)),
    st.tuples(st.just("toggle_edge"), st.tuples(IDS, IDS)),
    st.tuples(st.just("rename_node"), st.tuples(IDS, IDS)),
    st.tuples(st.just("set_start"), st.tuples(IDS)),
    st.tuples(st.just("set_mode"), st.tuples(st.sampled_from(["roadmap", "ltl"]))),
    st.tuples(st.just("add_spec_node"), st.tuples(COORD, COORD)),
    st.tuples(st.just("add_spec_edge"), st.tuples(st.sampled_from(["n0", "n1", "n2"]), st.sampled_from(["n0", "n1", "n2"]))),
    st.tuples(st.just("set_formula"), st.tuples(st.sampled_from(["", "F q1", "G (q0 ->", "q0 U q2"]))),
    st.tuples(st.just("undo"), st.just(())),
    st.tuples(st.just("redo"), st.just(())),
)


def apply(s: Session, intents: list[tuple[str, tuple]]) -> None:
    for name, args in intents:
        before = s.state
        try:
            getattr(s, name)(*args)
        except PlannerError:
            assert s.state is before


@settings(max_examples=examples(40), deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(intents=st.lists(INTENTS, max_size=25))
def test_replay_of_a_saved_session_reproduces_it(room: Path, intents: list[tuple[str, tuple]]) -> None:
    s = Session(room, autosave=False)
    apply(s, intents)
    text = s.script().dumps()
    assert json.loads(text)["format"] == "eltlvis-session"
    again = Session.replay(SessionScript.loads(text), autosave=False)
    assert again.document() == s.document()
    assert again.state == s.state


@settings(max_examples=examples(30), deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(intents=st.lists(INTENTS.filter(lambda i: i[0] not in ("undo", "redo")), max_size=20))
def test_undo_walks_back_through_every_edit_and_redo_forward(room: Path, intents: list[tuple[str, tuple]]) -> None:
    s = Session(room, autosave=False)
    history = [s.document()]
    for name, args in intents:
        try:
            getattr(s, name)(*args)
        except PlannerError:
            continue
        if s.document()["roadmap"] != history[-1]["roadmap"] or s.document()["spec"] != history[-1]["spec"] or s.document()["formula"] != history[-1]["formula"]:
            history.append(s.document())
    steps = 0
    while s.can_undo:
        s.undo()
        steps += 1
    assert steps == len(history) - 1
    assert {k: s.document()[k] for k in ("roadmap", "spec", "formula")} == {k: history[0][k] for k in ("roadmap", "spec", "formula")}
    while s.can_redo:
        s.redo()
    assert {k: s.document()[k] for k in ("roadmap", "spec", "formula")} == {k: history[-1][k] for k in ("roadmap", "spec", "formula")}


ROADMAP_INTENTS = st.one_of(
    INTENTS,
    st.tuples(st.just("add_edge"), st.tuples(IDS, IDS, st.sampled_from([None, 0.5, 0.0, -1.0, float("nan")]))),
    st.tuples(st.just("add_node"), st.tuples(COORD, COORD, st.sampled_from([None, "q1", "room", "G", "3x"]))),
    st.tuples(st.just("set_node_props"), st.tuples(IDS, st.sampled_from([[], ["kitchen"], ["q1", "q1"], ["F"], ["a b"]]))),
    st.tuples(st.just("move_node"), st.tuples(IDS, st.sampled_from([float("inf"), "1", True]), COORD)),
)


@settings(max_examples=examples(40), deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(intents=st.lists(ROADMAP_INTENTS, max_size=25))
def test_edited_roadmaps_are_what_the_full_validator_makes_of_them(room: Path, intents: list[tuple[str, tuple]]) -> None:
    """Roadmap edits skip revalidating what they did not change: the oracle is the file validator."""
    s = Session(room, autosave=False)
    for intent in intents:
        apply(s, [intent])
        rm = s.state.roadmap
        assert Roadmap.model_validate(rm.model_dump(mode="json")) == rm
        assert Roadmap.loads(rm.dumps()).model_dump() == rm.model_dump()


def test_undo_keeps_at_least_fifty_steps(room: Path) -> None:
    s = Session(room, autosave=False)
    s.add_node(1.0, 1.0)
    for i in range(UNDO_LIMIT + 10):
        s.move_node("q0", 0.5 + 0.01 * (i % 100), 1.0)
    for _ in range(UNDO_LIMIT):
        s.undo()
    assert UNDO_LIMIT >= 50 and not s.can_undo


def test_replay_reports_the_failing_action(room: Path) -> None:
    script = {"format": "eltlvis-session", "version": 1, "map": str(room),
              "actions": [{"do": "add_node", "x": 1.0, "y": 1.0}, {"do": "remove_node", "id": "q7"}]}
    with pytest.raises(SessionError, match=r"action 2 \(remove_node\)"):
        Session.replay(script, autosave=False)
    with pytest.raises(SessionError, match="action 1: do: unknown action 'explode'"):
        Session.replay({"format": "eltlvis-session", "version": 1, "actions": [{"do": "explode"}]})
    with pytest.raises(SessionError, match=r"action 1 \(add_node\)"):
        Session.replay({"format": "eltlvis-session", "version": 1, "actions": [{"do": "add_node", "z": 1}]})
    with pytest.raises(SessionError, match="newer"):
        SessionScript.loads('{"format": "eltlvis-session", "version": 9}')


# ---------------------------------------------------------------------- LTLvis graph and formula


def test_spec_graph_intents_and_live_formula(room: Path) -> None:
    s = Session(room, autosave=False)
    square(s)
    s.set_mode("ltl")
    s.click(0.52, 0.5)  # new graph node labelled from the nearest roadmap node
    s.click(1.5, 1.45)
    assert [(n.label, n.color) for n in s.state.spec.nodes] == [("q0", "green"), ("q2", "green")]
    assert s.state.spec_selected == ("node", "n1")
    s.drag(0.5, 0.5, 1.5, 1.5)  # node -> node: an edge with the default label
    assert s.formula == "q0 & F q2"
    s.click(0.5, 0.5)  # a click on a graph node selects it
    assert s.state.spec_selected == ("node", "n0")
    s.click(*edge_anchor(s.state.spec, "n0", "n1", s.node_radius))  # on an edge's operator label: the edge
    assert s.state.spec_selected == ("edge", ("n0", "n1")) and len(s.state.spec.nodes) == 2
    s.add_spec_node(1.5, 0.5, color="red")
    s.add_spec_edge("n1", "n2")
    assert s.formula == "q0 & F (q2 & G !q1)"
    s.set_edge_ops("n0", "n1", "AND", "AND", "ALWAYS", "FUTURE")
    assert s.formula == "q0 & G F (q2 & G !q1)"
    s.set_spec_node("n2", label="q3", color="green")
    s.drag(1.5, 0.5, 0.5, 1.5)  # onto empty map: moves the node
    assert (s.state.spec.node("n2").x, s.state.spec.node("n2").y) == (0.5, 1.5)
    s.select_spec_edge("n1", "n2")
    assert s.state.spec_selected == ("edge", ("n1", "n2"))
    s.remove_spec_edge("n1", "n2")
    assert s.formula == "(q0 & G F q2) & F q3"
    s.set_spec_node("n1", start=True)
    assert s.state.spec.start == "n1"
    s.remove_spec_node("n1")
    assert s.state.spec.start == "n0"
    s.set_formula("G F q1 & G F q3")
    assert s.formula == "G F q1 & G F q3"
    with pytest.raises(FormulaSyntaxError) as caught:
        s.set_formula("G F q1 &")
    assert caught.value.where.startswith("column")
    assert s.formula == "G F q1 & G F q3"  # the work is kept
    s.set_formula("")
    assert s.formula == "q0 & F q3"


def test_plan_needs_a_specification() -> None:
    s = Session()
    with pytest.raises(SpecError, match="sketch a path, build a graph"):
        s.plan()


# ---------------------------------------------------------------------- sketches, plan, robot (bundled lab)

LAB = Path(__file__).resolve().parent.parent / "maps" / "lab"


@pytest.fixture
def lab(tmp_path: Path) -> Path:
    """A copy of the bundled lab map and its roadmap (autosave must not touch the original)."""
    shutil.copytree(LAB, tmp_path / "lab")
    return tmp_path / "lab" / "lab.yaml"


def node_xy(s: Session, q: str) -> tuple[float, float]:
    n = s.state.roadmap.node(q)
    return (n.x, n.y)


def stroke_through(s: Session, *nodes: str, steps: int = 8) -> list[list[float]]:
    """A stroke that runs straight from node to node (a little off to the side)."""
    points: list[list[float]] = []
    for a, b in zip(nodes, nodes[1:]):
        (ax, ay), (bx, by) = node_xy(s, a), node_xy(s, b)
        points += [[ax + (bx - ax) * t / steps + 0.02, ay + (by - ay) * t / steps] for t in range(steps)]
    points.append(list(node_xy(s, nodes[-1])))
    return points


def test_lab_opens_in_sketch_mode_and_a_sketch_gets_its_bmp_and_default_spec(lab: Path) -> None:
    s = Session(lab)
    assert s.state.mode == "sketch" and s.state.roadmap.ids == ("q0", "q1", "q2", "q3", "q4", "q5")
    made = s.sketch(stroke_through(s, "q0", "q1", "q3", "q2"))
    assert made.match.nodes == ("q0", "q1", "q3", "q2")
    assert len(made.match.samples) == len(made.match.path)
    assert s.formula == "q0 & F (q1 & F (q3 & F q2))"  # the report's Fig. 6 default
    s.set_mode("ltl")
    assert [n.label for n in s.state.spec.nodes] == ["q0", "q1", "q3", "q2"]


def test_live_stroke_follows_the_pointer_and_release_records_one_sketch(lab: Path) -> None:
    s = Session(lab)
    heard: list[frozenset[str]] = []
    s.subscribe(heard.append)
    points = stroke_through(s, "q0", "q1", "q4")
    s.begin_stroke(*points[0])
    for p in points[1:]:
        s.extend_stroke(*p)
    assert s.stroke_match is not None and s.stroke_match.nodes == ("q0", "q1", "q4")
    assert s.state.sketches == () and all(h == {"stroke"} for h in heard)
    s.end_stroke()
    assert s.stroke == () and s.stroke_match is None
    assert [sk.match.nodes for sk in s.state.sketches] == [("q0", "q1", "q4")]
    assert [a["do"] for a in s.script().actions] == ["sketch"]
    assert Session.replay(s.script(), autosave=False).document() == s.document()


def test_sketches_follow_roadmap_edits_settings_and_can_be_removed(lab: Path) -> None:
    s = Session(lab, autosave=False)
    s.sketch(stroke_through(s, "q0", "q1", "q3", "q2"))
    s.sketch(stroke_through(s, "q2", "q4", "q1"))
    assert s.formula.startswith("(q0 & F (q1 & F (q3 & F q2))) & (q0 & F (q2 & F (q4 & F ")  # two branches
    s.remove_edge("q1", "q3")  # the first sketch must now go another way
    assert s.state.sketches[0].match.nodes != ("q0", "q1", "q3", "q2")
    s.undo()
    s.set_sketch_settings(0.05, 45.0)
    assert (s.state.distance, s.state.angle_deg) == (0.05, 45.0)
    assert len(s.state.sketches[0].match.samples) > 10
    s.remove_sketch(0)
    assert [sk.match.nodes[0] for sk in s.state.sketches] == ["q2"]
    s.clear_sketches()
    assert s.state.sketches == () and s.formula == ""
    s.undo()
    assert len(s.state.sketches) == 1


def test_plan_and_robot_run_on_the_lab(lab: Path) -> None:
    s = Session(lab, autosave=False)
    s.sketch(stroke_through(s, "q0", "q1", "q3", "q2"))
    plan = s.plan()
    assert plan.run(1)[0] == "q0" and "q2" in plan.run(1)
    assert s.state.plan is plan
    run = s.simulate(loops=1)
    assert s.state.run is run and run.reached[0] == "q0" and run.collisions == 0
    assert run.trajectory.shape[1] == 6 and run.trajectory[-1, 0] > 1.0
    s.move_node("q5", 1.1, 3.85)  # an edit makes the plan and its run out of date
    assert s.state.plan is None and s.state.run is None
    s.set_formula("q0 & G F q4 & G F q5")
    s.plan()
    assert set(s.state.plan.suffix) >= {"q4", "q5"}
    again = Session.replay(s.script(), autosave=False)
    assert again.document()["plan"] == s.document()["plan"]


def test_plan_reports_number_sketches_as_the_session_lists_them(lab: Path) -> None:
    s = Session(lab, autosave=False)
    s.set_mode("roadmap")
    s.add_node(1.25, 1.1, "x")
    s.add_node(1.25, 1.8, "y")
    s.add_edge("x", "y")
    s.set_mode("sketch")
    s.sketch([[1.25, 1.1 + 0.1 * k] for k in range(8)])  # sketch 0: x → y
    s.sketch(stroke_through(s, "q0", "q1", "q3"))
    s.sketch(stroke_through(s, "q3", "q2", "q5"))
    s.remove_edge("x", "y")  # sketch 0 no longer matches: it stays in the list, out of the plan
    assert s.state.sketches[0].match is None and s.state.sketches[0].error
    plan = s.plan()
    assert sorted(r.index for r in plan.sketches) == [1, 2]
    for report in plan.sketches:
        assert tuple(report.bmp) == s.state.sketches[report.index].match.nodes
    again = Session.replay(s.script(), autosave=False).state.plan
    assert again is not None and again.model_dump(exclude={"timing_ms"}) == plan.model_dump(exclude={"timing_ms"})


def test_robot_runs_trace_the_walls_once_per_map(lab: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    traced: list[object] = []

    def counting(occupancy: object) -> object:
        traced.append(occupancy)
        return map_segments(occupancy)

    monkeypatch.setattr(session_shell, "map_segments", counting)
    s = Session(lab, autosave=False)
    s.set_formula("q0 & G F q4 & G F q3")
    s.plan()
    runs = [s.simulate(loops=1, seed=seed) for seed in (0, 1)]
    assert len(traced) == 1
    for seed, run in enumerate(runs):  # oracle: the simulator tracing the map itself
        alone = simulate(s.state.roadmap, s.state.plan, occupancy_map=s.map, loops=1, seed=seed)
        assert np.array_equal(run.trajectory, alone.trajectory) and run.collisions == alone.collisions
    s.load_map(str(lab))
    s.set_formula("G F q5")
    s.plan()
    s.simulate()
    assert len(traced) == 2  # a newly loaded map is traced again


def test_auto_roadmap_replaces_the_roadmap(lab: Path) -> None:
    s = Session(lab, autosave=False)
    s.set_mode("roadmap")
    s.auto_roadmap(spacing=0.6)
    rm = s.state.roadmap
    assert len(rm.nodes) > 6 and rm.edges and rm.map is not None
    x0, y0, x1, y1 = s.bounds
    assert all(x0 <= n.x <= x1 and y0 <= n.y <= y1 for n in rm.nodes)
    s.undo()
    assert s.state.roadmap.ids == ("q0", "q1", "q2", "q3", "q4", "q5")


def test_a_script_records_the_roadmap_it_started_from_and_replays_on_it(room: Path) -> None:
    s = Session(room, autosave=False)
    square(s)
    s.save_roadmap()  # the square is on disk now
    started = Session(room, autosave=False)
    started.add_node(1.0, 2.5)
    script = started.script()
    assert script.version == 2 and script.sha256 and len(script.roadmap["nodes"]) == 4
    roadmap_path(room).write_text('{"format": "eltlvis-roadmap", "version": 1}')  # edited on disk since
    again = Session.replay(script, autosave=False)
    assert again.state.roadmap == started.state.roadmap
    changed = script.model_copy(update={"sha256": "0" * 64})
    assert any("the image changed since this session was recorded" in n
               for n in Session.replay(changed, autosave=False).notices)
    old = script.model_copy(update={"version": 1, "roadmap": None, "sha256": None})  # as before: the disk's
    assert Session.replay(old, autosave=False).state.roadmap.ids == ("q0",)


def test_a_bundled_map_is_recorded_relative_to_the_project(tmp_path: Path) -> None:
    from eltlvis_web.commands.serve import DEFAULT_MAP

    s = Session(DEFAULT_MAP, autosave=False)
    s.load_map(str(DEFAULT_MAP))
    script = s.script()
    assert script.map == "maps/lab/lab.yaml" and script.actions[0]["path"] == "maps/lab/lab.yaml"
    assert script.actions[0]["roadmap"] == script.roadmap
