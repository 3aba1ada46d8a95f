"""The 3D view drawn with viser ("Scene"): the map image, and the shapes of each layer
:mod:`eltlvis_web.layers` computes from the session's state (:meth:`SceneView.show`).

The map lies on the ground plane z = 0 in map metres (x right, y up, north up) and everything
else is drawn just above it: roadmap edges, sketch strokes with their samples p^0 and best
matching paths, the LTLvis graph, the plan and the robot. Each part is one or a few scene nodes
that are updated in place, never one node per item where viser can batch (docs/design/viser-notes.md),
labels one node each, placed apart at the current zoom (:func:`scene_labels`, the placement the
exported picture uses too) and diffed so an edit touches only the labels that changed.

What can be large is drawn without instancing: under software WebGL (SwiftShader) every
instance of a batched mesh or of a line segment costs about 0.05 ms per frame, so 1,024 roadmap
nodes as instanced discs and their 1,984 edges as line segments took 90 + 85 ms of each frame
(measured in docs/interface.md). Roadmap nodes are therefore one point cloud (round points,
one colour each; clicks and drags on them are hit-tested by the session in metres) and roadmap
edges one flat mesh of quads (:func:`band`), a few milliseconds each. The small overlays
(LTLvis graph, robot, the plan's wait ring) stay batched discs with a little spare capacity, so
the graph's drag callbacks survive edits; an empty one is hidden, because even unused
instances are drawn.

The pure helpers (:func:`disc`, :func:`band`, :func:`segments`, :func:`polyline`,
:func:`plan_walks`) build arrays and are tested without a server.

>>> v, f = disc(8)
>>> v.shape, f.shape
((9, 3), (8, 3))
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import viser

from planner.ltlvis import SpecGraph
from planner.roadmap import Roadmap

from eltlvis_web.labels import MapLabels, box_size, font, map_labels
from eltlvis_web.palette import (  # noqa: F401 (the scene's colours, by name)
    BMP, BOX, DOOR, EDGE, GREEN, INK, LIVE, NEIGHBOUR, NODE, PREFIX, RED, ROBOT, SAMPLE, SELECTED, STROKE, SUFFIX,
    TRAIL,
)

START = INK
SPEC_EDGE = INK
LABEL_SCALE = 1.1
"""Labels are 12 CSS px times this (viser's screen-space labels): 13 px at any zoom."""
LAYER_ROOTS = {"map": "/map", "roadmap": "/roadmap", "sketches": "/sketch", "bmp": "/bmp", "spec": "/spec",
               "plan": "/plan", "trail": "/trail"}
"""The scene frame of each layer the View tab toggles; the robot is always shown."""
LABEL_ROOTS = {"nodes": "/roadmap/labels", "breaches": "/roadmap/breach_labels", "spec": "/spec/labels",
               "ops": "/spec/ops"}
LABEL_PX = 12 * LABEL_SCALE
"""A label's font size in screen pixels."""
LABEL_WIDER = 1.1
"""The browser draws labels in the system's sans-serif; its letters are measured in the
picture's font (Aileron, as wide as Arial and Liberation Sans) and taken this much wider."""

LEVEL = {
    "edges": 0.002, "bmp": 0.003, "stroke": 0.004, "plan": 0.005, "samples": 0.006,
    "nodes": 0.007, "spec_edges": 0.009, "spec": 0.010, "robot": 0.02,
}
"""Height of each layer above the map (metres): later layers are drawn over earlier ones."""

MIN_CAPACITY = 8
"""Instances a batched disc mesh starts with. Every instance is drawn each frame, even at scale 0
(about 0.04 ms each under software WebGL), so spare capacity is kept small and an empty mesh is
hidden."""


def disc(sides: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """A unit disc in the z = 0 plane as a triangle fan: (vertices (sides+1, 3), faces (sides, 3))."""
    angles = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    vertices = np.zeros((sides + 1, 3), dtype=np.float32)
    vertices[1:, 0], vertices[1:, 1] = np.cos(angles), np.sin(angles)
    faces = np.array([(0, 1 + i, 1 + (i + 1) % sides) for i in range(sides)], dtype=np.uint32)
    return vertices, faces


def ring(inner: float = 0.7, sides: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """A unit annulus (outer radius 1, inner ``inner``) in the z = 0 plane."""
    angles = np.linspace(0.0, 2 * np.pi, sides, endpoint=False)
    outer = np.stack([np.cos(angles), np.sin(angles), np.zeros(sides)], axis=1)
    vertices = np.concatenate([outer, outer * [inner, inner, 0]]).astype(np.float32)
    faces = []
    for i in range(sides):
        j = (i + 1) % sides
        faces += [(i, j, sides + i), (j, sides + j, sides + i)]
    return vertices, np.array(faces, dtype=np.uint32)


def srgb(colors: np.ndarray | Sequence[int]) -> np.ndarray:
    """RGB 0-255 colours encoded to sRGB: what a point cloud is given so that it looks like a lit
    disc of the same colour (point clouds draw their colour as it is; lit meshes come out about
    the sRGB encoding of theirs).

    >>> srgb((40, 70, 160)).tolist()
    [110, 143, 208]
    """
    c = np.asarray(colors, dtype=np.float64) / 255.0
    encoded = np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)
    return np.round(255 * encoded).astype(np.uint8)


def band(segs: np.ndarray, width: float, round_ends: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Segments (N, 2, 3) as one flat mesh of quads ``width`` wide: (vertices (4N, 3), faces (2N, 3));
    ``round_ends`` adds an octagon at every end, so that a polyline's joints have no notches.

    >>> v, f = band(np.array([[[0, 0, 0], [2, 0, 0]]]), 0.2)
    >>> v.astype(float).round(2).tolist(), f.tolist()
    ([[0.0, 0.1, 0.0], [0.0, -0.1, 0.0], [2.0, -0.1, 0.0], [2.0, 0.1, 0.0]], [[0, 1, 2], [0, 2, 3]])
    >>> [a.shape for a in band(np.array([[[0, 0, 0], [2, 0, 0]]]), 0.2, round_ends=True)]
    [(22, 3), (18, 3)]
    """
    segs = np.asarray(segs, dtype=np.float32).reshape(-1, 2, 3)
    a, b = segs[:, 0], segs[:, 1]
    d = b[:, :2] - a[:, :2]
    length = np.hypot(d[:, 0], d[:, 1])
    length[length == 0] = 1.0
    side = np.zeros_like(a)
    side[:, 0], side[:, 1] = -d[:, 1] / length * width / 2, d[:, 0] / length * width / 2
    vertices = np.stack([a + side, a - side, b - side, b + side], axis=1).reshape(-1, 3)
    first = np.arange(len(segs), dtype=np.uint32)[:, None] * 4
    faces = np.concatenate([first + [0, 1, 2], first + [0, 2, 3]], axis=1).reshape(-1, 3)
    if round_ends:
        ends = segs.reshape(-1, 3)
        ring_v, ring_f = disc(8)
        fan = (ends[:, None, :] + ring_v[None] * [width / 2, width / 2, 0]).reshape(-1, 3)
        fan_faces = (ring_f[None] + (len(vertices) + 9 * np.arange(len(ends), dtype=np.uint32))[:, None, None]).reshape(-1, 3)
        vertices, faces = np.concatenate([vertices, fan]), np.concatenate([faces, fan_faces])
    return vertices.astype(np.float32), faces.astype(np.uint32)


def segments(points: np.ndarray, pairs: Sequence[tuple[int, int]], z: float) -> np.ndarray:
    """(len(pairs), 2, 3) segment end points at height ``z`` from (N, 2) points and index pairs.

    >>> segments(np.array([[0, 0], [1, 2]]), [(0, 1)], 0.5).tolist()
    [[[0.0, 0.0, 0.5], [1.0, 2.0, 0.5]]]
    """
    pts = np.asarray(points, dtype=np.float32).reshape(-1, 2)
    idx = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    out = np.zeros((len(idx), 2, 3), dtype=np.float32)
    out[:, :, :2] = pts[idx]
    out[:, :, 2] = z
    return out


def lane(segs: np.ndarray, shift: float) -> np.ndarray:
    """Each segment (N, 2, 3) moved ``shift`` to the left of its direction, as the exported
    picture draws the plan, so that a move and the path under it are both seen.

    >>> lane(np.array([[[0, 0, 0], [2, 0, 0]]]), 0.5).tolist()
    [[[0.0, 0.5, 0.0], [2.0, 0.5, 0.0]]]
    """
    segs = np.asarray(segs, dtype=np.float32).reshape(-1, 2, 3).copy()
    d = segs[:, 1, :2] - segs[:, 0, :2]
    length = np.hypot(d[:, 0], d[:, 1])
    length[length == 0] = 1.0
    normal = np.stack([-d[:, 1], d[:, 0]], axis=1) / length[:, None] * shift
    segs[:, :, :2] += normal[:, None, :]
    return segs


def polyline(points: Sequence[Sequence[float]], z: float) -> np.ndarray:
    """The (N-1, 2, 3) segments joining consecutive points (N ≥ 2), at height ``z``."""
    pts = np.asarray(points, dtype=np.float32).reshape(-1, 2)
    return segments(pts, [(i, i + 1) for i in range(len(pts) - 1)], z)


@lru_cache(maxsize=4096)
def measure(text: str) -> tuple[float, float]:
    """A label's box (width, height) on screen in pixels, as viser draws it: its lines at
    :data:`LABEL_PX` with a line height of 1.15 em and a fifth of a line of padding.

    >>> [round(v) for v in measure("q0")]
    [21, 18]
    """
    letters = font(round(LABEL_PX))
    line = 1.15 * LABEL_PX
    widths = [letters.getlength(part) * LABEL_WIDER for part in text.split("\n")]
    return box_size(widths, line, 0.1 * line)


def scene_labels(
    roadmap: Roadmap, spec: SpecGraph | None, breaches: Sequence[Any], *, node_r: float, spec_r: float,
    ids: Sequence[str] | None = None, selected_edge: tuple[str, str] | None = None,
    within: tuple[float, float, float, float] | None = None,
) -> MapLabels:
    """The browser's labels (:func:`eltlvis_web.labels.map_labels` measured as viser draws them):
    roadmap ids (the start marked ▸), the LTLvis graph and the breach reasons, on the map
    ``within`` where they fit."""
    return map_labels(roadmap, spec, breaches, measure, node_r=node_r, spec_r=spec_r, ids=ids, start_mark=" ▸",
                      selected_edge=selected_edge, within=within)


def plan_walks(roadmap: Roadmap, prefix: Sequence[str], suffix: Sequence[str]) -> tuple[list[tuple[float, float]], list[tuple[float, float]]]:
    """The plan's prefix and suffix as point lists, waits dropped; the prefix ends at suffix[0]
    and the suffix closes its loop (suffix[-1] back to suffix[0]).

    >>> rm = Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 1, "y": 0}],
    ...                              "edges": [{"u": "a", "v": "b"}]})
    >>> plan_walks(rm, ["a"], ["b", "a"])
    ([(0.0, 0.0), (1.0, 0.0)], [(1.0, 0.0), (0.0, 0.0), (1.0, 0.0)])
    """
    where = {n.id: (n.x, n.y) for n in roadmap.nodes}

    def walk(ids: Sequence[str]) -> list[tuple[float, float]]:
        out: list[tuple[float, float]] = []
        for node_id in ids:
            if not out or out[-1] != where[node_id]:
                out.append(where[node_id])
        return out

    return walk(list(prefix) + [suffix[0]]), walk(list(suffix) + [suffix[0]])


@dataclass
class ShownBand:
    """A flat mesh of quads drawn for line segments; ``count`` segments are shown."""

    handle: Any
    count: int = 0


@dataclass
class Instances:
    """A batched disc mesh with spare capacity; instance i is item i, the rest have scale 0."""

    handle: Any
    capacity: int
    count: int = 0


class SceneView:
    """The viser scene of one server: the map and every overlay, updated in place."""

    def __init__(self, server: viser.ViserServer, on_new_mesh: Callable[[str, Any], None]) -> None:
        self.server = server
        self.scene = server.scene
        self.on_new_mesh = on_new_mesh
        """Called with (name, handle) when a clickable mesh is (re)created, to bind its events."""
        self.scene.configure_environment_map(None)
        self.scene.configure_default_lights(enabled=True, cast_shadow=False)
        self.scene.set_up_direction("+z")
        self.map_handle: Any = None
        self.meshes: dict[str, Instances] = {}
        self.labels: dict[str, dict[str, tuple[Any, str, tuple[float, float]]]] = {group: {} for group in LABEL_ROOTS}
        self.lines: dict[str, Any] = {}
        self.bands: dict[str, ShownBand] = {}
        self.points: dict[str, Any] = {}
        self.layers = {key: self.scene.add_frame(root, show_axes=False) for key, root in LAYER_ROOTS.items()}
        self.map_shown = True
        self._map: tuple[np.ndarray, tuple[float, float, float, float]] | None = None

    def show_layer(self, layer: str, shown: bool) -> None:
        """Show or hide one layer (:data:`LAYER_ROOTS`). A hidden map is drawn blank, so that
        strokes and drags on it still work."""
        if layer == "map":
            if shown != self.map_shown:
                self.map_shown = shown
                if self._map is not None:
                    self.draw_map(*self._map)
            return
        if self.layers[layer].visible != shown:
            self.layers[layer].visible = shown

    # ------------------------------------------------------------------ map

    def draw_map(self, image: np.ndarray, bounds: tuple[float, float, float, float]) -> Any:
        """Show the map image on the ground, north up, covering ``bounds`` (metres), lightened
        towards white as in the exported picture so that the drawing stands out."""
        self._map = (image, bounds)
        x0, y0, x1, y1 = bounds
        rgb = image if image.ndim == 3 else np.repeat(image[:, :, None], 3, axis=2)
        shown = (rgb.astype(np.float32) * 0.6 + 255 * 0.4).astype(np.uint8) if self.map_shown else np.full((2, 2, 3), 255, np.uint8)
        self.map_handle = self.scene.add_image(
            "/map/image", shown, render_width=x1 - x0, render_height=y1 - y0, format="png",
            cast_shadow=False, receive_shadow=False,
            wxyz=(0.0, 1.0, 0.0, 0.0), position=((x0 + x1) / 2, (y0 + y1) / 2, 0.0),
        )
        self.on_new_mesh("/map/image", self.map_handle)
        return self.map_handle

    # ------------------------------------------------------------------ batched discs

    def discs(self, name: str, xy: np.ndarray, colors: np.ndarray, radius: float | np.ndarray, z: float, shape: str = "disc") -> None:
        """Show discs at ``xy`` (N, 2) with per-disc ``colors`` (N, 3) in the batched mesh ``name``."""
        n = len(xy)
        inst = self.meshes.get(name)
        if inst is None or n > inst.capacity:
            capacity = max(MIN_CAPACITY, 2 * n)
            if inst is not None:
                inst.handle.remove()
            vertices, faces = disc() if shape == "disc" else ring()
            handle = self.scene.add_batched_meshes_simple(
                name, vertices, faces,
                batched_wxyzs=np.tile([1.0, 0.0, 0.0, 0.0], (capacity, 1)),
                batched_positions=np.zeros((capacity, 3)),
                batched_scales=np.zeros(capacity),
                batched_colors=np.zeros((capacity, 3), dtype=np.uint8),
                material="toon3", side="double", cast_shadow=False, receive_shadow=False, lod="off",
            )
            inst = Instances(handle, capacity)
            self.meshes[name] = inst
            self.on_new_mesh(name, handle)
        positions = np.zeros((inst.capacity, 3), dtype=np.float32)
        positions[:n, :2] = xy
        positions[:n, 2] = z
        scales = np.zeros(inst.capacity, dtype=np.float32)
        scales[:n] = radius
        cols = np.zeros((inst.capacity, 3), dtype=np.uint8)
        cols[:n] = colors
        with self.server.atomic():
            inst.handle.batched_positions = positions
            inst.handle.batched_scales = scales
            inst.handle.batched_colors = cols
            inst.handle.visible = n > 0
        inst.count = n

    # ------------------------------------------------------------------ lines, points, labels

    def segments(self, name: str, segs: np.ndarray, color: tuple[int, int, int] | np.ndarray, thickness: float) -> None:
        """Show line segments (N, 2, 3) as the one scene node ``name`` (hidden when N = 0)."""
        handle = self.lines.get(name)
        if len(segs) == 0:
            if handle is not None:
                handle.visible = False
            return
        colors = np.broadcast_to(np.asarray(color, dtype=np.uint8).reshape(-1, 1, 3) if np.ndim(color) > 1 else np.asarray(color, dtype=np.uint8), (len(segs), 2, 3))
        if handle is None:
            self.lines[name] = self.scene.add_line_segments(name, segs, np.ascontiguousarray(colors), thickness=thickness)
            return
        with self.server.atomic():
            handle.points = segs
            handle.colors = np.ascontiguousarray(colors)
            handle.thickness = thickness
            handle.visible = True

    def arrows(self, name: str, segs: np.ndarray, color: tuple[int, int, int], size: float) -> None:
        """Show arrows (N, 2, 3) from start to end as the one scene node ``name``."""
        old = self.lines.pop(name, None)
        if old is not None:
            old.remove()
        if len(segs):
            self.lines[name] = self.scene.add_arrows(
                name, segs, color, shaft_radius=size * 0.25, head_radius=size * 0.8, head_length=size * 2.0
            )

    def band(self, name: str, segs: np.ndarray, color: tuple[int, int, int], width: float, round_ends: bool = False) -> None:
        """Show line segments (N, 2, 3) as the one flat mesh ``name`` (see :func:`band`); a flat
        mesh shows its colour exactly, as the legend does."""
        shown = self.bands.get(name)
        if len(segs) == 0:
            if shown is not None:
                shown.handle.visible = False
                shown.count = 0
            return
        vertices, faces = band(segs, width, round_ends)
        if shown is None:
            handle = self.scene.add_mesh_simple(
                name, vertices, faces, color=color, material="toon3", side="double",
                cast_shadow=False, receive_shadow=False,
            )
            self.bands[name] = ShownBand(handle, len(segs))
            return
        with self.server.atomic():
            shown.handle.vertices = vertices
            shown.handle.faces = faces
            shown.handle.visible = True
        shown.count = len(segs)

    def dots(self, name: str, xy: np.ndarray, colors: tuple[int, int, int] | np.ndarray, size: float, z: float) -> None:
        """Show round dots of radius ``size`` (viser's ``point_size`` is a dot's radius) at ``xy``
        (N, 2) as one point cloud ``name``, in one colour or one per dot (N, 3); updated in place,
        hidden when N = 0."""
        handle = self.points.get(name)
        if len(xy) == 0:
            if handle is not None:
                handle.visible = False
            return
        pts = np.zeros((len(xy), 3), dtype=np.float32)
        pts[:, :2], pts[:, 2] = xy, z
        cols = np.asarray(colors, dtype=np.uint8)
        cols = np.ascontiguousarray(np.broadcast_to(cols.reshape(-1, 3), (len(xy), 3)))
        if handle is None:
            self.points[name] = self.scene.add_point_cloud(
                name, pts, cols, point_size=size, point_shape="circle", point_shading="flat", precision="float32",
            )
            return
        with self.server.atomic():
            handle.points = pts
            handle.colors = cols
            handle.point_size = size
            handle.visible = True

    def texts(self, group: str, items: dict[str, tuple[str, tuple[float, float]]], z: float) -> None:
        """Show one label per item ``{key: (text, (x, y))}``, centred on its point: add, update or
        remove only what changed."""
        shown = self.labels[group]
        for key in [k for k in shown if k not in items]:
            shown.pop(key)[0].remove()
        for key, (text, xy) in items.items():
            old = shown.get(key)
            if old is None:
                handle = self.scene.add_label(
                    f"{LABEL_ROOTS[group]}/{key}", text, position=(xy[0], xy[1], z),
                    anchor="center-center", font_screen_scale=LABEL_SCALE,
                )
                shown[key] = (handle, text, xy)
                continue
            handle, old_text, old_xy = old
            if old_text != text:
                handle.text = text
            if old_xy != xy:
                handle.position = (xy[0], xy[1], z)
            shown[key] = (handle, text, xy)

    def clear(self, *names: str) -> None:
        """Hide the named line nodes, bands and point clouds."""
        for name in names:
            for shown in (self.points, self.lines):
                if name in shown:
                    shown[name].visible = False
            if name in self.bands:
                self.bands[name].handle.visible = False
                self.bands[name].count = 0

    # ------------------------------------------------------------------ layers

    def show(self, layer: Mapping[str, Any], replace: str | None = None) -> None:
        """Draw a layer (:mod:`eltlvis_web.layers`: scene node name → shape) in one message; an
        empty shape hides its node (and makes none). With ``replace``, the nodes under that
        prefix that the layer does not name are hidden too (a robot taken away)."""
        with self.server.atomic():
            for name, shape in layer.items():
                if not shape.empty or self.shows(name):
                    shape.draw(self, name)
            if replace is not None:
                self.clear(*(name for name in (*self.bands, *self.lines, *self.points)
                             if name.startswith(replace) and name not in layer))

    def shows(self, name: str) -> bool:
        """Whether the scene node ``name`` was drawn (it may be hidden now)."""
        return any(name in shown for shown in (self.meshes, self.bands, self.lines, self.points)) or name in LABEL_ROOTS.values()
