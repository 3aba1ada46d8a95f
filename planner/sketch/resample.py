"""Resampling a raw stroke (docs/design/algorithms.md §4), its end nodes and its framing into p^0.

>>> resample([(0, 0), (0.4, 0), (1, 0), (1.2, 0)], 1.0).tolist()
[[0.0, 0.0], [1.0, 0.0], [1.2, 0.0]]
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from scipy.spatial import cKDTree

from planner.roadmap import Roadmap
from planner.sketch.model import _as_points, _as_ts, _check_settings
from planner.planning.ts import TransitionSystem

DEFAULT_ANGLE_DEG = 30.0
SINGLE_NODE_DISTANCE = 0.25
"""d_m (metres) on a roadmap whose nodes are all at one place: nothing to measure it by."""


def default_distance(roadmap: Roadmap | TransitionSystem) -> float:
    """d_m's default: half the median length of the roadmap's edges (docs/design/algorithms.md §4).

    A roadmap without edges (nodes placed, edges not drawn yet) still gets a stroke to draw:
    half the median distance from a node to the nearest other one, or ``SINGLE_NODE_DISTANCE``
    if all nodes are at one place. (Matching then says that no roadmap path joins the ends.)

    >>> from planner.roadmap import Roadmap
    >>> default_distance(Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0},
    ...     {"id": "b", "x": 3, "y": 4}], "edges": [{"u": "a", "v": "b"}]}))
    2.5
    >>> default_distance(Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0},
    ...     {"id": "b", "x": 3, "y": 4}, {"id": "c", "x": 9, "y": 4}]}))
    2.5
    """
    ts = _as_ts(roadmap)
    lengths = np.hypot(*(ts.pos[ts.edge_u] - ts.pos[ts.edge_v]).T)
    if not (lengths > 0).any() and ts.num_states > 1:
        lengths = cKDTree(ts.pos).query(ts.pos, k=2)[0][:, 1]
    lengths = lengths[lengths > 0]
    return float(np.median(lengths)) / 2 if len(lengths) else SINGLE_NODE_DISTANCE


class _Resampler:
    """The keep-or-drop rule of docs/design/algorithms.md §4 for one point at a time (first point kept)."""

    def __init__(self, first: np.ndarray, distance: float, angle_deg: float) -> None:
        self.kept: list[tuple[float, float]] = [(float(first[0]), float(first[1]))]
        self.distance = distance
        self.angle = math.radians(angle_deg)
        self.heading: tuple[float, float] | None = None

    def offer(self, point: np.ndarray) -> bool:
        """Keep ``point`` as an inner sample if the rule says so; return whether it was kept."""
        x, y = float(point[0]), float(point[1])
        lx, ly = self.kept[-1]
        dx, dy = x - lx, y - ly
        step = math.hypot(dx, dy)
        keep = step >= self.distance
        if not keep and self.heading is not None and step >= self.distance / 4:
            hx, hy = self.heading
            keep = math.atan2(abs(hx * dy - hy * dx), hx * dx + hy * dy) >= self.angle
        if keep:
            self.heading = (dx, dy)
            self.kept.append((x, y))
        return keep


def resample(points: Sequence[Sequence[float]] | np.ndarray, distance: float,
             angle_deg: float = DEFAULT_ANGLE_DEG) -> np.ndarray:
    """The kept points of a raw stroke, in order (docs/design/algorithms.md §4; the report's d_m and θ_m).

    The first and last points are always kept. A later point is kept when it is at least
    ``distance`` from the last kept point, or when the heading turns by at least ``angle_deg``
    since the last kept segment and the point is at least ``distance / 4`` away (so jitter of
    the finger never passes).

    >>> resample([(0, 0), (0.4, 0), (1, 0), (1.2, 0), (1.2, 0.3), (1.2, 0.35)], 1.0).tolist()
    [[0.0, 0.0], [1.0, 0.0], [1.2, 0.3], [1.2, 0.35]]
    """
    array = _as_points(points, "points")
    _check_settings(distance, angle_deg)
    rule = _Resampler(array[0], float(distance), float(angle_deg))
    for point in array[1:-1]:
        rule.offer(point)
    return np.array(rule.kept + [tuple(array[-1])], dtype=float)


def _gaps(x: float | np.ndarray, y: float | np.ndarray, px: float | np.ndarray, py: float | np.ndarray) -> np.ndarray:
    """Distances from (x, y) to (px, py), elementwise: one formula for every "nearest node" and
    "within d_m/2" test, so that batch and incremental matching decide them alike (and five
    times faster than ``np.hypot``)."""
    return np.sqrt((x - px) ** 2 + (y - py) ** 2)


def nearest_node(ts: TransitionSystem, point: Sequence[float] | np.ndarray) -> int:
    """The index of the node nearest to ``point`` (the first such node on ties)."""
    return int(np.argmin(_gaps(ts.pos[:, 0], ts.pos[:, 1], point[0], point[1])))


def frame(ts: TransitionSystem, kept: np.ndarray, start: int, end: int, distance: float) -> np.ndarray:
    """p^0: the positions of q_start and q_end (node indices) around the kept points of a
    stroke (``resample``'s output), without the leading kept points within ``distance / 2`` of
    q_start and the trailing ones within ``distance / 2`` of q_end: the node positions stand for
    them (``docs/sketch.md``, a refinement of docs/design/algorithms.md §4). A stroke that ends a little past
    its end node therefore gets no sample beyond the node, which would make an out-and-back the
    better match.

    >>> from planner.roadmap import Roadmap
    >>> ts = TransitionSystem.from_roadmap(Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0},
    ...     {"id": "b", "x": 2, "y": 0}], "edges": [{"u": "a", "v": "b"}]}))
    >>> frame(ts, np.array([(0.1, 0), (0.6, 0), (1.2, 0), (2.2, 0)]), 0, 1, 0.5).tolist()
    [[0.0, 0.0], [0.6, 0.0], [1.2, 0.0], [2.0, 0.0]]
    """
    radius = distance / 2
    near_start = _gaps(ts.pos[start, 0], ts.pos[start, 1], kept[:, 0], kept[:, 1]) <= radius
    near_end = _gaps(ts.pos[end, 0], ts.pos[end, 1], kept[:, 0], kept[:, 1]) <= radius
    first, last = 0, len(kept)
    while first < last and near_start[first]:
        first += 1
    while last > first and near_end[last - 1]:
        last -= 1
    return np.vstack([ts.pos[start], kept[first:last], ts.pos[end]])
