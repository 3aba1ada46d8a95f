"""``eltlvis spec GRAPH.json``: LTLvis specification graph → LTL formula."""

from __future__ import annotations

import argparse

from eltlvis_web.commands import not_built


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("graph", help="an eltlvis-spec file")


def run(args: argparse.Namespace) -> int:
    return not_built("spec", 6)
