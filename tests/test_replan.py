"""Replanning as the planner does it for any robot (planner.replan, docs/live.md): a sketch is
followed only from where the robot is along it, and a closure never sends the robot back into
the dead end it came from."""

from __future__ import annotations

import numpy as np

from conftest import ROOT
from planner.events import BlockEdge, UnblockEdge
from planner.ltl import holds, parse
from planner.maps import load_map
from planner.plan import optimal_plan
from planner.replan import Mission, Progress, Where, World, replan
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
    world, opened = replan(mission, so_far, world, Where(target="q3"), UnblockEdge(6.0, "q3", "q2"), 6.0)
    assert world.blocked == set() and [*opened.prefix, *opened.suffix][:3] == ["q3", "q2", "q5"]  # the rest again
