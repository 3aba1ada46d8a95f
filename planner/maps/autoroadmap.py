"""Automatic roadmaps from a map's free space (the report's future work: "roadmaps can be generated
by grid or polyhedral decomposition").

1. *Configuration space*: the free pixels whose ``distance_to_obstacle`` is at least
   ``clearance + resolution`` (the extra pixel makes every point of an edge, not only its
   sampled pixels, keep ``clearance`` from every not-free pixel centre; see
   :meth:`OccupancyMap.segment_clearance`). Its 8-connected components: the largest is where the
   roadmap goes, the others are reported as :class:`Pocket` s.
2. *Nodes* (greedy cover): repeatedly take the not yet covered pixel farthest from obstacles
   (so nodes sit on corridor centre lines and in the middle of rooms) and cover what it reaches
   within ``spacing``, i.e. the connected piece of the space inside that disc that contains it.
   Every pixel of the space ends up within ``spacing`` of a node; a corridor gets about one node
   per ``spacing`` of its length. With ``samples=N`` the nodes are instead N random pixels (a
   probabilistic roadmap, PRM).
3. *Edges*: a multi-source Dijkstra over the pixel graph splits the space into the nodes'
   geodesic Voronoi regions. Two nodes whose regions touch are joined: by a straight edge when
   that keeps the clearance, else along the shortest pixel path between them through the widest
   point of their common border, shortened by line of sight into a few extra nodes. The regions
   cover a connected space, so the roadmap is connected.

>>> import numpy as np
>>> from planner.maps.occupancy import map_from_array
>>> room = np.zeros((40, 80), np.uint8); room[2:-2, 2:-2] = 254
>>> result = auto_roadmap(map_from_array(room, resolution=0.05), spacing=1.0, clearance=0.25)
>>> len(result.roadmap.nodes), result.pockets
(3, ())
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from planner.budget import check
from planner.errors import MapError
from planner.maps.clearance import DEFAULT_CLEARANCE
from planner.maps.files import map_ref
from planner.maps.occupancy import OccupancyMap
from planner.roadmap import Roadmap

TARGET_NODES = 150
"""The default spacing aims at about this many nodes on a large map (but never below 4 × clearance)."""

MAX_POCKETS = 10
"""The pockets reported one by one; the others are counted."""

_EIGHT = np.ones((3, 3), dtype=bool)


@dataclass(frozen=True)
class Pocket:
    """A piece of the robot's space that the roadmap cannot reach from its main region."""

    x: float
    y: float
    """The pocket's point farthest from obstacles, metres."""
    area: float
    """Square metres of robot-centre positions in it."""

    def describe(self) -> str:
        return f"a free pocket of {self.area:.2g} m² around ({self.x:.2f}, {self.y:.2f}) that the roadmap cannot reach"


@dataclass(frozen=True)
class AutoRoadmap:
    """The result of :func:`auto_roadmap`: the roadmap, the pockets left out and the settings used."""

    roadmap: Roadmap
    pockets: tuple[Pocket, ...]
    """The :data:`MAX_POCKETS` largest pockets, largest first."""
    spacing: float
    clearance: float
    smaller_pockets: int = 0
    """How many more pockets there are, none larger than the last of ``pockets``."""

    @property
    def warnings(self) -> list[str]:
        """One line per pocket, largest first, and one for the smaller ones."""
        lines = [pocket.describe() for pocket in self.pockets]
        if self.smaller_pockets:
            lines.append(f"and {self.smaller_pockets:,} smaller free pockets that the roadmap cannot reach")
        return lines


def robot_space(occupancy_map: OccupancyMap, clearance: float) -> np.ndarray:
    """(H, W) bool: pixels where the robot's centre keeps ``clearance`` (plus one pixel) from obstacles."""
    return occupancy_map.distance_to_obstacle >= clearance + occupancy_map.resolution


def auto_roadmap(
    occupancy_map: OccupancyMap,
    *,
    spacing: float | None = None,
    clearance: float | None = None,
    samples: int | None = None,
    seed: int = 0,
) -> AutoRoadmap:
    """A sparse, connected roadmap over the largest region of free space the robot fits in.

    ``clearance`` (default :data:`DEFAULT_CLEARANCE`) is kept by every node and every point of
    every edge; ``spacing`` (default ``max(4 · clearance, sqrt(area / TARGET_NODES))`` for the
    region's area in m²) bounds how far any point of the region is from a node. ``samples=N``
    places N random nodes (seeded by ``seed``) instead of the greedy cover, with the same
    connections; it does not promise coverage.
    Raises :class:`~planner.errors.MapError` when the robot fits nowhere, and
    :class:`~planner.budget.BudgetError` when the robot fits on more pixels than the ``pixels``
    budget (its graph and search take about 300 bytes a pixel) or the roadmap would have more
    nodes than the ``nodes`` budget.
    """
    clearance = DEFAULT_CLEARANCE if clearance is None else float(clearance)
    if not math.isfinite(clearance) or clearance < 0:
        raise MapError("auto roadmap", "clearance", f"must be a distance of at least 0 m, got {clearance}")
    space = robot_space(occupancy_map, clearance)
    check("pixels", int(np.count_nonzero(space)))
    labels, count = ndimage.label(space, structure=_EIGHT)
    if count == 0:
        raise MapError(
            "auto roadmap",
            occupancy_map.image_name or "map",
            f"no free place keeps {clearance} m from obstacles; lower the clearance or check the map's thresholds",
        )
    sizes = np.bincount(labels.ravel())[1:]
    main_label = int(np.argmax(sizes)) + 1
    main = labels == main_label
    if spacing is None:
        spacing = _spacing_for(occupancy_map, int(sizes[main_label - 1]), clearance)
    spacing = float(spacing)
    if not math.isfinite(spacing) or spacing <= 0:
        raise MapError("auto roadmap", "spacing", f"must be a positive distance, got {spacing}")
    if samples is not None and samples < 1:
        raise MapError("auto roadmap", "samples", f"must be at least 1, got {samples}")
    check("nodes", samples or 0)
    pockets, smaller = _pockets(occupancy_map, labels, sizes, main_label)
    pixels = np.flatnonzero(main)
    if samples is None:
        seeds = _greedy_cover(occupancy_map, main, spacing)
    else:
        rng = np.random.default_rng(seed)
        seeds = rng.choice(pixels, size=min(samples, len(pixels)), replace=False)
    nodes, edges = _connect(occupancy_map, main, pixels, seeds, clearance)
    roadmap = _roadmap(occupancy_map, nodes, edges, clearance)
    return AutoRoadmap(roadmap=roadmap, pockets=pockets, spacing=spacing, clearance=clearance, smaller_pockets=smaller)


def default_spacing(occupancy_map: OccupancyMap, clearance: float | None = None) -> float:
    """The spacing :func:`auto_roadmap` uses when it is given none, for the same ``clearance``
    (what the interface offers): ``max(4 · clearance, sqrt(area / TARGET_NODES))`` for the area
    in m² of the largest region the robot fits in (``4 · clearance`` where it fits nowhere).

    >>> import numpy as np
    >>> from planner.maps.occupancy import map_from_array
    >>> room = np.zeros((40, 80), np.uint8); room[2:-2, 2:-2] = 254
    >>> default_spacing(map_from_array(room, resolution=0.05))
    1.0
    """
    clearance = DEFAULT_CLEARANCE if clearance is None else float(clearance)
    labels, count = ndimage.label(robot_space(occupancy_map, clearance), structure=_EIGHT)
    largest = int(np.bincount(labels.ravel())[1:].max(initial=0))
    return _spacing_for(occupancy_map, largest, clearance)


def _spacing_for(occupancy_map: OccupancyMap, pixels: int, clearance: float) -> float:
    return max(4 * clearance, math.sqrt(float(pixels) * occupancy_map.resolution**2 / TARGET_NODES))


def _pockets(
    occupancy_map: OccupancyMap, labels: np.ndarray, sizes: np.ndarray, main_label: int
) -> tuple[tuple[Pocket, ...], int]:
    """The :data:`MAX_POCKETS` largest regions besides the main one, and how many others there
    are (a noisy map can have hundreds of thousands)."""
    others = np.delete(np.arange(1, len(sizes) + 1), main_label - 1)
    largest = others[np.argsort(-sizes[others - 1], kind="stable")[:MAX_POCKETS]]
    if len(largest) == 0:
        return (), 0
    best = ndimage.maximum_position(occupancy_map.distance_to_obstacle, labels, largest)
    pockets = []
    for label, (v, u) in zip(largest, best):
        x, y = occupancy_map.pixel_to_world(u, v)
        pockets.append(Pocket(x=x, y=y, area=float(sizes[label - 1]) * occupancy_map.resolution**2))
    return tuple(sorted(pockets, key=lambda p: (-p.area, p.x, p.y))), len(others) - len(largest)


def _greedy_cover(occupancy_map: OccupancyMap, main: np.ndarray, spacing: float) -> np.ndarray:
    """Flat pixel indices of the nodes: the farthest-from-obstacles uncovered pixel, again and again."""
    height, width = main.shape
    key = np.where(main, occupancy_map.distance_to_obstacle, -1.0).ravel()
    radius = spacing / occupancy_map.resolution
    r = int(min(radius, max(height, width)))  # no offset inside the map is larger
    dv, du = np.ogrid[-r : r + 1, -r : r + 1]  # the disc's only array: 50 m on the lab was 3.2 GB of grid
    disc = dv**2 + du**2 <= radius**2
    chosen = []
    while True:
        check("nodes", len(chosen))  # each node scans the map once; also the deadline and Cancel
        best = int(np.argmax(key))
        if key[best] < 0:
            break
        chosen.append(best)
        v, u = divmod(best, width)
        v0, v1, u0, u1 = max(v - r, 0), min(v + r + 1, height), max(u - r, 0), min(u + r + 1, width)
        window = main[v0:v1, u0:u1] & disc[v0 - v + r : v1 - v + r, u0 - u + r : u1 - u + r]
        pieces, _ = ndimage.label(window, structure=_EIGHT)
        reached = pieces == pieces[v - v0, u - u0]
        rows, cols = np.nonzero(reached)
        key[(rows + v0) * width + cols + u0] = -1.0
    return np.array(chosen, dtype=np.int64)


def pixel_graph(main: np.ndarray, pixels: np.ndarray):
    """The 8-neighbour graph of the robot space's pixels (weights 1 and √2, in pixels), numbered as
    ``pixels`` (flat indices of ``main``); also the number of each flat index (-1: not in it) and
    the edges' two ends."""
    height, width = main.shape
    number = np.full(main.size, -1, dtype=np.int64)
    number[pixels] = np.arange(len(pixels))
    rows, cols = [], []
    weights = []
    v, u = np.divmod(pixels, width)
    for dv, du in ((0, 1), (1, 0), (1, 1), (1, -1)):
        nv, nu = v + dv, u + du
        ok = (nv < height) & (nu >= 0) & (nu < width)
        other = np.full(len(pixels), -1, dtype=np.int64)
        other[ok] = number[nv[ok] * width + nu[ok]]
        has = other >= 0
        rows.append(np.flatnonzero(has))
        cols.append(other[has])
        weights.append(np.full(int(has.sum()), math.hypot(dv, du)))
    a, b, w = np.concatenate(rows), np.concatenate(cols), np.concatenate(weights)
    graph = coo_matrix((w, (a, b)), shape=(len(pixels), len(pixels))).tocsr()
    return graph, number, a, b


def _connect(
    occupancy_map: OccupancyMap, main: np.ndarray, pixels: np.ndarray, seeds: np.ndarray, clearance: float
) -> tuple[list[int], set[tuple[int, int]]]:
    """Node pixels (flat indices) and edges (pairs of positions in that list): geodesic Voronoi neighbours."""
    graph, number, a, b = pixel_graph(main, pixels)
    seed_numbers = number[seeds]
    _, predecessors, sources = dijkstra(
        graph, directed=False, indices=seed_numbers, min_only=True, return_predecessors=True
    )
    owner_of = np.full(len(pixels), -1, dtype=np.int64)
    owner_of[seed_numbers] = np.arange(len(seed_numbers))
    owner = owner_of[sources]
    across = owner[a] != owner[b]
    pa, pb = a[across], b[across]
    oa, ob = owner[pa], owner[pb]
    swap = oa > ob
    oa, ob = np.where(swap, ob, oa), np.where(swap, oa, ob)
    pa, pb = np.where(swap, pb, pa), np.where(swap, pa, pb)
    distance = occupancy_map.distance_to_obstacle.ravel()
    gate = np.minimum(distance[pixels[pa]], distance[pixels[pb]])
    order = np.lexsort((-gate, ob, oa))
    first = np.ones(len(order), dtype=bool)
    first[1:] = (oa[order][1:] != oa[order][:-1]) | (ob[order][1:] != ob[order][:-1])
    pairs = order[first]
    need = clearance + occupancy_map.resolution
    world = np.column_stack(occupancy_map.pixel_to_world(*_uv(pixels, main.shape[1])))
    nodes = [int(p) for p in seeds]
    node_of = {int(p): i for i, p in enumerate(seeds)}
    edges: set[tuple[int, int]] = set()
    if len(pairs) == 0:
        return nodes, edges
    ends_a = world[seed_numbers[oa[pairs]]]
    ends_b = world[seed_numbers[ob[pairs]]]
    direct = np.asarray(occupancy_map.segment_clearance(ends_a, ends_b)) >= need
    for k, pair in enumerate(pairs):
        check("pixels")
        i, j = int(oa[pair]), int(ob[pair])
        if direct[k]:
            edges.add((i, j))
            continue
        path = _walk(predecessors, int(pa[pair]))[::-1] + _walk(predecessors, int(pb[pair]))
        stops = _line_of_sight(occupancy_map, world[path], need)
        chain = []
        for stop in stops:
            flat = int(pixels[path[stop]])
            if flat not in node_of:
                node_of[flat] = len(nodes)
                nodes.append(flat)
            chain.append(node_of[flat])
        for p, q in zip(chain, chain[1:]):
            if p != q:
                edges.add((min(p, q), max(p, q)))
    return nodes, edges


def _uv(flat: np.ndarray, width: int) -> tuple[np.ndarray, np.ndarray]:
    v, u = np.divmod(flat, width)
    return u, v


def _walk(predecessors: np.ndarray, start: int) -> list[int]:
    """Pixel numbers from ``start`` back to its Voronoi source, following Dijkstra's predecessors."""
    path = [start]
    while predecessors[path[-1]] >= 0:
        path.append(int(predecessors[path[-1]]))
    return path


def _line_of_sight(occupancy_map: OccupancyMap, points: np.ndarray, need: float) -> list[int]:
    """Indices into ``points`` of a path's corners: from each stop, the farthest point still in sight."""
    stops = [0]
    while stops[-1] < len(points) - 1:
        here = stops[-1]
        ahead = np.arange(here + 1, len(points))
        clear = np.asarray(
            occupancy_map.segment_clearance(np.repeat(points[here : here + 1], len(ahead), axis=0), points[ahead])
        ).reshape(-1) >= need
        clear[0] = True
        stops.append(int(ahead[np.flatnonzero(clear)[-1]]))
    return stops


def _roadmap(occupancy_map: OccupancyMap, nodes: list[int], edges: set[tuple[int, int]], clearance: float) -> Roadmap:
    u, v = _uv(np.array(nodes, dtype=np.int64), occupancy_map.width)
    xs, ys = occupancy_map.pixel_to_world(u, v)
    data = {
        "map": map_ref(occupancy_map).model_dump(),
        "nodes": [{"id": f"n{i}", "x": round(float(x), 4), "y": round(float(y), 4)} for i, (x, y) in enumerate(zip(xs, ys))],
        "edges": [{"u": f"n{i}", "v": f"n{j}"} for i, j in sorted(edges)],
        "clearance": clearance,
    }
    return Roadmap.model_validate(data)
