"""Where the map's text labels go, so that none overlaps another or covers a node disc.

The browser and the exported picture label the same things: roadmap node ids, the LTLvis
graph's node labels and edge operators (the report's Fig. 6 writes each edge's operators beside
it), the reason of each clearance breach beside its red item and, in the picture, a team's
robot names. Both call :func:`place` with their own scale, so they agree on where a label goes
at the same zoom. Placement works in screen units (pixels at the current zoom, as map tools and
RViz place their labels), because the browser's labels keep their pixel size at any zoom while
the map scales.

Each label has a list of candidate spots in order of preference (:func:`candidates`): around
a node's disc (upper right first, where the roadmap ids always sat), beside an edge (the
middle of its left side first, then nearer its ends, then its right side, then farther out),
above a self-loop. Labels are placed greedily by priority (then in the order given): each
takes its first candidate whose box meets no box placed before and no node disc. When every
candidate is taken the search goes on in rings round the first one, farther each time, so
every label gets a spot (the obstacles are finitely many); a label that ends up far from its
item gets a line to it (:func:`leaders`). Each label's candidates are tested at once with
numpy: the 11 to 55 labels of a bundled example take 1 to 16 ms of CPU on the shared machine
(bench/ui.py --labels, docs/interface.md).

>>> a = Wanted("a", (40.0, 14.0), "node", ((0.0, 0.0),), 0.1)
>>> b = Wanted("b", (40.0, 14.0), "node", ((0.0, 0.0),), 0.1)     # same spot wanted
>>> spots = place([a, b], [Disc(0.0, 0.0, 0.1)], px_per_m=100.0)
>>> spots["a"].centre != spots["b"].centre
True
>>> overlap(spots["a"], spots["b"])
False
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Callable, Literal, Mapping, NamedTuple, Sequence

import numpy as np
from PIL import ImageFont

from planner.ltlvis import SYMBOL, SpecGraph
from planner.roadmap import Roadmap

Point = tuple[float, float]
Measure = Callable[[str], tuple[float, float]]
"""A label's text → its box (width, height) in pixels, in the font it is drawn with."""

GAP = 3.0
"""Pixels kept between a label and what it labels."""
RING_ANGLES = 16
"""Directions tried on each fallback ring round a label's first candidate."""
RINGS_PER_BATCH = 8
"""Fallback rings tested at once."""
LABELS_UP_TO = 50
"""Every roadmap node is labelled up to this many; beyond, only the start by default (the
browser adds the selected node and its neighbours): a dense roadmap's ids would hide it, and in
the browser each label is a few instanced quads, about 0.13 ms of every frame under software
WebGL (the warehouse's 179 labels took 24 of its 37 ms per frame, docs/interface.md)."""
LEADER_AFTER = 2.0
"""A label placed farther than this many of its own heights from what it labels gets a thin
line to it (:func:`leaders`), as map tools draw for a label moved out of a crowd."""
MARGIN = 0.5
"""Pixels added round each box while placing, so that placed labels are at least a pixel apart
and clear of every disc by half a pixel."""


class Disc(NamedTuple):
    """A node's disc (map metres) that no label may cover: one row of a discs array."""

    x: float
    y: float
    r: float


@dataclass(frozen=True)
class Wanted:
    """A label to place (map metres, except ``size``).

    ``kind`` says what it labels: ``"node"`` (``points`` = its centre, ``clear`` = its disc's
    radius), ``"edge"`` (``points`` = its two ends, ``clear`` = how far left of the segment
    its line is drawn) or ``"loop"`` (``points`` = the node, ``clear`` = the loop's top above
    it). ``size`` is the label's box (width, height) in pixels; lower ``priority`` goes first.
    """

    key: str
    size: tuple[float, float]
    kind: Literal["node", "edge", "loop"]
    points: tuple[Point, ...]
    clear: float
    priority: int = 0


@dataclass(frozen=True)
class Placed:
    """Where a label went: its box's centre and half its size, map metres."""

    centre: Point
    half: Point

    @property
    def box(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` in map metres."""
        (x, y), (hw, hh) = self.centre, self.half
        return (x - hw, y - hh, x + hw, y + hh)


def overlap(a: Placed, b: Placed) -> bool:
    """Whether two placed boxes overlap (touching is not overlapping)."""
    ax0, ay0, ax1, ay1 = a.box
    bx0, by0, bx1, by1 = b.box
    return ax0 < bx1 and bx0 < ax1 and ay0 < by1 and by0 < ay1


def covers(p: Placed, disc: Disc | Sequence[float]) -> bool:
    """Whether a placed box covers part of a disc ``(x, y, r)``."""
    x0, y0, x1, y1 = p.box
    x, y, r = disc
    dx, dy = max(x0 - x, 0.0, x - x1), max(y0 - y, 0.0, y - y1)
    return dx * dx + dy * dy < r * r


AROUND = np.array([(1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1), (0, 1)], dtype=float)
"""Directions round a disc, upper right first (where the roadmap ids always sat), clockwise."""
REACH = np.where(np.all(AROUND != 0, axis=1), 0.72, 1.0)[:, None]
"""How far along each direction the box's nearest corner or side sits, per unit of distance:
0.72 on a diagonal puts the corner just outside the circle."""
ALONG = np.array([0.0, -1.0, 1.0])
"""The middle of an edge, then the label's end at the middle on either side."""
TS = np.array([0.38, 0.62, 0.26, 0.74])
"""Then spots nearer an edge's ends (fractions of its length)."""


def _around(c: np.ndarray, r: float, w: float, h: float) -> np.ndarray:
    """Box centres just outside a disc of radius ``r`` round ``c``, upper right first, then
    one and two label heights farther."""
    d = (r + GAP + np.array([0.0, h, 2 * h]))[:, None, None]  # (3, 1, 1)
    offsets = AROUND[None] * (REACH[None] * d + np.array([w / 2, h / 2])[None, None])
    return (c + offsets).reshape(-1, 2)


def _beside(a: np.ndarray, b: np.ndarray, lane: float, w: float, h: float) -> np.ndarray:
    """Box centres beside the segment a→b: left side first (its line is drawn ``lane`` to the
    left), the middle, then the label's end at the middle, then nearer the segment's ends; then
    the right side; then farther out."""
    d = b - a
    length = float(np.hypot(*d)) or 1.0
    unit = d / length
    normal = np.array([-unit[1], unit[0]])
    extent = abs(normal[0]) * w / 2 + abs(normal[1]) * h / 2
    along = abs(unit[0]) * w / 2 + abs(unit[1]) * h / 2
    spots = np.concatenate([a + d / 2 + ALONG[:, None] * unit * along, a + TS[:, None] * d])  # (7, 2)
    away = np.array([side * (shift + GAP + extent + far) for far in (0.0, h, 2 * h)
                     for side, shift in ((1.0, lane), (-1.0, 0.0))])  # (6,)
    return (spots[None] + away[:, None, None] * normal).reshape(-1, 2)


def candidates(wanted: Wanted, px_per_m: float) -> np.ndarray:
    """The label's candidate box centres in pixels (y up), in order of preference."""
    w, h = wanted.size
    pts = [np.asarray(p, dtype=float) * px_per_m for p in wanted.points]
    clear = wanted.clear * px_per_m
    if wanted.kind == "node":
        return _around(pts[0], clear, w, h)
    if wanted.kind == "edge":
        return _beside(pts[0], pts[1], clear, w, h)
    top = pts[0] + (0.0, clear + GAP + h / 2)
    return np.concatenate([top[None], _around(pts[0], clear, w, h)])


def _free(centres: np.ndarray, half: np.ndarray, boxes: np.ndarray, discs: np.ndarray) -> np.ndarray:
    """For each candidate centre (C, 2) with half size ``half``: meets no box (N, 4) and no disc (M, 3)."""
    lo, hi = centres - half, centres + half
    ok = np.ones(len(centres), dtype=bool)
    if len(boxes):
        hit = ((lo[:, None, 0] < boxes[None, :, 2]) & (boxes[None, :, 0] < hi[:, None, 0])
               & (lo[:, None, 1] < boxes[None, :, 3]) & (boxes[None, :, 1] < hi[:, None, 1]))
        ok &= ~hit.any(axis=1)
    if len(discs):
        dx = np.maximum(np.maximum(lo[:, None, 0] - discs[None, :, 0], discs[None, :, 0] - hi[:, None, 0]), 0.0)
        dy = np.maximum(np.maximum(lo[:, None, 1] - discs[None, :, 1], discs[None, :, 1] - hi[:, None, 1]), 0.0)
        ok &= ~(dx * dx + dy * dy < discs[None, :, 2] ** 2).any(axis=1)
    return ok


def _rings(first: np.ndarray, step: float, start: int) -> np.ndarray:
    """Fallback centres on :data:`RINGS_PER_BATCH` rings round ``first``, from ring ``start``."""
    angles = np.linspace(0.0, 2 * np.pi, RING_ANGLES, endpoint=False) + np.pi / 4
    radii = step * np.arange(start, start + RINGS_PER_BATCH, dtype=float)
    offsets = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    return (first[None, None, :] + radii[:, None, None] * offsets[None, :, :]).reshape(-1, 2)


def place(wanted: Sequence[Wanted], discs: Sequence[Disc] | np.ndarray, px_per_m: float,
          within: tuple[float, float, float, float] | None = None) -> dict[str, Placed]:
    """Every label's spot: greedy by priority (then order), first free candidate, else the
    nearest free spot on rings round the first candidate. No two boxes overlap and none
    covers a disc. With ``within`` (the drawing's extent, map metres), a spot inside it comes
    before one that would be cut at its border; a label that fits nowhere inside goes outside.

    >>> spots = place([Wanted("e", (30.0, 14.0), "edge", ((0.0, 0.0), (1.0, 0.0)), 0.0)], [], 100.0)
    >>> [round(v, 3) for v in spots["e"].centre]          # the middle of the edge, on its left
    [0.5, 0.1]
    """
    scale = float(px_per_m)
    disc_px = np.asarray(discs, dtype=float).reshape(-1, 3) * scale
    area = np.asarray(within if within is not None else (-np.inf,) * 2 + (np.inf,) * 2, dtype=float) * scale
    reach = float(np.hypot(area[2] - area[0], area[3] - area[1])) if within is not None else 0.0
    boxes = np.zeros((len(wanted), 4), dtype=float)
    out: dict[str, Placed] = {}
    for k, item in enumerate(sorted(wanted, key=lambda item: item.priority)):
        half = np.array(item.size, dtype=float) / 2
        room = half + MARGIN
        spots = candidates(item, scale)
        first, step, ring = spots[0], max(item.size[1], 1.0), 1
        outside: np.ndarray | None = None
        while True:
            free = _free(spots, room, boxes[:k], disc_px)
            lo, hi = spots - half, spots + half
            inside = free & (lo[:, 0] >= area[0]) & (lo[:, 1] >= area[1]) & (hi[:, 0] <= area[2]) & (hi[:, 1] <= area[3])
            if inside.any():
                centre = spots[int(np.argmax(inside))]
                break
            if outside is None and free.any():
                outside = spots[int(np.argmax(free))]
            if outside is not None and step * ring > reach:
                centre = outside
                break
            spots = _rings(first, step, ring)
            ring += RINGS_PER_BATCH
        boxes[k, :2], boxes[k, 2:] = centre - room, centre + room
        out[item.key] = Placed((float(centre[0] / scale), float(centre[1] / scale)),
                               (float(half[0] / scale), float(half[1] / scale)))
    return out


def leaders(labels: MapLabels, placed: dict[str, Placed], px_per_m: float) -> list[tuple[str, Point, Point]]:
    """``(group, start, end)`` of a line (map metres) from what each far label labels (the rim
    of its disc, the nearest point of its edge) to the nearest point of its box, for the labels
    placed more than :data:`LEADER_AFTER` of their heights away.

    >>> a = Wanted("a", (40.0, 14.0), "node", ((0.0, 0.0),), 0.1)
    >>> crowd = MapLabels({"a": "a"}, [a], np.array([[0.4, 0.0, 0.3]]), {"a": "nodes"})
    >>> leaders(crowd, {"a": Placed((0.0, 1.0), (0.2, 0.05))}, 100.0)
    [('nodes', (0.0, 0.1), (0.0, 0.95))]
    """
    out = []
    for item in labels.wanted:
        (x0, y0, x1, y1), height = placed[item.key].box, item.size[1] / px_per_m
        centre = np.array(placed[item.key].centre)
        if item.kind == "edge":
            a, b = (np.array(p, dtype=float) for p in item.points)
            d = b - a
            t = float(np.clip(np.dot(centre - a, d) / (np.dot(d, d) or 1.0), 0.0, 1.0))
            start, rim = a + t * d, 0.0
        else:
            start, rim = np.array(item.points[0], dtype=float), item.clear
        end = np.array([min(max(start[0], x0), x1), min(max(start[1], y0), y1)])
        length = float(np.hypot(*(end - start)))
        if length - rim > LEADER_AFTER * height:
            start = start + (end - start) / length * rim
            out.append((labels.groups[item.key], (float(start[0]), float(start[1])), (float(end[0]), float(end[1]))))
    return out


@lru_cache(maxsize=8)
def font(size: int) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    """The labels' font (Pillow's own, Aileron) at ``size`` pixels: the picture draws with it and
    the browser's labels are measured with it."""
    return ImageFont.load_default(size=size)


def box_size(widths: Sequence[float], line_height: float, pad: float) -> tuple[float, float]:
    """A text box's (width, height) in pixels from its lines' widths, with ``pad`` round it.

    >>> box_size([20.0, 30.0], 15.0, 2.0)
    (34.0, 34.0)
    """
    return (max(widths, default=0.0) + 2 * pad, line_height * len(widths) + 2 * pad)


def breach_text(describe: str) -> str:
    """A clearance breach's reason as a label: the panel's line, broken after its "where"
    part so that it stays short.

    >>> breach_text("edge q1–q3 passes 0.23 m from an obstacle at (0.69, 2.04); the robot needs 0.25 m")
    'edge q1–q3 passes 0.23 m from an obstacle at (0.69, 2.04)\\nthe robot needs 0.25 m'
    """
    return "\n".join(part.strip() for part in describe.split(";"))


def edge_label(spec: SpecGraph, index: int) -> str:
    """An LTLvis edge's operators as symbols (the browser and the picture show the same text), ε
    left out; BO1 in brackets where it matters (the source node's second and later edges)."""
    edge = spec.edges[index]
    words = [SYMBOL[op] for op in (edge.bo2, edge.to2, edge.to1) if op is not None]
    earlier = [e for e in spec.edges[:index] if e.u == edge.u]
    prefix = f"[{SYMBOL[edge.bo1]}] " if earlier else ""
    return prefix + " ".join(words)


@dataclass(frozen=True)
class MapLabels:
    """What the map labels: each label's text and placement request, and the discs to keep clear."""

    texts: dict[str, str]
    wanted: list[Wanted]
    discs: np.ndarray
    """(M, 3): x, y, radius of each disc to keep clear (:class:`Disc` rows), map metres."""
    groups: dict[str, str]
    """Each label's group: ``nodes`` (roadmap ids), ``spec`` (LTLvis nodes), ``ops`` (LTLvis
    edges' operators), ``breaches`` (clearance breach reasons), ``robots`` (a team's names)."""
    within: tuple[float, float, float, float] | None = None
    """The drawing's extent (map metres), where labels go when they can."""

    def place(self, px_per_m: float) -> dict[str, Placed]:
        """Where each label goes at ``px_per_m`` screen pixels per map metre (:func:`place`)."""
        return place(self.wanted, self.discs, px_per_m, self.within)


def map_labels(
    roadmap: Roadmap, spec: SpecGraph | None, breaches: Sequence[Any], measure: Measure, *, node_r: float,
    spec_r: float, ids: Sequence[str] | None = None, start_mark: str = "", selected_edge: tuple[str, str] | None = None,
    within: tuple[float, float, float, float] | None = None, robots: Mapping[str, Point] | None = None,
) -> MapLabels:
    """The labels of a drawing: the roadmap nodes ``ids`` (by default all up to
    :data:`LABELS_UP_TO`, else the start; the start's id followed by ``start_mark``), the
    LTLvis graph's nodes and edges (``selected_edge`` marked ▶), and each
    :class:`~planner.maps.clearance.Breach`'s reason on its red item, with the discs they keep
    clear: roadmap nodes of radius ``node_r``, LTLvis nodes of ``spec_r`` (metres), and each
    breach's obstacle point and the point of a breaching edge nearest to it. Priorities: breach
    reasons, LTLvis nodes and ``robots`` (a team's names at their starts, the picture's), LTLvis
    edges, roadmap ids. Labels stay ``within`` the drawing's extent where they can.

    Keys are ``node:<id>``, ``spec:<id>``, ``op:<u>-<v>``, ``breach:<where>`` and ``robot:<name>``.
    """
    texts: dict[str, str] = {}
    wanted: list[Wanted] = []
    groups: dict[str, str] = {}
    where = {n.id: (n.x, n.y) for n in roadmap.nodes}
    discs = [np.array([(n.x, n.y, node_r) for n in roadmap.nodes], dtype=float).reshape(-1, 3)]
    extra: list[Disc] = []

    def want(key: str, group: str, text: str, kind: Any, points: tuple[Point, ...], clear: float, priority: int) -> None:
        texts[key], groups[key] = text, group
        wanted.append(Wanted(key, measure(text), kind, points, clear, priority))

    for breach in breaches:
        text = breach_text(breach.describe())
        if breach.kind == "node":
            want(f"breach:{breach.where}", "breaches", text, "node", (breach.at,), node_r, 0)
        else:
            (ux, uy), (vx, vy) = where[breach.ids[0]], where[breach.ids[1]]
            dx, dy = (vx - ux) / 4, (vy - uy) / 4
            ax, ay = breach.at
            want(f"breach:{breach.where}", "breaches", text, "edge", ((ax - dx, ay - dy), (ax + dx, ay + dy)), node_r, 0)
            extra.append(Disc(ax, ay, node_r))  # where the edge comes closest stays in sight
        extra.append(Disc(*breach.obstacle, 0.6 * node_r))
    if spec is not None:
        spots = {n.id: (n.x, n.y) for n in spec.nodes}
        for n in spec.nodes:
            want(f"spec:{n.id}", "spec", n.label if n.color == "green" else f"!{n.label}", "node", (spots[n.id],),
                 1.3 * spec_r, 1)
            extra.append(Disc(n.x, n.y, 1.3 * spec_r))
        for i, e in enumerate(spec.edges):
            text = ("▶ " if selected_edge == (e.u, e.v) else "") + (edge_label(spec, i) or "·")
            if e.u == e.v:
                want(f"op:{e.u}-{e.v}", "ops", text, "loop", (spots[e.u],), 2 * spec_r, 2)
            else:
                want(f"op:{e.u}-{e.v}", "ops", text, "edge", (spots[e.u], spots[e.v]), 0.3 * spec_r, 2)
    for name, at in (robots or {}).items():  # the picture marks a start with a square round the node
        want(f"robot:{name}", "robots", name, "node", (at,), 2.6 * node_r, 1)
        extra.append(Disc(*at, 2.6 * node_r))
    if ids is None:
        ids = list(where) if len(where) <= LABELS_UP_TO else [q for q in (roadmap.start,) if q in where]
    for q in ids:
        text = q + (start_mark if q == roadmap.start else "")
        want(f"node:{q}", "nodes", text, "node", (where[q],), node_r, 3)
    discs.append(np.array(extra, dtype=float).reshape(-1, 3))
    return MapLabels(texts, wanted, np.concatenate(discs), groups, within)
