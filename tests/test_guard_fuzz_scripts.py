"""Fuzzing replay scripts: hostile arguments to every session action (docs/security.md).

A session script may come from someone else. Whatever its actions' arguments (huge and
non-finite numbers, a billion ``times``, texts of 20,000 characters, NUL and lone surrogates,
paths out of the folder, points of one or three numbers, dicts where lists belong), a replay
does the action or stops with a :class:`~planner.errors.PlannerError` that says what, where and
why in a bounded message, never a traceback. The actions run as ``eltlvis replay`` runs them
(:func:`eltlvis_web.commands.replay.perform`: its ``load_map`` and ``save_roadmap``), under a
deadline, so a budget error is a clear error too. (Random scripts of ordinary values, and the
session staying consistent, are ``tests/test_guard_fuzz.py``'s.) Whatever such a script did,
its results are written, the picture too.
"""

from __future__ import annotations

import inspect
import json
import shutil
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from test_binding import LAB

from conftest import examples
from eltlvis_web.commands.replay import perform, write_results
from eltlvis_web.session import ACTIONS, Session, SessionScript
from eltlvis_web.session.intents import MAX_TEXT
from planner.budget import limits
from planner.errors import PlannerError

MESSAGE = 3 * MAX_TEXT
"""The longest error message: it may quote a script's texts (each at most ``MAX_TEXT`` long),
never an unbounded value."""
HOSTILE = st.one_of(
    st.sampled_from([10**9, -10**9, 10**10, 10**400, 1e9, 1e308, -1e308, float("nan"), float("inf"), -0.0, 0, -1,
                     True, None, "", "![](x)", "<img src=x>", "a\x00b", "\ud800", "x" * MAX_TEXT, "x" * 20_001, "q" * 101, [], [[]],
                     {"x": 1}, [{"t": 1}]]),
    st.integers(), st.floats(), st.text(max_size=8), st.lists(st.integers(), max_size=3),
)
"""Values wrong for any argument, or at the edge of every bound."""
NODES = ["q0", "q1", "q3", "q9", "n0", "s0", "r1"]
NUMBERS = st.one_of(st.floats(-1.0, 5.0), st.sampled_from([-1, 0, 1, 2, 50, 51, 100, 101, 3600, 3601, 10**9]))
POINTS = st.lists(st.lists(st.floats(-1.0, 5.0), min_size=0, max_size=3), max_size=5)
EVENTS = st.lists(st.fixed_dictionaries({"t": NUMBERS}, optional={
    "block": st.lists(st.sampled_from(NODES), max_size=3), "push": st.lists(NUMBERS, max_size=3),
    "box": st.lists(st.one_of(NUMBERS, st.just(10**400)), max_size=4)}), max_size=3)
PLAUSIBLE = {
    "name": st.sampled_from(["lower_restricted_avoidance", "visit", "wait", "r1"]),
    "times": st.sampled_from([2, 51, 10**9]),
    "locations": st.one_of(st.just(["q1"]), st.lists(st.sampled_from(NODES + ["q0 & q1"]), max_size=3),
                           st.just(["q1"] * 60)),
    "points": POINTS, "events": EVENTS, "duration": NUMBERS, "loops": NUMBERS, "seed": NUMBERS, "index": NUMBERS,
    "path": st.sampled_from(["lab/lab.yaml", "lab/lab.pgm", "lab", "../lab/lab.yaml", "/etc/passwd", "..", "lab/\x00"]),
    "mode": st.sampled_from(["roadmap", "sketch", "ltl", "mission", "tasks", "LTL"]),
    "text": st.sampled_from(["F q1", "G F q1 & G F q3", "q0 <-> q1 <-> q3", "(", "![](q1)", "X" * 300 + " q1"]),
    "label": st.sampled_from(["q1", "q1 & !q3", "![](q1)", "(", "x" * 10_001]),
    "props": st.lists(st.sampled_from(["a", "b1", "G", "1x", "q" * 101]), max_size=3),
    "color": st.sampled_from(["green", "red", "blue"]),
    **dict.fromkeys(["id", "u", "v", "node", "new_id", "robot", "start"], st.sampled_from(NODES + ["q" * 101])),
    **dict.fromkeys(["bo1", "bo2", "to2", "to1"], st.sampled_from(["AND", "OR", "IMPLIES", "FUTURE", "UNTIL", None])),
}
"""For each argument, values of about the right kind (so that actions get past their types and
reach their bounds); any other argument is a number."""
SLOW = {"simulate", "simulate_team", "execute", "auto_roadmap", "plan_team"}
"""Robot runs and grids: each valid one takes a second or more, so they come up less often."""


@st.composite
def action(draw: st.DrawFn) -> dict:
    name = draw(st.sampled_from(sorted(ACTIONS)))
    if name in SLOW and draw(st.integers(0, 3)):
        name = "plan"
    record: dict = {"do": name}
    for parameter in list(inspect.signature(ACTIONS[name]).parameters)[1:]:
        kind = draw(st.sampled_from(("plausible", "plausible", "hostile", "left out")))
        if kind != "left out":
            record[parameter] = draw(HOSTILE if kind == "hostile" else PLAUSIBLE.get(parameter, NUMBERS))
    return record


START = [{"do": "set_formula", "text": "G F q1"}, {"do": "plan"}, {"do": "add_robot", "node": "q0"}]
"""A start that gives the runs something to drive, now and then."""


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    here = tmp_path_factory.mktemp("fuzz_scripts")
    shutil.copytree(LAB, here / "lab")
    (here / "out").mkdir()
    return here


@pytest.mark.slow
@settings(max_examples=examples(200), deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(st.booleans(), st.lists(action(), min_size=1, max_size=5))
@example(False, [{"do": "sketch", "points": [[0.5], [1.0]]}, {"do": "sketch", "points": [[], []]}])
@example(False, [{"do": "add_pattern", "name": "lower_restricted_avoidance", "locations": ["q1"], "times": 10**9},
                 {"do": "arm_pattern", "name": "exact_restricted_avoidance", "times": 10**9}])
@example(False, [{"do": "load_map", "path": "lab/\x00"}, {"do": "load_map", "path": "a" * 5_000}])
@example(True, [{"do": "execute", "duration": 1e9}, {"do": "simulate", "loops": 10**9},
                {"do": "execute", "duration": 0.5, "seed": -1},
                {"do": "add_node", "x": 1.0, "y": 1.0, "id": "q" * 1_000_000}])
def test_hostile_action_arguments_in_a_replayed_script_are_clear_errors(folder: Path, start: bool, actions: list[dict]) -> None:
    session = Session(folder / "lab" / "lab.yaml", autosave=False)
    for record in (START if start else []) + actions:  # one script each: a replay stops at its first error
        script = SessionScript(map="lab/lab.yaml", actions=[record])
        json.dumps(script.model_dump(mode="json"))  # what a script file can hold
        try:
            with limits(seconds=3.0):
                perform(session, script, folder, folder / "out")
        except PlannerError as exc:
            assert exc.what and (exc.where or exc.why), repr(exc)
            assert len(str(exc)) <= MESSAGE, str(exc)[:200]


@pytest.mark.slow
@settings(max_examples=examples(40), deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(st.lists(action(), min_size=1, max_size=6))
@example([{"do": "load_map", "path": "lab/lab.yaml", "roadmap": {  # a 448-megapixel label
    "format": "eltlvis-roadmap", "nodes": [{"id": "q" * 1_000_000, "x": 1.0, "y": 1.0}]}}])
def test_whatever_a_hostile_script_did_its_results_are_written(folder: Path, actions: list[dict]) -> None:
    session = Session(folder / "lab" / "lab.yaml", autosave=False)
    for record in START + actions:
        try:
            with limits(seconds=3.0):
                perform(session, SessionScript(map="lab/lab.yaml", actions=[record]), folder, folder / "out")
        except PlannerError:
            pass
    files = write_results(session, folder / "out")  # the roadmap, the plan, the picture, …
    assert Path(files["picture"]).stat().st_size > 0
