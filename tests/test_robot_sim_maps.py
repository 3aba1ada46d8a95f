"""The issue's "Done when": the report's experiment 2 on the lab map, and a real ROS map."""

from __future__ import annotations

from pathlib import Path

import networkx as nx
import numpy as np

from planner.maps import load_map
from planner.planning.plan import Cost, Plan
from planner.roadmap import Roadmap
from robot_sim import TurtleBot, simulate

LAB = Path(__file__).resolve().parent.parent / "maps" / "lab"
ROBOT = TurtleBot()


def collapse(nodes: tuple[str, ...]) -> list[str]:
    return [n for i, n in enumerate(nodes) if i == 0 or nodes[i - 1] != n]


def is_subsequence(small: list[str], big: list[str]) -> bool:
    it = iter(big)
    return all(any(x == y for y in it) for x in small)


def test_experiment_2_on_the_lab_map() -> None:
    """``q0 && G F (q1 && F q2)`` (report §Experiments): prefix to q1, then q2 and back, twice."""
    occupancy = load_map(LAB / "lab.yaml")
    roadmap = Roadmap.load(LAB / "lab.roadmap.json")
    # the cheapest lasso by hand: q1–q3–q2 (2.33 m) is shorter than q1–q4–q2 (2.53 m)
    plan = Plan(formula="q0 && G F (q1 && F q2)", start="q0", prefix=["q0", "q1", "q3"],
                suffix=["q2", "q3", "q1", "q3"], cost=Cost(prefix=1.76, suffix=4.66, total=6.42))
    run = simulate(roadmap, plan, occupancy_map=occupancy, loops=2, seed=0)
    assert run.reached == run.planned and run.skipped == ()
    seen = [p for n in run.reached for p in roadmap.node(n).props if p in ("q0", "q1", "q2")]
    assert collapse(tuple(seen)) == ["q0", "q1", "q2", "q1", "q2", "q1", "q2"]
    assert is_subsequence(["q0", "q1", "q2", "q1", "q2"], collapse(run.reached))
    assert run.collisions == 0 and run.monitor.satisfied
    traj = run.trajectory
    assert np.abs(traj[:, 4]).max() <= ROBOT.max_speed + 1e-6
    assert np.abs(traj[:, 5]).max() <= ROBOT.max_turn_rate + 1e-6
    clearance = np.asarray(occupancy.clearance(traj[:, 1], traj[:, 2]))
    assert clearance.min() >= ROBOT.radius - occupancy.resolution


def test_a_far_node_on_the_real_turtlebot3_world_with_an_automatic_roadmap(real_maps: Path) -> None:
    from planner.maps.autoroadmap import auto_roadmap

    occupancy = load_map(real_maps / "turtlebot3_world.yaml")
    roadmap = auto_roadmap(occupancy).roadmap
    lengths, paths = nx.single_source_dijkstra(roadmap.graph(), roadmap.start)
    far = max(lengths, key=lengths.get)
    path = paths[far]
    assert lengths[far] > 3.0 and len(path) >= 4  # across the arena, between the pillars
    plan = Plan(formula=f"F {far}", start=roadmap.start, prefix=path, suffix=[far],
                cost=Cost(prefix=lengths[far], suffix=0, total=lengths[far]))
    run = simulate(roadmap, plan, occupancy_map=occupancy, seed=1)
    assert run.reached == run.planned and run.collisions == 0 and run.monitor.satisfied
    traj = run.trajectory
    clearance = np.asarray(occupancy.clearance(traj[:, 1], traj[:, 2]))
    assert clearance.min() >= ROBOT.radius - occupancy.resolution
    assert np.abs(traj[:, 4]).max() <= ROBOT.max_speed + 1e-6


def test_surveillance_on_automatic_roadmaps_keeps_the_clearance_without_collisions(real_maps: Path) -> None:
    """Two loops of ``G F a & G F b & G F c`` over far-apart nodes: the robot keeps to its path."""
    from planner.maps.autoroadmap import DEFAULT_CLEARANCE, auto_roadmap
    from planner.planning.plan import optimal_plan
    from robot_sim.follower import stops

    for path in (real_maps / "turtlebot3_world.yaml", LAB / "lab.yaml"):
        occupancy = load_map(path)
        roadmap = auto_roadmap(occupancy).roadmap
        graph = roadmap.graph()
        chosen = [roadmap.start]
        for _ in range(3):
            lengths = nx.multi_source_dijkstra_path_length(graph, chosen)
            chosen.append(max(sorted(lengths), key=lengths.get))
        plan = optimal_plan(roadmap, " & ".join(f"G F {n}" for n in chosen[1:]))
        run = simulate(roadmap, plan, occupancy_map=occupancy, loops=2, seed=0)
        assert run.collisions == 0 and run.reached == run.planned and run.monitor.satisfied
        legs = np.array([(s.x, s.y) for s in stops(roadmap, plan, 2)])
        a, ab = legs[:-1], legs[1:] - legs[:-1]
        xy = run.trajectory[:, 1:3]
        t = np.clip(np.einsum("nmk,mk->nm", xy[:, None] - a[None], ab) / np.maximum((ab**2).sum(1), 1e-12), 0, 1)
        stray = np.linalg.norm(xy[:, None] - (a[None] + t[..., None] * ab[None]), axis=2).min(axis=1)
        assert stray.max() < 0.04  # well inside the 8 cm the clearance keeps beyond the robot's radius
        clearance = np.asarray(occupancy.clearance(xy[:, 0], xy[:, 1]))
        assert clearance.min() >= DEFAULT_CLEARANCE - 0.04 - occupancy.resolution
