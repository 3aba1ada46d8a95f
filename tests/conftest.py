"""Suite-wide rules.

In CI (``CI=true``) a test that cannot run is a failure, not a skip: every skip is turned into
a failure that keeps the skip's reason (which says what to install).
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared"
REAL_MAPS = SHARED / "real-maps"


def in_ci() -> bool:
    return os.environ.get("CI", "").lower() in ("1", "true", "yes")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo) -> object:
    outcome = yield
    report = outcome.get_result()
    if in_ci() and report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        report.outcome = "failed"
        report.longrepr = f"skipped in CI, where every test must run: {reason}"


@pytest.fixture(scope="session")
def real_maps() -> Path:
    """``../shared/real-maps``: real ROS maps nobody here drew (skips where absent)."""
    if not REAL_MAPS.is_dir():
        pytest.skip(f"{REAL_MAPS} is absent: the real ROS maps come with the project's shared/ folder")
    return REAL_MAPS
