"""``eltlvis replay SESSION.json [--out DIR]``: run a session script headless."""

from __future__ import annotations

import argparse

from eltlvis_web.commands import not_built


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("session", help="an eltlvis-session file")
    parser.add_argument("--out", help="folder for the results (default: SESSION's stem + '.out')")


def run(args: argparse.Namespace) -> int:
    return not_built("replay", 11)
