"""What each layer of the 3D view shows, as plain data: functions from the session's state to shapes.

A layer function takes the parts of the session it draws (its :class:`~eltlvis_web.session.State`,
the clearance breaches, the live run, sizes in map metres) and returns a :data:`Layer`: for each
scene node, by name, the shape it shows: :class:`Dots` (a point cloud), :class:`Discs` (a
batched disc or ring mesh), :class:`Band` (segments as one flat mesh), :class:`Lines` (line
segments), :class:`Arrows` or :class:`Texts` (one label each). An empty shape hides its node.
:meth:`eltlvis_web.scene.SceneView.show` draws a layer with viser; the binding only chooses
which layers to draw again when the session changes (as :mod:`eltlvis_web.picture` draws the
same pieces into a PNG).

>>> from planner.roadmap import Roadmap
>>> from eltlvis_web.session import State
>>> rm = Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 1, "y": 0}],
...                              "edges": [{"u": "a", "v": "b"}]})
>>> layer = roadmap_layer(State(roadmap=rm, selected="a"), (), disc=0.1, radius=0.1)
>>> layer["/roadmap/nodes"].colours.tolist() == [list(SELECTED), list(NEIGHBOUR)]
True
>>> len(layer["/roadmap/edges"].segs), len(layer["/roadmap/breaches"].segs)
(1, 0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable, Sequence, Union

import numpy as np

from planner.maps.clearance import Breach
from planner.planning.plan import Plan
from planner.roadmap import Roadmap

from eltlvis_web.labels import LABELS_UP_TO, leaders
from eltlvis_web.palette import (BMP, BOX, DOOR, EDGE, GREEN, LIVE, NEIGHBOUR, NODE, PREFIX, RED, ROBOT, SAMPLE,
                                 SELECTED, STROKE, SUFFIX, TEAM, TRAIL)
from eltlvis_web.scene import LABEL_ROOTS, LEVEL, SPEC_EDGE, START, lane, plan_walks, polyline, scene_labels, segments
from eltlvis_web.session.gestures import Drag
from eltlvis_web.session.state import Point, State

RGB = tuple[int, int, int]
PLAN_LANE = 0.5
"""The plan is drawn this many node radii to the left of each move (the picture's lanes)."""
TRAIL_POINTS = 400
"""A trail shows at most about this many of its trajectory's points."""


@dataclass(frozen=True, eq=False)
class Dots:
    """Round dots of radius ``size`` at ``xy`` (N, 2), one colour or one per dot (N, 3), at height ``z``."""

    xy: np.ndarray
    colours: Any
    size: float
    z: float

    @property
    def empty(self) -> bool:
        return len(self.xy) == 0

    def draw(self, view: Any, name: str) -> None:
        """Draw it as the scene node ``name`` of ``view`` (:class:`eltlvis_web.scene.SceneView`)."""
        view.dots(name, self.xy, self.colours, self.size, self.z)


@dataclass(frozen=True, eq=False)
class Discs:
    """Discs (or rings) at ``xy`` (N, 2) with colours (N, 3) and one radius or one each (N,)."""

    xy: np.ndarray
    colours: np.ndarray
    radius: Any
    z: float
    shape: str = "disc"

    @property
    def empty(self) -> bool:
        return len(self.xy) == 0

    def draw(self, view: Any, name: str) -> None:
        """Draw it as the scene node ``name`` of ``view`` (:class:`eltlvis_web.scene.SceneView`)."""
        view.discs(name, self.xy, self.colours, self.radius, self.z, shape=self.shape)


@dataclass(frozen=True, eq=False)
class Band:
    """Segments (N, 2, 3) drawn as a flat band ``width`` wide (:func:`eltlvis_web.scene.band`)."""

    segs: np.ndarray
    colour: RGB
    width: float
    round_ends: bool = False

    @property
    def empty(self) -> bool:
        return len(self.segs) == 0

    def draw(self, view: Any, name: str) -> None:
        """Draw it as the scene node ``name`` of ``view`` (:class:`eltlvis_web.scene.SceneView`)."""
        view.band(name, self.segs, self.colour, self.width, self.round_ends)


@dataclass(frozen=True, eq=False)
class Lines:
    """Segments (N, 2, 3) drawn as thin lines."""

    segs: np.ndarray
    colour: RGB
    thickness: float

    @property
    def empty(self) -> bool:
        return len(self.segs) == 0

    def draw(self, view: Any, name: str) -> None:
        """Draw it as the scene node ``name`` of ``view`` (:class:`eltlvis_web.scene.SceneView`)."""
        view.segments(name, self.segs, self.colour, self.thickness)


@dataclass(frozen=True, eq=False)
class Arrows:
    """Arrows (N, 2, 3) from each segment's start to its end."""

    segs: np.ndarray
    colour: RGB
    size: float

    @property
    def empty(self) -> bool:
        return len(self.segs) == 0

    def draw(self, view: Any, name: str) -> None:
        """Draw it as the scene node ``name`` of ``view`` (:class:`eltlvis_web.scene.SceneView`)."""
        view.arrows(name, self.segs, self.colour, self.size)


@dataclass(frozen=True, eq=False)
class Texts:
    """One label per item ``{key: (text, (x, y))}`` of a label group (:data:`eltlvis_web.scene.LABEL_ROOTS`)."""

    group: str
    items: dict[str, tuple[str, Point]]
    z: float

    @property
    def empty(self) -> bool:
        return len(self.items) == 0

    def draw(self, view: Any, name: str) -> None:
        """Draw it as the scene node ``name`` of ``view`` (:class:`eltlvis_web.scene.SceneView`)."""
        view.texts(self.group, self.items, self.z)


Shape = Union[Dots, Discs, Band, Lines, Arrows, Texts]
Layer = dict[str, Shape]
"""Scene node name → what it shows."""


def _points(xy: Iterable[Sequence[float]]) -> np.ndarray:
    return np.array(list(xy), dtype=np.float32).reshape(-1, 2)


def _segs(segs: Sequence[Any]) -> np.ndarray:
    return np.array(segs, dtype=np.float32).reshape(-1, 2, 3)


def _colours(colours: Sequence[RGB]) -> np.ndarray:
    return np.array(colours, dtype=np.uint8).reshape(-1, 3)


def _joined(parts: Sequence[np.ndarray]) -> np.ndarray:
    return np.concatenate(parts) if parts else np.zeros((0, 2, 3), dtype=np.float32)


def _moved(roadmap: Roadmap, moving: tuple[str, float, float] | None) -> Roadmap:
    """The roadmap with the node being dragged where the pointer is."""
    if moving is None or moving[0] not in roadmap.ids:
        return roadmap
    return roadmap.model_copy(update={"nodes": [n.model_copy(update={"x": moving[1], "y": moving[2]})
                                                if n.id == moving[0] else n for n in roadmap.nodes]})


def _neighbours(roadmap: Roadmap, node: str) -> set[str]:
    return {e.v if e.u == node else e.u for e in roadmap.edges if node in (e.u, e.v)}


def roadmap_layer(st: State, breaches: Sequence[Breach], *, disc: float, radius: float,
                  moving: tuple[str, float, float] | None = None) -> Layer:
    """Nodes (``disc`` in radius; selected green, its neighbours red, red where they break the
    clearance), edges (red where they break it, with a red line to the obstacle); ``moving`` =
    (node, x, y) previews a drag. ``radius`` is the session's node radius (widths follow it)."""
    rm = _moved(st.roadmap, moving)
    index = {q: i for i, q in enumerate(rm.ids)}
    xy = _points((n.x, n.y) for n in rm.nodes)
    colours = np.tile(np.array(NODE, dtype=np.uint8), (len(index), 1))
    if st.mode == "roadmap" and st.selected in index:
        for q in _neighbours(rm, st.selected):
            colours[index[q]] = NEIGHBOUR
        colours[index[st.selected]] = SELECTED
    for breach in breaches:
        if breach.kind == "node" and breach.ids[0] in index:
            colours[index[breach.ids[0]]] = RED
    width = min(disc * 0.5, radius * 0.3)
    bad = [(index[b.ids[0]], index[b.ids[1]]) for b in breaches if b.kind == "edge" and set(b.ids) <= index.keys()]
    over = LEVEL["nodes"] + 0.0005
    return {
        "/roadmap/nodes": Dots(xy, colours, disc, LEVEL["nodes"]),
        "/roadmap/edges": Band(segments(xy, [(index[e.u], index[e.v]) for e in rm.edges], LEVEL["edges"]), EDGE, width),
        "/roadmap/breaches": Band(segments(xy, bad, LEVEL["plan"] + 0.0005), RED, width),  # over paths
        "/roadmap/breach_leaders": Band(_segs([[[*b.at, over], [*b.obstacle, over]] for b in breaches]), RED, width * 0.6),
        "/roadmap/obstacles": Dots(_points(b.obstacle for b in breaches), RED, disc * 0.6, over),
    }


def label_layer(st: State, breaches: Sequence[Breach], *, disc: float, radius: float, mpp: float,
                within: tuple[float, float, float, float], moving: tuple[str, float, float] | None = None) -> tuple[Layer, dict[tuple[str, str], Point]]:
    """Every label on the map, placed so that none overlaps another or covers a node disc at
    ``mpp`` metres per screen pixel, kept ``within`` the view (:func:`eltlvis_web.labels.place`,
    as the exported picture places its own): roadmap ids (all up to :data:`~eltlvis_web.labels.LABELS_UP_TO` nodes,
    beyond only the start, the selected node and its neighbours), the LTLvis graph in LTL mode,
    and beside each red item the reason it breaks the clearance; a label placed far from its item
    gets a one-pixel line to it (grey, red for a breach). Also returns where each LTLvis edge's
    operators went (a click there selects the edge). ``moving`` previews a drag."""
    rm = _moved(st.roadmap, moving)
    focus: set[str] = {rm.start} if rm.start is not None else set()
    if st.mode == "roadmap" and st.selected in rm.ids:
        focus |= _neighbours(rm, st.selected) | {st.selected}
    ids = rm.ids if len(rm.ids) <= LABELS_UP_TO else [q for q in rm.ids if q in focus]
    spec = st.spec if st.mode == "ltl" else None
    selected = st.spec_selected[1] if st.spec_selected is not None and st.spec_selected[0] == "edge" else None
    shown = [b for b in breaches if set(b.ids) <= set(rm.ids)] if moving is None else []
    labels = scene_labels(rm, spec, shown, node_r=disc, spec_r=2 * radius, ids=ids, selected_edge=selected,
                          within=within)
    placed = labels.place(1 / mpp)
    groups: dict[str, dict[str, tuple[str, Point]]] = {group: {} for group in LABEL_ROOTS}
    for key, text in labels.texts.items():
        groups[labels.groups[key]][key.split(":", 1)[1].replace(" ", "_")] = (text, placed[key].centre)
    layer: Layer = {
        root: Texts(group, groups[group], LEVEL["spec"] + 0.001 if group in ("spec", "ops") else LEVEL["nodes"])
        for group, root in LABEL_ROOTS.items()
    }
    lines = leaders(labels, placed, 1 / mpp)
    z = LEVEL["nodes"] + 0.0005
    for name, colour, red in (("/roadmap/label_leaders", EDGE, False), ("/roadmap/breach_label_leaders", RED, True)):
        layer[name] = Band(_segs([[[*a, z], [*b, z]] for group, a, b in lines if (group == "breaches") == red]), colour, mpp)
    ops = {(e.u, e.v): placed[f"op:{e.u}-{e.v}"].centre for e in (spec.edges if spec is not None else ())}
    return layer, ops


def walk_points(roadmap: Roadmap, path: Sequence[str]) -> list[Point]:
    """Where a walk of roadmap nodes goes, repeated points (waits) and unknown nodes left out.

    >>> rm = Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 1, "y": 0}]})
    >>> walk_points(rm, ["a", "a", "b", "gone"])
    [(0.0, 0.0), (1.0, 0.0)]
    """
    where = {n.id: (n.x, n.y) for n in roadmap.nodes}
    out: list[Point] = []
    for q in path:
        if q in where and (not out or out[-1] != where[q]):
            out.append(where[q])
    return out


def team_colour(index: int) -> RGB:
    """The colour of the team's ``index``-th robot (the picture's, :data:`eltlvis_web.palette.TEAM`)."""
    return TEAM[index % len(TEAM)]


def sketch_layer(st: State, *, radius: float) -> Layer:
    """Each stroke (purple, or its team robot's colour, under ``/sketch/robot/<name>``), its
    samples p^0 (blue dots) and its best matching path (gold band)."""
    strokes, bmps, samples = [], [], []
    owned: dict[str, list[np.ndarray]] = {name: [] for name, _ in st.robots}
    for sk in st.sketches:
        (owned[sk.robot] if sk.robot in owned else strokes).append(polyline(sk.points, LEVEL["stroke"]))
        if sk.match is not None:
            walk = walk_points(st.roadmap, sk.match.nodes)
            if len(walk) >= 2:
                bmps.append(polyline(walk, LEVEL["bmp"]))
            samples.extend(sk.match.samples)
    layer: Layer = {"/sketch/strokes": Band(_joined(strokes), STROKE, radius * 0.25, True)}
    for i, (name, mine) in enumerate(owned.items()):
        layer[f"/sketch/robot/{name}"] = Band(_joined(mine), team_colour(i), radius * 0.35, True)
    layer["/bmp/paths"] = Band(_joined(bmps), BMP, radius * 1.6, True)
    layer["/sketch/samples"] = Dots(_points(samples), SAMPLE, radius * 0.45, LEVEL["samples"])
    return layer


def stroke_layer(stroke: Sequence[Point], match: Any, roadmap: Roadmap, *, radius: float) -> Layer:
    """The stroke being drawn and its live best matching path (``match``, or ``None``)."""
    walk = walk_points(roadmap, match.nodes) if match is not None else []
    return {
        "/sketch/live": Band(polyline(stroke, LEVEL["stroke"] + 0.001) if len(stroke) >= 2 else _segs([]),
                             STROKE, radius * 0.3, True),
        "/bmp/live": Band(polyline(walk, LEVEL["bmp"] + 0.001) if len(walk) >= 2 else _segs([]), LIVE, radius * 1.6, True),
    }


def spec_layer(st: State, *, radius: float) -> Layer:
    """The LTLvis graph in LTL mode: green/red discs (the start ringed black, the selected one
    green), arrows, and a loop over a node for a self-loop edge."""
    spec, r = st.spec, radius
    visible = spec is not None and st.mode == "ltl"
    nodes = spec.nodes if visible else ()
    rings: list[tuple[Point, RGB, float]] = []
    if visible and spec.start is not None:
        n = spec.node(spec.start)
        rings.append(((n.x, n.y), START, 2.6 * r))
    if visible and st.spec_selected is not None and st.spec_selected[0] == "node":
        n = spec.node(st.spec_selected[1])
        rings.append(((n.x, n.y), SELECTED, 3.2 * r))
    arrows, loops = [], []
    z = LEVEL["spec_edges"]
    for e in spec.edges if visible else ():
        a, b = spec.node(e.u), spec.node(e.v)
        if e.u == e.v:
            angles = np.linspace(-0.3 * np.pi, 1.3 * np.pi, 13)
            cx, cy = a.x, a.y + 2.6 * r
            loops.append(polyline(np.stack([cx + 1.2 * r * np.cos(angles), cy + 1.2 * r * np.sin(angles)], axis=1), z))
        else:
            d = np.array([b.x - a.x, b.y - a.y])
            unit = d / (float(np.hypot(*d)) or 1.0)
            normal = np.array([-unit[1], unit[0]]) * 0.5 * r
            p0 = np.array([a.x, a.y]) + unit * 2 * r + normal
            p1 = np.array([b.x, b.y]) - unit * 2.2 * r + normal
            arrows.append([[*p0, z], [*p1, z]])
    return {
        "/spec/nodes": Dots(_points((n.x, n.y) for n in nodes), _colours([GREEN if n.color == "green" else RED for n in nodes]),
                            2 * r, LEVEL["spec"]),
        "/spec/rings": Discs(_points(p for p, _, _ in rings), _colours([c for _, c, _ in rings]),
                             np.array([d for _, _, d in rings], dtype=np.float32), LEVEL["spec"] - 0.0005, "ring"),
        "/spec/arrows": Arrows(_segs(arrows), SPEC_EDGE, r * 0.5),
        "/spec/loops": Band(_joined(loops), SPEC_EDGE, r * 0.2),
    }


def drag_layer(drags: Iterable[Drag], *, radius: float) -> Layer:
    """The rubber band of an LTLvis edge being dragged out of a node, to the pointer."""
    z = LEVEL["spec_edges"]
    bands = [[[*d.start, z], [*d.at, z]] for d in drags if d.kind == "spec" and d.at is not None]
    return {"/spec/rubber": Band(_segs(bands), SPEC_EDGE, radius * 0.3)}


def plan_layer(roadmap: Roadmap, plan: Plan | None, *, radius: float, way: Sequence[Point] = ()) -> Layer:
    """The plan: prefix (orange) then suffix loop (magenta), each move shifted into its lane with
    an arrow showing its direction; a suffix that stays at one node (the robot waits there
    forever) is a magenta ring round it. ``way``: a live robot pushed off the roadmap drives this
    way back through free space first, drawn as the start of the prefix."""
    r, z = radius, LEVEL["plan"]
    prefix, suffix = plan_walks(roadmap, plan.prefix, plan.suffix) if plan is not None else ([], [])
    if way:
        prefix = list(way) + prefix[1:]
    wait = _points(suffix if len(suffix) == 1 else [])
    layer: Layer = {"/plan/wait": Discs(wait, _colours([SUFFIX] * len(wait)), 3.6 * r, z, "ring")}  # outside the LTLvis rings
    for walk, name, colour in ((prefix, "/plan/prefix", PREFIX), (suffix, "/plan/suffix", SUFFIX)):
        moves = lane(polyline(walk, z), PLAN_LANE * r) if plan is not None and len(walk) >= 2 else _segs([])
        heads = []
        for p, q in moves[:, :, :2]:
            mid = (p + q) / 2
            d = (q - p) / (np.hypot(*(q - p)) or 1.0) * 1.2 * r
            heads.append([[mid[0] - d[0], mid[1] - d[1], z + 0.001], [mid[0] + d[0], mid[1] + d[1], z + 0.001]])
        layer[name] = Band(moves, colour, r * 0.45, True)
        layer[name + "_arrows"] = Arrows(_segs(heads), colour, r * 0.45)
    return layer


def live_layer(live: Any, *, radius: float) -> Layer:
    """The live run's closed doors (a red bar across the edge) and boxes (brown discs); nothing
    without a live run (:class:`robot_sim.LiveRun`)."""
    r = radius
    z = LEVEL["robot"] + 0.003  # a door is drawn over the plan, the trail and the robot
    doors, boxes = [], []
    if live is not None:
        for u, v in sorted(live.closed):
            a, b = live.nodes[u], live.nodes[v]
            mx, my = (a.x + b.x) / 2, (a.y + b.y) / 2
            length = math.hypot(b.x - a.x, b.y - a.y) or 1.0
            nx, ny = -(b.y - a.y) / length * 2 * r, (b.x - a.x) / length * 2 * r
            doors.append([[mx - nx, my - ny, z], [mx + nx, my + ny, z]])
        boxes = [(box.x, box.y, box.radius) for box in live.boxes]
    return {
        "/live/doors": Band(_segs(doors), DOOR, 0.8 * r),
        "/live/boxes": Discs(_points(b[:2] for b in boxes), _colours([BOX] * len(boxes)),
                             np.array([b[2] for b in boxes], dtype=np.float32), LEVEL["robot"] - 0.002),
    }


def team_layer(st: State, *, radius: float) -> Layer:
    """A ring on each team robot's start and each robot's plan (its detour once a run took one),
    in its colour, under ``/team/plan/<name>``; each robot shifted a little apart."""
    r = radius
    where = {n.id: (n.x, n.y) for n in st.roadmap.nodes}
    starts = [(i, where[node]) for i, (_, node) in enumerate(st.robots) if node in where]
    layer: Layer = {"/team/starts": Discs(_points(xy for _, xy in starts), _colours([team_colour(i) for i, _ in starts]),
                                          2.2 * r, LEVEL["nodes"] - 0.0005, "ring")}
    plans = dict(st.team_plan.plans) if st.team_plan is not None else {}
    if st.team_run is not None:
        plans.update(st.team_run.detours)
    for i, (name, _) in enumerate(st.robots):
        plan, segs = plans.get(name), []
        if plan is not None:
            shift = (i % 3 - 1) * 0.35 * r
            segs = [polyline([(x + shift, y + shift) for x, y in walk], LEVEL["plan"])
                    for walk in plan_walks(st.roadmap, plan.prefix, plan.suffix) if len(walk) >= 2]
        layer[f"/team/plan/{name}"] = Lines(_joined(segs), team_colour(i), 0.5 * r)
    return layer


def robot_layer(pose: tuple[float, float, float] | None, radius: float) -> Layer:
    """The robot: a disc and a white heading tick at ``pose`` = (x, y, θ), or nothing.

    >>> robot_layer((0.0, 0.0, 0.0), 0.2)["/robot/heading"].segs[0, :, :2].tolist()
    [[0.0, 0.0], [0.20000000298023224, 0.0]]
    """
    if pose is None:
        return {"/robot/body": Discs(_points([]), _colours([]), radius, LEVEL["robot"]),
                "/robot/heading": Band(_segs([]), (255, 255, 255), radius * 0.25)}
    x, y, theta = pose
    tip = (x + radius * math.cos(theta), y + radius * math.sin(theta))
    return {"/robot/body": Discs(_points([(x, y)]), _colours([ROBOT]), radius, LEVEL["robot"]),
            "/robot/heading": Band(polyline([(x, y), tip], LEVEL["robot"] + 0.001), (255, 255, 255), radius * 0.25)}


def pose_at(trajectory: np.ndarray, t: float) -> int:
    """The row of a trajectory (rows t, x, y, θ, …) that holds at time ``t``.

    >>> pose_at(np.array([[0.0, 0, 0, 0], [1.0, 1, 0, 0]]), 0.5)
    0
    """
    k = int(np.searchsorted(trajectory[:, 0], t, side="right")) - 1
    return max(0, min(k, len(trajectory) - 1))


def trail(trajectory: np.ndarray, k: int) -> np.ndarray:
    """The trail's points up to row ``k``, at most about :data:`TRAIL_POINTS` of them."""
    return trajectory[: k + 1 : max(1, k // TRAIL_POINTS), 1:3]


def run_layer(trajectory: np.ndarray | None, t: float, *, robot: float, radius: float) -> Layer:
    """The robot of a recorded run at time ``t`` (drawn ``robot`` in radius) and its trail so far
    (teal); nothing without a run."""
    if trajectory is None:
        return {**robot_layer(None, robot), "/trail/line": Band(_segs([]), TRAIL, radius * 0.3)}
    k = pose_at(trajectory, t)
    points = trail(trajectory, k)
    line = polyline(points, LEVEL["robot"] - 0.005) if len(points) >= 2 else _segs([])
    pose = (float(trajectory[k, 1]), float(trajectory[k, 2]), float(trajectory[k, 3]))
    return {**robot_layer(pose, robot), "/trail/line": Band(line, TRAIL, radius * 0.3)}


def live_robot_layer(live: Any, *, radius: float) -> Layer:
    """The live robot where it is now and its trail (:class:`robot_sim.LiveRun`)."""
    line = polyline(live.trail(), LEVEL["robot"] - 0.005)
    return {**robot_layer(tuple(live.pose), live.turtlebot.radius), "/trail/line": Band(line, TRAIL, radius * 0.3)}


def team_run_layer(st: State, t: float, *, robot: float) -> Layer:
    """Each team robot's disc (drawn ``robot`` in radius) at time ``t`` of the team's run, and its
    trail so far (under ``/team/trail/<name>``); no discs without a run."""
    run = st.team_run
    names = [name for name, _ in st.robots]
    if run is None:
        return {"/team/robots": Discs(_points([]), _colours([]), robot, LEVEL["robot"]),
                **{f"/team/trail/{name}": Lines(_segs([]), team_colour(i), 0.0) for i, name in enumerate(names)}}
    layer: Layer = {}
    poses, colours = [], []
    for i, name in enumerate(names):
        if name not in run.runs:
            continue
        traj = run.runs[name].trajectory
        k = pose_at(traj, t)
        poses.append(traj[k, 1:3])
        colours.append(team_colour(i))
        points = trail(traj, k)
        if len(points) >= 2:
            layer[f"/team/trail/{name}"] = Lines(polyline(points, LEVEL["robot"] - 0.005), team_colour(i),
                                                 run.robot.radius * 0.15)
    layer["/team/robots"] = Discs(_points(poses), _colours(colours), robot, LEVEL["robot"])
    return layer
