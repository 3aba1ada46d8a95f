"""Benchmark of live replanning: how long a replan takes while the robot drives.

Run: ``.venv/bin/python bench/live.py``. Prints a markdown table; ``docs/live.md`` keeps it.
Three roadmaps: the bundled lab (6 nodes) and office (20), and an automatic roadmap of the real
warehouse map (``warehouse.yaml`` in the folder ``ELTLVIS_REAL_MAPS`` names; skipped when that
is unset). On each, the robot drives a patrol with a one-time goal and an avoided place; every
few seconds the door on the next edge of its route closes, and opens again a little later;
one box and one push come on top. Goals (median replan): lab < 10 ms, office and warehouse
< 100 ms. A replan's time is the whole of :meth:`robot_sim.LiveRun.apply`: progression,
translation (cached per formula), product, search and, when there is no plan, the explanation.
Both the wall-clock time and the process's CPU time are printed: on a shared machine the wall
clock also counts the time other processes held the cores.

A second table times the re-localisation after a push: the robot is put down at
:data:`PUSHES` random points of the map that are not wall (seeded), one after the other, each
after a few seconds of driving; per push, the search for the ways back through free space
(:func:`planner.planning.replan.ways_back`) and the whole :meth:`robot_sim.LiveRun.apply` (the search and
the plan from the hub node that picks the node to drive back to), in CPU time. The first push
also builds the free space's grid graph (kept for the next pushes); its time is apart.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numpy as np

from planner.maps import load_map
from planner.maps.autoroadmap import auto_roadmap
from planner.maps.way_back import free_space
from planner.planning.replan import ways_back
from planner.roadmap import Roadmap
from real_maps import real_maps
from robot_sim import BlockEdge, LiveRun, Obstacle, Push, UnblockEdge
from robot_sim.world import map_segments

ROOT = Path(__file__).resolve().parent.parent
DT = 1 / 30
PERIOD = 4.0
"""Seconds between two door events."""
PUSHES = 20
"""Random drop points per map in the re-localisation table."""


def cases() -> list[tuple[str, Roadmap, object, str]]:
    lab = load_map(ROOT / "maps/lab/lab.yaml")
    office = load_map(ROOT / "maps/office/office.yaml")
    out = [
        ("lab", Roadmap.load(ROOT / "maps/lab/lab.roadmap.json"), lab, "F q4 & G F q5 & G F q3 & G F q0"),
        ("office", Roadmap.load(ROOT / "maps/office/office.roadmap.json"), office,
         "F printer & G F kitchen & G F desk & G F meeting & G !storage"),
    ]
    folder = real_maps()
    if folder is None:
        print("(warehouse skipped: ELTLVIS_REAL_MAPS is unset)", file=sys.stderr)
        return out
    warehouse = load_map(folder / "warehouse.yaml")
    roadmap = auto_roadmap(warehouse).roadmap
    ids = roadmap.ids
    picks = [ids[len(ids) * k // 5] for k in (1, 2, 3, 4)]
    formula = f"F {picks[0]} & G F {picks[1]} & G F {picks[2]} & G F {ids[0]} & G !{picks[3]}"
    out.append(("warehouse (auto roadmap)", roadmap, warehouse, formula))
    return out


def drive(roadmap: Roadmap, occupancy, formula: str, duration: float) -> tuple[LiveRun, float, list]:
    """The live run with a door closing on the route every PERIOD s (opened PERIOD/2 later);
    also the wall time and, per event, (wall ms, CPU ms, whether it found a plan)."""
    began = time.perf_counter()
    run = LiveRun(roadmap, formula, occupancy_map=occupancy, segments=map_segments(occupancy))
    timed = []

    def apply(event) -> None:
        wall, cpu = time.perf_counter(), time.process_time()
        run.apply(event)
        timed.append(((time.perf_counter() - wall) * 1e3, (time.process_time() - cpu) * 1e3,
                      run.stopped is None))
    closed = None
    next_event = PERIOD
    extra = [Obstacle(duration * 0.4, *_midpoint(roadmap, 0), 0.05), Push(duration * 0.7, *_offset(roadmap, 1))]
    while run.time < duration:
        if extra and run.time >= extra[0].t:
            apply(extra.pop(0))
        if run.time >= next_event:
            if closed is not None:
                apply(UnblockEdge(run.time, *closed))
                closed, next_event = None, run.time + PERIOD
            elif run.leg is not None:
                closed = run.leg
                apply(BlockEdge(run.time, *closed))
                next_event = run.time + PERIOD / 2
        run.step(DT)
    return run, time.perf_counter() - began, timed


def relocalise(roadmap: Roadmap, occupancy, formula: str) -> tuple[float, list[tuple[float, float, bool]]]:
    """CPU ms of the first push (it builds the free space), then per push (search ms, apply ms,
    back on the roadmap)."""
    free_space.cache_clear()
    run = LiveRun(roadmap, formula, occupancy_map=occupancy, segments=map_segments(occupancy))
    rng = np.random.default_rng(0)
    free = np.argwhere(occupancy.free)
    first, timed = 0.0, []
    for k in range(PUSHES + 1):
        v, u = free[rng.integers(len(free))]
        x, y = occupancy.pixel_to_world(u, v)
        cpu = time.process_time()
        run.apply(Push(run.time, x, y))
        whole = (time.process_time() - cpu) * 1e3
        cpu = time.process_time()
        ways_back(run.mission, run.world, x, y)
        search = (time.process_time() - cpu) * 1e3
        if k == 0:
            first = whole
        else:
            timed.append((search, whole, run.stopped is None))
        for _ in range(int(3 / DT)):
            run.step(DT)
    return first, timed


def _spread(values: list[float]) -> str:
    ordered = sorted(values)
    return f"{statistics.median(ordered):.1f} / {ordered[int(0.9 * (len(ordered) - 1))]:.1f} / {ordered[-1]:.1f}"


def _midpoint(roadmap: Roadmap, k: int) -> tuple[float, float]:
    e = roadmap.edges[k]
    a, b = roadmap.node(e.u), roadmap.node(e.v)
    return (a.x + b.x) / 2, (a.y + b.y) / 2


def _offset(roadmap: Roadmap, k: int) -> tuple[float, float]:
    node = roadmap.nodes[k]
    return node.x + 0.1, node.y + 0.1


def _median(values: list[float]) -> str:
    return f"{statistics.median(values):.1f}" if values else "–"


def main() -> None:
    print("| roadmap | nodes | edges | replans (stops) | median wall (ms) | median CPU (ms) | p90 CPU (ms) | "
          "max CPU (ms) | median stop, CPU (ms) | goal (median) | run (s robot / s wall) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name, roadmap, occupancy, formula in cases():
        run, wall, timed = drive(roadmap, occupancy, formula, 90.0)
        planned = sorted(cpu for _, cpu, ok in timed if ok)
        walls = [w for w, _, ok in timed if ok]
        stops = [cpu for _, cpu, ok in timed if not ok]
        goal = 10.0 if name == "lab" else 100.0
        met = "met" if planned and statistics.median(planned) < goal else "MISSED"
        p90 = f"{planned[int(0.9 * (len(planned) - 1))]:.1f}" if planned else "–"
        top = f"{max(planned):.1f}" if planned else "–"
        print(f"| {name} | {len(roadmap.nodes)} | {len(roadmap.edges)} | {len(planned)} ({len(stops)}) | "
              f"{_median(walls)} | {_median(planned)} | {p90} | {top} | {_median(stops)} | "
              f"< {goal:.0f} ms: {met} (CPU) | {run.time:.0f} / {wall:.1f} |")
        print(f"{name}: {formula}", file=sys.stderr)
    print()
    print("| roadmap | pushes | back on the roadmap | stopped | search median / p90 / max CPU (ms) | "
          "re-localisation (apply) median / p90 / max CPU (ms) | first push, with the grid (ms) |")
    print("|---|---|---|---|---|---|---|")
    pushed = cases()
    if len(pushed) == 3:  # goals only, no G F: the hub plan's X formula is the exact core's slow case
        name, roadmap, occupancy, _ = pushed[-1]
        ids = roadmap.ids
        pushed.append((f"{name}, goals only", roadmap, occupancy, f"F {ids[50]} & F {ids[120]}"))
    for name, roadmap, occupancy, formula in pushed:
        first, timed = relocalise(roadmap, occupancy, formula)
        back = sum(ok for _, _, ok in timed)
        print(f"| {name} | {len(timed)} | {back} | {len(timed) - back} | {_spread([s for s, _, _ in timed])} | "
              f"{_spread([w for _, w, _ in timed])} | {first:.0f} |")
        print(f"{name}: {formula}", file=sys.stderr)


if __name__ == "__main__":
    main()
