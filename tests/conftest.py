"""Suite-wide rules.

In CI (``CI=true``) a test that cannot run is a failure, not a skip: every skip is turned into
a failure that keeps the skip's reason (which says what to install). The one exception is a
test marked ``real_robot``: it needs a robot running ROS 2 and rosbridge, which no CI machine
has, so it stays a skip that says how to run it (docs/ros.md, "What was tested where").

Property tests run under a Hypothesis profile: ``ci`` (loaded when ``CI=true``, or with
``pytest --hypothesis-profile=ci``) runs each test's full number of examples, ``dev`` (the
default) a tenth of it, for a quick run while developing. A test states its full count as
``@settings(max_examples=examples(N))``. Tests that take more than a few seconds are marked
``@pytest.mark.slow``; ``pytest -m "not slow"`` leaves them out, CI runs everything.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any, Callable

import pytest
from hypothesis import settings

ROOT = Path(__file__).resolve().parent.parent
REAL_MAPS_VARIABLE = "ELTLVIS_REAL_MAPS"


def in_ci() -> bool:
    return os.environ.get("CI", "").lower() in ("1", "true", "yes")


FULL = 100
"""The ``ci`` profile's ``max_examples``: a test's full count of examples is scaled by it / 100."""
settings.register_profile("ci", max_examples=FULL, deadline=None)
settings.register_profile("dev", max_examples=FULL // 10, deadline=None)
settings.load_profile("ci" if in_ci() else "dev")


def examples(full: int) -> int:
    """How many examples a property test whose full count is ``full`` runs under the loaded
    profile: ``full`` with ``ci``, a tenth (at least 5, at most ``full``) with ``dev``."""
    return max(min(full, 5), full * settings().max_examples // FULL)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo) -> object:
    outcome = yield
    report = outcome.get_result()
    if in_ci() and report.skipped and not hasattr(report, "wasxfail") and item.get_closest_marker("real_robot") is None:
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        report.outcome = "failed"
        report.longrepr = f"skipped in CI, where every test must run: {reason}"


@pytest.fixture(scope="session")
def real_maps() -> Path:
    """Real ROS maps nobody here drew (turtlebot3_world, depot, warehouse), from the folder that
    ``ELTLVIS_REAL_MAPS`` names; the project does not ship them (it ships only maps it drew)."""
    folder = os.environ.get(REAL_MAPS_VARIABLE, "")
    if not folder or not (Path(folder) / "warehouse.yaml").is_file():
        pytest.skip(
            f"set {REAL_MAPS_VARIABLE} to a folder with the ROS map_server maps turtlebot3_world, "
            "depot and warehouse (.yaml + .pgm) to run the real-map tests"
        )
    return Path(folder)


def wait_for(condition: Callable[[], Any], timeout: float = 15.0) -> Any:
    """Poll until ``condition()`` is truthy and return it (a server handles messages
    asynchronously); fail after ``timeout`` seconds."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = condition()
        if value:
            return value
        time.sleep(0.02)
    raise AssertionError(f"not reached within {timeout} s: {condition}")


def start_eltlvis(args: list[str], folder: Path) -> subprocess.Popen:
    """The installed ``eltlvis`` command running ``args`` in ``folder`` (its data there too), its
    stdout and stderr piped as text; skips when the script is not installed."""
    command = shutil.which("eltlvis", path=str(Path(sys.executable).parent))
    if command is None:
        pytest.skip("the eltlvis script is not installed: pip install -e '.[test,ros]'")
    env = {**os.environ, "XDG_DATA_HOME": str(folder)}
    return subprocess.Popen([command, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            cwd=folder)
