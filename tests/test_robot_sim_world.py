"""Walls from occupancy: through the obstacle pixels the distance field measures from, closed at the
border, conservative when pooled."""

from __future__ import annotations

import math

import numpy as np
import pymunk
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from conftest import examples
from planner.maps import map_from_array
from scipy import ndimage

from planner.maps.cells import pool_factor, pooled
from robot_sim.world import SIMPLIFY, WALL, WALL_RADIUS, add_walls, map_segments, wall_segments

RES = 0.1
bitmaps = arrays(bool, st.tuples(st.integers(2, 12), st.integers(2, 12)), elements=st.booleans())


def framed(blocked: np.ndarray) -> np.ndarray:
    """``blocked`` with a frame of blocked pixels around it (the map's border is wall)."""
    out = np.ones((blocked.shape[0] + 2, blocked.shape[1] + 2), dtype=bool)
    out[1:-1, 1:-1] = blocked
    return out


def centres(mask: np.ndarray, h: int) -> np.ndarray:
    """World centres of the True pixels of a framed (h + 2 rows) mask."""
    r, c = np.nonzero(mask)
    return np.column_stack([(c - 0.5) * RES, h * RES - (r - 0.5) * RES])


def point_segment_distance(p: np.ndarray, segs: np.ndarray) -> np.ndarray:
    """Distance from each point in p (N, 2) to the nearest of segs (M, 4)."""
    a, b = segs[:, :2], segs[:, 2:]
    ab = b - a
    t = np.clip(np.einsum("nmk,mk->nm", p[:, None, :] - a[None], ab) / np.maximum((ab**2).sum(1), 1e-12), 0, 1)
    nearest = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(p[:, None, :] - nearest, axis=2).min(axis=1)


#: How much closer than the distance field a wall may come, in pixels: a diagonal step of the
#: contour passes 1 - 1/√2 pixel inside a free pixel's distance, plus the simplification.
INSIDE = 1 - 1 / math.sqrt(2) + SIMPLIFY + 0.02


@settings(max_examples=examples(60), deadline=None)
@given(bitmaps)
def test_walls_pass_through_the_boundary_pixel_centres_and_keep_the_distance_field(blocked: np.ndarray) -> None:
    segs = np.array(wall_segments(blocked, RES, (0.0, 0.0))).reshape(-1, 4)
    h = blocked.shape[0]
    wall = framed(blocked)
    free = ~wall
    if not free.any():  # all wall: nothing to trace
        assert len(segs) == 0
        return
    # every free pixel's centre is as far from the walls as the distance field says, give or take
    distance = ndimage.distance_transform_edt(free) * RES
    free_centres = centres(free, h)
    assert (point_segment_distance(free_centres, segs) >= distance[free] - INSIDE * RES).all()
    # every wall pixel beside free space has a wall through (or right by) its centre
    edge = wall & ndimage.binary_dilation(free)  # a side shared with a free pixel
    assert point_segment_distance(centres(edge, h), segs).max() <= (SIMPLIFY + 0.02) * RES


def test_an_empty_map_is_walled_by_its_border() -> None:
    segs = wall_segments(np.zeros((30, 50), dtype=bool), 0.02, (-1.0, 2.0))
    points = {(round(x, 9), round(y, 9)) for s in segs for x, y in (s[:2], s[2:])}
    xs, ys = sorted({x for x, _ in points}), sorted({y for _, y in points})
    # the border runs through the centres of a frame of pixels around the image (its corners cut)
    assert math.isclose(xs[0], -1.01, abs_tol=1e-3) and math.isclose(xs[-1], 0.01, abs_tol=1e-3)
    assert math.isclose(ys[0], 1.99, abs_tol=1e-3) and math.isclose(ys[-1], 2.61, abs_tol=1e-3)


def test_unknown_counts_as_wall() -> None:
    pixels = np.full((20, 20), 254, dtype=np.uint8)
    pixels[5:15, 5:15] = 205  # unknown square in the middle
    segs = np.array(map_segments(map_from_array(pixels, resolution=0.1)))
    # the walls run through the centres of the square's outer pixels
    inner = point_segment_distance(np.array([[0.55, 1.0], [1.45, 1.0], [1.0, 0.55], [1.0, 1.45]]), segs)
    assert np.allclose(inner, 0, atol=0.002)


@settings(max_examples=examples(40), deadline=None)
@given(bitmaps, st.integers(1, 5))
def test_pooling_blocks_a_cell_when_any_of_its_pixels_is_blocked(blocked: np.ndarray, k: int) -> None:
    cells = pooled(blocked, k)
    h, w = blocked.shape
    assert cells.shape == (math.ceil(h / k), math.ceil(w / k))
    for r in range(cells.shape[0]):
        for c in range(cells.shape[1]):
            block = blocked[r * k:(r + 1) * k, c * k:(c + 1) * k]
            ragged = block.shape != (k, k)
            assert cells[r, c] == (block.any() or ragged)


def test_pool_factor_keeps_the_cell_budget() -> None:
    for h, w, budget in [(1674, 1006, 500_000), (100, 100, 10_000), (100, 100, 9_999), (7, 3000, 50)]:
        k = pool_factor(h, w, budget)
        assert math.ceil(h / k) * math.ceil(w / k) <= budget
        assert k == 1 or math.ceil(h / (k - 1)) * math.ceil(w / (k - 1)) > budget


def test_pooled_walls_keep_every_blocked_pixel_walled() -> None:
    rng = np.random.default_rng(3)
    blocked = rng.random((60, 80)) < 0.1
    segs = np.array(wall_segments(blocked, RES, (0.0, 0.0), max_cells=600))  # forces 3×3 cells
    cell = 3 * RES
    x0, y0, x1, y1 = segs.T
    for r, c in zip(*np.nonzero(blocked)):
        x, y = (c + 0.5) * RES, (60 - r - 0.5) * RES + 1e-4
        # inside the walls: a ray to the right crosses the contours an even number of times (the
        # border contour around the free space counts once), or within half a cell of a wall
        straddle = (y0 > y) != (y1 > y)
        cross = x0 + (y - y0) * (x1 - x0) / np.where(y1 == y0, 1, y1 - y0)
        near = point_segment_distance(np.array([[x, y]]), segs)[0] <= (1 / math.sqrt(2) + SIMPLIFY) * cell
        assert near or np.count_nonzero(straddle & (cross > x)) % 2 == 0


def test_walls_are_static_segments_of_the_wall_type() -> None:
    space = pymunk.Space()
    shapes = add_walls(space, [(0.0, 0.0, 1.0, 0.0)])
    assert [s.collision_type for s in shapes] == [WALL]
    assert shapes[0].body is space.static_body and shapes[0].radius == WALL_RADIUS
