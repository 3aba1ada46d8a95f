"""Coarser grids of a map: blocks of k × k pixels, for the searches and tracings that would be too
slow pixel by pixel on a large map (the physics' walls, :func:`robot_sim.world.wall_segments`;
the way back through free space, :mod:`planner.maps.way_back`).

>>> pool_factor(384, 384, 500_000), pool_factor(1674, 1006, 500_000)
(1, 2)
>>> pooled(np.array([[0, 0, 1], [0, 0, 0]], dtype=bool), 2).astype(int).tolist()
[[0, 1]]
"""

from __future__ import annotations

import math

import numpy as np


def pool_factor(height: int, width: int, max_cells: int) -> int:
    """The smallest block size k (pixels per cell side) with ⌈H/k⌉·⌈W/k⌉ ≤ ``max_cells``."""
    k = 1
    while math.ceil(height / k) * math.ceil(width / k) > max_cells:
        k += 1
    return k


def pooled(blocked: np.ndarray, k: int) -> np.ndarray:
    """Blocks of k×k pixels, blocked when any pixel is; the ragged edge is padded with wall."""
    if k == 1:
        return blocked.astype(bool)
    h, w = blocked.shape
    hh, ww = math.ceil(h / k), math.ceil(w / k)
    padded = np.ones((hh * k, ww * k), dtype=bool)
    padded[:h, :w] = blocked
    return padded.reshape(hh, k, ww, k).any(axis=(1, 3))
