"""Where things are on the map: the drawn extent, node sizes and what a click hits.

The session (hit-testing clicks) and the picture (drawing) share these rules, so what the
picture shows is what a click in the browser hits. All lengths are map metres.

>>> bounds = padded_bounds([(0.0, 0.0), (10.0, 5.0)])
>>> bounds
(-1.0, -1.0, 11.0, 6.0)
>>> round(node_radius(bounds), 3)
0.144
>>> nearest([("a", 0.0, 0.0), ("b", 1.0, 0.0)], 0.9, 0.1, 0.5)
'b'
"""

from __future__ import annotations

import math
from typing import Any, Iterable

Bounds = tuple[float, float, float, float]

NODE_RADIUS = 0.012
"""A roadmap node's drawn radius, as a fraction of the longer side of the drawn extent."""
PADDING = 0.1
"""A bare roadmap (no map) is drawn with this fraction of its longer side as a margin."""


def padded_bounds(points: Iterable[tuple[float, float]]) -> Bounds:
    """``(xmin, ymin, xmax, ymax)`` of the points with a margin (the unit square when empty)."""
    points = list(points)
    if not points:
        return (0.0, 0.0, 1.0, 1.0)
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    pad = max(max(xs) - min(xs), max(ys) - min(ys), 1.0) * PADDING
    return (min(xs) - pad, min(ys) - pad, max(xs) + pad, max(ys) + pad)


def node_radius(bounds: Bounds) -> float:
    """Drawn radius of a roadmap node in metres for a drawing of ``bounds``."""
    x0, y0, x1, y1 = bounds
    return max(x1 - x0, y1 - y0) * NODE_RADIUS


def nearest(items: list[tuple[str, float, float]], x: float, y: float, radius: float) -> str | None:
    """The name of the item ``(name, x, y)`` nearest to the point within ``radius``, or ``None``."""
    best, best_d = None, radius
    for name, nx_, ny_ in items:
        d = math.hypot(nx_ - x, ny_ - y)
        if d <= best_d:
            best, best_d = name, d
    return best


def edge_anchor(spec: Any, u: str, v: str, radius: float) -> tuple[float, float]:
    """Where the operator label of the LTLvis edge u→v sits (map metres): beside the middle of
    the edge, on its left, so u→v and v→u do not overlap; above the node for a self-loop."""
    a, b = spec.node(u), spec.node(v)
    if u == v:
        return (a.x, a.y + 4.5 * radius)
    dx, dy = b.x - a.x, b.y - a.y
    length = math.hypot(dx, dy) or 1.0
    return ((a.x + b.x) / 2 - dy / length * 1.5 * radius, (a.y + b.y) / 2 + dx / length * 1.5 * radius)


def node_spacing(xy: Any) -> float:
    """The median distance from a node (rows of ``xy``, (N, 2)) to its nearest neighbour
    (``inf`` for fewer than 2 nodes): a dense roadmap's nodes are drawn smaller than this.

    >>> import numpy as np
    >>> node_spacing(np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]]))
    1.0
    """
    if len(xy) < 2:
        return math.inf
    import numpy as np
    from scipy.spatial import cKDTree

    distances, _ = cKDTree(xy).query(xy, k=2)
    return float(np.median(distances[:, 1]))
