"""The way back to the roadmap: collision-free paths through the map's free space from where the
robot was put down to the roadmap's nodes (docs/live.md, "Pushed").

A robot carried off its roadmap drives back to it round the walls and boxes, keeping the
clearance ``keep`` (the roadmap's, robot radius plus a margin, docs/maps.md) as every roadmap edge
does. Everything is read off the map's distance field (:attr:`OccupancyMap.distance_to_obstacle`,
with the boxes painted in as obstacles, :func:`with_boxes`):

1. *Put down*: where the field is below the robot's radius plus :data:`FIT_MARGIN`, the robot
   does not move at all: it is on an obstacle (below its radius) or too close to one to drive
   off safely.
2. *Escape*: where it is below ``keep`` + one pixel, the robot first drives out by moves that
   never bring it closer to an obstacle (the field never decreases along them), the shortest such
   way into the *robot space*, the pixels at ``keep`` + one pixel or more
   (:func:`planner.maps.autoroadmap.robot_space`, where every point of a straight leg between
   them keeps ``keep``).
3. *Search*: Dijkstra over the 8-neighbour graph of the robot space
   (:func:`planner.maps.autoroadmap.pixel_graph`, built once per map and set of boxes) from the
   escape's end; on a large map the graph joins cells of k × k pixels, a cell in the robot space
   when all its pixels are (:data:`MAX_CELLS`, pooled as the physics' walls are,
   :func:`planner.maps.cells.pooled`). A node's way ends at the robot-space cell within
   :data:`NEAR` cells of it that makes the way shortest, then goes onto the node.
4. *Corners*: the pixel path is cut into a few straight legs by line of sight (:func:`corners`:
   the field along a leg stays at least ``keep`` + one pixel in the robot space, at least the
   start's value on the escape), which the follower drives stopping at each corner.

Without a map the free space is the plane without the boxes: the way to a node is the straight
line, unless it passes closer than ``keep`` to a box.

>>> import numpy as np
>>> from planner.maps.occupancy import map_from_array
>>> from planner.roadmap import Node
>>> room = np.full((60, 80), 254, np.uint8)
>>> room[:40, 38:42] = 0                           # 4 m x 3 m, a wall from the top down to y = 1
>>> space = FreeSpace(map_from_array(room, resolution=0.05), [Node(id="q0", x=3.0, y=2.0)], keep=0.25, radius=0.17)
>>> ways = space.ways(1.0, 2.0)                    # behind the wall: round its end, not through it
>>> round(ways.lengths["q0"], 1), [(round(x, 1), round(y, 1)) for x, y in ways.route("q0")]
(3.6, [(1.6, 0.9), (1.8, 0.7), (2.2, 0.7), (2.4, 0.9), (3.0, 2.0)])
>>> space.ways(1.8, 2.0).why
'(1.80, 2.00) is on an obstacle: the robot (radius 0.17 m) overlaps the one at (1.93, 2.02)'
>>> space.ways(1.752, 2.0).why
'at (1.75, 2.00) the robot is 0.17 m from an obstacle at (1.93, 2.02); it needs 0.20 m to drive off'
"""

from __future__ import annotations

import dataclasses
import functools
import heapq
import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from scipy.sparse.csgraph import dijkstra

from planner.geometry import point_segment_distance
from planner.maps.autoroadmap import pixel_graph, robot_space
from planner.maps.clearance import nearest_obstacle
from planner.maps.occupancy import OccupancyMap
from planner.roadmap import Node
from planner.maps.cells import pool_factor, pooled

FIT_MARGIN = 0.03
"""Metres beyond its radius the robot needs from every obstacle to drive off at all: the follower
keeps within about 2 cm of its path (docs/sim.md), and the way back may start that close."""
NEAR = 2
"""A node's way ends at a robot-space pixel at most this many pixels from the node (a node that
keeps the clearance may sit on a pixel just below the robot space's threshold)."""
MAX_CELLS = 400_000
"""The search runs on cells of k × k pixels, a cell in the robot space when all its pixels are,
with the least k that keeps the map within this many cells (k = 3 on the 1006 × 1674 px
warehouse: a push there searched 1.3 million pixels in 0.4 s)."""
MAX_ESCAPE = 200_000
"""The escape explores at most this many pixels (a long passage narrower than the clearance)."""

Point = tuple[float, float]


@dataclass(frozen=True)
class Ways:
    """The ways from ``origin`` back to the roadmap: the length in metres of each reachable node's
    way, or, when none is, ``why`` in words; :meth:`route` gives a node's way as corners."""

    origin: Point
    lengths: dict[str, float]
    why: str = ""
    routes: Callable[[str], list[Point]] = field(default=lambda node: [], repr=False)

    def route(self, node: str) -> list[Point]:
        """The corners of the way to ``node`` after ``origin``, the node's position last."""
        return self.routes(node)


def with_boxes(occupancy_map: OccupancyMap, boxes: Sequence[tuple[float, float, float]]) -> OccupancyMap:
    """``occupancy_map`` with the pixels whose centres lie in a box (x, y, radius) made occupied.

    >>> from planner.maps.occupancy import map_from_array
    >>> m = with_boxes(map_from_array(np.full((10, 10), 254, np.uint8), resolution=0.1), [(0.5, 0.5, 0.12)])
    >>> int(m.occupied.sum()), round(float(m.clearance(0.5, 0.8)), 2)
    (4, 0.2)
    """
    if not boxes:
        return occupancy_map
    occupied = occupancy_map.occupied.copy()
    for x, y, radius in boxes:
        (u0, u1), (v1, v0) = occupancy_map.pixel_of([x - radius, x + radius], [y - radius, y + radius])
        us = np.arange(max(u0, 0), min(u1, occupancy_map.width - 1) + 1)
        vs = np.arange(max(v0, 0), min(v1, occupancy_map.height - 1) + 1)
        if not len(us) or not len(vs):
            continue
        uu, vv = np.meshgrid(us, vs)
        px, py = occupancy_map.pixel_to_world(uu, vv)
        inside = np.hypot(px - x, py - y) <= radius
        occupied[vv[inside], uu[inside]] = True
    free = occupancy_map.free & ~occupied
    unknown = occupancy_map.unknown & ~occupied
    for array in (occupied, free, unknown):
        array.setflags(write=False)
    return dataclasses.replace(occupancy_map, occupied=occupied, free=free, unknown=unknown)


def corners(points: np.ndarray, visible: Callable[[np.ndarray, np.ndarray], bool]) -> list[int]:
    """Indices into a path's ``points`` of the corners of a shortcut: from each corner, the farthest
    point found in sight by doubling then halving the step (the next point always counts as in
    sight, so the result is the path itself where nothing can be cut).

    >>> pts = np.array([(0, 0), (1, 0), (2, 0), (2, 1), (2, 2)], dtype=float)
    >>> corners(pts, lambda a, b: a[0] == b[0] or a[1] == b[1])
    [0, 2, 4]
    """
    out = [0]
    last = len(points) - 1
    while out[-1] < last:
        i = out[-1]
        good, probe = i + 1, i + 2
        while probe <= last and visible(points[i], points[probe]):
            good, probe = probe, i + 2 * (probe - i)
        high = min(probe, last + 1)
        while high - good > 1:
            middle = (good + high) // 2
            if visible(points[i], points[middle]):
                good = middle
            else:
                high = middle
        out.append(good)
    return out


class FreeSpace:
    """The robot's free space on ``occupancy_map`` with ``boxes`` (x, y, radius): where it drives
    keeping ``keep`` metres from everything not free; :meth:`ways` searches it from a point for
    the ways back to ``nodes`` for a robot of ``radius`` metres."""

    def __init__(self, occupancy_map: OccupancyMap, nodes: Sequence[Node], keep: float, radius: float,
                 boxes: Sequence[tuple[float, float, float]] = ()) -> None:
        self.map = with_boxes(occupancy_map, boxes)
        self.keep, self.radius, self.fits = keep, radius, radius + FIT_MARGIN
        self.field = self.map.distance_to_obstacle
        self.k = pool_factor(self.map.height, self.map.width, MAX_CELLS)
        self.cells = ~pooled(~robot_space(self.map, keep), self.k)
        self.flat = np.flatnonzero(self.cells)
        self.graph, self.number, _, _ = pixel_graph(self.cells, self.flat)
        self.nodes = {node.id: (node.x, node.y) for node in nodes}
        self.ends = {node.id: self._ends(node.x, node.y) for node in nodes}

    def _cell(self, pixel: int) -> int:
        """The flat index of the cell that holds the pixel of flat index ``pixel``."""
        v, u = divmod(pixel, self.map.width)
        return (v // self.k) * self.cells.shape[1] + u // self.k

    def _centres(self, cells: Sequence[int]) -> np.ndarray:
        """(K, 2) world centres of the cells with flat indices ``cells``."""
        v, u = np.divmod(np.asarray(cells, dtype=np.int64), self.cells.shape[1])
        centre = (self.k - 1) / 2
        return np.column_stack(self.map.pixel_to_world(u * self.k + centre, v * self.k + centre)).reshape(-1, 2)

    def _ends(self, x: float, y: float) -> list[tuple[int, float]]:
        """(flat cell index, metres to the node) of the robot-space cells within NEAR cells of (x, y)."""
        u, v = (int(a) // self.k for a in self.map.pixel_of(x, y))
        height, width = self.cells.shape
        near = [(cv * width + cu) for cv in range(v - NEAR, v + NEAR + 1) for cu in range(u - NEAR, u + NEAR + 1)
                if 0 <= cu < width and 0 <= cv < height and self.cells[cv, cu]]
        return [(cell, math.hypot(cx - x, cy - y)) for cell, (cx, cy) in zip(near, self._centres(near))]

    def ways(self, x: float, y: float) -> Ways:
        """The ways from (x, y) to every node it can reach (see the module docstring)."""
        where = f"({x:.2f}, {y:.2f})"
        start = float(self.map.clearance(x, y))
        found = nearest_obstacle(self.map, (x, y), (x, y), self.fits) if start < self.fits else None
        if start <= 0 or (found is not None and found[0] < self.radius):
            return Ways((x, y), {}, f"{where} is on an obstacle" + (
                f": the robot (radius {self.radius:.2f} m) overlaps the one at ({found[1][0]:.2f}, {found[1][1]:.2f})"
                if start > 0 else ""))
        if found is not None:
            distance, (ox, oy), _ = found
            return Ways((x, y), {}, f"at {where} the robot is {distance:.2f} m from an obstacle at ({ox:.2f}, {oy:.2f}); "
                                    f"it needs {self.fits:.2f} m to drive off")
        u, v = (int(a) for a in self.map.pixel_of(x, y))
        escape = self._escape(v * self.map.width + u)
        if escape is None:
            return Ways((x, y), {}, f"from {where} no way that keeps clear of the obstacles reaches a place "
                                    f"{self.keep:.2f} m from them")
        res = self.map.resolution
        end = self._points(escape[-1:])
        cell = self._cell(escape[-1])
        lengths, predecessors = dijkstra(self.graph, directed=False, indices=int(self.number[cell]),
                                         return_predecessors=True)
        out_of = _steps(escape, self.map.width) * res + float(np.hypot(*(self._centres([cell]) - end)[0]))
        best = {}
        for node, ends in self.ends.items():
            reached = [(lengths[self.number[c]] * self.k * res + hop, int(self.number[c])) for c, hop in ends
                       if np.isfinite(lengths[self.number[c]])]
            if reached:
                best[node] = min(reached)
        if not best:
            return Ways((x, y), {}, f"no way from {where} that keeps {self.keep:.2f} m from the obstacles "
                                    "reaches the roadmap")

        def route(node: str) -> list[Point]:
            path = [best[node][1]]
            while predecessors[path[-1]] >= 0:
                path.append(int(predecessors[path[-1]]))
            inside = np.vstack([end, self._centres(self.flat[path[::-1]]), [self.nodes[node]]])
            return self._corners(self._points(escape), start)[1:] + self._corners(inside, self.keep + res)[1:]

        return Ways((x, y), {node: float(out_of + length) for node, (length, _) in best.items()}, routes=route)

    def _points(self, flat: Sequence[int]) -> np.ndarray:
        """(K, 2) world centres of the pixels with flat indices ``flat``."""
        v, u = np.divmod(np.asarray(flat, dtype=np.int64), self.map.width)
        return np.column_stack(self.map.pixel_to_world(u, v)).reshape(-1, 2)

    def _corners(self, points: np.ndarray, need: float) -> list[Point]:
        """The corners of the path ``points`` whose legs keep the field at ``need`` or more."""
        keep = [int(k) for k in corners(points, lambda a, b: self.map.segment_clearance(a, b) >= need)]
        return [(float(points[k, 0]), float(points[k, 1])) for k in keep]

    def _escape(self, begin: int) -> list[int] | None:
        """Flat pixel indices from ``begin`` into the robot space along which the field never
        decreases, the shortest such way (``[begin]`` when it is in already); None if there is none."""
        width, height = self.map.width, self.map.height
        field_ = self.field.ravel()
        cells = self.cells.ravel()
        came, best, done = {begin: -1}, {begin: 0.0}, set()
        queue = [(0.0, begin)]
        while queue and len(done) < MAX_ESCAPE:
            length, p = heapq.heappop(queue)
            if p in done:
                continue
            if cells[self._cell(p)]:
                path = [p]
                while came[path[-1]] >= 0:
                    path.append(came[path[-1]])
                return path[::-1]
            done.add(p)
            pv, pu = divmod(p, width)
            for dv in (-1, 0, 1):
                for du in (-1, 0, 1):
                    qv, qu = pv + dv, pu + du
                    q = qv * width + qu
                    if (dv or du) and 0 <= qv < height and 0 <= qu < width and field_[q] >= field_[p]:
                        step = length + math.hypot(dv, du)
                        if step < best.get(q, math.inf):
                            came[q], best[q] = p, step
                            heapq.heappush(queue, (step, q))
        return None


@functools.lru_cache(maxsize=4)
def free_space(occupancy_map: OccupancyMap, nodes: tuple[tuple[str, float, float], ...], keep: float, radius: float,
               boxes: tuple[tuple[float, float, float], ...] = ()) -> FreeSpace:
    """The :class:`FreeSpace` of a map, nodes (id, x, y), clearance, robot radius and boxes, built
    once and kept for the next push (building it is most of a push's time on a large map)."""
    return FreeSpace(occupancy_map, [Node(id=i, x=x, y=y) for i, x, y in nodes], keep, radius, boxes)


def _steps(flat: Sequence[int], width: int) -> float:
    """The length in pixels of a pixel path given by flat indices (steps of 1 and √2)."""
    v, u = np.divmod(np.asarray(flat, dtype=np.int64), width)
    return float(np.hypot(np.diff(u), np.diff(v)).sum())


def straight_ways(x: float, y: float, nodes: Sequence[Node], keep: float,
                  boxes: Sequence[tuple[float, float, float]] = ()) -> Ways:
    """The ways back without a map: the straight line to each node that passes no box closer than ``keep``.

    >>> nodes = [Node(id="a", x=0, y=0), Node(id="b", x=2, y=0)]
    >>> straight_ways(1.0, 0.0, nodes, 0.25, [(0.5, 0.0, 0.1)]).lengths
    {'b': 1.0}
    """
    where = f"({x:.2f}, {y:.2f})"
    if any(math.hypot(x - bx, y - by) < r for bx, by, r in boxes):
        return Ways((x, y), {}, f"{where} is on a box")
    lengths = {node.id: math.hypot(node.x - x, node.y - y) for node in nodes
               if all(point_segment_distance((bx, by), (x, y), (node.x, node.y)) >= r + keep for bx, by, r in boxes)}
    if not lengths:
        return Ways((x, y), {}, f"every node is behind a box from {where}")
    places = {node.id: (node.x, node.y) for node in nodes}
    return Ways((x, y), lengths, routes=lambda node: [places[node]])
