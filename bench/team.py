"""Benchmark of a team of robots: the office patrol shared by 2–4 robots, and 10 robots on the
warehouse's automatic roadmap.

For each team: the team's cost (its dearest robot) and its largest loop against one robot's
optimal patrol, whether the allocation is exact, planning time; then, before → after (plain
prioritised planning → the chosen priority order and detours, ``schedule_team``'s
``improve``): scheduling time, the waiting its execution predicts (robot·metres), and over 5
loops in the pymunk world the contacts between robots and with walls, how long robots waited
for each other (robot·s) and how long the run took. Goals: 3 robots' largest loop ≤ 0.5 × one robot's loop on the office patrol of
every room, zero contacts, planning < 2 s; 10 robots on the warehouse in < 10 s.

The last row gives the warehouse's 10 robots crossing patrols of their own (each two random
nodes), where robots meet often and detours pay.

``--allocation`` measures only the allocation past the exact range: on random roadmaps, 4–5 robots
and 9–12 patrols (fixed seeds), the exact search's time and cost beside a brute force over every
allocation, the previous heuristic (greedy, moves and swaps) with its lower bound, and a search
stopped after a few nodes with the bound it proved; then ``plan_team`` itself, 5 robots and 12
patrols planned by the single-robot planner.

Run: ``.venv/bin/python bench/team.py [--loops 5] [--no-sim] [--allocation [--no-brute]]``; the
warehouse needs ``ELTLVIS_REAL_MAPS``. Prints Markdown tables; docs/team.md keeps them.
"""

from __future__ import annotations

import argparse
import itertools
import math
import random
import sys
import time
from pathlib import Path

import networkx as nx

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from planner.maps import load_map  # noqa: E402
from planner.maps.autoroadmap import auto_roadmap  # noqa: E402
from planner.planning.plan import optimal_plan  # noqa: E402
from planner.roadmap import Roadmap  # noqa: E402
from planner.team import Conflicts, allocate, plan_team, schedule_team  # noqa: E402
from planner.team.allocate import Cost  # noqa: E402
from planner.team.schedule import execution  # noqa: E402
from real_maps import real_maps  # noqa: E402
from robot_sim.team import MARGIN, simulate_team  # noqa: E402
from robot_sim.robot import TurtleBot  # noqa: E402
from robot_sim.world import map_segments  # noqa: E402

OFFICE = ROOT / "maps" / "office"
ROOMS = ["office1", "office2", "meeting", "lab", "kitchen", "office3", "storage", "office4"]
STARTS = ["c1", "c5", "c9", "c3"]
CLEARANCE = 2 * TurtleBot().radius + MARGIN


def row(name: str, roadmap: Roadmap, robots: dict[str, str], mission: str | dict[str, str], alone_loop: float,
        occupancy, loops: int, simulate: bool) -> None:
    began = time.perf_counter()
    if isinstance(mission, str):
        team = plan_team(roadmap, robots, formula=mission)
    else:
        team = plan_team(roadmap, robots, tasks=mission)
    planned = time.perf_counter() - began
    largest = max(p.cost.suffix for p in team.plans.values())
    ratio = f"{largest / alone_loop:.2f}" if isinstance(mission, str) else "—"
    cells = [name, str(len(robots)), f"{team.cost.max:.1f}", f"{largest:.1f}", ratio,
             "yes" if team.cost.exact else f"heuristic, gap {team.cost.max / team.cost.lower_bound - 1:.0%}",
             str(team.planned_shares), f"{planned * 1e3:.0f}"]
    measured: dict[bool, list[str]] = {}
    detours = ""
    for improve in (False, True):
        began = time.perf_counter()
        plan = schedule_team(roadmap, team, loops=loops, clearance=CLEARANCE, improve=improve)
        scheduled = time.perf_counter() - began
        waits = sum(t.waited for t in execution(plan, Conflicts(roadmap, CLEARANCE)).values())
        measured[improve] = [f"{scheduled * 1e3:.0f}", f"{waits:.1f}"]
        detours = ", ".join(sorted(plan.detours)) or "none"
        if simulate:
            run = simulate_team(roadmap, team, plan, occupancy_map=occupancy,
                                segments=map_segments(occupancy) if occupancy is not None else None)
            waited = sum(r.waited for r in run.runs.values())
            measured[improve] += [str(run.robot_contacts), str(run.wall_contacts), f"{waited:.0f}",
                                  f"{run.duration:.0f}", "yes" if run.finished else "NO"]
    pairs = [f"{before} → {after}" for before, after in zip(measured[False], measured[True])]
    cells += pairs[:1] + [detours] + pairs[1:]
    print("| " + " | ".join(cells) + " |", flush=True)


# --- Allocation past the exact range ----------------------------------------------------------

ALLOCATION_SEEDS = range(8)
#: The search budget of the last column: a search stopped early, and the lower bound it proved.
STOPPED = 10


def random_roadmap(seed: int) -> Roadmap:
    """24 random nodes on 12 × 12 m, each joined to its two nearest and to its nearest earlier one."""
    rng = random.Random(seed)
    points = [(rng.uniform(0, 12), rng.uniform(0, 12)) for _ in range(24)]
    edges = set()
    for k, p in enumerate(points):
        others = sorted((j for j in range(len(points)) if j != k), key=lambda j: math.dist(p, points[j]))
        earlier = [min(range(k), key=lambda j: math.dist(p, points[j]))] if k else []
        edges |= {(min(j, k), max(j, k)) for j in others[:2] + earlier}
    return Roadmap.model_validate({"nodes": [{"id": f"p{i}", "x": x, "y": y} for i, (x, y) in enumerate(points)],
                                   "edges": [{"u": f"p{i}", "v": f"p{j}"} for i, j in sorted(edges)]})


def allocation_instance(seed: int, n_robots: int,
                        n_tasks: int) -> tuple[Roadmap, dict[str, str], dict[str, str], Cost]:
    """``random_roadmap(seed)``, robots on random nodes, each task the patrol of another node
    (``robots``: start, ``places``: task → node); a robot's cost for its tasks is its round: the
    shortest closed walk from its start through all their nodes (Held–Karp on shortest paths)."""
    roadmap = random_roadmap(seed)
    rng = random.Random(seed)
    distance = dict(nx.all_pairs_dijkstra_path_length(roadmap.graph()))
    robots = dict(zip([f"r{i}" for i in range(n_robots)], rng.sample(roadmap.ids, n_robots)))
    others = [q for q in roadmap.ids if q not in robots.values()]
    places = dict(zip([f"t{j}" for j in range(n_tasks)], rng.sample(others, n_tasks)))
    walks: dict[str, dict[frozenset[str], float]] = {}
    for r, start in robots.items():
        ends = {(frozenset([t]), t): distance[start][places[t]] for t in places}
        for size in range(2, n_tasks + 1):
            for share in map(frozenset, itertools.combinations(places, size)):
                for t in share:
                    rest = share - {t}
                    ends[share, t] = min(ends[rest, u] + distance[places[u]][places[t]] for u in rest)
        walks[r] = {frozenset(): 0.0}
        for (share, last), length in ends.items():
            walks[r][share] = min(walks[r].get(share, math.inf), length + distance[places[last]][start])
    return roadmap, robots, places, lambda r, share: walks[r][share]


def brute_force(robots: list[str], tasks: list[str], cost: Cost) -> tuple[float, float]:
    """The least ``(max, sum)`` over every allocation, each tried in turn."""
    best = (math.inf, math.inf)
    for owners in itertools.product(robots, repeat=len(tasks)):
        costs = [cost(r, frozenset(t for t, o in zip(tasks, owners) if o == r)) for r in robots]
        best = min(best, (max(costs), sum(costs)))
    return best


def allocation_rows(brute: bool) -> None:
    print("\n| robots × tasks | seed | allocations | exact search (s) | shares costed | cost (max, sum) | "
          "brute force (s) | brute force (max, sum) | previous heuristic: max, lower bound | above optimum | "
          f"stopped after {STOPPED:,} nodes: max, lower bound | gap |")
    print("|" + "---|" * 12)
    for seed in ALLOCATION_SEEDS:
        for n_robots, n_tasks in [(4, 11) if seed % 2 == 0 else (5, 9)] + [(5, 12)] * (seed < 2):
            _, starts, places, cost = allocation_instance(seed, n_robots, n_tasks)
            robots, tasks = list(starts), list(places)
            shares: set[tuple[str, frozenset[str]]] = set()

            def counted(r: str, share: frozenset[str]) -> float:
                shares.add((r, share))
                return cost(r, share)

            began = time.perf_counter()
            exact = allocate(robots, tasks, counted)
            searched = time.perf_counter() - began
            if brute and n_robots ** n_tasks <= 5**9 * 3:
                began = time.perf_counter()
                optimum = brute_force(robots, tasks, cost)
                brute_cells = [f"{time.perf_counter() - began:.1f}", f"{optimum[0]:.2f}, {optimum[1]:.2f}"]
            else:
                optimum, brute_cells = (exact.max_cost, exact.sum_cost), ["—", "—"]
            previous = allocate(robots, tasks, cost, exact_limit=0, budget=0)
            stopped = allocate(robots, tasks, cost, exact_limit=0, budget=STOPPED)
            print(f"| {n_robots} × {n_tasks} | {seed} | {n_robots ** n_tasks:,} | {searched:.2f} | {len(shares)} | "
                  f"{exact.max_cost:.2f}, {exact.sum_cost:.2f}{'' if exact.exact else ' (stopped)'} | "
                  + " | ".join(brute_cells) + f" | {previous.max_cost:.2f}, {previous.lower_bound:.2f} | {previous.max_cost / optimum[0] - 1:+.1%} | "
                  f"{stopped.max_cost:.2f}, {stopped.lower_bound:.2f} | "
                  f"{stopped.max_cost / stopped.lower_bound - 1:.1%} |", flush=True)
    print("\n| planner costs: robots × patrols | seed | plan_team (s) | shares planned | cost (max, sum) | exact |")
    print("|---|---|---|---|---|---|")
    for seed in (0, 1):
        roadmap, starts, places, _ = allocation_instance(seed, 5, 12)
        began = time.perf_counter()
        team = plan_team(roadmap, starts, formula=" & ".join(f"G F {p}" for p in places.values()))
        print(f"| 5 × {len(team.allocation)} | {seed} | {time.perf_counter() - began:.1f} | {team.planned_shares} | "
              f"{team.cost.max:.2f}, {team.cost.sum:.2f} | {'yes' if team.cost.exact else 'no'} |", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--loops", type=int, default=5)
    parser.add_argument("--no-sim", action="store_true", help="plan and schedule only")
    parser.add_argument("--allocation", action="store_true", help="only the allocation past the exact range")
    parser.add_argument("--no-brute", action="store_true", help="leave out the brute force (about 10 s a row)")
    args = parser.parse_args()
    if args.allocation:
        allocation_rows(not args.no_brute)
        return
    header = ["map", "robots", "team cost (max)", "largest loop", "÷ one robot's loop", "exact",
              "shares planned", "plan ms", "schedule ms", "detours", "predicted wait (robot·m)"]
    if not args.no_sim:
        header += [f"robot contacts ({args.loops} loops)", "wall contacts", "waited (robot·s)", "run (s)",
                   "finished"]
    print("Each measured cell: plain prioritised planning → chosen order and detours.\n")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    office = Roadmap.load(OFFICE / "office.roadmap.json")
    occupancy = load_map(OFFICE / "office.yaml")
    mission = " & ".join(f"G F {r}" for r in ROOMS)
    alone = optimal_plan(office, mission, start=STARTS[0]).cost.suffix
    for k in (2, 3, 4):
        row("office", office, {f"r{i}": s for i, s in enumerate(STARTS[:k])}, mission, alone, occupancy,
            args.loops, not args.no_sim)
    folder = real_maps()
    if folder is None:
        print("\n(warehouse skipped: set ELTLVIS_REAL_MAPS)")
        return
    warehouse = load_map(folder / "warehouse.yaml")
    roadmap = auto_roadmap(warehouse).roadmap
    ids = list(roadmap.ids)
    regions = ids[:: max(1, len(ids) // 10)][:10]
    starts = [i for i in ids if i not in regions][:: max(1, len(ids) // 10)][:10]
    mission = " & ".join(f"G F {r}" for r in regions)
    alone = optimal_plan(roadmap, mission, start=starts[0]).cost.suffix
    row("warehouse", roadmap, {f"r{i}": s for i, s in enumerate(starts)}, mission, alone, warehouse, args.loops,
        not args.no_sim)
    places = random.Random(0).sample(ids, 30)
    patrols = {f"r{i}": f"G F {places[10 + 2 * i]} & G F {places[11 + 2 * i]}" for i in range(10)}
    row("warehouse, own patrols", roadmap, {f"r{i}": places[i] for i in range(10)}, patrols, alone, warehouse,
        args.loops, not args.no_sim)
    print(f"\nwarehouse automatic roadmap: {len(ids)} nodes, {roadmap.graph().number_of_edges()} edges; the team "
          "patrols 10 nodes; own patrols: 10 robots on random nodes, each patrolling two other random nodes")


if __name__ == "__main__":
    main()
