"""The Best Matching Path of samples (``best_matching_path``) and of a raw stroke (``match_sketch``),
by the exact dynamic program or the report's table, with errors that say what to draw instead.

>>> from planner.roadmap import Roadmap
>>> rm = Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 2, "y": 0}],
...                              "edges": [{"u": "a", "v": "b"}]})
>>> match_sketch(rm, [(0, 0.1), (1, 0.1), (2, 0.1)], distance=0.5).nodes
('a', 'b')
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from planner.errors import SketchError
from planner.roadmap import Roadmap
from planner.sketch.exact import _exact
from planner.sketch.grid import MAX_SAMPLES, UNREACHED, _cwpd_of, _Graph
from planner.sketch.model import Match, _as_points, _as_ts, _node_index
from planner.sketch.paper import _paper
from planner.sketch.resample import DEFAULT_ANGLE_DEG, default_distance, frame, nearest_node, resample
from planner.planning.ts import TransitionSystem

METHODS = {"exact": _exact, "paper": _paper}


def _hops(ts: TransitionSystem, start: int, end: int) -> int | None:
    """The fewest edges from ``start`` to ``end``, or None if ``end`` cannot be reached."""
    seen = {start: 0}
    frontier = [start]
    while frontier and end not in seen:
        nxt = []
        for u in frontier:
            for v in ts.neighbors(u).tolist():
                if v not in seen:
                    seen[v] = seen[u] + 1
                    nxt.append(v)
        frontier = nxt
    return seen.get(end)


def _no_walk(ts: TransitionSystem, start: int, end: int, n: int) -> SketchError:
    a, b = ts.ids[start], ts.ids[end]
    hops = _hops(ts, start, end)
    if hops is None:
        return SketchError(
            "sketch", f"end node {b}",
            f"no roadmap path joins {a} to {b}: end the stroke near a node connected to {a}, or add edges in Roadmap mode",
        )
    if hops >= n:
        return SketchError(
            "sketch", f"{n} samples",
            f"the stroke is too short: going from {a} to {b} takes {hops} moves on the roadmap but {n} samples "
            f"allow only {n - 1}; draw a longer stroke, or lower the sample spacing",
        )
    return SketchError(
        "sketch", f"{n} samples",
        f"every walk from {a} to {b} has a CWPD over {_cwpd_of(UNREACHED):,.0f} m: draw the stroke along the roadmap",
    )


def _too_many(n: int) -> SketchError:
    return SketchError(
        "sketch", f"{n} samples",
        f"at most {MAX_SAMPLES:,} samples can be matched: draw a shorter stroke, or raise the sample spacing",
    )


def _match(ts: TransitionSystem, samples: np.ndarray, start: int, end: int, method: str) -> Match:
    if method not in METHODS:
        raise SketchError("sketch", "method", f"unknown method {method!r}: use 'exact' or 'paper'")
    if len(samples) > MAX_SAMPLES:
        raise _too_many(len(samples))
    value, walk = METHODS[method](_Graph(ts, start), samples, end)
    if not walk:
        raise _no_walk(ts, start, end, len(samples))
    return _make_match(ts, walk, value, samples, start, end, method)


def _make_match(ts: TransitionSystem, walk: list[int], value: float, samples: np.ndarray,
                start: int, end: int, method: str) -> Match:
    ids = ts.ids
    path = tuple(ids[i] for i in walk)
    nodes = tuple(q for i, q in enumerate(path) if i == 0 or q != path[i - 1])
    return Match(path, nodes, value, tuple(map(tuple, samples.tolist())), ids[start], ids[end], method)


def best_matching_path(roadmap: Roadmap | TransitionSystem, samples: Sequence[Sequence[float]] | np.ndarray,
                       start: str, end: str, method: str = "exact") -> Match:
    """The walk from ``start`` to ``end`` with one node per sample of least CWPD (the BMP).

    ``samples`` is p^0 (its first and last points are normally the positions of ``start`` and
    ``end``). ``method="exact"``: the dynamic program over (node, last node left), O(N·E) time
    and O(N·E) bits of back-pointers (docs/design/algorithms.md §5); of the walks of least CWPD (each
    sample's distance rounded to ``COST_STEP``) it returns one with the fewest moves.
    ``method="paper"``: the report's Alg. 1–2. ``SketchError`` if no walk of that length joins
    the two nodes.

    >>> from planner.roadmap import Roadmap
    >>> rm = Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 2, "y": 0}],
    ...                              "edges": [{"u": "a", "v": "b"}]})
    >>> best_matching_path(rm, [(0, 0), (0.2, 0.1), (1.9, 0.1), (2, 0)], "a", "b").path
    ('a', 'b', 'b', 'b')
    """
    ts = _as_ts(roadmap)
    array = _as_points(samples, "samples")
    return _match(ts, array, _node_index(ts, start, "start"), _node_index(ts, end, "end"), method)


def match_sketch(roadmap: Roadmap | TransitionSystem, points: Sequence[Sequence[float]] | np.ndarray, *,
                 distance: float | None = None, angle_deg: float = DEFAULT_ANGLE_DEG,
                 method: str = "exact") -> Match:
    """Match a raw stroke: q_start / q_end are the nodes nearest its first / last point, p^0 is
    (q_start, resampled stroke…, q_end) without the kept points within d_m/2 of either end node
    (``frame``), and the result its BMP (report §"Sketch Path").

    ``distance`` (d_m) defaults to ``default_distance``, ``angle_deg`` (θ_m) to 30°."""
    ts = _as_ts(roadmap)
    raw = _as_points(points, "points")
    distance = default_distance(ts) if distance is None else distance
    kept = resample(raw, distance, angle_deg)
    start, end = nearest_node(ts, raw[0]), nearest_node(ts, raw[-1])
    return _match(ts, frame(ts, kept, start, end, distance), start, end, method)
