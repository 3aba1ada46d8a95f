"""``eltlvis plan ROADMAP (--formula F | --graph G) [--sketch S]… [--start N] [--suffix-weight L]
[--method closest|paper]``.

Prints the plan of :func:`planner.planning.mission.plan_mission` as the docs/design/contracts.md ``plan`` JSON.
When the roadmap's map is found (as ``eltlvis simulate`` finds it), nodes and edges that break the
roadmap's clearance are left out of planning, one ``warning:`` line each on stderr
(:func:`planner.maps.clearance.for_planning`). The plan is the exact cheapest run, or with
sketches the extended planner's plan (``--method`` its conflict rule). No plan: exit 3 with
``{"plan": null, "reason": …}`` (done by :func:`eltlvis_web.cli.main`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from eltlvis_web.commands import emit
from planner.maps import roadmap_map
from planner.maps.clearance import for_planning
from planner.errors import MapError
from planner.ltlvis import SpecGraph, to_formula
from planner.planning.mission import plan_mission
from planner.roadmap import Roadmap
from planner.sketch import Sketch


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("roadmap", help="an eltlvis-roadmap file")
    spec = parser.add_mutually_exclusive_group(required=True)
    spec.add_argument("--formula", help="LTL formula")
    spec.add_argument("--graph", help="an eltlvis-spec file (LTLvis graph)")
    parser.add_argument("--sketch", action="append", default=[], help="an eltlvis-sketch file (repeatable)")
    parser.add_argument("--start", help="start node (default: the roadmap's start)")
    parser.add_argument("--suffix-weight", type=float, default=1.0, help="λ, weight of the loop's cost")
    parser.add_argument("--method", choices=("closest", "paper"), default="closest")


def run(args: argparse.Namespace) -> int:
    loaded = Roadmap.load(args.roadmap)
    try:
        occupancy = roadmap_map(loaded, Path(args.roadmap))
    except MapError as exc:
        occupancy = None
        print(f"warning: the clearance is not checked: {exc}", file=sys.stderr)
    roadmap, notes = for_planning(loaded, occupancy)
    for note in notes:
        print(f"warning: {note}", file=sys.stderr)
    formula = args.formula if args.formula is not None else to_formula(SpecGraph.load(args.graph))
    strokes = [Sketch.load(path).points for path in args.sketch]
    plan = plan_mission(roadmap, formula, strokes, start=args.start, suffix_weight=args.suffix_weight, method=args.method)
    emit(plan.model_dump(mode="json"))
    return 0
