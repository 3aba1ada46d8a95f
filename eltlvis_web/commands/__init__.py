"""One module per ``eltlvis`` sub-command: ``add_arguments(parser)`` and ``run(args) -> int``."""

from __future__ import annotations

import json
import sys
from typing import Any

from planner.errors import PlannerError


def emit(data: Any) -> None:
    """Print ``data`` as JSON on stdout (the contract: results on stdout, logs on stderr)."""
    json.dump(data, sys.stdout, indent=2, ensure_ascii=False)
    sys.stdout.write("\n")


def not_built(name: str, issue: int) -> int:
    """Say that a sub-command is not built yet, and exit 2."""
    raise PlannerError(f"eltlvis {name}", "", f"not built yet (issue {issue})")
