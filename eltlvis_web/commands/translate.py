"""``eltlvis translate FORMULA [--format hoa|dot|json]``: LTL → Büchi automaton."""

from __future__ import annotations

import argparse

from eltlvis_web.commands import not_built


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("formula", help="LTL formula, e.g. 'q0 && [] <> (q1 && <> q2)'")
    parser.add_argument("--format", choices=("hoa", "dot", "json"), default="hoa")


def run(args: argparse.Namespace) -> int:
    return not_built("translate", 3)
