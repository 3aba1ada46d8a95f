"""``eltlvis export ROADMAP PLAN --to nav2-waypoints|nav2-route|path [--map MAP] [--loops N]
[--closed U,V]… --out FILE``: the plan in nav2's files, in the ROS ``map`` frame (docs/ros.md).

``nav2-waypoints`` is the RViz nav2 panel's waypoints YAML (load it with "Load WPs"),
``nav2-route`` the roadmap as a nav2_route GeoJSON graph (``--closed`` lists edges whose ids go
to ``closed_edges``), ``path`` the plan as a ``nav_msgs/Path`` in JSON. The map (``--map``, else
the roadmap's own) places the roadmap in the ``map`` frame, its origin's yaw included; without
one the roadmap's metres are the frame. The file is written atomically.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from eltlvis_web.commands import emit
from planner.io.atomic import write_text_atomic
from planner.errors import PlannerError
from planner.maps import load_map, roadmap_map
from planner.planning.plan import Plan
from planner.roadmap import Roadmap
from robot_link.export import FORMATS, export_text
from robot_link.frame import MapFrame
from robot_sim.run import MAX_LOOPS, check_loops


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("roadmap", help="an eltlvis-roadmap file")
    parser.add_argument("plan", help="a plan file (the output of 'eltlvis plan')")
    parser.add_argument("--to", required=True, choices=FORMATS, help="the file to write")
    parser.add_argument("--map", help="map YAML whose frame the file is in (default: the roadmap's map)")
    parser.add_argument("--loops", type=int, default=1, help=f"how many times the suffix is driven (1 to {MAX_LOOPS})")
    parser.add_argument("--closed", action="append", default=[], metavar="U,V",
                        help="a closed door on edge U–V (nav2-route; repeatable)")
    parser.add_argument("--out", required=True, help="the file to write")


def run(args: argparse.Namespace) -> int:
    check_loops(args.loops)
    closed = []
    for text in args.closed:
        u, _, v = text.replace(" ", "").partition(",")
        if not u or not v:
            raise PlannerError("--closed", repr(text), "write U,V (the edge's two node ids)")
        closed.append((u, v))
    roadmap_file = Path(args.roadmap)
    roadmap = Roadmap.load(roadmap_file)
    plan = Plan.load(args.plan)
    occupancy = load_map(args.map) if args.map else roadmap_map(roadmap, roadmap_file)
    frame = MapFrame.of(occupancy)
    write_text_atomic(args.out, export_text(args.to, roadmap, plan, frame, args.loops, closed))
    emit({"file": args.out, "to": args.to, "frame": {"origin": list(frame.origin), "yaw": frame.yaw,
                                                      "resolution": frame.resolution}})
    return 0
