"""The top-down view's geometry: where a pointer ray meets the map, the camera pose that shows
the whole map north up, and the pose that undoes a tilt (docs/design/viser-notes.md: viser has
no orthographic camera, so a perspective camera looks straight down from above).

>>> ground((0.0, 0.0, 2.0), (0.5, 0.25, -1.0))
(1.0, 0.5)
>>> position, look_at = fit_pose((0.0, 0.0, 4.0, 2.0), aspect=2.0, fov=math.pi / 2)
>>> look_at, round(position[2], 2)
((2.0, 1.0, 0.0), 1.03)
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

Bounds = tuple[float, float, float, float]
Vector = tuple[float, float, float]
ASPECT = 16 / 9
"""The canvas's width over height before a browser has told its own."""
FOV = math.radians(75)
"""The camera's vertical field of view before a browser has told its own."""
NORTH = 1e-4
"""The camera stands this fraction of the map's height south of the point it looks at, so that
"up" on screen is +y (north)."""


def ground(origin: Any, direction: Any) -> tuple[float, float] | None:
    """Where the ray ``origin + t·direction`` (t ≥ 0) meets the map plane z = 0, if it does."""
    o, d = np.asarray(origin, dtype=float), np.asarray(direction, dtype=float)
    if abs(d[2]) < 1e-12:
        return None
    t = -o[2] / d[2]
    if t < 0:
        return None
    return (float(o[0] + t * d[0]), float(o[1] + t * d[1]))


def fit_pose(bounds: Bounds, aspect: float, fov: float) -> tuple[Vector, Vector]:
    """``(position, look_at)`` of a camera straight above the middle of ``bounds`` that sees all
    of them (with 3 % to spare) on a canvas of ``aspect`` under a vertical field of view ``fov``."""
    x0, y0, x1, y1 = bounds
    w, h = x1 - x0, y1 - y0
    t = math.tan(fov / 2)
    distance = 1.03 * max(h / 2 / t, w / 2 / (t * max(aspect, 1e-3)))
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    return (cx, cy - NORTH * h, distance), (cx, cy, 0.0)


def straightened(position: Any, look_at: Any, bounds: Bounds) -> tuple[Vector, Vector] | None:
    """The pose looking straight down on the same point from the same distance, when the camera
    was tilted (by the arrow keys) or is below the map; ``None`` when it looks straight down.

    >>> straightened((0.0, 0.0, 5.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0, 1.0)) is None
    True
    >>> straightened((3.0, 0.0, 4.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0, 1.0))
    ((0.0, -0.0001, 5.0), (0.0, 0.0, 0.0))
    """
    pos, look = np.asarray(position, dtype=float), np.asarray(look_at, dtype=float)
    height = float(pos[2] - look[2])
    if height > 0 and math.hypot(*(pos[:2] - look[:2])) <= 0.01 * abs(height) + 1e-3:
        return None
    distance = float(np.linalg.norm(pos - look))
    x, y = float(look[0]), float(look[1])
    return (x, y - NORTH * (bounds[3] - bounds[1]), distance), (x, y, 0.0)


def pixel_metres(position: Any, look_at: Any, fov: float, image_height: float) -> float:
    """Map metres per screen pixel of a camera looking straight down from ``position``.

    >>> round(pixel_metres((0.0, 0.0, 1.0), (0.0, 0.0, 0.0), math.pi / 2, 200), 6)
    0.01
    """
    height = float(position[2] - look_at[2])
    return 2 * abs(height) * math.tan(fov / 2) / image_height
