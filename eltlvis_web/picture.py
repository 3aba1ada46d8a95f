"""The session picture: everything a session did, drawn on its map in one PNG.

:func:`draw_picture` is a plain function of the pieces (map, roadmap, sketches with their best
matching paths, LTLvis graph, plan, robot run, formula); :func:`session_picture` takes them from
a :class:`~eltlvis_web.session.Session` (what ``eltlvis replay`` writes as ``session.png`` and the
browser's "export picture" offers); :func:`png_bytes` encodes the result.

Layers, bottom to top: the map (lightened, so the drawing stands out), the LTLvis graph (green
"visit" and red "avoid" discs, arrows), roadmap edges (red where they break the clearance), each
sketch's best matching path (a thick translucent gold band along the roadmap), its raw stroke
(purple), the plan (prefix orange, suffix magenta, each move offset to the left of its direction
of travel and marked with an arrow; a wait is a ring), the robot's trail and final pose (teal),
roadmap nodes (black, red where they break the clearance, a red line from each breach to its
obstacle), the samples p^0 (blue dots), and over everything the labels, placed apart as the
browser places its own (:mod:`eltlvis_web.labels`): node ids, the LTLvis graph's labels and
operators, each breach's reason in red, a team's robot names. Below the map: the formula, the plan's cost
and route, the robot's result, and a legend of what is drawn (:mod:`eltlvis_web.picture_caption`). Small maps are scaled up (nearest
neighbour) so that the longer side is about :data:`TARGET` pixels; everything is drawn at twice
that size and scaled down, for smooth lines.

>>> from planner.roadmap import Roadmap
>>> rm = Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 1, "y": 0}],
...                              "edges": [{"u": "a", "v": "b"}]})
>>> image = draw_picture(roadmap=rm, formula="F b")
>>> image.mode, image.width >= MIN_WIDTH
('RGB', True)
"""

from __future__ import annotations

import io
import math
from functools import lru_cache
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np
from PIL import Image, ImageDraw

from eltlvis_web.geometry import node_radius, padded_bounds
from eltlvis_web.labels import MapLabels, Placed, font, leaders, map_labels
from eltlvis_web.palette import BMP, EDGE, GREEN, INK, NODE, PAPER, PREFIX, RED, RGB, SAMPLE, STROKE, SUFFIX, TEAM, TRAIL
from eltlvis_web.picture_caption import (SUPER, SketchPiece, arrow_head, caption_lines, footer_image, legend_items,
                                         team_lines)
from planner.io.atomic import write_bytes_atomic
from planner.ltlvis import SpecGraph
from planner.maps import OccupancyMap
from planner.maps.clearance import Breach
from planner.planning.plan import Plan
from planner.roadmap import Roadmap
from robot_sim import Run

TARGET = 1100
"""The longer side of the map area in pixels (maps are scaled up or down to about this)."""
MIN_WIDTH = 720
"""The picture is at least this wide, so the caption and legend have room."""


Point = tuple[float, float]


class _Frame:
    """World metres → canvas pixels (of the supersampled canvas)."""

    def __init__(self, bounds: tuple[float, float, float, float], scale: float, offset: Point) -> None:
        self.x0, self.y0, self.x1, self.y1 = bounds
        self.scale = scale
        self.offset = offset

    def __call__(self, x: float, y: float) -> Point:
        return (self.offset[0] + (x - self.x0) * self.scale, self.offset[1] + (self.y1 - y) * self.scale)

    def size(self) -> tuple[int, int]:
        return (round((self.x1 - self.x0) * self.scale), round((self.y1 - self.y0) * self.scale))


def _bounds(
    occupancy_map: OccupancyMap | None, roadmap: Roadmap, spec: SpecGraph | None, sketches: Sequence[SketchPiece]
) -> tuple[float, float, float, float]:
    """The map's extent; for a bare roadmap, the drawn things with a margin."""
    if occupancy_map is not None:
        return occupancy_map.bounds
    points = [(n.x, n.y) for n in roadmap.nodes]
    points += [(n.x, n.y) for n in (spec.nodes if spec is not None else ())]
    points += [(float(p[0]), float(p[1])) for stroke, _ in sketches for p in stroke]
    return padded_bounds(points)


def _map_scale(occupancy_map: OccupancyMap | None, bounds: tuple[float, float, float, float]) -> float:
    """Pixels per metre of the final picture: the map's pixels enlarged by a whole factor (or
    reduced) so that its longer side is about :data:`TARGET`."""
    extent = max(bounds[2] - bounds[0], bounds[3] - bounds[1])
    if occupancy_map is None:
        return TARGET / extent
    pixels = max(occupancy_map.width, occupancy_map.height)
    zoom = max(1, round(TARGET / pixels)) if pixels <= TARGET else TARGET / pixels
    return zoom / occupancy_map.resolution


def _layout(
    occupancy_map: OccupancyMap | None, roadmap: Roadmap, spec: SpecGraph | None, sketches: Sequence[SketchPiece]
) -> tuple[_Frame, int]:
    """The map area's frame (centred when the picture is wider than the map) and the width."""
    bounds = _bounds(occupancy_map, roadmap, spec, sketches)
    scale = _map_scale(occupancy_map, bounds) * SUPER
    map_w = round((bounds[2] - bounds[0]) * scale)
    width = max(map_w, MIN_WIDTH * SUPER)
    return _Frame(bounds, scale, ((width - map_w) / 2, 0.0)), width


def _map_layer(occupancy_map: OccupancyMap, size: tuple[int, int]) -> Image.Image:
    """The map image, lightened towards white, at ``size``."""
    shown = Image.fromarray(occupancy_map.image).convert("RGB")
    light = (np.asarray(shown, dtype=np.float32) * 0.6 + 255 * 0.4).astype(np.uint8)
    return Image.fromarray(light).resize(size, Image.NEAREST)


def _lane(a: Point, b: Point, shift: float) -> tuple[Point, Point]:
    """The segment a→b moved ``shift`` pixels to its left (as seen on the picture)."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    length = math.hypot(dx, dy) or 1.0
    nx_, ny_ = dy / length * shift, -dx / length * shift
    return (a[0] + nx_, a[1] + ny_), (b[0] + nx_, b[1] + ny_)


def _draw_spec(image: Image.Image, frame: _Frame, spec: SpecGraph) -> None:
    """The LTLvis graph: translucent discs and arrows between their rims (its labels are drawn
    with the others, :func:`_draw_labels`)."""
    layer = Image.new("RGBA", image.size, (0, 0, 0, 0))
    draw = ImageDraw.Draw(layer)
    disc = _spec_px(frame)
    pos = {n.id: frame(n.x, n.y) for n in spec.nodes}
    width = 2 * SUPER
    pairs = {(e.u, e.v) for e in spec.edges}
    for edge in spec.edges:
        a, b = pos[edge.u], pos[edge.v]
        if edge.u == edge.v:
            loop = (a[0] - disc * 0.7, a[1] - disc * 2.0, a[0] + disc * 0.7, a[1] - disc * 0.6)
            draw.arc(loop, 140, 400, fill=INK + (255,), width=width)
            arrow_head(draw, (a[0] + disc * 0.45, a[1] - disc * 0.85), (-0.3, 1.0), 5 * SUPER + width, INK + (255,))
            continue
        if (edge.v, edge.u) in pairs:
            a, b = _lane(a, b, 0.3 * disc)
        dx, dy = b[0] - a[0], b[1] - a[1]
        length = math.hypot(dx, dy) or 1.0
        start = (a[0] + dx / length * disc, a[1] + dy / length * disc)
        tip = (b[0] - dx / length * disc, b[1] - dy / length * disc)
        if length > 2 * disc:
            draw.line([start, tip], fill=INK + (255,), width=width)
            arrow_head(draw, tip, (dx, dy), 6 * SUPER + width, INK + (255,))
    for node in spec.nodes:
        x, y = pos[node.id]
        colour = GREEN if node.color == "green" else RED
        draw.ellipse((x - disc, y - disc, x + disc, y + disc), fill=colour + (150,), outline=colour + (255,),
                     width=width)
        if node.id == spec.start:
            ring = disc + 3 * SUPER
            draw.ellipse((x - ring, y - ring, x + ring, y + ring), outline=colour + (255,), width=width)
    image.alpha_composite(layer)


def _walk_points(roadmap: Roadmap, walk: Sequence[str], frame: _Frame) -> list[Point]:
    return [frame(roadmap.node(n).x, roadmap.node(n).y) for n in walk]


def _draw_plan(draw: ImageDraw.ImageDraw, roadmap: Roadmap, plan: Plan, frame: _Frame, node_px: float,
               colours: tuple[RGB, RGB] = (PREFIX, SUFFIX), lane: int = 0) -> None:
    """Prefix then suffix moves (the suffix closes its loop), offset into lanes, arrows, wait
    rings; ``colours`` are the prefix's and the suffix's, ``lane`` shifts a team's robots apart."""
    width = 4 * SUPER
    prefix_moves = list(zip(plan.prefix, plan.prefix[1:] + plan.suffix[:1]))
    loop = plan.suffix + plan.suffix[:1]
    suffix_moves = list(zip(loop, loop[1:]))
    for moves, colour in ((suffix_moves, colours[1]), (prefix_moves, colours[0])):
        for u, v in moves:
            a, b = _walk_points(roadmap, (u, v), frame)
            if u == v:
                ring = node_px + (4 + 3 * lane) * SUPER
                draw.ellipse((a[0] - ring, a[1] - ring, a[0] + ring, a[1] + ring), outline=colour, width=width)
                continue
            a, b = _lane(a, b, width * (0.9 + 1.3 * lane))
            draw.line([a, b], fill=colour, width=width)
            at = (a[0] + (b[0] - a[0]) * 0.6, a[1] + (b[1] - a[1]) * 0.6)
            arrow_head(draw, at, (b[0] - a[0], b[1] - a[1]), 6 * SUPER + width, colour)


def _draw_sketches(image: Image.Image, roadmap: Roadmap, sketches: Sequence[SketchPiece], frame: _Frame,
                   node_px: float, colours: Sequence[RGB | None] = ()) -> None:
    layer = Image.new("RGBA", image.size, (0, 0, 0, 0))
    band = ImageDraw.Draw(layer)
    for _, match in sketches:
        if match is not None and len(match.nodes) > 1:
            band.line(_walk_points(roadmap, match.nodes, frame), fill=BMP + (150,), width=round(2.2 * node_px),
                      joint="curve")
    image.alpha_composite(layer)
    draw = ImageDraw.Draw(image)
    for k, (stroke, _) in enumerate(sketches):
        points = [frame(float(p[0]), float(p[1])) for p in stroke]
        colour = colours[k] if k < len(colours) else None
        if len(points) > 1:
            draw.line(points, fill=colour or STROKE, width=(3 if colour else 2) * SUPER, joint="curve")


def _draw_samples(draw: ImageDraw.ImageDraw, sketches: Sequence[SketchPiece], frame: _Frame) -> None:
    dot = 3.5 * SUPER
    for _, match in sketches:
        for x, y in match.samples if match is not None else ():
            px, py = frame(x, y)
            draw.ellipse((px - dot, py - dot, px + dot, py + dot), fill=SAMPLE, outline=PAPER, width=SUPER)


def _draw_run(draw: ImageDraw.ImageDraw, run: Run, frame: _Frame, colour: RGB = TRAIL) -> None:
    _draw_trail(draw, run.trajectory, run.robot.radius, frame, colour)


def _draw_trail(draw: ImageDraw.ImageDraw, traj: Any, radius: float, frame: _Frame, colour: RGB) -> None:
    """A trajectory's trail (rows t, x, y, θ, …) and the robot's final pose as a disc with a heading."""
    if len(traj) == 0:
        return
    step = max(1, len(traj) // 4000)
    points = [frame(float(x), float(y)) for x, y in traj[::step, 1:3]]
    points.append(frame(float(traj[-1, 1]), float(traj[-1, 2])))
    if len(points) > 1:
        draw.line(points, fill=colour, width=round(1.5 * SUPER), joint="curve")
    x, y, theta = (float(v) for v in traj[-1, 1:4])
    cx, cy = frame(x, y)
    r = max(radius * frame.scale, 6 * SUPER)
    draw.ellipse((cx - r, cy - r, cx + r, cy + r), outline=colour, width=3 * SUPER)
    draw.line([(cx, cy), (cx + r * math.cos(theta), cy - r * math.sin(theta))], fill=colour, width=3 * SUPER)


def _draw_team(draw: ImageDraw.ImageDraw, roadmap: Roadmap, team: Any, team_run: Any, frame: _Frame,
               node_px: float) -> None:
    """Each robot's plan (its detour once a run took one) and trail in its colour (:data:`TEAM`),
    its start marked with a square (its name is placed with the other labels)."""
    for k, (name, plan) in enumerate(team.plans.items()):
        if team_run is not None:
            plan = team_run.detours.get(name, plan)
        colour = TEAM[k % len(TEAM)]
        _draw_plan(draw, roadmap, plan, frame, node_px, colours=(colour, colour), lane=k % 3)
        if team_run is not None and name in team_run.runs:
            _draw_trail(draw, team_run.runs[name].trajectory, team_run.robot.radius, frame, colour)
        x, y = frame(roadmap.node(plan.start).x, roadmap.node(plan.start).y)
        r = node_px + 5 * SUPER
        draw.rectangle((x - r, y - r, x + r, y + r), outline=colour, width=3 * SUPER)


def _node_px(frame: _Frame) -> float:
    """A roadmap node's drawn radius in (supersampled) pixels."""
    return max(node_radius((frame.x0, frame.y0, frame.x1, frame.y1)) * frame.scale, 6 * SUPER)


def _spec_px(frame: _Frame) -> float:
    """An LTLvis node's drawn radius in (supersampled) pixels: twice a roadmap node's."""
    return max(2 * node_radius((frame.x0, frame.y0, frame.x1, frame.y1)) * frame.scale, 12 * SUPER)


def _draw_roadmap_edges(draw: ImageDraw.ImageDraw, roadmap: Roadmap, frame: _Frame, breaches: Sequence[Breach]) -> None:
    """Roadmap edges, those that break the clearance red (drawn over the others)."""
    bad = {b.ids for b in breaches if b.kind == "edge"}
    for e in roadmap.edges:
        if (e.u, e.v) not in bad:
            draw.line(_walk_points(roadmap, (e.u, e.v), frame), fill=EDGE, width=2 * SUPER)
    for e in roadmap.edges:
        if (e.u, e.v) in bad:
            draw.line(_walk_points(roadmap, (e.u, e.v), frame), fill=RED, width=3 * SUPER)


def _draw_roadmap_nodes(draw: ImageDraw.ImageDraw, roadmap: Roadmap, frame: _Frame, node_px: float,
                        breaches: Sequence[Breach]) -> None:
    """Roadmap nodes (black, the start ringed; red when they break the clearance), and for each
    breach a thin red line from where it is closest to the obstacle to a red dot on it."""
    bad = {b.ids[0] for b in breaches if b.kind == "node"}
    for n in roadmap.nodes:
        x, y = frame(n.x, n.y)
        draw.ellipse((x - node_px, y - node_px, x + node_px, y + node_px), fill=RED if n.id in bad else NODE,
                     outline=PAPER, width=SUPER)
        if n.id == roadmap.start:
            ring = node_px + 2 * SUPER
            draw.ellipse((x - ring, y - ring, x + ring, y + ring), outline=NODE, width=SUPER)
    for breach in breaches:
        at, (ox, oy) = frame(*breach.at), frame(*breach.obstacle)
        draw.line([at, (ox, oy)], fill=RED, width=SUPER)
        dot = 3 * SUPER
        draw.ellipse((ox - dot, oy - dot, ox + dot, oy + dot), fill=RED)


LABEL_PX = 13 * SUPER
"""The labels' font size on the supersampled canvas."""
HALO = max(2, LABEL_PX // 6)
"""The width of the white halo round each label's letters."""
LABEL_COLOUR = {"nodes": INK, "ops": INK, "breaches": RED}


def _printable(text: str) -> str:
    """The text in letters the picture's font has (it has no en dash: ``q1–q3`` is drawn ``q1-q3``)."""
    return text.replace("–", "-")


@lru_cache(maxsize=4096)
def _measure(text: str) -> tuple[float, float]:
    """A label's box in supersampled pixels (its letters and their halo)."""
    scratch = ImageDraw.Draw(Image.new("L", (1, 1)))
    x0, y0, x1, y1 = scratch.multiline_textbbox((0, 0), _printable(text), font=font(LABEL_PX), anchor="mm",
                                                stroke_width=HALO)
    return (x1 - x0 + SUPER, y1 - y0 + SUPER)


def picture_labels(roadmap: Roadmap, spec: SpecGraph | None, breaches: Sequence[Breach], frame: _Frame,
                   width: int, team: Any = None) -> MapLabels:
    """The picture's labels, sized in its font (:func:`eltlvis_web.labels.map_labels`), kept on
    its map area (``width`` pixels wide: the map and the margins beside a narrow one); a
    ``team``'s robots named at their starts."""
    left = frame.x0 - frame.offset[0] / frame.scale
    robots = {name: (roadmap.node(plan.start).x, roadmap.node(plan.start).y)
              for name, plan in (team.plans.items() if team is not None else ())}
    return map_labels(roadmap, spec, breaches, _measure, node_r=_node_px(frame) / frame.scale,
                      spec_r=_spec_px(frame) / frame.scale, within=(left, frame.y0, left + width / frame.scale, frame.y1),
                      robots=robots)


def _draw_labels(draw: ImageDraw.ImageDraw, labels: MapLabels, placed: dict[str, Placed], spec: SpecGraph | None,
                 frame: _Frame, team: Any = None) -> None:
    """Every label at its placed spot, over everything else, a far one with a thin grey line to
    what it labels (red for a breach); LTLvis node labels in their node's colour, breach reasons red, a team's robots in theirs."""
    colour = {f"spec:{n.id}": GREEN if n.color == "green" else RED for n in (spec.nodes if spec is not None else ())}
    colour |= {f"robot:{name}": TEAM[k % len(TEAM)] for k, name in enumerate(team.plans if team is not None else ())}
    for group, start, end in leaders(labels, placed, frame.scale):
        draw.line([frame(*start), frame(*end)], fill=RED if group == "breaches" else EDGE, width=SUPER)
    letters = font(LABEL_PX)
    for key, text in labels.texts.items():
        fill = colour.get(key, LABEL_COLOUR.get(labels.groups[key], INK))
        xy = frame(*placed[key].centre)
        draw.multiline_text(xy, _printable(text), font=letters, fill=fill, anchor="mm", align="center", stroke_width=HALO,
                            stroke_fill=PAPER)


def draw_picture(
    *,
    occupancy_map: OccupancyMap | None = None,
    roadmap: Roadmap | None = None,
    sketches: Sequence[SketchPiece] = (),
    spec: SpecGraph | None = None,
    plan: Plan | None = None,
    run: Run | None = None,
    formula: str = "",
    team: Any = None,
    team_run: Any = None,
    breaches: Sequence[Breach] = (),
    sketch_colours: Sequence[RGB | None] = (),
) -> Image.Image:
    """The picture of a session's pieces (any may be missing) as an RGB image.

    ``sketches`` are ``(raw points, match)`` pairs, ``match`` a :class:`~planner.sketch.Match`
    or ``None`` for a stroke that does not match the roadmap. ``run`` is the robot's
    :class:`robot_sim.Run` (its trajectory, nodes reached, collisions). ``team`` is a
    :class:`planner.team.TeamPlan` and ``team_run`` its :class:`robot_sim.team.TeamRun`, each
    robot drawn in its colour of :data:`TEAM`. ``breaches`` are the roadmap's nodes and edges that
    break its clearance (:func:`planner.maps.clearance.breaches`): drawn red, each with its reason.
    ``sketch_colours`` gives a sketch given to a team robot that robot's colour (``None``: purple).
    """
    roadmap = roadmap if roadmap is not None else Roadmap()
    frame, width = _layout(occupancy_map, roadmap, spec, sketches)
    area = Image.new("RGBA", (width, frame.size()[1]), PAPER + (255,))
    if occupancy_map is not None:
        area.paste(_map_layer(occupancy_map, frame.size()), (round(frame.offset[0]), 0))
    node_px = _node_px(frame)
    if spec is not None and spec.nodes:
        _draw_spec(area, frame, spec)
    draw = ImageDraw.Draw(area)
    _draw_roadmap_edges(draw, roadmap, frame, breaches)
    _draw_sketches(area, roadmap, sketches, frame, node_px, sketch_colours)
    draw = ImageDraw.Draw(area)
    if plan is not None:
        _draw_plan(draw, roadmap, plan, frame, node_px)
    if run is not None:
        _draw_run(draw, run, frame)
    if team is not None:
        _draw_team(draw, roadmap, team, team_run, frame, node_px)
    _draw_roadmap_nodes(draw, roadmap, frame, node_px, breaches)
    _draw_samples(draw, sketches, frame)
    labels = picture_labels(roadmap, spec, breaches, frame, width, team)
    _draw_labels(draw, labels, labels.place(frame.scale), spec, frame, team)
    caption = caption_lines(formula, plan, run, sketches) + (team_lines(team, team_run) if team is not None else [])
    legend = legend_items(roadmap, sketches, spec, plan, run, breaches)
    if team is not None:
        legend += [("arrow", TEAM[k % len(TEAM)], f"{name}: plan, start, trail, its sketches")
                   for k, name in enumerate(team.plans)]
    footer = footer_image(width, caption, legend)
    canvas = Image.new("RGBA", (width, area.height + footer.height), PAPER + (255,))
    canvas.paste(area, (0, 0))
    canvas.paste(footer, (0, area.height))
    final = (canvas.width // SUPER, canvas.height // SUPER)
    return canvas.convert("RGB").resize(final, Image.LANCZOS)


def picture_frame(
    *, occupancy_map: OccupancyMap | None = None, roadmap: Roadmap | None = None, spec: SpecGraph | None = None,
    sketches: Sequence[SketchPiece] = (),
) -> Callable[[float, float], tuple[float, float]]:
    """A function (x, y) metres → (column, row) pixel of the picture :func:`draw_picture` makes
    of these pieces (for checking where things are drawn)."""
    frame, _ = _layout(occupancy_map, roadmap if roadmap is not None else Roadmap(), spec, sketches)

    def to_pixel(x: float, y: float) -> tuple[float, float]:
        px, py = frame(x, y)
        return (px / SUPER, py / SUPER)

    return to_pixel


def placed_labels(
    *, occupancy_map: OccupancyMap | None = None, roadmap: Roadmap | None = None, spec: SpecGraph | None = None,
    sketches: Sequence[SketchPiece] = (), breaches: Sequence[Breach] = (),
) -> tuple[MapLabels, dict[str, Placed]]:
    """The labels :func:`draw_picture` draws of these pieces and where (map metres; for checking
    that they are apart)."""
    roadmap = roadmap if roadmap is not None else Roadmap()
    frame, width = _layout(occupancy_map, roadmap, spec, sketches)
    labels = picture_labels(roadmap, spec, breaches, frame, width)
    return labels, labels.place(frame.scale)


def session_picture(session: Any) -> Image.Image:
    """The picture of a :class:`~eltlvis_web.session.Session`'s current state.

    The LTLvis graph is drawn when it is the specification, not when a typed formula replaces it.
    """
    st = session.state
    robots = {name: k for k, (name, _) in enumerate(st.robots)}
    return draw_picture(
        occupancy_map=session.map,
        roadmap=st.roadmap,
        sketches=[(s.points, s.match) for s in st.sketches],
        spec=None if st.formula_text else st.spec,
        plan=st.plan,
        run=st.run,
        formula=session.formula,
        team=st.team_plan,
        team_run=st.team_run,
        breaches=session.breaches,
        sketch_colours=[TEAM[robots[s.robot] % len(TEAM)] if s.robot in robots else None for s in st.sketches],
    )


def png_bytes(image: Image.Image) -> bytes:
    """The image as PNG file bytes (to save atomically or send to the browser)."""
    buffer = io.BytesIO()
    image.save(buffer, format="PNG", optimize=True)
    return buffer.getvalue()


def save_picture(image: Image.Image, path: str | Path) -> Path:
    """Write the image as a PNG file, atomically."""
    write_bytes_atomic(path, png_bytes(image))
    return Path(path)
