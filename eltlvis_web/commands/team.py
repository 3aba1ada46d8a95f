"""``eltlvis team ROADMAP --robot NAME=NODE… (--formula F | --task NAME=F…) [--sketch NAME=FILE]…
[--map MAP] [--suffix-weight L] [--simulate [--loops K] [--mcap OUT]]``: plan a team of robots (docs/team.md).

``--formula`` is a team mission: its tasks are shared out among the robots and its rules bind
every robot (:func:`planner.team.plan_team`); ``--task`` gives a robot its own formula instead.
``--sketch NAME=FILE`` gives robot NAME a sketch (an ``eltlvis-sketch`` file) to follow where its
share allows.
Prints the team plan as JSON: ``allocation`` (task → robot), ``shares`` (each robot's formula),
``plans`` (each robot's ``prefix``, ``suffix``, ``cost``), ``cost`` (``max``, ``sum``, the
allocation's ``lower_bound`` and whether it is ``exact``). ``--simulate`` also drives every robot
together on the map (:func:`robot_sim.team.simulate_team`) and adds ``simulation``: contacts
between robots and with walls, and each robot's monitor and ``detour`` (the plan it drove instead
of its own to wait less, or null); ``--mcap`` records that run with ROS 2 topics.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from eltlvis_web.commands import emit, ros_module
from planner.errors import PlannerError
from planner.maps import load_map, roadmap_map
from planner.roadmap import Roadmap
from planner.sketch import Sketch
from planner.team import plan_team, schedule_team
from robot_sim.run import MAX_LOOPS, check_loops
from robot_sim.team import simulate_team


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("roadmap", help="an eltlvis-roadmap file")
    parser.add_argument("--robot", action="append", default=[], metavar="NAME=NODE",
                        help="a robot and its start node (repeat for each robot)")
    spec = parser.add_mutually_exclusive_group(required=True)
    spec.add_argument("--formula", help="a team mission, shared out among the robots")
    spec.add_argument("--task", action="append", metavar="NAME=FORMULA", help="a robot's own task (repeat)")
    parser.add_argument("--sketch", action="append", default=[], metavar="NAME=FILE",
                        help="a sketch for robot NAME to follow (an eltlvis-sketch file; repeat)")
    parser.add_argument("--suffix-weight", type=float, default=1.0, help="λ: the weight of each loop's cost")
    parser.add_argument("--map", help="map YAML or image for walls (default: the roadmap's map)")
    parser.add_argument("--simulate", action="store_true", help="drive the robots together on the map")
    parser.add_argument("--loops", type=int, default=1, help=f"with --simulate: rounds of each loop (1 to {MAX_LOOPS})")
    parser.add_argument("--mcap", help="with --simulate: record the robots' run here as MCAP (docs/ros.md)")


def pairs(values: list[str], what: str) -> dict[str, str]:
    """``NAME=VALUE`` arguments as a dict, each name once.

    >>> pairs(["r1=q0", "r2 = q4"], "--robot")
    {'r1': 'q0', 'r2': 'q4'}
    """
    out: dict[str, str] = {}
    for value in values:
        name, sep, rest = value.partition("=")
        name, rest = name.strip(), rest.strip()
        if not sep or not name or not rest:
            raise PlannerError(what, repr(value), "write NAME=VALUE")
        if name in out:
            raise PlannerError(what, repr(value), f"{name} is given twice")
        out[name] = rest
    return out


def run(args: argparse.Namespace) -> int:
    check_loops(args.loops)
    roadmap_file = Path(args.roadmap)
    roadmap = Roadmap.load(roadmap_file)
    robots = pairs(args.robot, "--robot")
    tasks = pairs(args.task, "--task") if args.task else None
    sketches: dict[str, list] = {}
    for value in args.sketch:
        name, _, path = value.partition("=")
        if not name.strip() or not path.strip():
            raise PlannerError("--sketch", repr(value), "write NAME=FILE")
        sketches.setdefault(name.strip(), []).append(Sketch.load(path.strip()).points)
    team = plan_team(roadmap, robots, formula=args.formula, tasks=tasks, sketches=sketches,
                     suffix_weight=args.suffix_weight)
    out = team.model_dump(mode="json", include={"mode", "formula", "rules", "allocation", "shares", "cost", "planned_shares", "timing_ms"})
    out["plans"] = {r: {"start": p.start, "prefix": p.prefix, "suffix": p.suffix, "cost": p.cost.model_dump()}
                    for r, p in team.plans.items()}
    if args.mcap and not args.simulate:
        raise PlannerError("--mcap", args.mcap, "records the team's run: give --simulate too")
    mcap_file = ros_module("mcap_file") if args.mcap else None
    if args.simulate:
        occupancy = load_map(args.map) if args.map else roadmap_map(roadmap, roadmap_file)
        result = simulate_team(roadmap, team, schedule_team(roadmap, team, loops=args.loops), occupancy_map=occupancy)
        if mcap_file is not None:
            mcap_file.write_mcap(args.mcap, ros_module("recording").team_recording(roadmap, result, occupancy))
        out["simulation"] = {
            "loops": args.loops,
            "robot_contacts": result.robot_contacts,
            "wall_contacts": result.wall_contacts,
            "finished": result.finished,
            "stalled": result.stalled,
            "duration": round(result.duration, 3),
            "robots": {r: {"reached": list(x.reached), "skipped": list(x.skipped), "waited": round(x.waited, 3),
                           "wall_contacts": x.wall_contacts, "monitor": str(x.verdict),
                           "progress": [str(c) for c in x.progress],
                           "detour": ({"prefix": result.detours[r].prefix, "suffix": result.detours[r].suffix,
                                       "cost": result.detours[r].cost.model_dump()} if r in result.detours else None)}
                       for r, x in result.runs.items()},
        }
    emit(out)
    return 0
