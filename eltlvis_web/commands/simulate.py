"""``eltlvis simulate ROADMAP PLAN [--map MAP] [--loops K] [--trajectory OUT.csv]``.

Drives the plan with the simulated TurtleBot (:func:`robot_sim.simulate`) and prints the run's
metrics as JSON. The walls come from ``--map`` (a map_server YAML or an image), else from the
image the roadmap's ``map.image`` names (relative to the roadmap file's folder; its map_server
YAML ``<stem>.yaml`` beside it if there is one, else the roadmap's resolution and origin), else
there are none. ``--trajectory`` writes the rows t, x, y, θ, v, ω as CSV, ``--mcap`` the run as
MCAP with ROS 2 topics (:mod:`robot_link.recording`), each atomically.
"""

from __future__ import annotations

import argparse
import io
import time
from pathlib import Path

import numpy as np

from eltlvis_web.commands import emit, ros_module
from planner.io.atomic import write_text_atomic
from planner.maps import load_map, roadmap_map
from planner.planning.plan import Plan
from planner.roadmap import Roadmap
from robot_sim.run import COLUMNS, MAX_LOOPS, check_loops, simulate


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("roadmap", help="an eltlvis-roadmap file")
    parser.add_argument("plan", help="a plan file (the output of 'eltlvis plan')")
    parser.add_argument("--map", help="map YAML or image for walls (default: the roadmap's map)")
    parser.add_argument("--loops", type=int, default=1, help=f"how many times to drive the suffix (1 to {MAX_LOOPS})")
    parser.add_argument("--trajectory", help="write the trajectory as CSV here")
    parser.add_argument("--mcap", help="record the run here as MCAP with ROS 2 topics (docs/ros.md)")


def trajectory_csv(trajectory: np.ndarray) -> str:
    """The trajectory as CSV text with a header row ``t,x,y,theta,v,omega``."""
    out = io.StringIO()
    np.savetxt(out, trajectory, delimiter=",", fmt="%.6f", header=",".join(COLUMNS), comments="")
    return out.getvalue()


def run(args: argparse.Namespace) -> int:
    check_loops(args.loops)
    roadmap_file = Path(args.roadmap)
    roadmap = Roadmap.load(roadmap_file)
    plan = Plan.load(args.plan)
    occupancy = load_map(args.map) if args.map else roadmap_map(roadmap, roadmap_file)
    mcap_file = ros_module("mcap_file") if args.mcap else None
    began = time.perf_counter()
    result = simulate(roadmap, plan, occupancy_map=occupancy, loops=args.loops)
    wall = time.perf_counter() - began
    if args.trajectory:
        write_text_atomic(args.trajectory, trajectory_csv(result.trajectory))
    if mcap_file is not None:
        mcap_file.write_mcap(args.mcap, ros_module("recording").run_recording(roadmap, result, occupancy))
    emit({
        "planned": list(result.planned),
        "reached": list(result.reached),
        "skipped": list(result.skipped),
        "collisions": result.collisions,
        "distance": round(result.distance, 4),
        "duration": round(result.duration, 4),
        "monitor": {"satisfied": result.monitor.satisfied, "step": result.monitor.step,
                    "verdict": str(result.monitor)},
        "wall_time": round(wall, 4),
        "realtime_factor": round(result.duration / wall, 1) if wall > 0 else None,
        "map": str(occupancy.source) if occupancy is not None and occupancy.source else None,
        "loops": args.loops,
    })
    return 0
