"""``eltlvis plan --timeout S`` stops every search within 1.2·S + 1 s of CPU (docs/commands.md:
"a little after"), whatever the formula: run under a CPU-time cap (RLIMIT_CPU) that allows the
interpreter's start and 1.2·S + 1 s more, the planner must answer (a plan, or the budget error)
before the cap kills it. No wall-clock time is asserted: CPU time is what the cap counts.

The roadmaps are ones where the exact search once ran for minutes past its deadline: a grid
crossed by bands of ``a`` (thousands of key nodes whose corridor knots were computed without a
look at the clock) with ``F c & G (a -> X !a)`` and a long ``X`` chain, and a patrol of 60 rooms
(a loop search of far more than a second)."""

from __future__ import annotations

import json
import random
import resource
import signal
import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = Path(sys.executable).parent / "eltlvis"
TIMEOUT = 1.0
START = 2.0
"""CPU seconds allowed for the interpreter to start and read the roadmap (about 1 s here)."""


def banded(n: int) -> dict:
    """An n×n grid, unit edges, crossed by bands of ``a`` (each with one gap), ``c`` near the
    bottom, the start near the top."""
    gap = {r: (b * 7) % n for b in range(n // 6, n - 3, n // 4) for r in (b, b + 1, b + 2)}

    def props(r: int, col: int) -> list[str]:
        if (r, col) == (n - 2, n // 2):
            return ["c"]
        return ["a"] if r in gap and col != gap[r] else []

    nodes = [{"id": f"g{r}_{col}", "x": float(col), "y": float(-r), "props": props(r, col)}
             for r in range(n) for col in range(n)]
    edges = [{"u": f"g{r}_{col}", "v": f"g{r}_{col + 1}"} for r in range(n) for col in range(n - 1)]
    edges += [{"u": f"g{r}_{col}", "v": f"g{r + 1}_{col}"} for r in range(n - 1) for col in range(n)]
    return {"format": "eltlvis-roadmap", "version": 1, "nodes": nodes, "edges": edges, "start": f"g1_{n // 2}"}


def rooms(n: int, count: int) -> tuple[dict, str]:
    """An n×n grid with ``count`` rooms at random nodes, and their patrol."""
    rng = random.Random(1)
    at = dict(zip(rng.sample(range(n * n), count), range(1, count + 1)))
    nodes = [{"id": f"g{q}", "x": float(q % n), "y": float(q // n), "props": [f"r{at[q]}"] if q in at else []}
             for q in range(n * n)]
    edges = [{"u": f"g{q}", "v": f"g{q + 1}"} for q in range(n * n) if q % n < n - 1]
    edges += [{"u": f"g{q}", "v": f"g{q + n}"} for q in range(n * n - n)]
    roadmap = {"format": "eltlvis-roadmap", "version": 1, "nodes": nodes, "edges": edges, "start": "g0"}
    return roadmap, " & ".join(f"G F r{i}" for i in range(1, count + 1))


CASES = {
    "bands, F c & G (a -> X !a)": (banded(60), "F c & G (a -> X !a)"),
    "bands, G (a -> X X X X !a) & F c": (banded(60), "G (a -> X X X X !a) & F c"),
    "60 rooms": rooms(60, 60),
}


def _cap() -> None:
    seconds = int(START + 1.2 * TIMEOUT + 1 + 0.999)
    resource.setrlimit(resource.RLIMIT_CPU, (seconds, seconds))


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(CASES))
def test_the_timeout_stops_the_search_before_a_cpu_cap(tmp_path: Path, case: str) -> None:
    data, formula = CASES[case]
    roadmap = tmp_path / "case.roadmap.json"
    roadmap.write_text(json.dumps(data))
    done = subprocess.run([str(SCRIPT), "plan", str(roadmap), "--formula", formula, "--timeout", str(TIMEOUT)],
                          capture_output=True, text=True, timeout=600, preexec_fn=_cap, check=False)
    assert done.returncode not in (-signal.SIGXCPU, -signal.SIGKILL), "killed at the CPU cap"
    assert done.returncode == 0 or (done.returncode == 2 and "error: budget: " in done.stderr), done.stderr
