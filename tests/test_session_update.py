"""The session's dispatcher (eltlvis_web.session.update): update functions over a frozen State.

A random intent sequence dispatched through ``update`` reaches the state the session's methods
reach (same results, same errors), no update changes the state it is given, and the effects
are returned, not performed.
"""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from eltlvis_web.session import ACTIONS, Session
from eltlvis_web.session.intents import PROJECT
from eltlvis_web.session.state import State
from eltlvis_web.session.step import Autosave, CancelStroke, Fail, Notice, OpenMap, SaveRoadmap, Step, World
from eltlvis_web.session.update import UPDATES, update
from planner.errors import PlannerError
from planner.planning.plan import Plan

coordinate = st.integers(0, 4).map(float)
node = st.sampled_from(["q0", "q1", "q2", "q3", "q7"])
label = st.sampled_from(["q0", "q1", "q2", "kitchen", "q1 & q2", "(("])

intents = st.one_of(
    st.builds(lambda x, y: {"do": "add_node", "x": x, "y": y}, coordinate, coordinate),
    st.builds(lambda x, y: {"do": "click", "x": x, "y": y}, coordinate, coordinate),
    st.builds(lambda a, b, c, d: {"do": "drag", "x0": a, "y0": b, "x1": c, "y1": d},
              coordinate, coordinate, coordinate, coordinate),
    st.builds(lambda u, v: {"do": "toggle_edge", "u": u, "v": v}, node, node),
    st.builds(lambda u, v: {"do": "add_edge", "u": u, "v": v}, node, node),
    st.builds(lambda n: {"do": "remove_node", "id": n}, node),
    st.builds(lambda n, p: {"do": "set_node_props", "id": n, "props": [p]}, node, label),
    st.builds(lambda n: {"do": "set_start", "id": n}, node),
    st.builds(lambda n: {"do": "select", "id": n}, node),
    st.builds(lambda a, b: {"do": "sketch", "points": [[a, 0.1], [b, 0.1]]}, coordinate, coordinate),
    st.builds(lambda i: {"do": "remove_sketch", "index": i}, st.integers(0, 2)),
    st.builds(lambda d: {"do": "set_sketch_settings", "distance": d}, st.sampled_from([0.3, 1.0, -1.0])),
    st.builds(lambda m: {"do": "set_mode", "mode": m}, st.sampled_from(["roadmap", "sketch", "ltl", "nowhere"])),
    st.builds(lambda f: {"do": "set_formula", "text": f}, st.sampled_from(["", "F q1", "G F q2 & F q0", "F ("])),
    st.builds(lambda x, y, t: {"do": "add_spec_node", "x": x, "y": y, "label": t}, coordinate, coordinate, label),
    st.just({"do": "default_spec"}),
    st.builds(lambda name: {"do": "arm_pattern", "name": name}, st.sampled_from(["wait", "visit", None])),
    st.builds(lambda t: {"do": "pick_location", "label": t}, label),
    st.just({"do": "finish_pattern"}),
    st.builds(lambda on: {"do": "arm_robots", "on": on}, st.booleans()),
    st.builds(lambda n: {"do": "add_robot", "node": n}, node),
    st.builds(lambda i, r: {"do": "assign_sketch", "index": i, "robot": r}, st.integers(0, 1), st.sampled_from(["", "r1"])),
    st.just({"do": "plan"}),
)
sequences = st.lists(
    st.one_of(intents.map(lambda intent: [intent]),
              st.sampled_from(["F q2", "G F q1 & G F q3"]).map(lambda f: [{"do": "set_formula", "text": f}, {"do": "plan"}])),
    min_size=1, max_size=10,
).map(lambda groups: [intent for group in groups for intent in group])


SETUP = [{"do": "add_node", "x": float(x), "y": 0.0} for x in range(4)] + [
    {"do": "add_edge", "u": f"q{i}", "v": f"q{i + 1}"} for i in range(3)]
"""A small line of a roadmap that most random intents find nodes on."""


def outcome(call):
    """What a call gives: ("ok", result) or ("error", its message); a plan without its timings.
    A step whose effects end in ``Fail`` is its error."""
    try:
        result = call()
    except PlannerError as exc:
        return "error", str(exc)
    if isinstance(result, Step):
        if result.effects and isinstance(result.effects[-1], Fail):
            return "error", str(result.effects[-1].error)
        result = result.result
    return "ok", comparable(result)


def notices(step: Step) -> list[str]:
    return [e.text for e in step.effects if isinstance(e, Notice)]


def comparable(value):
    """``value`` with the plan's timings left out (they differ from one planning to the next)."""
    if isinstance(value, Plan):
        return value.model_copy(update={"timing_ms": {}})
    if isinstance(value, State) and value.plan is not None:
        return dataclasses.replace(value, plan=comparable(value.plan))
    return value


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sequences)
def test_dispatching_intents_is_calling_the_sessions_methods_and_never_changes_a_state(sequence) -> None:
    session, world, state = Session(), World(), State()
    for intent in SETUP + sequence:
        arguments = {k: v for k, v in intent.items() if k != "do"}
        by_method = outcome(lambda: getattr(session, intent["do"])(**arguments))
        given_state = copy.deepcopy(state)
        try:
            step = update(state, intent, world)
        except PlannerError as exc:
            step = None
            assert by_method == ("error", str(exc))
        assert state == given_state  # the update left its input as it was
        if step is not None:
            assert by_method == outcome(lambda: step)
            assert {type(e) for e in step.effects} <= {Notice, CancelStroke, Autosave, Fail}
            state = step.state
        assert comparable(state) == comparable(session.state)


def test_every_recordable_intent_but_undo_and_redo_is_an_update_function() -> None:
    assert set(ACTIONS) == set(UPDATES) | {"undo", "redo"}
    for name, function in UPDATES.items():
        assert list(function.__code__.co_varnames[:2]) == ["st", "world"], name


def test_opening_a_map_and_saving_its_roadmap_are_effects_the_update_only_returns(tmp_path: Path) -> None:
    lab = PROJECT / "maps" / "lab" / "lab.yaml"
    state = State()
    step = update(state, {"do": "load_map", "path": str(lab)}, World())
    assert step.state is state and step.effects == (OpenMap(str(lab)),)

    session = Session(lab, workdir=tmp_path, autosave=False)
    session.remove_node(session.state.roadmap.nodes[-1].id)
    step = update(session.state, {"do": "save_roadmap"}, session.world())
    target = tmp_path / "roadmaps" / "maps" / "lab" / "lab.roadmap.json"
    assert step.result == str(target) and step.effects[0] == SaveRoadmap(session.state.roadmap, target)
    assert step.state is session.state and not target.exists() and session.dirty
    assert session.save_roadmap() == str(target) and target.exists() and not session.dirty


def test_leaving_roadmap_mode_asks_for_an_autosave_and_drops_the_stroke() -> None:
    step = update(State(), {"do": "set_mode", "mode": "ltl"}, World())
    assert step.state.mode == "ltl" and step.effects == (Autosave(), CancelStroke())
    assert update(step.state, {"do": "set_mode", "mode": "sketch"}, World()).effects == (CancelStroke(),)


lab_point = st.tuples(st.sampled_from([0.3, 0.55, 0.75, 1.0, 1.42, 1.9, 2.5]), st.sampled_from([0.4, 0.95, 2.02, 3.1, 3.9]))
on_the_lab = st.one_of(
    st.builds(lambda p: {"do": "add_node", "x": p[0], "y": p[1]}, lab_point),
    st.builds(lambda p: {"do": "click", "x": p[0], "y": p[1]}, lab_point),
    st.builds(lambda p, q: {"do": "drag", "x0": p[0], "y0": p[1], "x1": q[0], "y1": q[1]}, lab_point, lab_point),
    st.builds(lambda c: {"do": "set_clearance", "clearance": c}, st.sampled_from([0.05, 0.2, 0.3, 0.6])),
    st.builds(lambda m: {"do": "set_mode", "mode": m}, st.sampled_from(["roadmap", "sketch", "ltl"])),
    st.builds(lambda name, p: {"do": "add_pattern", "name": name, "locations": [p]},
              st.sampled_from(["visit", "avoidance"]), st.sampled_from(["q2", "q5", "nowhere"])),
    st.just({"do": "set_formula", "text": "G F q2 & G F q5"}),
    st.just({"do": "plan"}),
)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(on_the_lab, min_size=1, max_size=8))
def test_on_a_map_the_notices_the_session_shows_are_the_effects_the_updates_return(sequence) -> None:
    session = Session(PROJECT / "maps" / "lab" / "lab.yaml", autosave=False)
    world, state = session.world(), session.state
    for intent in sequence:
        session.notices.clear()
        by_method = outcome(lambda: getattr(session, intent["do"])(**{k: v for k, v in intent.items() if k != "do"}))
        try:
            step = update(state, intent, world)
        except PlannerError as exc:
            assert by_method == ("error", str(exc)) and not session.notices
            continue
        assert by_method == outcome(lambda: step)
        assert list(session.notices) == notices(step)
        state = step.state
        assert comparable(state) == comparable(session.state)


def test_a_plan_that_cannot_be_made_still_says_what_it_left_out() -> None:
    session = Session(PROJECT / "maps" / "lab" / "lab.yaml", autosave=False)
    session.set_clearance(0.3)  # q3 and its edges break it: q2 cannot be reached
    session.set_formula("G F q2 & G F q5")
    before = session.state
    step = update(before, {"do": "plan"}, session.world())
    assert step.state is before and isinstance(step.effects[-1], Fail)
    session.notices.clear()
    with pytest.raises(PlannerError, match="not reachable"):
        session.plan()
    assert session.state is before and list(session.notices) == notices(step)
    assert any("node q3" in n and "left out of planning" in n for n in session.notices)
