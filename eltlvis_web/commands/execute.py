"""``eltlvis execute ROADMAP (--formula F | --graph G) [--map MAP] [--duration S] [--block U,V@T]…
[--unblock U,V@T]… [--obstacle X,Y,R@T]… [--push X,Y@T]… [--trajectory OUT.csv] [--mcap OUT.mcap]``.

Drives the mission live (:func:`robot_sim.execute`): the robot plans, drives, and replans at each
event (a door on edge U–V closes or opens at T seconds, a box of radius R appears at (X, Y), the
robot is carried to (X, Y)). Prints the execution as JSON: the word of entered nodes, every
replan with its reason and planning time, collisions, and the monitor's status per conjunct.
The walls come from ``--map`` or the roadmap's own map, as for ``eltlvis simulate``.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from eltlvis_web.commands import emit, ros_module
from eltlvis_web.commands.simulate import trajectory_csv
from planner.io.atomic import write_text_atomic
from planner.errors import PlannerError
from planner.ltlvis import SpecGraph, to_formula
from planner.maps import load_map, roadmap_map
from planner.roadmap import Roadmap
from planner.sketch import Sketch
from planner.planning.events import BlockEdge, Event, Obstacle, Push, UnblockEdge
from robot_sim.live import MAX_DURATION, execute

NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
SHAPES = {
    "block": (rf"(\w+),(\w+)@({NUMBER})", "U,V@T (edge U–V closes at T seconds)"),
    "unblock": (rf"(\w+),(\w+)@({NUMBER})", "U,V@T (edge U–V opens at T seconds)"),
    "obstacle": (rf"({NUMBER}),({NUMBER}),({NUMBER})@({NUMBER})", "X,Y,R@T (a box of radius R at X,Y at T s)"),
    "push": (rf"({NUMBER}),({NUMBER})@({NUMBER})", "X,Y@T (the robot is carried to X,Y at T s)"),
}


def parse_event(kind: str, text: str) -> Event:
    """One ``--block``/``--unblock``/``--obstacle``/``--push`` value as an event.

    >>> parse_event("block", "q1,q3@5"), parse_event("push", "1.5,-2@12.5")
    (BlockEdge(t=5.0, u='q1', v='q3'), Push(t=12.5, x=1.5, y=-2.0))
    """
    pattern, shape = SHAPES[kind]
    match = re.fullmatch(pattern, text.replace(" ", ""))
    if match is None:
        raise PlannerError(f"--{kind}", repr(text), f"write {shape}")
    parts = match.groups()
    if kind in ("block", "unblock"):
        return (BlockEdge if kind == "block" else UnblockEdge)(float(parts[2]), parts[0], parts[1])
    numbers = [float(p) for p in parts]
    if kind == "obstacle":
        return Obstacle(numbers[3], numbers[0], numbers[1], numbers[2])
    return Push(numbers[2], numbers[0], numbers[1])


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("roadmap", help="an eltlvis-roadmap file")
    spec = parser.add_mutually_exclusive_group(required=True)
    spec.add_argument("--formula", help="LTL formula")
    spec.add_argument("--graph", help="an eltlvis-spec file (LTLvis graph)")
    parser.add_argument("--map", help="map YAML or image for walls (default: the roadmap's map)")
    parser.add_argument("--sketch", action="append", default=[], help="an eltlvis-sketch file (repeatable)")
    parser.add_argument("--start", help="start node (default: the roadmap's start)")
    parser.add_argument("--duration", type=float, default=60.0,
                        help=f"seconds of robot time (default 60, at most {MAX_DURATION:g})")
    parser.add_argument("--seed", type=int, default=0, help="seed of the wheel slip")
    for kind, (_, shape) in SHAPES.items():
        parser.add_argument(f"--{kind}", action="append", default=[], metavar=shape.split(" ")[0],
                            help=f"{shape} (repeatable)")
    parser.add_argument("--trajectory", help="write the trajectory as CSV here")
    parser.add_argument("--mcap", help="record the run, its events and replans here as MCAP (docs/ros.md)")


def run(args: argparse.Namespace) -> int:
    roadmap_file = Path(args.roadmap)
    roadmap = Roadmap.load(roadmap_file)
    spec = SpecGraph.load(args.graph) if args.graph is not None else None
    formula = args.formula if args.formula is not None else to_formula(spec)
    mcap_file = ros_module("mcap_file") if args.mcap else None
    events = [parse_event(kind, text) for kind in SHAPES for text in getattr(args, kind)]
    occupancy = load_map(args.map) if args.map else roadmap_map(roadmap, roadmap_file)
    strokes = [Sketch.load(path).points for path in args.sketch]
    result = execute(roadmap, formula, start=args.start, occupancy_map=occupancy, sketches=strokes,
                     duration=args.duration, events=events, seed=args.seed)
    if args.trajectory:
        write_text_atomic(args.trajectory, trajectory_csv(result.trajectory))
    if mcap_file is not None:
        mcap_file.write_mcap(args.mcap, ros_module("recording").execution_recording(roadmap, result, occupancy, spec))
    emit({"formula": str(formula), **result.to_json()})
    return 0
