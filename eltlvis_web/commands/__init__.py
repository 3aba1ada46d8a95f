"""One module per ``eltlvis`` sub-command: ``add_arguments(parser)`` and ``run(args) -> int``."""

from __future__ import annotations

import json
import sys
from typing import Any


def emit(data: Any) -> None:
    """Print ``data`` as JSON on stdout (the contract: results on stdout, logs on stderr)."""
    json.dump(data, sys.stdout, indent=2, ensure_ascii=False)
    sys.stdout.write("\n")


def ros_module(name: str) -> Any:
    """``robot_link.<name>``, or a one-line error saying to install the ``ros`` extra when a
    package it needs (rosbags, mcap, foxglove-sdk, roslibpy) is missing."""
    import importlib

    from planner.errors import PlannerError

    try:
        return importlib.import_module(f"robot_link.{name}")
    except ModuleNotFoundError as exc:
        raise PlannerError("ros", f"package {exc.name}", "is not installed: pip install 'eltlvis[ros]'") from None
