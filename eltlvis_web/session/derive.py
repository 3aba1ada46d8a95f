"""The derivation rules: what follows from an edit of the session's :class:`State`.

After an edit of the roadmap or of d_m / θ_m every sketch is matched again (a sketch that no
longer matches is kept with the reason); the selection forgets a deleted node; while the LTLvis
graph has no hand edit it is the default specification of the sketches (the report's Fig. 6);
an edit of any plan input drops the plan and its robot run; robots on deleted nodes leave the
team, a robot that leaves the team leaves its sketches to no robot, and an edit of any team
input drops the team's plan and run.

>>> st = derive(State(), {"formula_text": "F a"}, lambda roadmap: roadmap)
>>> st.formula_text, st.plan
('F a', None)
>>> spec_formula(st)
('F a', '')
"""

from __future__ import annotations

import dataclasses
from typing import Any, Callable

from planner import ltlvis
from planner.errors import PlannerError, SpecError
from planner.roadmap import Roadmap
from planner.sketch import match_sketch
from planner.planning.ts import TransitionSystem

from eltlvis_web.session.state import DrawnSketch, State

PLAN_INPUTS = frozenset({"roadmap", "sketches", "spec", "formula_text", "distance", "angle_deg"})
"""Changing any of these makes the current plan (and its robot run) out of date."""

TEAM_INPUTS = frozenset({"roadmap", "sketches", "spec", "formula_text", "robots", "team_mode", "team_tasks"})
"""Changing any of these makes the team's plan (and its run) out of date."""

Graph = Roadmap | TransitionSystem


def matching_graph(roadmap: Roadmap) -> Graph:
    """What sketches are matched on: the roadmap's transition system. An empty roadmap is passed
    as it is, so the matcher says why it cannot be matched (the session caches this per roadmap:
    every sketch is matched again after each roadmap edit)."""
    return TransitionSystem.from_roadmap(roadmap) if roadmap.nodes else roadmap


def derive(before: State, changes: dict[str, Any], graph: Callable[[Roadmap], Graph]) -> State:
    """``before`` with ``changes`` applied and everything that follows from them.

    ``graph(roadmap)`` is what sketches are matched on (the session caches it per roadmap)."""
    st = dataclasses.replace(before, **changes)
    if "roadmap" in changes or "distance" in changes or "angle_deg" in changes:
        if st.selected is not None and st.selected not in st.roadmap.ids:
            st = dataclasses.replace(st, selected=None)
        kept = tuple(r for r in st.robots if r[1] in st.roadmap.ids)
        if kept != st.robots:
            names = {name for name, _ in kept}
            st = dataclasses.replace(st, robots=kept, team_tasks=tuple(t for t in st.team_tasks if t[0] in names))
        if ("sketches" not in changes) and st.sketches:
            matched_on = graph(st.roadmap)
            st = dataclasses.replace(st, sketches=tuple(rematch(s, matched_on, st) for s in st.sketches))
    if st.robots is not before.robots:
        names = {name for name, _ in st.robots}
        if any(s.robot and s.robot not in names for s in st.sketches):
            st = dataclasses.replace(st, sketches=tuple(s if not s.robot or s.robot in names
                                                        else dataclasses.replace(s, robot="") for s in st.sketches))
    if st.spec_auto and st.sketches is not before.sketches:
        st = dataclasses.replace(st, spec=default_spec(st))
    if any(getattr(st, k) is not getattr(before, k) for k in PLAN_INPUTS) and "plan" not in changes:
        st = dataclasses.replace(st, plan=None, run=None)
    if any(getattr(st, k) is not getattr(before, k) for k in TEAM_INPUTS) and "team_plan" not in changes:
        st = dataclasses.replace(st, team_plan=None, team_run=None)
    return st


def spec_formula(st: State) -> tuple[str, str]:
    """(formula text, why there is none) of the typed formula or else the LTLvis graph."""
    if st.formula_text:
        return st.formula_text, ""
    if st.spec is None or not st.spec.nodes:
        return "", ""
    try:
        return ltlvis.to_formula(st.spec), ""
    except SpecError as exc:
        return "", str(exc)


def rematch(sketch: DrawnSketch, graph: Graph, st: State) -> DrawnSketch:
    """The sketch matched again on ``graph`` with the state's d_m / θ_m (or why it cannot be)."""
    try:
        match = match_sketch(graph, list(sketch.points), distance=st.distance, angle_deg=st.angle_deg)
    except PlannerError as exc:
        return DrawnSketch(points=sketch.points, match=None, error=str(exc), robot=sketch.robot)
    return DrawnSketch(points=sketch.points, match=match, robot=sketch.robot)


def default_spec(st: State) -> ltlvis.SpecGraph | None:
    """The default LTLvis graph of the matched sketches, or ``None`` without any."""
    paths = [list(s.match.nodes) for s in st.sketches if s.match is not None]
    if not paths:
        return None
    return ltlvis.default_spec(paths, st.roadmap)
