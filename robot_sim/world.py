"""The simulated world: static pymunk wall segments traced from an occupancy map (docs/design/algorithms.md §7).

Every pixel that is not free is wall (unknown space too, so the robot never drives into the
unscanned). The bitmap is traced with pymunk's own marching squares
(:func:`pymunk.autogeometry.march_soft`) through the centres of the wall pixels that border free
space, since that is where the map's distance field measures obstacles from (a roadmap that keeps
0.25 m by the distance field then keeps 0.25 m from these walls, give or take a third of a
pixel); the contours are simplified (Douglas–Peucker, :func:`pymunk.autogeometry.simplify_curves`)
and turned into segments in map metres (docs/design/contracts.md "Coordinates"). A frame of wall one cell wide is added around the image, so the
map border is a wall too. Big maps are traced on a coarser grid (a cell is blocked when any of
its pixels is), which keeps tracing the 1006×1674 px warehouse near a second and only ever
narrows free space.

>>> blocked = np.zeros((4, 6), dtype=bool)
>>> blocked[1:3, 2] = True                      # a short wall in a 6 × 4 px room
>>> segs = wall_segments(blocked, resolution=0.5, origin=(0.0, 0.0))
>>> xs = sorted({round(x / 0.5, 1) for (x0, y0, x1, y1) in segs for x in (x0, x1)})   # in pixels
>>> xs[0], 2.5 in xs, xs[-1]   # the border half a pixel outside, the wall through its pixels' centres
(-0.5, True, 6.5)
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
import pymunk
import pymunk.autogeometry

from planner.maps.cells import pool_factor, pooled

#: Trace on at most this many cells; bigger maps are pooled into coarser cells.
MAX_CELLS = 500_000
#: The collision type of wall shapes (the robot's is in :mod:`robot_sim.robot`).
WALL = 1
#: Wall segments are this thick (metres) on each side of the traced contour.
WALL_RADIUS = 0.01
#: Contours are traced this close to 1 between a wall cell's sample (1) and a free one (0), i.e.
#: through the wall cells' centres, where the map's distance field measures obstacles from.
CENTRE_THRESHOLD = 0.99
#: Douglas–Peucker tolerance, in cells.
SIMPLIFY = 0.25


class Occupancy(Protocol):
    """What the world needs of :class:`planner.maps.OccupancyMap`."""

    free: np.ndarray
    resolution: float
    origin: tuple[float, float]


def wall_segments(
    blocked: np.ndarray,
    resolution: float,
    origin: tuple[float, float],
    *,
    max_cells: int = MAX_CELLS,
) -> list[tuple[float, float, float, float]]:
    """Wall segments ``(x0, y0, x1, y1)`` in metres around the ``True`` pixels of ``blocked``.

    ``blocked`` is H×W with row 0 at the top (like the image); the map border counts as wall.
    Contours run through the centres of the blocked cells that border free cells (marching
    squares at :data:`CENTRE_THRESHOLD`), simplified with a tolerance of :data:`SIMPLIFY` cells.
    """
    height = blocked.shape[0]
    k = pool_factor(*blocked.shape, max_cells=max_cells)
    cells = pooled(blocked, k)
    framed = np.ones((cells.shape[0] + 2, cells.shape[1] + 2), dtype=bool)
    framed[1:-1, 1:-1] = cells
    rows = framed.astype(float).tolist()
    h, w = framed.shape

    def sample(point: tuple[float, float]) -> float:
        return rows[round(point[1])][round(point[0])]

    polylines = pymunk.autogeometry.march_soft(pymunk.BB(0, 0, w - 1, h - 1), w, h, CENTRE_THRESHOLD, sample)
    cell = k * resolution
    ox, oy = origin
    top = oy + height * resolution
    segments = []
    for line in polylines:
        points = pymunk.autogeometry.simplify_curves(line, SIMPLIFY)
        # framed sample (c, r) is the centre of cell (c - 1, r - 1): its pixel corner is at
        # (c - 1)·k pixels from the left and (r - 1)·k pixels from the top; the centre ½ cell in.
        world = [(ox + (c - 0.5) * cell, top - (r - 0.5) * cell) for c, r in points]
        segments.extend((*a, *b) for a, b in zip(world, world[1:]) if a != b)
    return segments


def add_walls(space: pymunk.Space, segments: list[tuple[float, float, float, float]]) -> list[pymunk.Segment]:
    """Add the segments to ``space`` as static shapes of collision type :data:`WALL`."""
    shapes = []
    for x0, y0, x1, y1 in segments:
        shape = pymunk.Segment(space.static_body, (x0, y0), (x1, y1), WALL_RADIUS)
        shape.collision_type = WALL
        shape.friction = 0.5
        shape.elasticity = 0.0
        shapes.append(shape)
    space.add(*shapes)
    return shapes


def map_segments(occupancy: Occupancy) -> list[tuple[float, float, float, float]]:
    """The wall segments of an occupancy map: every pixel that is not free is wall."""
    return wall_segments(~np.asarray(occupancy.free, dtype=bool), occupancy.resolution, occupancy.origin)
