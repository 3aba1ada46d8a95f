"""``eltlvis match ROADMAP SKETCH [--distance D] [--angle DEG] [--method exact|paper]``."""

from __future__ import annotations

import argparse

from eltlvis_web.commands import not_built


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("roadmap", help="an eltlvis-roadmap file")
    parser.add_argument("sketch", help="an eltlvis-sketch file")
    parser.add_argument("--distance", type=float, help="sample spacing d_m in metres")
    parser.add_argument("--angle", type=float, default=30.0, help="heading change θ_m in degrees")
    parser.add_argument("--method", choices=("exact", "paper"), default="exact")


def run(args: argparse.Namespace) -> int:
    return not_built("match", 5)
