"""A pushed robot drives back to the roadmap through free space: round walls, never into them, to
the node that makes the whole run cheapest, or it stops where it is and says why (docs/live.md)."""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, note, settings
from hypothesis import strategies as st

from conftest import ROOT, examples
from planner.errors import NoPlanError
from planner.maps import load_map, map_from_array
from planner.maps.autoroadmap import auto_roadmap
from planner.maps.clearance import nearest_obstacle
from planner.planning.plan import optimal_plan
from planner.roadmap import Roadmap
from robot_sim import BlockEdge, LiveRun, Obstacle, Push, execute
from robot_sim.world import WALL_RADIUS, map_segments

DT = 1 / 20


def corridor_and_room() -> tuple[object, Roadmap]:
    """A 6 m × 4 m floor: a corridor along the bottom with the roadmap in it, and above it a room
    whose wall has one doorway, at the far right; a second room, top left, is closed all round."""
    res = 0.05
    pixels = np.full((80, 120), 254, np.uint8)  # row 0 at the top: y = 4 m
    pixels[:, :2] = pixels[:, -2:] = pixels[:2] = pixels[-2:] = 0  # outer walls
    pixels[38:42, :100] = 0  # the corridor's wall at y = 2 m, open from x = 5 m to the right
    pixels[:38, 38:42] = 0  # a wall between the closed room (x < 2 m) and the open one
    walls = map_from_array(pixels, resolution=res)
    roadmap = Roadmap.model_validate({
        "nodes": [{"id": f"q{i}", "x": 0.6 + 1.2 * i, "y": 1.0} for i in range(4)],
        "edges": [{"u": f"q{i}", "v": f"q{i + 1}"} for i in range(3)]})
    return walls, roadmap


def test_dropped_behind_a_wall_from_every_node_it_drives_round_through_the_doorway() -> None:
    walls, roadmap = corridor_and_room()
    drop = (3.0, 3.0)
    # the straight-line rule failed here: the wall cuts the line to every node
    assert all(walls.segment_clearance(drop, (n.x, n.y)) == 0 for n in roadmap.nodes)
    ex = execute(roadmap, "F q0", start="q3", occupancy_map=walls, duration=80.0, dt=DT, events=[Push(1.0, *drop)])
    pushed = ex.replans[1]
    assert pushed.stopped is None and len(pushed.way) >= 3
    assert pushed.reason.startswith(f"pushed to (3.00, 3.00); back to the roadmap at {pushed.start}, ")
    assert max(x for x, _ in pushed.way) > 5.0  # through the doorway
    assert ex.word[-1] == "q0" and ex.collisions == 0 and [c.status for c in ex.monitor] == ["met"]
    after = ex.trajectory[ex.trajectory[:, 0] > 1.0]
    assert np.min(walls.clearance(after[:, 1], after[:, 2])) >= 0.25 - walls.resolution


def test_an_event_on_the_way_back_replans_from_where_the_robot_is_then() -> None:
    walls, roadmap = corridor_and_room()
    run = LiveRun(roadmap, "F q0", start="q3", occupancy_map=walls)
    run.step(DT)
    run.apply(Push(run.time, 3.0, 3.0))
    for _ in range(int(3.0 / DT)):
        run.step(DT)
    assert run.off_roadmap
    x, y, _ = run.pose
    run.apply(BlockEdge(run.time, "q1", "q2"))
    replan = run.replans[-1]
    assert replan.reason.startswith("q1–q2 closed; back to the roadmap at ") and replan.way[0] == (x, y)
    while run.monitor[0].status != "met" and run.time < 80:
        run.step(DT)
    assert run.monitor[0].status == "met" and run.collisions == 0
    assert all({a, b} != {"q1", "q2"} for a, b in zip(run.word, run.word[1:]))  # the closed door


def test_dropped_in_a_closed_room_it_stops_where_it_is_and_says_why() -> None:
    walls, roadmap = corridor_and_room()
    ex = execute(roadmap, "F q3", occupancy_map=walls, duration=20.0, dt=DT, events=[Push(1.0, 1.0, 3.0)])
    assert ex.replans[1].stopped == ("no way back to the roadmap: no way from (1.00, 3.00) that keeps 0.25 m "
                                     "from the obstacles reaches the roadmap")
    after = ex.trajectory[ex.trajectory[:, 0] > 1.0 + DT]
    assert np.ptp(after[:, 1]) < 1e-3 and np.ptp(after[:, 2]) < 1e-3 and ex.collisions == 0
    assert "q3" not in ex.word


def test_dropped_on_an_obstacle_or_a_box_it_stops() -> None:
    walls, roadmap = corridor_and_room()
    ex = execute(roadmap, "F q3", occupancy_map=walls, duration=5.0, dt=DT, events=[Push(1.0, 3.0, 2.0)])
    assert ex.replans[1].stopped == "no way back to the roadmap: (3.00, 2.00) is on an obstacle"
    ex = execute(roadmap, "F q3", occupancy_map=walls, duration=5.0, dt=DT,
                 events=[Obstacle(0.5, 3.0, 3.0, 0.2), Push(1.0, 3.05, 3.0)])
    assert ex.replans[2].stopped == "no way back to the roadmap: (3.05, 3.00) is on an obstacle"


def test_a_box_in_the_doorway_closes_the_way_back() -> None:
    walls, roadmap = corridor_and_room()
    ex = execute(roadmap, "F q3", occupancy_map=walls, duration=5.0, dt=DT,
                 events=[Obstacle(0.5, 5.5, 2.0, 0.3), Push(1.0, 3.0, 3.0)])
    assert ex.replans[2].stopped.endswith("reaches the roadmap")


SQUARE = Roadmap.model_validate({
    "nodes": [{"id": "q0", "x": 0, "y": 0}, {"id": "q1", "x": 2, "y": 0}, {"id": "q2", "x": 2, "y": 2},
              {"id": "q3", "x": 0, "y": 2}, {"id": "q4", "x": 4, "y": 0}],
    "edges": [{"u": "q0", "v": "q1"}, {"u": "q1", "v": "q2"}, {"u": "q2", "v": "q3"}, {"u": "q3", "v": "q0"},
              {"u": "q1", "v": "q4"}]})
FORMULAS = ["F q4", "G F q1 & G F q3", "F q0 & G !q2", "G F q4 & G !q1", "q2 & F q0", "F (q3 & F q4)", "G !q3",
            "F q4 & F q3"]


@settings(max_examples=examples(60), deadline=None)
@example(2.0, 1.0, "F q4 & F q3", "q0")  # between the goals: the cheapest run must not come back through the drop point
@given(st.floats(-0.5, 4.5), st.floats(-0.5, 2.5), st.sampled_from(FORMULAS), st.sampled_from(SQUARE.ids))
def test_the_node_it_drives_back_to_makes_the_whole_run_cheapest(x: float, y: float, formula: str, start: str) -> None:
    """Oracle: plan from every node on its own and add the straight drive back (no map, no box)."""
    run = LiveRun(SQUARE, formula, start=start)
    if run.stopped is not None:
        return
    run.apply(Push(0.0, x, y))
    replan = run.replans[-1]
    totals = {}
    for node in SQUARE.nodes:
        try:
            plan = optimal_plan(SQUARE, run.left[len(run.word)], start=node.id)
        except NoPlanError:
            continue
        totals[node.id] = math.hypot(node.x - x, node.y - y) + plan.cost.total
    note(f"{replan} {totals}")
    if not totals:
        assert replan.stopped is not None
        return
    assert replan.stopped is None and replan.cost == pytest.approx(min(totals.values()), abs=1e-6)
    assert totals[replan.start] == pytest.approx(replan.cost, abs=1e-6)
    while run.off_roadmap and run.time < 60:
        run.step(DT)
    assert run.word[-1] == replan.start  # the first letter after the push is the node it drove to


@lru_cache(maxsize=None)
def world(path: Path) -> tuple[object, Roadmap, list]:
    occupancy = load_map(path)
    roadmap_file = path.with_name(path.stem + ".roadmap.json")
    roadmap = Roadmap.load(roadmap_file) if roadmap_file.is_file() else auto_roadmap(occupancy).roadmap
    return occupancy, roadmap, map_segments(occupancy)


def drop_anywhere(path: Path, data: st.DataObject) -> None:
    """The robot drives its first leg, is put down at a random point of the map that is not wall,
    then has to reach a random node: it never touches a wall after the push, and it either
    reaches the roadmap and finishes or stops (where it is) with a reason."""
    occupancy, roadmap, segments = world(path)
    free = np.argwhere(occupancy.free)
    v, u = free[data.draw(st.integers(0, len(free) - 1), label="pixel")]
    x, y = occupancy.pixel_to_world(u, v)
    near = sorted(roadmap.nodes, key=lambda n: (math.hypot(n.x - x, n.y - y), n.id))[:6]
    goal = data.draw(st.sampled_from(near), label="goal")
    run = LiveRun(roadmap, f"F {goal.props[0]}", occupancy_map=occupancy, segments=segments)
    for _ in range(20):
        run.step(DT)
    touching = run.collisions
    run.apply(Push(run.time, x, y))
    replan = run.replans[-1]
    note(f"pushed to ({x:.2f}, {y:.2f}): {replan}")
    reach = run.turtlebot.radius + WALL_RADIUS + occupancy.resolution
    on_a_wall = nearest_obstacle(occupancy, (x, y), (x, y), reach) is not None  # it may touch where put down
    if replan.stopped is not None:
        assert replan.stopped
        begin = len(run.trajectory)
        for _ in range(20):
            run.step(DT)
        held = run.trajectory[begin:]
        assert on_a_wall or (run.collisions == touching and np.ptp(held[:, 1]) < 1e-3 and np.ptp(held[:, 2]) < 1e-3)
        return
    end = run.time + replan.cost / 0.15 + 30
    while run.time < end and run.monitor[0].status != "met":
        run.step(DT)
    assert on_a_wall or run.collisions == touching, "touched a wall after the push"
    assert run.monitor[0].status == "met" and run.stopped is None


@pytest.mark.slow
@pytest.mark.parametrize("name", ["lab", "office"])
@settings(max_examples=examples(20), deadline=None)
@given(data=st.data())
def test_random_drops_on_the_bundled_maps(name: str, data: st.DataObject) -> None:
    drop_anywhere(ROOT / "maps" / name / f"{name}.yaml", data)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["turtlebot3_world", "depot", "warehouse"])
@settings(max_examples=examples(10), deadline=None)
@given(data=st.data())
def test_random_drops_on_the_real_maps(real_maps: Path, name: str, data: st.DataObject) -> None:
    drop_anywhere(real_maps / f"{name}.yaml", data)
