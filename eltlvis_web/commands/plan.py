"""``eltlvis plan ROADMAP (--formula F | --graph G) [--sketch S]… [--start N] [--suffix-weight L]``."""

from __future__ import annotations

import argparse

from eltlvis_web.commands import not_built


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
    return not_built("plan", 4)
