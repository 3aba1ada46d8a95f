"""Benchmark of the simulated TurtleBot: wall tracing per map, runs vs real time, collisions.

Run: ``ELTLVIS_REAL_MAPS=<folder of the real ROS maps> .venv/bin/python bench/sim.py``. Prints three
tables (markdown); ``docs/sim.md`` keeps them. The report gives no simulator figures (its robot was
real); the goals: at least 50× faster than real time headless, the 1006×1674 px warehouse map
traced in about a second, and no collision on an automatic roadmap.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import networkx as nx
import numpy as np

from planner.maps import load_map
from planner.planning.plan import Cost, Plan
from planner.roadmap import Roadmap
from real_maps import real_maps
from robot_sim import Simulation, simulate
from planner.maps.cells import pool_factor
from robot_sim.world import MAX_CELLS, map_segments, wall_segments

ROOT = Path(__file__).resolve().parent.parent
LAB = ROOT / "maps" / "lab"
REAL = real_maps() or Path("ELTLVIS_REAL_MAPS-is-unset")


def best_of(repeats: int, work) -> float:
    times = []
    for _ in range(repeats):
        began = time.perf_counter()
        work()
        times.append(time.perf_counter() - began)
    return min(times)


def walls_table() -> None:
    maps = [("lab", LAB / "lab.yaml")] + [(n, REAL / f"{n}.yaml") for n in ("turtlebot3_world", "depot", "warehouse")]
    print("| map | pixels | cell (px) | segments | trace (ms) | trace at full resolution (ms) |")
    print("|---|---|---|---|---|---|")
    for name, path in maps:
        if not path.is_file():
            print(f"| {name} | absent ({path}) | | | | |")
            continue
        occupancy = load_map(path)
        k = pool_factor(occupancy.height, occupancy.width, MAX_CELLS)
        segments = map_segments(occupancy)
        seconds = best_of(3, lambda: map_segments(occupancy))
        full = best_of(1, lambda: wall_segments(~occupancy.free, occupancy.resolution, occupancy.origin,
                                                max_cells=occupancy.height * occupancy.width))
        print(f"| {name} | {occupancy.width}×{occupancy.height} | {k} | {len(segments)} | "
              f"{seconds * 1e3:.0f} | {full * 1e3:.0f} |")
    print(f"\ncells traced at most: {MAX_CELLS:,}; target: warehouse in about 1 s\n")


def run_table() -> None:
    occupancy = load_map(LAB / "lab.yaml")
    roadmap = Roadmap.load(LAB / "lab.roadmap.json")
    plan = Plan(formula="q0 && G F (q1 && F q2)", start="q0", prefix=["q0", "q1", "q3"],
                suffix=["q2", "q3", "q1", "q3"], cost=Cost(prefix=0, suffix=0, total=0))
    segments = map_segments(occupancy)
    print("| run | dt (s) | loops | simulated (s) | wall (s) | × real time | steps | µs/step | distance (m) | collisions |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for dt, loops in [(1 / 60, 2), (1 / 30, 2), (1 / 60, 10)]:
        walls, factors, last = [], [], None
        for seed in range(3):
            began = time.perf_counter()
            sim = Simulation(roadmap, plan, occupancy_map=occupancy, loops=loops, seed=seed, segments=segments)
            while not sim.done:
                sim.step(dt)
            last = sim.result()
            wall = time.perf_counter() - began
            walls.append(wall)
            factors.append(last.duration / wall)
        steps = len(last.trajectory) - 1
        wall = statistics.median(walls)
        print(f"| lab, experiment 2 | {dt:.4f} | {loops} | {last.duration:.1f} | {wall:.3f} | "
              f"{statistics.median(factors):.0f} | {steps} | {wall / steps * 1e6:.0f} | "
              f"{last.distance:.2f} | {last.collisions} |")
    print("\nwall time excludes tracing the walls (done once per map); median of seeds 0–2; "
          "target: ≥ 50× real time\n")


def surveillance(roadmap: Roadmap, places: int = 3) -> str:
    """``G F a & G F b & …``: the start's farthest node along the roadmap, then the node farthest
    from all chosen so far, ``places`` times."""
    graph = roadmap.graph()
    chosen = [roadmap.start]
    for _ in range(places):
        lengths = nx.multi_source_dijkstra_path_length(graph, chosen)
        chosen.append(max(sorted(lengths), key=lengths.get))
    return " & ".join(f"G F {name}" for name in chosen[1:])


def deviation(run, stops) -> float:
    """The farthest the robot's centre strayed from the legs it drove (metres)."""
    points = np.array([(s.x, s.y) for s in stops])
    a, b = points[:-1], points[1:]
    ab = b - a
    xy = run.trajectory[:, 1:3]
    worst = 0.0
    for chunk in np.array_split(xy, max(1, len(xy) // 2000)):
        t = np.clip(np.einsum("nmk,mk->nm", chunk[:, None] - a[None], ab) / np.maximum((ab**2).sum(1), 1e-12), 0, 1)
        gap = np.linalg.norm(chunk[:, None] - (a[None] + t[..., None] * ab[None]), axis=2).min(axis=1)
        worst = max(worst, float(gap.max()))
    return worst


def collisions_table(seeds: int = 3) -> None:
    from planner.maps.autoroadmap import auto_roadmap
    from planner.planning.plan import optimal_plan
    from robot_sim.follower import stops

    maps = [(n, REAL / f"{n}.yaml") for n in ("turtlebot3_world", "depot", "warehouse")]
    maps += [("office", ROOT / "maps" / "office" / "office.yaml"), ("lab", LAB / "lab.yaml")]
    print("| map, automatic roadmap | nodes | surveillance plan | simulated (s) | collisions (seeds 0–2) | "
          "least clearance (m) | farthest from the path (m) | reached all |")
    print("|---|---|---|---|---|---|---|---|")
    for name, path in maps:
        if not path.is_file():
            print(f"| {name} | absent ({path}) | | | | | | |")
            continue
        occupancy = load_map(path)
        roadmap = auto_roadmap(occupancy).roadmap
        formula = surveillance(roadmap)
        plan = optimal_plan(roadmap, formula)
        segments = map_segments(occupancy)
        collisions, clearances, strays, durations, reached = [], [], [], [], True
        for seed in range(seeds):
            run = simulate(roadmap, plan, occupancy_map=occupancy, loops=2, seed=seed, segments=segments)
            collisions.append(run.collisions)
            clearances.append(float(np.asarray(occupancy.clearance(run.trajectory[:, 1], run.trajectory[:, 2])).min()))
            strays.append(deviation(run, stops(roadmap, plan, 2)))
            durations.append(run.duration)
            reached = reached and run.reached == run.planned
        print(f"| {name} | {len(roadmap.nodes)} | `{formula}` | {statistics.median(durations):.0f} | "
              f"{' '.join(map(str, collisions))} | {min(clearances):.3f} | {max(strays):.3f} | {reached} |")
    print("\n2 loops of the plan; clearance is the map's distance field at the robot's centre (the roadmap "
          "keeps 0.25 m; the robot's radius is 0.17 m); goal: no collision\n")


if __name__ == "__main__":
    walls_table()
    run_table()
    collisions_table()
