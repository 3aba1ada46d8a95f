"""The session picture's footer: the caption (formula, plan, sketches, robot, team) and the
legend of what is drawn, below the map (:mod:`eltlvis_web.picture`).

>>> caption_lines("F q1", None, None, [])
['formula: F q1', 'plan: none']
"""

from __future__ import annotations

import math
from typing import Any, Sequence

from PIL import Image, ImageDraw

from eltlvis_web.labels import font
from eltlvis_web.palette import EDGE, INK, LEGEND, PAPER, RGB
from planner.ltlvis import SpecGraph
from planner.maps.clearance import Breach
from planner.planning.plan import Plan
from planner.roadmap import Roadmap
from planner.sketch import Match
from robot_sim import Run

SUPER = 2
"""The picture (and its footer) is drawn this many times larger, then scaled down (anti-aliasing)."""
SketchPiece = tuple[Sequence[Sequence[float]], Match | None]
"""A sketch as (raw stroke points in metres, its best matching path or ``None``)."""


def arrow_head(draw: ImageDraw.ImageDraw, tip: tuple[float, float], direction: tuple[float, float], size: float,
               fill: Any) -> None:
    """A filled arrow head with its tip at ``tip``, pointing along ``direction``, ``size`` long."""
    dx, dy = direction
    length = math.hypot(dx, dy) or 1.0
    ux, uy = dx / length, dy / length
    back = (tip[0] - ux * size, tip[1] - uy * size)
    left = (back[0] - uy * size * 0.55, back[1] + ux * size * 0.55)
    right = (back[0] + uy * size * 0.55, back[1] - ux * size * 0.55)
    draw.polygon([tip, left, right], fill=fill)


def _route(walk: Sequence[str]) -> str:
    return " ".join(walk) if walk else "(none)"


def team_lines(team: Any, team_run: Any) -> list[str]:
    """The caption's lines for a team: its cost, then each robot's share, route and run."""
    c = team.cost
    exact = "exact" if c.exact else f"heuristic, lower bound {c.lower_bound:.2f}"
    lines = [f"team ({team.mode}): cost max {c.max:.2f} m, sum {c.sum:.2f} m ({exact})"]
    for name, plan in team.plans.items():
        text = (f"{name} from {plan.start}: {team.shares[name]}; cost {plan.cost.total:.2f}, prefix "
                f"{_route(plan.prefix)}, then repeat {_route(plan.suffix)}")
        if team_run is not None and name in team_run.runs:
            result = team_run.runs[name]
            if name in team_run.detours:
                detour = team_run.detours[name]
                text += f"; took a detour, cost {detour.cost.total:.2f}, repeat {_route(detour.suffix)}"
            text += f"; waited {result.waited:.0f} s, {result.verdict}"
        lines.append(text)
        for report in plan.sketches:
            reason = f": {report.reason}" if report.reason else ""
            lines.append(f"{name} sketch {report.index + 1}: {report.status} by its plan{reason}")
    if team_run is not None:
        lines.append(f"robots: {team_run.robot_contacts} contact(s) between robots, {team_run.wall_contacts} "
                     f"with walls, {'finished' if team_run.finished else 'did not finish'} in {team_run.duration:.0f} s")
    return lines


def caption_lines(formula: str, plan: Plan | None, run: Run | None, sketches: Sequence[SketchPiece]) -> list[str]:
    """The caption's lines: formula, plan (route and cost), each sketch, the robot's result."""
    lines = [f"formula: {formula or '(none)'}"]
    if plan is None:
        lines.append("plan: none")
    else:
        c = plan.cost
        weight = "" if c.suffix_weight == 1 else f"{c.suffix_weight:g} x "
        lines.append(
            f"plan: cost {c.total:.2f} m = prefix {c.prefix:.2f} + {weight}suffix {c.suffix:.2f};"
            f" prefix {_route(plan.prefix)}, then repeat {_route(plan.suffix)}"
        )
    reports = {r.index: r for r in plan.sketches} if plan is not None else {}
    for i, (_, match) in enumerate(sketches):
        if match is None:
            lines.append(f"sketch {i + 1}: does not match the roadmap")
            continue
        text = f"sketch {i + 1}: best matching path {_route(match.nodes)} (CWPD {match.cwpd:.2f}, {len(match.samples)} samples)"
        report = reports.get(i)
        if report is not None:
            text += f"; {report.status} by the plan"
            if report.status == "adjusted":
                text += f" to {_route(report.used)} (CWPD {report.cwpd_used:.2f})"
            if report.reason:
                text += f": {report.reason}"
        lines.append(text)
    if run is not None:
        outcome = "finished" if run.finished else "did not finish"
        lines.append(f"robot: {outcome}, reached {_route(run.reached)}; {run.collisions} collision(s),"
                     f" {run.distance:.1f} m in {run.duration:.1f} s; {run.monitor}")
    return lines


def legend_items(roadmap: Roadmap, sketches: Sequence[SketchPiece], spec: SpecGraph | None, plan: Plan | None,
            run: Run | None, breaches: Sequence[Breach] = ()) -> list[tuple[str, RGB, str]]:
    """(swatch kind, colour, text) for each kind of thing that is drawn."""
    kinds: list[str] = []
    if roadmap.nodes:
        kinds += ["node", "edge"]
    if breaches:
        kinds.append("breach")
    if sketches:
        kinds += ["stroke", "sample", "bmp"]
    colours = {n.color for n in spec.nodes} if spec is not None else set()
    kinds += [k for k, c in (("visit", "green"), ("avoid", "red")) if c in colours]
    if spec is not None and spec.edges:
        kinds.append("spec_edge")
    if plan is not None:
        kinds += ["prefix", "suffix"]
    if run is not None:
        kinds.append("trail")
    items = [LEGEND[k] for k in kinds]
    return items


def _wrap(text: str, font: Any, width: float) -> list[str]:
    lines, current = [], ""
    for word in text.split(" "):
        trial = f"{current} {word}" if current else word
        if current and font.getlength(trial) > width:
            lines.append(current)
            current = "    " + word
        else:
            current = trial
    return lines + [current]


def footer_image(width: int, caption: list[str], legend: list[tuple[str, RGB, str]]) -> Image.Image:
    """Caption lines (wrapped), then the legend in columns, on white."""
    size, pad, line = 15 * SUPER, 12 * SUPER, 21 * SUPER
    letters = font(size)
    wrapped = [part for text in caption for part in _wrap(text, letters, width - 2 * pad)]
    cell = 235 * SUPER
    per_row = max(1, (width - 2 * pad) // cell)
    rows = math.ceil(len(legend) / per_row)
    height = pad + line * len(wrapped) + (pad + line * rows if legend else 0) + pad
    footer = Image.new("RGBA", (width, height), PAPER + (255,))
    draw = ImageDraw.Draw(footer)
    draw.line([(0, SUPER), (width, SUPER)], fill=EDGE, width=SUPER)
    y = pad
    for text in wrapped:
        draw.text((pad, y), text, font=letters, fill=INK)
        y += line
    y += pad
    small = font(13 * SUPER)
    for i, (kind, colour, text) in enumerate(legend):
        x = pad + (i % per_row) * cell
        top = y + (i // per_row) * line
        mid = top + line * 0.45
        if kind == "disc" or kind == "dot":
            r = (7 if kind == "disc" else 4) * SUPER
            draw.ellipse((x + 14 * SUPER - r, mid - r, x + 14 * SUPER + r, mid + r), fill=colour)
        elif kind == "band":
            draw.line([(x, mid), (x + 28 * SUPER, mid)], fill=colour, width=10 * SUPER)
        else:
            draw.line([(x, mid), (x + 28 * SUPER, mid)], fill=colour, width=3 * SUPER)
            if kind == "arrow":
                arrow_head(draw, (x + 30 * SUPER, mid), (1.0, 0.0), 9 * SUPER, colour)
        draw.text((x + 38 * SUPER, mid), text, font=small, fill=INK, anchor="lm")
    return footer
