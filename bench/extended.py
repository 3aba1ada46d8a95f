"""Benchmark of the extended planner: the cost of sketch-awareness on the 100×100 grid.

The grid of ``bench/plan.py`` (4-connected, unit edges; a, b, c at three places, o a wall on the
middle row) with the surveillance mission ``G F a && G F b && G F c && G !o`` and the sequenced
visit ``F(a && F(b && F c))``, planned with 0, 1 and 5 sketches (strokes in map metres, a point
every 0.1 m, matched at the default spacing of half an edge):

1. from the start down to row 20 and west to a (a detour the plan can take);
2. from a down column 10 to row 89, then east to c;
3. a shortcut through the wall 4 columns from its west end, rows 70 → 30 (the specification
   forbids it: the constrained BMP goes round the end of the wall);
4. a loop round a 10×10 square from b back to b (cyclic);
5. far from everything, bottom right (the plan does not need it).

The row "5, wall middle" replaces sketch 3 by one from c straight up column 50 to row 10,
through the middle of the wall: the worst case, as the closest allowed walk is 30 columns away
and the constrained BMP's dynamic program must cover the whole grid.

For each case: the exact search's size (states settled, edges relaxed), time per phase
(translate; product = the roadmap × automaton pairs and which are live, or the key-node graph and
prefix search without sketches; sketches = macro transitions and constrained BMPs; search; other =
the transition system and matching the strokes), the whole call, the plan's real cost and each
sketch's status. The report gives no timings
for its extended planner; the plain planner's figures (docs/plan.md) are the 0-sketch rows.

Run: ``.venv/bin/python bench/extended.py [--size 100] [--repeat 3]``; prints a Markdown table.
"""

from __future__ import annotations

import argparse
import importlib.util
import time
from pathlib import Path

import numpy as np

from planner.planning.extended import plan_with_sketches
from planner.roadmap import Roadmap

HERE = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("bench_plan", HERE / "plan.py")
bench_plan = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench_plan)

CASES = {"surveillance": bench_plan.surveillance(3), "sequenced": "F (a & F (b & F c))"}


def stroke(corners: list[tuple[int, int]], step: float = 0.1) -> list[tuple[float, float]]:
    """A stroke through grid cells (row, column), as map points (x = column, y = -row) every ``step`` m,
    0.2 m off the grid lines so that it is a sketch, not a copy of the roadmap."""
    pts = [np.array([c + 0.2, -r - 0.2]) for r, c in corners]
    out = [pts[0]]
    for a, b in zip(pts, pts[1:]):
        k = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        out.extend(a + (b - a) * t for t in np.linspace(0, 1, k + 1)[1:])
    return [tuple(p) for p in np.array(out).tolist()]


def sketches(n: int, wall_middle: bool = False) -> list[list[tuple[float, float]]]:
    k = max(1, n // 10)
    start, a, b, c = (k, n // 2), (k, k), (k, n - 1 - k), (n - 1 - k, n // 2)
    west = n // 5 + 4
    return [
        stroke([start, (2 * k, n // 2), (2 * k, k), a]),
        stroke([a, (n - 1 - k, k), c]),
        stroke([c, (k, n // 2)]) if wall_middle else stroke([(n // 2 + 2 * k, west), (n // 2 - 2 * k, west)]),
        stroke([b, (b[0] + k, b[1]), (b[0] + k, b[1] - k), (b[0], b[1] - k), b]),
        stroke([(n - 1, n - 1), (n - 1 - k, n - 1)]),
    ]


def measure(roadmap: Roadmap, formula: str, strokes: list, repeat: int) -> tuple[float, float, object]:
    """The best of ``repeat`` calls: (wall s, CPU s, plan)."""
    best = None
    for _ in range(repeat):
        clock, cpu = time.perf_counter(), time.process_time()
        plan = plan_with_sketches(roadmap, formula, strokes)
        wall, cpu = time.perf_counter() - clock, time.process_time() - cpu
        if best is None or wall < best[0]:
            best = (wall, cpu, plan)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=100)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    n = args.size
    roadmap = bench_plan.grid(n, 3)
    runs = [("0", []), ("1", sketches(n)[:1]), ("5", sketches(n)), ("5, wall middle", sketches(n, wall_middle=True))]
    print("| case | sketches | search states | search edges | translate ms | product ms | "
          "sketches ms | search ms | other ms (TS, matching) | plan ms (all) | plan ms (CPU) | cost | statuses |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for case, formula in CASES.items():
        for count, strokes in runs:
            wall, cpu, plan = measure(roadmap, formula, strokes, args.repeat if count != "5, wall middle" else 1)
            t = plan.timing_ms
            statuses = ", ".join(r.status for r in plan.sketches) or "–"
            print(f"| {case} | {count} | {plan.product.states:,} | {plan.product.edges:,} | {t['translate']:,.1f} | "
                  f"{t['product']:,.1f} | {t.get('sketches', 0.0):,.1f} | {t['search']:,.1f} | "
                  f"{wall * 1e3 - sum(t.values()):,.1f} | {wall * 1e3:,.1f} | {cpu * 1e3:,.1f} | "
                  f"{plan.cost.total:g} | {statuses} |", flush=True)


if __name__ == "__main__":
    main()
