"""Replanning as the planner does it for any robot (planner.planning.replan, docs/live.md): a sketch is
followed only from where the robot is along it, and a closure never sends the robot back into
the dead end it came from."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from conftest import ROOT, examples
from planner.errors import PlannerError
from planner.planning.events import BlockEdge, Stuck, UnblockEdge
from planner.ltl import holds, parse
from planner.maps import load_map
from planner.planning.plan import optimal_plan
from planner.planning.replan import Mission, Progress, Where, World, replan
from planner.roadmap import Roadmap
from robot_sim import LiveRun

FORMULA = "G F (q2 & F q5)"
SKETCH = ("q0", "q1", "q3", "q2", "q5")
DT = 1 / 20


def lab() -> Roadmap:
    return Roadmap.load(ROOT / "maps" / "lab" / "lab.roadmap.json")


def stroke(roadmap: Roadmap, nodes: tuple[str, ...]) -> list[tuple[float, float]]:
    """A hand-drawn-like stroke through the nodes' positions, eight points a leg."""
    at = {n.id: np.array([n.x, n.y]) for n in roadmap.nodes}
    points = [tuple(at[a] * (1 - t) + at[b] * t) for a, b in zip(nodes, nodes[1:])
              for t in np.linspace(0, 1, 8, endpoint=False)]
    return [(float(x), float(y)) for x, y in points + [tuple(at[nodes[-1]])]]


@st.composite
def sketched_grids(draw: st.DrawFn) -> tuple[Roadmap, list[str], int]:
    """A 3 × 4 grid roadmap (1 m apart), a sketch along a random simple walk of 3 to 6 nodes, and
    how many of its nodes the robot has driven (at least 2, not all)."""
    rows, cols = 3, 4
    name = {(r, c): f"n{r * cols + c}" for r in range(rows) for c in range(cols)}
    roadmap = Roadmap.model_validate({
        "nodes": [{"id": n, "x": float(c), "y": float(r)} for (r, c), n in name.items()],
        "edges": [{"u": name[a], "v": name[b]} for a in name for b in ((a[0] + 1, a[1]), (a[0], a[1] + 1))
                  if b in name]})
    cell = draw(st.sampled_from(sorted(name)))
    walk = [cell]
    for _ in range(draw(st.integers(2, 5))):
        r, c = walk[-1]
        free = [b for b in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)) if b in name and b not in walk]
        if not free:
            break
        walk.append(draw(st.sampled_from(free)))
    assume(len(walk) >= 3)
    return roadmap, [name[c] for c in walk], draw(st.integers(2, len(walk) - 1))


@settings(max_examples=examples(60), deadline=None)
@given(sketched_grids(), st.data())
def test_a_replan_follows_a_sketch_only_from_where_the_robot_is_along_it(case, data) -> None:
    """Nothing blocked: the run from the robot's node is the sketch's rest, never back to its
    start. An edge of the rest closed: the sketch is dropped, saying so, and the plan costs what
    the exact planner's does from there on the open roadmap (the oracle)."""
    roadmap, walk, k = case
    mission = Mission(roadmap, f"F {walk[-1]}", [stroke(roadmap, tuple(walk))])
    assume(mission.sketches[0].nodes == tuple(walk))
    so_far = Progress.begin(mission.formula)
    for node in walk[:k]:
        so_far = so_far.enter(node, frozenset(roadmap.node(node).props), 0.0)
    rest = walk[k - 1:]
    if not data.draw(st.booleans(), label="cut"):
        _, plan = replan(mission, so_far, World(), Where(), None, 1.0)
        assert [*plan.prefix, *plan.suffix][:len(rest)] == rest
        return
    j = data.draw(st.integers(k - 1, len(walk) - 2), label="closed edge of the rest")
    world, plan = replan(mission, so_far, World(), Where(), BlockEdge(1.0, walk[j], walk[j + 1]), 1.0)
    assert f"sketch 1 dropped: the rest of it, from {walk[k - 1]}, drives {walk[j]}–{walk[j + 1]}" in plan.reason
    open_roadmap = roadmap.model_copy(update={"edges": [e for e in roadmap.edges
                                                        if {e.u, e.v} != {walk[j], walk[j + 1]}]})
    assert plan.cost == optimal_plan(open_roadmap, so_far.left[k - 1], start=walk[k - 1]).cost.total


def test_a_door_closing_ahead_on_the_sketch_never_sends_the_robot_back_into_the_dead_end() -> None:
    roadmap = lab()
    q1, q3 = roadmap.node("q1"), roadmap.node("q3")
    run = LiveRun(roadmap, FORMULA, occupancy_map=load_map(ROOT / "maps" / "lab" / "lab.yaml"),
                  sketches=[stroke(roadmap, SKETCH)])
    assert run.plan.prefix[:3] == ["q0", "q1", "q3"]  # it follows the sketch towards q3
    while not (run.leg == ("q1", "q3") and np.hypot(run.pose[0] - q1.x, run.pose[1] - q1.y) > 0.4):
        run.step(DT)
    closed_at = run.time
    run.apply(BlockEdge(closed_at, "q3", "q2"))
    replanned = run.replans[-1]
    assert replanned.start == "q3" and "sketch 1 dropped" in replanned.reason
    for _ in range(int(60 / DT)):
        run.step(DT)
    ex = run.result()
    after = ex.trajectory[ex.trajectory[:, 0] >= closed_at]
    inside = np.hypot(after[:, 1] - q3.x, after[:, 2] - q3.y) < 0.1
    assert int(np.sum(inside[1:] & ~inside[:-1])) + int(inside[0]) <= 1  # it finishes its leg, never comes back
    assert [n for n, t in zip(ex.word, ex.times) if t >= closed_at].count("q3") == 1
    # the run's word: what it drove before the replan, then the replanned lasso for ever
    prefix, loop = list(ex.word[:replanned.read]) + list(replanned.prefix), list(replanned.suffix)
    driven = list(ex.word[replanned.read:])
    lasso = list(replanned.prefix) + loop * (len(driven) // len(loop) + 1)
    assert driven == lasso[:len(driven)]
    props = {n.id: set(n.props) for n in roadmap.nodes}
    assert holds(parse(FORMULA), [props[n] for n in prefix], [props[n] for n in loop])


def test_replan_alone_drops_the_cut_sketch_and_plans_the_rest_as_the_planner_would() -> None:
    roadmap = lab()
    mission = Mission(roadmap, FORMULA, [stroke(roadmap, SKETCH)])
    so_far = Progress.begin(mission.formula)
    for node in ("q0", "q1"):
        so_far = so_far.enter(node, frozenset(roadmap.node(node).props), 0.0)
    world, plan = replan(mission, so_far, World(), Where(target="q3"), BlockEdge(5.0, "q3", "q2"), 5.0)
    assert world.blocked == {("q2", "q3")} and plan.start == "q3" and plan.read == 2
    assert plan.reason == "q3–q2 closed; sketch 1 dropped: the rest of it, from q3, drives q3–q2, which is blocked"
    run = [*plan.prefix, *plan.suffix]
    assert "q3" not in run[1:] and "q0" not in run
    open_roadmap = roadmap.model_copy(update={"edges": [e for e in roadmap.edges if {e.u, e.v} != {"q2", "q3"}]})
    assert plan.cost == optimal_plan(open_roadmap, so_far.left[2], start="q3").cost.total
    _, cut_off = replan(mission, so_far, world, Where(target="q3"), BlockEdge(5.5, "q1", "q4"), 5.5)
    assert cut_off.plan is None and "sketch 1 dropped" in cut_off.reason
    assert cut_off.stopped == "q2 is not reachable from q1 since q2–q3 closed at 5.0 s or q1–q4 closed at 5.5 s"
    world, opened = replan(mission, so_far, world, Where(target="q3"), UnblockEdge(6.0, "q3", "q2"), 6.0)
    assert world.blocked == set() and [*opened.prefix, *opened.suffix][:3] == ["q3", "q2", "q5"]  # the rest again


def test_a_robot_that_cannot_drive_on_takes_its_leg_as_a_closed_door_and_replans_from_where_it_came() -> None:
    roadmap = lab()
    mission = Mission(roadmap, "F q2")
    so_far = Progress.begin(mission.formula)
    for node in ("q0", "q1"):
        so_far = so_far.enter(node, frozenset(roadmap.node(node).props), 0.0)
    world, first = replan(mission, so_far, World(), Where(), None, 0.0)
    leg = first.prefix[1]
    world, plan = replan(mission, so_far, world, Where(target=leg), Stuck(3.0, leg, "navigation aborted"), 3.0)
    assert world.closed == {tuple(sorted(("q1", leg))): 3.0}
    assert plan.reason == f"navigation aborted: {'–'.join(sorted(('q1', leg)))} taken as closed"
    assert plan.start == "q1" and plan.read == 1 and plan.prefix[1] != leg
    world, off = replan(mission, so_far, world, Where(off=(0.3, 0.3)), Stuck(4.0, "q0", "stuck on the way back"), 4.0)
    assert off.plan is None and off.stopped and world.closed == {tuple(sorted(("q1", leg))): 3.0}


def test_an_event_on_an_edge_the_roadmap_lacks_is_refused_and_changes_nothing() -> None:
    roadmap = lab()
    mission = Mission(roadmap, "F q2")
    so_far = Progress.begin(mission.formula).enter("q0", frozenset({"q0"}), 0.0)
    world, _ = replan(mission, so_far, World(), Where(), None, 0.0)
    for event in (BlockEdge(1.0, "q0", "q5"), UnblockEdge(1.0, "q0", "nowhere"), Stuck(1.0, "q5", "aborted")):
        with pytest.raises(PlannerError):
            replan(mission, so_far, world, Where(target="q1"), event, 1.0)
    assert world == World()
