"""The layering, read off the import graph (docs/design/architecture.md, "Packages"): planner/
decides and never imports robot_sim or the interface (nor pymunk or viser); robot_sim/ drives and takes from the
planner only data types and the one replanning function (and two array helpers, below). Every module is parsed, so an import
inside a function or under TYPE_CHECKING counts too."""

from __future__ import annotations

import ast
import importlib
import inspect
from pathlib import Path

from conftest import ROOT

ALLOWED_IN_ROBOT_SIM = {
    "planner.errors": {"NoPlanError", "PlannerError", "RoadmapError"},
    "planner.planning.events": {"BlockEdge", "Event", "Obstacle", "Push", "Stuck", "UnblockEdge"},
    "planner.ltl": {"Formula"},
    "planner.ltl.monitor": {"ConjunctStatus"},
    "planner.maps.cells": {"pool_factor", "pooled"},
    "planner.planning.plan": {"Plan"},
    "planner.planning.replan": {"Mission", "Progress", "Replan", "Where", "World", "replan"},
    "planner.roadmap": {"Roadmap"},
    "planner.team": {"Schedule", "TeamPlan"},
}
"""What robot_sim may import from the planner: data types, ``replan``, and the two array helpers
that pool a map's pixels into cells, which the physics' wall tracing shares with the way back."""
FUNCTIONS = {("planner.planning.replan", "replan"), ("planner.maps.cells", "pool_factor"), ("planner.maps.cells", "pooled")}


def imports(package: str) -> list[tuple[Path, str, tuple[str, ...]]]:
    """(file, module imported, names) of every import in the package's modules; ``import m``
    gives the names ()."""
    out = []
    for path in sorted((ROOT / package).rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                out += [(path, alias.name, ()) for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                out.append((path, node.module, tuple(alias.name for alias in node.names)))
    return out


def test_the_planner_never_imports_the_simulator_the_interface_or_their_libraries() -> None:
    bad = [f"{path.relative_to(ROOT)} imports {module}" for path, module, _ in imports("planner")
           if module.split(".")[0] in ("robot_sim", "eltlvis_web", "pymunk", "viser")]
    assert bad == []


def test_the_simulator_takes_only_data_types_and_replan_from_the_planner() -> None:
    bad = []
    for path, module, names in imports("robot_sim"):
        if module.split(".")[0] == "eltlvis_web":
            bad.append(f"{path.relative_to(ROOT)} imports {module}")
        if module.split(".")[0] != "planner":
            continue
        for name in names or ("the whole module",):
            if name not in ALLOWED_IN_ROBOT_SIM.get(module, set()):
                bad.append(f"{path.relative_to(ROOT)} imports {name} from {module}")
    assert bad == []


def test_what_the_simulator_may_import_is_data_types_but_for_replan() -> None:
    for module, names in ALLOWED_IN_ROBOT_SIM.items():
        loaded = importlib.import_module(module)
        for name in names:
            value = getattr(loaded, name)
            assert inspect.isclass(value) or (module, name) in FUNCTIONS or not callable(value), f"{module}.{name}"
    assert all(inspect.isfunction(getattr(importlib.import_module(m), n)) for m, n in FUNCTIONS)
