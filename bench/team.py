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

Run: ``.venv/bin/python bench/team.py [--loops 5] [--no-sim]``; the warehouse needs
``ELTLVIS_REAL_MAPS``. Prints Markdown tables; docs/team.md keeps them.
"""

from __future__ import annotations

import argparse
import random
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from planner.maps import load_map  # noqa: E402
from planner.maps.autoroadmap import auto_roadmap  # noqa: E402
from planner.plan import optimal_plan  # noqa: E402
from planner.roadmap import Roadmap  # noqa: E402
from planner.team import Conflicts, plan_team, schedule_team  # noqa: E402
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--loops", type=int, default=5)
    parser.add_argument("--no-sim", action="store_true", help="plan and schedule only")
    args = parser.parse_args()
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
