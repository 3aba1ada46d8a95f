"""The Patterns control's update functions: pick a mission pattern, give it its locations, add its graph.

Each is an update ``f(st, world, **arguments) -> Step`` (:mod:`~eltlvis_web.session.step`).
:func:`arm_pattern` chooses a pattern of :mod:`planner.patterns`; then each click on a roadmap
node in LTL mode (see :func:`~eltlvis_web.session.gestures.click`) or :func:`pick_location` gives
it its next location, in the order of its roles. A pattern with a fixed number of locations is
added as soon as it has them all; one that takes any number (the core movement patterns, global
avoidance) when :func:`finish_pattern` says so. The pattern's graph is joined to the current
LTLvis graph with AND (:func:`planner.ltlvis.conjoin`), its nodes beside the roadmap nodes they
name; while a typed formula replaces the graph, the pattern's formula is added to that formula
instead (docs/ltlvis.md).

>>> from eltlvis_web.session.derive import spec_formula
>>> world = World()
>>> st = arm_pattern(State(), world, "wait").state
>>> st = pick_location(pick_location(st, world, "dock").state, world, "charged").state
>>> spec_formula(st)[0], st.pattern_pick
('dock U charged', None)
"""

from __future__ import annotations

from typing import Any

from planner import ltlvis, patterns
from planner.errors import SpecError
from planner.ltl import parse

from eltlvis_web.session.hits import bounds, radius
from eltlvis_web.session.state import PatternPick, State
from eltlvis_web.session.step import Step, World, edit

SPACING = 5.0
"""Nodes naming the same location ring around it this many roadmap node radii away."""


def _place(st: State, world: World, label: str) -> tuple[float, float]:
    """Where a location's nodes go: the roadmap node it names (its propositions, or one of
    them), else the middle of the map."""
    nodes = st.roadmap.nodes
    for node in nodes:
        if " & ".join(node.props) == label:
            return (node.x, node.y)
    for node in nodes:
        if label in node.props:
            return (node.x, node.y)
    x0, y0, x1, y1 = bounds(st, world)
    return ((x0 + x1) / 2, (y0 + y1) / 2)


def location_label(st: State, node_id: str) -> str:
    """The label a pattern gets for a roadmap node: its propositions, joined by ``&``."""
    node = st.roadmap.node(node_id)
    if not node.props:
        raise SpecError("pattern location", node_id, "the roadmap node has no propositions; give it one in Roadmap mode")
    return " & ".join(node.props)


def add_pattern(st: State, world: World, name: str, locations: list[str], times: int | None = None) -> Step[None]:
    """Add mission pattern ``name`` over ``locations`` (labels, in the order of its roles).

    Its graph joins the current LTLvis graph with AND, laid out beside the roadmap nodes it
    names; while a typed formula replaces the graph, the pattern's formula is conjoined to
    that formula instead. ``times`` is the count of the restricted avoidances.
    """
    args: dict[str, Any] = {} if times is None else {"times": times}
    if st.formula_text:
        added = patterns.formula(name, locations, **args)
        return Step(edit(st, world, formula_text=f"({st.formula_text}) & ({added})", pattern_pick=None))
    places = {label: _place(st, world, label) for label in locations}
    spacing = SPACING * radius(st, world)
    spec = st.spec if st.spec is not None else ltlvis.SpecGraph()
    taken = [(node.x, node.y) for node in spec.nodes]
    drawn = patterns.graph(name, locations, places=places, spacing=spacing, taken=taken, **args)
    return Step(edit(st, world, spec=ltlvis.conjoin(spec, drawn), spec_auto=False, spec_selected=None,
                     pattern_pick=None))


def arm_pattern(st: State, world: World, name: str | None, times: int | None = None) -> Step[None]:
    """Choose the pattern the next locations go to (``None``: none). Choosing the armed one
    again keeps the locations picked so far (only ``times`` changes)."""
    if name is None:
        return Step(edit(st, world, pattern_pick=None))
    entry = patterns.pattern(name)
    if times is not None:
        patterns.check_arguments(name, [""] * entry.arity[0], {"times": times})
    old = st.pattern_pick
    picked = old.locations if old is not None and old.name == name else ()
    return Step(edit(st, world, pattern_pick=PatternPick(name, times, picked)))


def pick_location(st: State, world: World, label: str) -> Step[None]:
    """Give the armed pattern its next location; it is added once it has all it takes."""
    pick = st.pattern_pick
    if pick is None:
        raise SpecError("pattern", "location", "choose a pattern first")
    label = label.strip()
    parse(label)
    locations = (*pick.locations, label)
    most = patterns.pattern(pick.name).arity[1]
    if most is not None and len(locations) == most:
        return add_pattern(st, world, pick.name, list(locations), pick.times)
    return Step(edit(st, world, pattern_pick=PatternPick(pick.name, pick.times, locations)))


def finish_pattern(st: State, world: World) -> Step[None]:
    """Add the armed pattern with the locations picked so far."""
    pick = st.pattern_pick
    if pick is None:
        raise SpecError("pattern", "", "choose a pattern first")
    return add_pattern(st, world, pick.name, list(pick.locations), pick.times)


UPDATES = (add_pattern, arm_pattern, pick_location, finish_pattern)
"""The Patterns control's intents."""
