"""Benchmark of the planner: the exact cheapest run against the product objectives, on grid
surveillance missions, and the report's lab experiments (docs/plan.md).

Grids of N×N nodes, 4-connected, unit edges; k = N/10; regions a…j (one node each) at (row, col)
(k,k), (k,N-1-k), (N-1-k,N/2), (N-1-k,k), (N-1-k,N-1-k), (N/2,k), (N/2,N-1-k), (3k,N/2),
(N-1-3k,N/2), (3k,N-1-3k); ``o`` a wall on row N/2 from column N/5 to 4N/5 (excluded); the start
at (k, N/2). Surveillance of r regions: ``G F a & … & G !o``. For each case and objective: the
whole planning call in wall-clock ms and, in brackets, CPU ms (best of ``--repeat`` each) and the plan's cost. Objectives: ``product``, the
product objective of the previous planner (a cheapest product lasso, knot anywhere on its
loop; Smith et al. with that one change), ``classic`` (Smith et al.: knot at an accepting
product state; LOMAP's and P_MAS_TG's), ``exact`` (``optimal_plan``'s default, the minimum over
all robot lassos). Then formulas with ``X`` on the grids with 3 regions (classic and exact), the
lab experiments and 300×300 with 3 regions (exact only, once).

Two families on new layouts, the exact planner and the product search (``classic``) side by
side, one call each (CPU ms, the machine being shared), a product search past a budget shown as
its error: **patrols** ``G F r1 & … & G F rk`` of k rooms (one node each) on N×N grids with
random walls (N/5 segments of N/10 to N/3 nodes) and rooms and start at random free nodes,
with the cost of an independent Held–Karp DP up to 14 rooms;
**next-step responses** ``F c & G (a -> X^j !a)`` (j = 1…4) on N×N grids with a share of the
nodes labelled ``a`` at random, ``c`` and the start at random free nodes (seeded, so the same
layouts every run).

Run: ``.venv/bin/python bench/plan.py [--tables surveillance x lab patrols next] [--sizes 10 30 100]
[--regions 3 5 8 10] [--repeat 3] [--rooms 3 8 12 20 30] [--room-sizes 50 100 300]
[--next-sizes 20 50 100] [--shares 0.1 0.25 0.4] [--seeds 3]``; prints Markdown tables.
"""

from __future__ import annotations

import argparse
import random
import time
from pathlib import Path
from typing import Callable

import numpy as np
from scipy.sparse.csgraph import dijkstra

from planner.buchi import translate
from planner.errors import PlannerError
from planner.ltl.parser import parse
from planner.planning.paths import csr
from planner.planning.plan import Plan, cheapest_lasso, optimal_plan, plan_from_lasso
from planner.planning.product import build_product
from planner.roadmap import Roadmap
from planner.planning.ts import TransitionSystem

ROOT = Path(__file__).resolve().parent.parent
NAMES = "abcdefghij"
X_CASES = ["F c & G (a -> X !a)", "G (a -> X !b) & G F a", "F (a & X X !a)", "G (a -> X X !a) & F c"]
"""Formulas with ``X`` (no unlabelled node is neutral; docs/design/exact-lasso.md § Limits)."""
LAB_CASES = {"lab experiment 1": "(q0 -> X q1) & (q0 & F q2)", "lab experiment 2": "q0 & G F (q1 & F q2)"}


def places(n: int) -> list[tuple[int, int]]:
    k = max(1, n // 10)
    return [(k, k), (k, n - 1 - k), (n - 1 - k, n // 2), (n - 1 - k, k), (n - 1 - k, n - 1 - k),
            (n // 2, k), (n // 2, n - 1 - k), (3 * k, n // 2), (n - 1 - 3 * k, n // 2), (3 * k, n - 1 - 3 * k)]


def grid(n: int, regions: int) -> Roadmap:
    """The N×N grid with the first ``regions`` regions and the wall (see the module docstring)."""
    k = max(1, n // 10)
    named = {p: NAMES[i] for i, p in enumerate(places(n)[:regions])}
    wall = {(n // 2, col) for col in range(n // 5, n - n // 5)}

    def props(r: int, col: int) -> list[str]:
        return [named[(r, col)]] if (r, col) in named else ["o"] if (r, col) in wall else []

    nodes = [{"id": f"n{r}_{col}", "x": float(col), "y": float(-r), "props": props(r, col)}
             for r in range(n) for col in range(n)]
    edges = [{"u": f"n{r}_{col}", "v": f"n{r}_{col + 1}", "weight": 1.0} for r in range(n) for col in range(n - 1)]
    edges += [{"u": f"n{r}_{col}", "v": f"n{r + 1}_{col}", "weight": 1.0} for r in range(n - 1) for col in range(n)]
    return Roadmap.model_validate({"nodes": nodes, "edges": edges, "start": f"n{k}_{n // 2}"})


def surveillance(regions: int) -> str:
    return " & ".join([f"G F {NAMES[i]}" for i in range(regions)] + ["G !o"])


def product_plan(roadmap: Roadmap, formula: str, objective: str) -> Plan:
    """The previous planner: the cheapest lasso of the product TS × BA (degeneralised)."""
    tree = parse(formula)
    ts = TransitionSystem.from_roadmap(roadmap)
    product = build_product(ts, translate(tree))
    lasso = cheapest_lasso(product.graph(), product.init, product.accepting, objective=objective)
    return plan_from_lasso(product, lasso, formula=tree, objective=objective)


PLANNERS: dict[str, Callable[[Roadmap, str], Plan]] = {
    "product": lambda rm, f: product_plan(rm, f, "run"),
    "classic": lambda rm, f: optimal_plan(rm, f, objective="classic"),
    "exact": lambda rm, f: optimal_plan(rm, f),
}


def best_of(repeat: int, planner: Callable[[Roadmap, str], Plan], roadmap: Roadmap, formula: str) -> tuple[str, Plan]:
    """The best wall-clock and CPU milliseconds of ``repeat`` calls, as "wall (cpu)", and the plan.
    CPU time is what the call costs on a machine that other work shares."""
    wall, cpu, plan = float("inf"), float("inf"), None
    for _ in range(repeat):
        clock, ticks = time.perf_counter(), time.process_time()
        plan = planner(roadmap, formula)
        wall = min(wall, (time.perf_counter() - clock) * 1e3)
        cpu = min(cpu, (time.process_time() - ticks) * 1e3)
    digits = 0 if wall >= 100 else 1 if wall >= 10 else 2
    return f"{wall:,.{digits}f} ({cpu:,.{digits}f})", plan


def walled(n: int, seed: int) -> tuple[random.Random, list[tuple[int, int]]]:
    """The free nodes of an N×N grid with N/5 random wall segments (those connected to the
    most central free node), and the generator."""
    rng = random.Random(seed)
    wall = set()
    for _ in range(n // 5):
        r, c, length, across = rng.randrange(n), rng.randrange(n), rng.randrange(n // 10, n // 3), rng.random() < 0.5
        wall |= {(r, min(n - 1, c + i)) if across else (min(n - 1, r + i), c) for i in range(length)}
    free = {(r, c) for r in range(n) for c in range(n) if (r, c) not in wall}
    todo = [min(free, key=lambda p: (abs(p[0] - n // 2) + abs(p[1] - n // 2), p))]
    seen = set(todo)
    while todo:
        r, c = todo.pop()
        for q in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)):
            if q in free and q not in seen:
                seen.add(q)
                todo.append(q)
    return rng, sorted(seen)


def layout(free: list[tuple[int, int]], props: dict[tuple[int, int], list[str]], start: tuple[int, int]) -> Roadmap:
    """The grid roadmap of the ``free`` nodes (4-connected, unit edges) with labels ``props``."""
    ok = set(free)
    nodes = [{"id": f"n{r}_{c}", "x": float(c), "y": float(-r), "props": props.get((r, c), [])} for r, c in free]
    edges = [{"u": f"n{r}_{c}", "v": f"n{r}_{c + 1}"} for r, c in free if (r, c + 1) in ok]
    edges += [{"u": f"n{r}_{c}", "v": f"n{r + 1}_{c}"} for r, c in free if (r + 1, c) in ok]
    return Roadmap.model_validate({"nodes": nodes, "edges": edges, "start": f"n{start[0]}_{start[1]}"})


def patrol(n: int, rooms: int, seed: int) -> tuple[Roadmap, str]:
    """A patrol of ``rooms`` random rooms on a walled N×N grid."""
    rng, free = walled(n, seed)
    picks = rng.sample(free, rooms + 1)
    props = {p: [f"r{i + 1}"] for i, p in enumerate(picks[1:])}
    return layout(free, props, picks[0]), " & ".join(f"G F r{i + 1}" for i in range(rooms))


def response(n: int, share: float, nexts: int, seed: int) -> tuple[Roadmap, str]:
    """``F c & G (a -> X^nexts !a)`` on an N×N grid with ``share`` of its nodes ``a``."""
    rng, free = walled(n, seed)
    picks = rng.sample(free, int(share * len(free)) + 2)
    props = {p: ["a"] for p in picks[2:]}
    props[picks[1]] = ["c"]
    return layout(free, props, picks[0]), f"F c & G (a -> {'X ' * nexts}!a)"


HELD_KARP_ROOMS = 14
"""Patrols of up to this many rooms get the Held–Karp column (its DP has rooms·2^rooms states)."""


def held_karp(roadmap: Roadmap, rooms: int) -> float:
    """The cheapest lasso of the patrol of rooms r1 … rk (one node each), independently of the
    planner: a tour through the rooms (Held–Karp over (rooms visited, last room, whether the
    knot is placed)) in which one leg u → v is replaced by the cheapest walk u → x → v plus the
    prefix start → x, min over x of d(u, x) + d(x, v) + d(start, x) (the knot x on that leg)."""
    ts = TransitionSystem.from_roadmap(roadmap)
    nodes = [ts.labels.index(frozenset({f"r{i + 1}"})) for i in range(rooms)]
    dist = dijkstra(csr(ts.num_states, np.repeat(np.arange(ts.num_states), np.diff(ts.indptr)), ts.indices,
                        ts.weights), indices=nodes + [ts.init])
    leg = dist[:rooms, nodes]
    knot = np.array([[np.min(dist[u] + dist[v] + dist[rooms]) for v in range(rooms)] for u in range(rooms)])
    cost = np.full((1 << rooms, rooms, 2), np.inf)
    cost[1, 0, 0] = 0.0
    for mask in range(1, 1 << rooms, 2):
        for j in np.nonzero([mask >> j & 1 for j in range(rooms)])[0]:
            ahead = np.array([l for l in range(rooms) if not mask >> l & 1], dtype=np.int64)
            if len(ahead):
                wider = mask | (1 << ahead)
                without, placed = cost[mask, j]
                cost[wider, ahead, 0] = np.minimum(cost[wider, ahead, 0], without + leg[j, ahead])
                cost[wider, ahead, 1] = np.minimum(cost[wider, ahead, 1],
                                                   np.minimum(placed + leg[j, ahead], without + knot[j, ahead]))
    full = cost[(1 << rooms) - 1]
    return float(np.minimum(full[:, 1] + leg[:, 0], full[:, 0] + knot[:, 0]).min())


def side_by_side(roadmap: Roadmap, formula: str, repeat: int) -> str:
    """Exact and product-search (classic) cells: CPU ms and cost, or the error of a refusal."""
    cells = []
    for name in ("exact", "classic"):
        try:
            ms, plan = best_of(repeat, PLANNERS[name], roadmap, formula)
            cells.append(f"{ms.split('(')[1].rstrip(')')} | {plan.cost.total:g}")
        except PlannerError as error:
            cells.append(f"{str(error)[:60]} | –")
    return " | ".join(cells)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[10, 30, 100])
    parser.add_argument("--regions", type=int, nargs="+", default=[3, 5, 8, 10])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--tables", nargs="+", default=["surveillance", "x", "lab", "patrols", "next"],
                        choices=["surveillance", "x", "lab", "patrols", "next"])
    parser.add_argument("--rooms", type=int, nargs="+", default=[3, 8, 12, 20, 30])
    parser.add_argument("--room-sizes", type=int, nargs="+", default=[50, 100, 300])
    parser.add_argument("--next-sizes", type=int, nargs="+", default=[20, 50, 100])
    parser.add_argument("--shares", type=float, nargs="+", default=[0.1, 0.25, 0.4])
    parser.add_argument("--seeds", type=int, default=3)
    args = parser.parse_args()
    if "surveillance" in args.tables:
        surveillance_table(args)
    if "x" in args.tables:
        x_table(args)
    if "lab" in args.tables:
        lab_table(args)
    if "patrols" in args.tables:
        patrols_table(args)
    if "next" in args.tables:
        next_table(args)


def patrols_table(args: argparse.Namespace) -> None:
    """Patrols of random rooms: exact vs product search, and an independent Held–Karp DP's cost."""
    print()
    print("| grid | rooms | seed | exact CPU ms | exact cost | product search CPU ms | product search cost "
          "| Held–Karp cost |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for n in args.room_sizes:
        for rooms in args.rooms:
            for seed in range(args.seeds):
                roadmap, formula = patrol(n, rooms, seed)
                oracle = f"{held_karp(roadmap, rooms):g}" if 2 <= rooms <= HELD_KARP_ROOMS else "–"
                print(f"| {n}×{n} | {rooms} | {seed} | {side_by_side(roadmap, formula, 1)} | {oracle} |", flush=True)


def next_table(args: argparse.Namespace) -> None:
    """Next-step responses ``F c & G (a -> X^k !a)``: exact vs product search."""
    print()
    print("| grid | formula | share of a | seed | exact CPU ms | exact cost | product search CPU ms "
          "| product search cost |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    for n in args.next_sizes:
        for nexts in range(1, 5):
            for share in args.shares:
                for seed in range(args.seeds):
                    roadmap, formula = response(n, share, nexts, seed)
                    print(f"| {n}×{n} | `{formula}` | {share:.0%} | {seed} | "
                          f"{side_by_side(roadmap, formula, 1)} |", flush=True)


def surveillance_table(args: argparse.Namespace) -> None:
    print("| grid | regions | product ms (CPU) | product cost | classic ms (CPU) | classic cost | exact ms (CPU) "
          "| exact cost | exact: translate / key graph and prefix / loops ms | exact search states |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---|---:|")
    for n in args.sizes:
        for regions in args.regions:
            roadmap, formula = grid(n, regions), surveillance(regions)
            cells = []
            for name, planner in PLANNERS.items():
                ms, plan = best_of(args.repeat, planner, roadmap, formula)
                cells.append(f"{ms} | {plan.cost.total:g}")
            t = plan.timing_ms
            print(f"| {n}×{n} | {regions} | {' | '.join(cells)} | {t['translate']:.1f} / {t['product']:.1f} / "
                  f"{t['search']:.1f} | {plan.product.states:,} |", flush=True)


def x_table(args: argparse.Namespace) -> None:
    print()
    print("| grid | formula with X | classic ms (CPU) | classic cost | exact ms (CPU) | exact cost | exact search states |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for n in args.sizes:
        roadmap = grid(n, 3)
        for formula in X_CASES:
            cells = []
            for name in ("classic", "exact"):
                ms, plan = best_of(args.repeat, PLANNERS[name], roadmap, formula)
                cells.append(f"{ms} | {plan.cost.total:g}")
            print(f"| {n}×{n} | `{formula}` | {' | '.join(cells)} | {plan.product.states:,} |", flush=True)


def lab_table(args: argparse.Namespace) -> None:
    print()
    print("| case | objective | ms (CPU) | cost | plan |")
    print("|---|---|---:|---:|---|")
    lab = Roadmap.load(ROOT / "maps" / "lab" / "lab.roadmap.json")
    for case, formula in LAB_CASES.items():
        for name, planner in PLANNERS.items():
            ms, plan = best_of(max(args.repeat, 20), planner, lab, formula)
            run = " ".join(plan.prefix) + " (" + " ".join(plan.suffix) + ")ω"
            print(f"| {case} | {name} | {ms} | {plan.cost.total:.5f} | {run} |", flush=True)
    big = grid(300, 3)
    ms, plan = best_of(1, PLANNERS["exact"], big, surveillance(3))
    print(f"| 300×300, 3 regions | exact | {ms} | {plan.cost.total:g} | a {len(plan.suffix)}-node loop |")


if __name__ == "__main__":
    main()
