"""``eltlvis robot ws://HOST:9090 ROADMAP (--formula F | --graph G | --session S) [--map MAP]
[--ros-distro humble|jazzy|kilted] [--pose amcl|tf] [--start NODE] [--stall S] [--duration S]
[--mcap OUT]``: drive a mission on a real robot, ROS 2 and nav2 through rosbridge (docs/ros.md).

The roadmap is placed in the ROS ``map`` frame by the map (``--map``, else the roadmap's own:
the map_server YAML the robot localises on). The robot starts at ``--start`` (default: the
roadmap's start; put it there, or near it, first). Each leg goes to nav2 (:mod:`robot_link.link`);
the word, the formula left and every replan go to stderr as they happen, and the run is printed
as JSON when it ends: after ``--duration`` seconds of ROS time, when nothing is left to do, or
at Ctrl-C, which cancels the goal (the robot stops). ``--session`` takes the specification of
a session script (``eltlvis replay``'s input).
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from eltlvis_web.commands import emit, ros_module
from planner.errors import PlannerError
from planner.ltlvis import SpecGraph, to_formula
from planner.maps import load_map, roadmap_map
from planner.roadmap import Roadmap


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("url", help="the rosbridge server, ws://HOST:9090")
    parser.add_argument("roadmap", help="an eltlvis-roadmap file")
    spec = parser.add_mutually_exclusive_group(required=True)
    spec.add_argument("--formula", help="LTL formula")
    spec.add_argument("--graph", help="an eltlvis-spec file (LTLvis graph)")
    spec.add_argument("--session", help="a session script: its specification")
    parser.add_argument("--map", help="the map_server YAML the robot localises on (default: the roadmap's map)")
    parser.add_argument("--ros-distro", default="humble", choices=("humble", "jazzy", "kilted"),
                        help="the robot's ROS 2 distribution: nav2's goal shapes differ (default humble)")
    parser.add_argument("--pose", default="amcl", choices=("amcl", "tf"),
                        help="read the pose from /amcl_pose or from /tf (map → odom → base_link)")
    parser.add_argument("--start", help="the node the robot starts at (default: the roadmap's start)")
    parser.add_argument("--stall", type=float, default=20.0,
                        help="seconds without progress towards a node before its edge is taken as closed (default 20)")
    parser.add_argument("--duration", type=float, help="stop after this many seconds of ROS time")
    parser.add_argument("--mcap", help="record the run here as MCAP (docs/ros.md)")


def session_formula(path: str) -> str:
    """The specification of the session script at ``path`` (its actions replayed headless)."""
    from eltlvis_web.commands.replay import perform, resolve_path
    from eltlvis_web.session import Session, SessionScript

    script_path = Path(path)
    script = SessionScript.load(script_path)
    map_path = resolve_path(script.map, script_path.parent, "map") if script.map is not None else None
    session = Session(map_path, autosave=False, roadmap=script.roadmap, sha256=script.sha256)
    with tempfile.TemporaryDirectory() as out:
        perform(session, script, script_path.parent, Path(out))
    if not session.formula:
        raise PlannerError("--session", path, "the session has no specification")
    return session.formula


def run(args: argparse.Namespace) -> int:
    link_module = ros_module("link")
    link_module.parse_url(args.url)
    for name in ("stall", "duration"):
        value = getattr(args, name)
        if value is not None and not 0 < value < float("inf"):
            raise PlannerError(f"--{name}", repr(value), "must be a positive number of seconds")
    roadmap_file = Path(args.roadmap)
    roadmap = Roadmap.load(roadmap_file)
    spec = SpecGraph.load(args.graph) if args.graph is not None else None
    formula = (args.formula if args.formula is not None else to_formula(spec) if spec is not None
               else session_formula(args.session))
    occupancy = load_map(args.map) if args.map else roadmap_map(roadmap, roadmap_file)
    mission = ros_module("mission").Mission(roadmap, formula, start=args.start)
    frame = ros_module("frame").MapFrame.of(occupancy)
    link = link_module.RobotLink(args.url, mission, frame, distro=args.ros_distro, pose=args.pose, stall=args.stall)
    try:
        link.run(duration=args.duration, until=lambda m: m.done)
    except KeyboardInterrupt:
        link.log("stopped (Ctrl-C)")
    if args.mcap:
        recording = ros_module("recording").mission_recording(
            roadmap, mission.replans, mission.word, mission.progress.times, link.trajectory(), occupancy, spec)
        ros_module("mcap_file").write_mcap(args.mcap, recording)
    emit({"url": args.url, "formula": str(formula), **link.status()})
    return 0
