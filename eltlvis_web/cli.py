"""The ``eltlvis`` command (docs/design/contracts.md, "Command line").

Each sub-command lives in its own module under :mod:`eltlvis_web.commands` with two functions,
``add_arguments(parser)`` and ``run(args) -> int``, imported only when that sub-command runs.
Bad input (:class:`planner.errors.PlannerError`) prints ``error: <what>: <where>: <why>`` on
stderr and exits 2; an impossible specification (:class:`planner.errors.NoPlanError`) exits 3.
The sub-commands that translate or plan (:data:`TIMED`) run under a deadline,
``--timeout S`` (default :data:`TIMEOUT` seconds) through :func:`planner.budget.limits`: past it
they stop with ``error: budget: …: it took longer than S s`` (exit 2).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from typing import Sequence

from planner.budget import limits
from planner.errors import NoPlanError, PlannerError

COMMANDS = {
    "serve": "the browser interface (default map: the bundled lab)",
    "translate": "LTL formula → Büchi automaton (HOA, DOT or JSON)",
    "spec": "LTLvis graph file or mission pattern → LTL formula",
    "match": "sketch → best matching path on a roadmap",
    "plan": "optimal plan for a formula, following sketches where allowed",
    "simulate": "drive a plan with the simulated TurtleBot",
    "execute": "drive a mission live, replanning when doors close, boxes appear or the robot is pushed",
    "replay": "run a session script headless and write its results",
    "roadmap": "build a roadmap automatically from a map's free space",
    "team": "plan a team of robots: a mission shared out, or each robot's task",
    "export": "a plan as nav2 waypoints, a nav2_route graph or a nav_msgs/Path",
    "robot": "drive a mission on a real robot: ROS 2 and nav2 through rosbridge",
}

TIMED = frozenset({"translate", "spec", "plan", "team", "replay"})
"""The sub-commands that take ``--timeout``: the ones that translate formulas or plan (a replay
plans as its script says, the whole replay under one deadline). Not ``execute``: its replans
come at any time of a long run (each has the size budgets)."""
TIMEOUT = 60.0
"""Their default deadline in seconds (the interface gives its background jobs 30 s)."""


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The ``eltlvis`` parser; only ``command``'s module is imported, to add its arguments.

    Every sub-command is listed with its help either way, so ``eltlvis --help`` imports none.

    >>> parser = build_parser("translate")
    >>> parser.parse_args(["translate", "G F a"]).formula
    'G F a'
    """
    parser = argparse.ArgumentParser(
        prog="eltlvis",
        description="E-LTLvis Web: sketch-based LTL planning for a mobile robot.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, help_text in COMMANDS.items():
        command_parser = sub.add_parser(name, help=help_text, description=help_text)
        if name == command:
            importlib.import_module(f"eltlvis_web.commands.{name}").add_arguments(command_parser)
        if name in TIMED:
            command_parser.add_argument(
                "--timeout", type=float, default=TIMEOUT, metavar="S",
                help=f"stop with an error after S seconds (default {TIMEOUT:g})",
            )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point: parse ``argv``, run the sub-command, turn errors into messages and exit codes."""
    argv = list(sys.argv[1:] if argv is None else argv)
    command = next((word for word in argv if not word.startswith("-")), None)
    args = build_parser(command).parse_args(argv)
    module = importlib.import_module(f"eltlvis_web.commands.{args.command}")
    timeout = getattr(args, "timeout", None)
    try:
        if timeout is not None and not 0 < timeout < float("inf"):
            raise PlannerError("--timeout", repr(timeout), "must be a positive number of seconds")
        with limits(seconds=timeout):
            return module.run(args)
    except NoPlanError as exc:
        print('{"plan": null, "reason": %s}' % _json_string(exc.why or str(exc)))
        print(f"error: {exc}", file=sys.stderr)
        return 3
    except PlannerError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # The reader went away (``eltlvis plan … | head``): say so once; nothing more goes to stdout.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        print("error: output: stdout: the reading end of the pipe closed", file=sys.stderr)
        return 2
    except OSError as exc:  # an output file that cannot be written (no such folder, a folder, read-only)
        where = exc.filename if exc.filename is not None else "file"
        print(f"error: output: {where}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


def _json_string(text: str) -> str:
    import json

    return json.dumps(text)


if __name__ == "__main__":
    sys.exit(main())
