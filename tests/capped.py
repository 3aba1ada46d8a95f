"""A child process under an address-space cap, for tests of how much memory work takes.

``resource.setrlimit(RLIMIT_AS)`` caps the child's virtual memory: work that would take more
fails there with ``MemoryError`` (a traceback on stderr), so a test that sees the child end
with one clear ``error:`` line knows that the work stopped early, under the cap, whatever the
machine's load. No time is measured. The child reports its peak virtual memory (``VmPeak``)
on its last stderr line, for the figures of docs/security.md.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

GB = 2**30
ROOT = Path(__file__).resolve().parent.parent
REPORT = (
    "import atexit, sys\n"
    "atexit.register(lambda: print('peak: ' + [l for l in open('/proc/self/status') if l.startswith('VmPeak')][0]"
    ".split()[1] + ' kB', file=sys.stderr))\n"
)


@dataclass(frozen=True)
class Outcome:
    """What the capped child did: its exit code, stdout, stderr without the peak line, and peak
    virtual memory in bytes."""

    code: int
    out: str
    err: str
    peak: int


def capped(code: str, cap: int = GB, cwd: Path | None = None) -> Outcome:
    """Run Python ``code`` in a child whose address space is capped at ``cap`` bytes.

    One BLAS thread and two malloc arenas: each thread's arena is address space too (a served
    app's threads reserved 1 GB with glibc's default, and used 140 MB)."""

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))

    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
           "MALLOC_ARENA_MAX": "2", "PYTHONPATH": f"{ROOT}{os.pathsep}{ROOT / 'tests'}"}
    done = subprocess.run([sys.executable, "-c", REPORT + code], capture_output=True, text=True, env=env,
                          cwd=cwd, preexec_fn=limit, timeout=600)
    lines = done.stderr.splitlines()
    peak = int(lines[-1].split()[1]) * 1024 if lines and lines[-1].startswith("peak: ") else 0
    return Outcome(done.returncode, done.stdout, "\n".join(lines[:-1] if peak else lines), peak)


def cli(*args: str, cap: int = GB, cwd: Path | None = None) -> Outcome:
    """``eltlvis ARGS`` in a capped child."""
    return capped(f"import sys\nfrom eltlvis_web.cli import main\nsys.exit(main({list(args)!r}))", cap, cwd)


def one_error_line(err: str, start: str) -> bool:
    """Whether ``err`` is a single line that starts with ``start`` (no traceback, no second line)."""
    return len(err.splitlines()) == 1 and err.startswith(start)
