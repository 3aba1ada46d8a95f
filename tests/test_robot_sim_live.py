"""Live execution: replans keep what the run achieved and never break the specification.

Random grid roadmaps (1 m spacing, no crossing edges), a mission ``F g & G F p1 & G F p2 & G !z``
and random doors, boxes and pushes; the checks read the executed word and the trajectory.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, note, settings
from hypothesis import event as statistic
from hypothesis import strategies as st

from conftest import examples
from planner.ltl import parse
from planner.maps import map_from_array
from planner.ltl.formula import conjuncts
from planner.planning.plan import optimal_plan
from planner.roadmap import Roadmap
from robot_sim import BlockEdge, LiveRun, Obstacle, Push, UnblockEdge, execute
from planner.geometry import point_segment_distance as segment_distance
from planner.ltl.monitor import conjunct_progress

DT = 1 / 20
TOLERANCE = 0.1
BACK = 5.0


@st.composite
def missions(draw: st.DrawFn) -> tuple[Roadmap, str, str, list]:
    rows, cols = draw(st.integers(2, 3)), draw(st.integers(3, 4))
    ids = [f"n{i}" for i in range(rows * cols)]
    nodes = [{"id": ids[r * cols + c], "x": float(c), "y": float(r)} for r in range(rows) for c in range(cols)]
    grid = [(r * cols + c, r * cols + c + 1) for r in range(rows) for c in range(cols - 1)]
    grid += [(r * cols + c, (r + 1) * cols + c) for r in range(rows - 1) for c in range(cols)]
    keep = draw(st.lists(st.booleans(), min_size=len(grid), max_size=len(grid)))
    edges = [(ids[a], ids[b]) for (a, b), k in zip(grid, keep) if k]
    tree = draw(st.permutations(grid))
    parent = list(range(len(ids)))

    def root(i: int) -> int:
        while parent[i] != i:
            i = parent[i]
        return i

    for a, b in tree:  # a spanning tree keeps the roadmap connected
        if root(a) != root(b):
            parent[root(a)] = root(b)
            if (ids[a], ids[b]) not in edges:
                edges.append((ids[a], ids[b]))
    roadmap = Roadmap.model_validate({"nodes": nodes, "edges": [{"u": u, "v": v} for u, v in edges]})
    start, g, p1, p2, z = draw(st.permutations(ids))[:5]
    formula = f"F {g} & G F {p1} & G F {p2} & G !{z}"
    events = []
    t = 0.0
    for kind in draw(st.lists(st.sampled_from(["block", "unblock", "box", "push"]), min_size=1, max_size=4)):
        t += draw(st.floats(1.0, 12.0))
        u, v = draw(st.sampled_from(edges))
        if kind == "block":
            events.append(BlockEdge(t, u, v))
        elif kind == "unblock":
            closed = [e for e in events if isinstance(e, BlockEdge)]
            if closed:
                e = draw(st.sampled_from(closed))
                events.append(UnblockEdge(t, e.u, e.v))
        elif kind == "box":
            a, b = roadmap.node(u), roadmap.node(v)
            events.append(Obstacle(t, (a.x + b.x) / 2, (a.y + b.y) / 2, 0.1))
        else:
            c, r = draw(st.integers(0, cols - 2)), draw(st.integers(0, rows - 2))
            events.append(Push(t, c + 0.5, r + 0.5))
    return roadmap, formula, start, events


def needed(run: LiveRun) -> float:
    """Time enough to drive the current plan's prefix and one round of its suffix."""
    cost = run.plan.cost
    hops = len(run.plan.prefix) + len(run.plan.suffix) + 2
    return (cost.prefix + cost.suffix + 2) / 0.2 + hops * 1.0


def drive(roadmap: Roadmap, formula: str, start: str, events: list) -> tuple[LiveRun, list[tuple[float, float]]]:
    """Run the events; after each replan wait until the plan has been driven or the next event.

    Returns the run and, per replan with a plan, the interval in which its plan was driven in full.
    """
    run = LiveRun(roadmap, formula, start=start)
    windows = []
    for event in [*events, None]:
        begin = run.time
        enough = needed(run) if run.plan is not None else 0.0
        end = begin + enough if event is None else max(event.t, run.time)
        while run.time < end:
            run.step(DT)
        if run.plan is not None and run.time >= begin + enough:
            windows.append((begin, begin + enough))
        if event is not None:
            run.apply(event)
    return run, windows


def visits(trajectory: np.ndarray, node, begin: float, end: float) -> bool:
    rows = trajectory[(trajectory[:, 0] >= begin) & (trajectory[:, 0] <= end)]
    return bool(np.any(np.hypot(rows[:, 1] - node.x, rows[:, 2] - node.y) <= TOLERANCE + 0.02))


@settings(max_examples=examples(15), deadline=None)
@given(missions())
def test_live_runs_keep_the_specification(mission) -> None:
    roadmap, formula, start, events = mission
    run, windows = drive(roadmap, formula, start, events)
    statistic(f"{len(windows)} plans driven in full, {sum(r.stopped is not None for r in run.replans)} stops")
    ex = run.result()
    labels = [roadmap.node(n).props for n in ex.word]
    forbidden = formula.split("G !")[1]
    # safety: the forbidden node is never entered, and no conjunct is ever violated
    assert forbidden not in ex.word
    assert all(c.status != "violated" for c in conjunct_progress(formula, labels, list(ex.times)))
    # every G F node is visited while each plan is driven in full
    patrols = [part.args[0].args[0].name for part in conjuncts(parse(formula)) if part.op == "G"
               and part.args[0].op == "F"]
    assert len(patrols) == 2
    note(f"{ex.replans}")
    for begin, end in windows:
        for p in patrols:
            assert visits(ex.trajectory, roadmap.node(p), begin, end), (p, begin, end, ex.replans)
    # the robot never drives a closed door: once back at a node after the close (it may be on
    # that edge then and drive back, BACK seconds are enough), it stays off the middle third of
    # the edge until the door opens again
    traj = ex.trajectory
    at_node = np.zeros(len(traj), dtype=bool)
    for node in roadmap.nodes:
        at_node |= np.hypot(traj[:, 1] - node.x, traj[:, 2] - node.y) <= TOLERANCE + 0.02
    for e in events:
        if not isinstance(e, BlockEdge):
            continue
        opened = min([o.t for o in events if isinstance(o, UnblockEdge) and {o.u, o.v} == {e.u, e.v} and o.t > e.t],
                     default=math.inf)
        pushes = [p.t for p in events if isinstance(p, Push) and e.t <= p.t < opened]
        a, b = roadmap.node(e.u), roadmap.node(e.v)
        third = ((2 * a.x + b.x) / 3, (2 * a.y + b.y) / 3), ((a.x + 2 * b.x) / 3, (a.y + 2 * b.y) / 3)
        for since in [e.t, *pushes]:
            later = np.nonzero((traj[:, 0] >= since + BACK) & at_node)[0]
            if not len(later):
                continue
            until = min([opened] + [p for p in pushes if p > since])
            for t, x, y in traj[later[0]:, :3]:
                if t >= until:
                    break
                assert segment_distance((x, y), *third) > 0.05, (e, t, x, y)


LINE = Roadmap.model_validate({
    "nodes": [{"id": "q0", "x": 0, "y": 0}, {"id": "q1", "x": 2, "y": 0}, {"id": "q2", "x": 2, "y": 2},
              {"id": "q3", "x": 0, "y": 2}],
    "edges": [{"u": "q0", "v": "q1"}, {"u": "q1", "v": "q2"}, {"u": "q2", "v": "q3"}, {"u": "q3", "v": "q0"}]})


def test_a_door_closing_under_the_robot_sends_it_back_and_round_the_other_way() -> None:
    ex = execute(LINE, "F q1", duration=30.0, dt=DT, events=[BlockEdge(2.0, "q0", "q1")])
    assert ex.word == ("q0", "q3", "q2", "q1")
    assert ex.replans[1].start == "q0" and ex.replans[1].prefix == ("q0", "q3", "q2")
    x_at_close = ex.trajectory[ex.trajectory[:, 0] <= 2.0][-1, 1]
    assert 0.1 < x_at_close < 1.9  # it was on the edge when the door closed
    back = ex.trajectory[(ex.trajectory[:, 0] > 2.0) & (ex.trajectory[:, 0] < ex.times[1])]
    assert np.all(back[:, 1] < x_at_close + 0.3)  # it braked and turned back to q0


def test_a_met_goal_is_not_driven_again() -> None:
    # the door closes after q1 is met on either of the two cheapest runs (q1 first, or the square)
    ex = execute(LINE, "F q1 & G F q3 & G F q0", duration=70.0, dt=DT, events=[BlockEdge(40.0, "q2", "q3")])
    met = next(t for n, t in zip(ex.word, ex.times) if n == "q1")
    assert met < 40.0
    replan = ex.replans[1]
    assert "q1" not in parse(replan.formula).props()
    expected = optimal_plan(LINE.model_copy(update={"edges": tuple(e for e in LINE.edges if {e.u, e.v} != {"q2", "q3"})}),
                            "G F q3 & G F q0", start=replan.start)
    assert replan.cost == expected.cost.total


def test_no_plan_stops_with_the_reason_and_a_reopened_door_resumes() -> None:
    events = [BlockEdge(1.0, "q0", "q1"), BlockEdge(1.0, "q0", "q3"), UnblockEdge(6.0, "q0", "q3")]
    ex = execute(LINE, "F q2", duration=30.0, dt=DT, events=events)
    assert ex.replans[2].stopped == ("q2 is not reachable from q0 since q0–q1 closed at 1.0 s "
                                     "or q0–q3 closed at 1.0 s")
    assert ex.replans[3].stopped is None and ex.word == ("q0", "q3", "q2")
    assert [c.status for c in ex.monitor] == ["met"]


def test_a_push_without_a_map_drives_straight_back_to_the_node_where_the_run_is_cheapest() -> None:
    ex = execute(LINE, "G F q1 & G F q3", duration=30.0, dt=DT, events=[Push(3.0, 1.8, 1.7)])
    pushed = next(k for k, t in enumerate(ex.times) if t > 3.0)
    assert ex.replans[1].start == "q2" and ex.word[pushed] == "q2"


def test_a_wall_the_roadmap_does_not_know_is_given_up_and_driven_round() -> None:
    res = 0.05
    pixels = np.full((70, 70), 254, np.uint8)  # 3.5 m × 3.5 m from (-0.75, -0.75), row 0 at the top
    col = int((1.0 + 0.75) / res)
    pixels[70 - int((0.6 + 0.75) / res):, col - 1:col + 2] = 0  # a wall across q0–q1, from the bottom up to y = 0.6
    walls = map_from_array(pixels, resolution=res, origin=(-0.75, -0.75))
    ex = execute(LINE, "F q1", occupancy_map=walls, clearance=0.0, duration=60.0, dt=DT)
    assert "could not get closer to q1" in ex.replans[1].reason and "q0–q1 taken as closed" in ex.replans[1].reason
    assert ex.word[-1] == "q1" and "q2" in ex.word
