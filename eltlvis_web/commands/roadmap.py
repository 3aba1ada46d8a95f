"""``eltlvis roadmap MAP [--spacing S] [--clearance C] [--out FILE]``: automatic roadmap."""

from __future__ import annotations

import argparse

from eltlvis_web.commands import not_built


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("map", help="map YAML or image")
    parser.add_argument("--spacing", type=float, help="target distance between nodes, metres")
    parser.add_argument("--clearance", type=float, help="least distance from obstacles, metres")
    parser.add_argument("--out", help="write the roadmap file here (atomically) instead of stdout")


def run(args: argparse.Namespace) -> int:
    return not_built("roadmap", 8)
