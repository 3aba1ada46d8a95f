"""Runs of whole plans: walls are real, runs repeat exactly, waits are waits, skips are flagged."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner.maps import map_from_array
from planner.planning.plan import Cost, Plan
from planner.roadmap import Roadmap
from robot_sim import Simulation, TurtleBot, simulate
from robot_sim.run import COLUMNS

RADIUS = TurtleBot().radius


def room() -> np.ndarray:
    """A 2 m × 3 m room at 0.02 m/px, walled, with a wall from the left edge to x = 1.2 at y ≈ 1.5."""
    pixels = np.full((150, 100), 254, dtype=np.uint8)
    pixels[:2, :] = pixels[-2:, :] = pixels[:, :2] = pixels[:, -2:] = 0
    pixels[72:78, :60] = 0
    return pixels


ROOM = map_from_array(room(), resolution=0.02)
ROADMAP = Roadmap.model_validate({
    "format": "eltlvis-roadmap", "version": 1,
    "nodes": [{"id": "a", "x": 0.4, "y": 0.4}, {"id": "b", "x": 1.6, "y": 0.6},
              {"id": "c", "x": 1.6, "y": 2.4}, {"id": "d", "x": 0.4, "y": 2.5, "props": ["goal"]}],
    "edges": [{"u": "a", "v": "b"}, {"u": "b", "v": "c"}, {"u": "c", "v": "d"}]})


def plan(prefix: list[str], suffix: list[str], start: str = "a") -> Plan:
    return Plan(formula="", start=start, prefix=prefix, suffix=suffix, cost=Cost(prefix=0, suffix=0, total=0))


AROUND = plan(["a", "b", "c"], ["d", "c", "b", "c"])


def clearance(trajectory: np.ndarray) -> np.ndarray:
    return np.asarray(ROOM.clearance(trajectory[:, 1], trajectory[:, 2]))


@pytest.fixture(scope="module")
def around() -> object:
    return simulate(ROADMAP, AROUND, occupancy_map=ROOM, loops=2, seed=7)


def test_a_plan_around_the_wall_is_driven_in_order_within_the_limits(around) -> None:
    run = around
    assert run.reached == run.planned == ("a", "b", "c", "d", "c", "b", "c", "d", "c", "b", "c", "d")
    assert run.skipped == () and run.collisions == 0 and run.monitor.satisfied
    traj = run.trajectory
    assert traj.shape[1] == len(COLUMNS) == 6
    limits = TurtleBot()
    assert np.abs(traj[:, 4]).max() <= limits.max_speed + 1e-6
    assert np.abs(traj[:, 5]).max() <= limits.max_turn_rate + 1e-6
    # the map's own distance field: the robot's disc never overlaps a wall pixel
    assert clearance(traj).min() >= RADIUS - ROOM.resolution
    # metrics agree with the trajectory
    assert math.isclose(run.duration, traj[-1, 0]) and np.all(np.diff(traj[:, 0]) > 0)
    legs = sum(math.dist((ROADMAP.node(u).x, ROADMAP.node(u).y), (ROADMAP.node(v).x, ROADMAP.node(v).y))
               for u, v in zip(run.planned, run.planned[1:]))
    assert legs * 0.98 < run.distance < legs * 1.15
    assert np.hypot(*(traj[-1, 1:3] - (0.4, 2.5))) <= 0.08 and traj[-1, 4] == pytest.approx(0, abs=1e-3)


def test_the_same_seed_repeats_exactly_another_seed_differs_slightly(around) -> None:
    again = simulate(ROADMAP, AROUND, occupancy_map=ROOM, loops=2, seed=7)
    assert np.array_equal(again.trajectory, around.trajectory)
    other = simulate(ROADMAP, AROUND, occupancy_map=ROOM, loops=2, seed=8)
    assert other.reached == around.reached
    n = min(len(other.trajectory), len(around.trajectory))
    gap = np.hypot(*(other.trajectory[:n, 1:3] - around.trajectory[:n, 1:3]).T)
    assert 0 < gap.max() < 0.5
    assert abs(other.duration - around.duration) < 0.1 * around.duration


def test_an_edge_through_a_wall_collides_and_the_monitor_flags_the_skipped_node() -> None:
    run = simulate(ROADMAP, plan(["a"], ["d", "a"]), occupancy_map=ROOM, loops=1)  # a→d crosses the wall
    assert run.collisions >= 1
    assert "d" in run.skipped and run.reached[0] == "a"
    assert not run.monitor.satisfied and run.monitor.step == 1
    assert "expected {goal}" in str(run.monitor)
    # the wall held: the robot never got past it (its top face is at y = 3 - 72·0.02 = 1.56)
    traj = run.trajectory
    assert traj[:, 2].max() < 1.44 - RADIUS + 0.02
    assert clearance(traj).min() >= RADIUS - 2 * ROOM.resolution


def test_coarse_steps_do_not_tunnel() -> None:
    sim = Simulation(ROADMAP, plan(["a"], ["d"]), occupancy_map=ROOM, seed=1)
    while not sim.done:
        sim.step(0.25)  # a slow browser frame: the physics still runs in small substeps
    run = sim.result()
    assert run.collisions >= 1 and run.trajectory[:, 2].max() < 1.44 - RADIUS + 0.02


def test_without_a_map_there_are_no_walls() -> None:
    run = simulate(ROADMAP, plan(["a"], ["d", "a"]), loops=1)
    assert run.reached == ("a", "d", "a", "d") and run.collisions == 0


def test_a_repeated_node_is_a_real_wait() -> None:
    run = simulate(ROADMAP, plan(["a", "b", "b", "b"], ["c"]), occupancy_map=ROOM)
    assert run.reached == ("a", "b", "b", "b", "c", "c")
    traj = run.trajectory
    at_b = np.hypot(traj[:, 1] - 1.6, traj[:, 2] - 0.6) <= 0.08
    still = at_b & (np.abs(traj[:, 4]) < 1e-3)
    dt = np.diff(traj[:, 0]).mean()
    assert still.sum() * dt >= 2.0 - 2 * dt  # two waits of 1 s at b


def test_stepping_gives_the_same_run_and_reports_progress() -> None:
    sim = Simulation(ROADMAP, AROUND, occupancy_map=ROOM, loops=1, seed=3)
    progress = [sim.progress]
    poses = [sim.pose]
    while not sim.done:
        sim.step(1 / 60)
        progress.append(sim.progress)
        poses.append(sim.pose)
    run = sim.result()
    assert np.array_equal(run.trajectory, simulate(ROADMAP, AROUND, occupancy_map=ROOM, loops=1, seed=3).trajectory)
    assert np.allclose(np.array(poses), run.trajectory[:, 1:4])
    assert progress[0] < 0.2 and progress[-1] == 1.0 and all(0 <= p <= 1 for p in progress)
    # progress grows: sampled once a second it never falls by more than a little
    per_second = progress[::60]
    assert all(b >= a - 0.02 for a, b in zip(per_second, per_second[1:]))
    assert sim.monitor.satisfied and sim.finished


def test_a_run_stopped_midway_is_satisfied_so_far() -> None:
    sim = Simulation(ROADMAP, AROUND, occupancy_map=ROOM)
    for _ in range(300):
        sim.step()
    run = sim.result()
    assert not run.finished and 0 < len(run.reached) < len(run.planned)
    assert str(run.monitor) == "satisfied so far"


@pytest.mark.parametrize("suffix, approaches", [(["d"], 1), (["d", "a"], 2)])
def test_a_collision_is_a_new_contact_not_every_step_of_pressing(suffix, approaches) -> None:
    # a→d runs into the wall; with suffix [d] the robot then presses on (12 s of contact), with
    # [d, a] it backs off to a and runs into the wall a second time
    for seed in range(3):
        run = simulate(ROADMAP, plan(["a"], suffix), occupancy_map=ROOM, seed=seed)
        assert run.collisions == approaches


def test_the_robot_is_a_parameter_and_the_run_keeps_it() -> None:
    """A slower, wider robot drives the same plan within its own limits and its own clearance."""
    slow = TurtleBot(radius=0.12, max_speed=0.25)
    run = simulate(ROADMAP, AROUND, robot=slow, occupancy_map=ROOM, seed=7)
    default = simulate(ROADMAP, AROUND, occupancy_map=ROOM, seed=7)
    assert run.robot == slow and default.robot == TurtleBot()
    assert run.reached == run.planned and run.collisions == 0
    assert np.abs(run.trajectory[:, 4]).max() <= slow.max_speed + 1e-6 < TurtleBot().max_speed
    assert run.duration > default.duration
