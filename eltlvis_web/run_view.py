"""What the panel shows of a robot run: when each node was entered, the speed plot with its
time cursor, and the specification's progress per top-level conjunct.

The word of a run is the label sets of the nodes it entered, in order (the report's TS
labelling, docs/design/algorithms.md §7); :func:`entry_times` finds when, from the trajectory.
The progress list comes from :func:`planner.ltl.monitor.conjunct_progress` on the word so far.

>>> import numpy as np
>>> traj = np.array([[0.0, 0, 0, 0, 0, 0], [1.0, 0.5, 0, 0, 0.5, 0], [2.0, 1, 0, 0, 0.5, 0]])
>>> entry_times(traj, [(0.0, 0.0), (1.0, 0.0)], 0.1)
[0.0, 2.0]
>>> 'class="cursor"' in speed_svg(traj, 1.0)
True
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from eltlvis_web.markup import code

PLOT_W, PLOT_H, PAD = 320, 110, 28
MAX_POINTS = 300
"""The speed plot draws at most this many points of the trajectory."""
STATUS_COLOUR = {"met": "#2b8a3e", "pending": "#868e96", "violated": "#c0282d"}
STATUS_MARK = {"met": "✓", "pending": "…", "violated": "✗"}


def entry_times(trajectory: np.ndarray, points: Sequence[tuple[float, float]], tolerance: float) -> list[float]:
    """The time the trajectory (rows t, x, y, …) first comes within ``tolerance`` of each point
    in turn, each search starting where the previous one ended (the end time when it never does)."""
    out: list[float] = []
    k = 0
    xy = trajectory[:, 1:3]
    for px, py in points:
        near = np.flatnonzero(np.hypot(xy[k:, 0] - px, xy[k:, 1] - py) <= tolerance)
        k = k + int(near[0]) if len(near) else len(trajectory) - 1
        out.append(float(trajectory[k, 0]))
    return out


def speed_svg(trajectory: np.ndarray, t: float) -> str:
    """The robot's speed over time with a vertical cursor at ``t`` (SVG)."""
    step = max(1, len(trajectory) // MAX_POINTS)
    rows = trajectory[::step]
    t_end = float(trajectory[-1, 0]) or 1.0
    v_max = max(float(np.max(np.abs(trajectory[:, 4]))), 0.05)
    w, h = PLOT_W - PAD - 6, PLOT_H - 22

    def sx(time: float) -> float:
        return PAD + time / t_end * w

    def sy(v: float) -> float:
        return 6 + (1 - v / v_max) * h

    line = " ".join(f"{sx(float(r[0])):.1f},{sy(float(r[4])):.1f}" for r in rows)
    cursor = sx(min(max(t, 0.0), t_end))
    ticks = "".join(
        f'<text x="{sx(x):.0f}" y="{PLOT_H - 4}" font-size="10" text-anchor="middle">{x:g}</text>'
        for x in _ticks(t_end)
    )
    return (
        f'<div style="font-size:0.85em"><b>Speed</b> (m/s) over time (s); the red line is now, {t:.1f} s</div>'
        f'<svg viewBox="0 0 {PLOT_W} {PLOT_H}" width="100%" style="font-family:sans-serif">'
        f'<rect x="{PAD}" y="6" width="{w}" height="{h}" fill="#f8f9fa" stroke="#ced4da"/>'
        f'<text x="{PAD - 3}" y="14" font-size="10" text-anchor="end">{v_max:.2f}</text>'
        f'<text x="{PAD - 3}" y="{6 + h}" font-size="10" text-anchor="end">0</text>'
        f'<polyline points="{line}" fill="none" stroke="#1e90ff" stroke-width="1.5"/>'
        f'<line class="cursor" x1="{cursor:.1f}" y1="4" x2="{cursor:.1f}" y2="{8 + h}" stroke="#e03131" stroke-width="2"/>'
        f"{ticks}</svg>"
    )


def _ticks(t_end: float) -> list[float]:
    raw = t_end / 5
    unit = 10 ** math.floor(math.log10(raw))
    step = next(m * unit for m in (1, 2, 5, 10) if m * unit >= raw)
    return [round(i * step, 6) for i in range(int(t_end / step) + 1)]


def progress_html(statuses: Sequence[Any]) -> str:
    """The specification's progress: each top-level conjunct, met / pending / violated with the
    time it was decided (``statuses`` from :func:`planner.ltl.monitor.conjunct_progress`)."""
    rows = []
    for st in statuses:
        colour = STATUS_COLOUR.get(st.status, "#343a40")
        when = f" at {st.time:.1f} s" if st.time is not None else ""
        rows.append(
            f'<div data-status="{st.status}" style="font-size:0.85em;color:{colour}">'
            f"{STATUS_MARK.get(st.status, '')} {code(st.conjunct)}: {st.status}{when}</div>"
        )
    return '<div style="font-size:0.85em"><b>Specification progress</b></div>' + "".join(rows)

