"""``eltlvis roadmap MAP [--spacing S | --grid S] [--clearance C] [--prm N] [--out FILE]``.

Builds a roadmap from the map's free space (:func:`planner.maps.autoroadmap.auto_roadmap`) and
prints it as an ``eltlvis-roadmap`` file, or writes it atomically to ``--out`` (recording the map
image's path relative to that file, so ``plan``, ``simulate`` and ``replay`` find the map from
there) and prints a short summary. Free pockets the roadmap cannot reach are listed on stderr.
"""

from __future__ import annotations

import argparse
import sys

from eltlvis_web.commands import emit
from planner.maps import load_map, save_roadmap
from planner.maps.autoroadmap import auto_roadmap


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("map", help="map_server YAML or a PNG / JPEG / PGM image")
    parser.add_argument(
        "--spacing", "--grid", type=float, dest="spacing",
        help="greatest distance from any reachable point to a node, metres (default: from the map's size)",
    )
    parser.add_argument("--clearance", type=float, help="least distance from obstacles, metres (default 0.25)")
    parser.add_argument("--prm", type=int, metavar="N", help="N random nodes (a PRM) instead of the covering ones")
    parser.add_argument("--out", help="write the roadmap file here (atomically) instead of stdout")


def run(args: argparse.Namespace) -> int:
    occupancy_map = load_map(args.map)
    result = auto_roadmap(occupancy_map, spacing=args.spacing, clearance=args.clearance, samples=args.prm)
    for warning in result.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    if args.out is None:
        sys.stdout.write(result.roadmap.dumps())
        return 0
    save_roadmap(result.roadmap, occupancy_map, args.out)
    emit({
        "out": args.out,
        "nodes": len(result.roadmap.nodes),
        "edges": len(result.roadmap.edges),
        "spacing": round(result.spacing, 4),
        "clearance": result.clearance,
        "pockets": [{"x": round(p.x, 3), "y": round(p.y, 3), "area": round(p.area, 4)} for p in result.pockets],
        "smaller_pockets": result.smaller_pockets,
    })
    return 0
