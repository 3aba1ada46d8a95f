"""``eltlvis simulate ROADMAP PLAN [--map MAP] [--loops K] [--trajectory OUT.csv]``."""

from __future__ import annotations

import argparse

from eltlvis_web.commands import not_built


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("roadmap", help="an eltlvis-roadmap file")
    parser.add_argument("plan", help="a plan file (the output of 'eltlvis plan')")
    parser.add_argument("--map", help="map YAML or image for walls (default: the roadmap's map)")
    parser.add_argument("--loops", type=int, default=1, help="how many times to drive the suffix")
    parser.add_argument("--trajectory", help="write the trajectory as CSV here")


def run(args: argparse.Namespace) -> int:
    return not_built("simulate", 9)
