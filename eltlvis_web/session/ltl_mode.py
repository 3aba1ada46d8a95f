"""LTL mode's update functions: edit the green/red LTLvis graph, pick edge operators, or type a formula.

Each is an update ``f(st, world, **arguments) -> Step`` (:mod:`~eltlvis_web.session.step`). A
hand edit of the graph ends the default specification of the sketches (:func:`default_spec`
brings it back).

>>> from eltlvis_web.session.derive import spec_formula
>>> world = World()
>>> a = add_spec_node(State(), world, 0.0, 0.0, "a")
>>> b = add_spec_node(a.state, world, 1.0, 0.0, "b")
>>> st = add_spec_edge(b.state, world, a.result, b.result).state
>>> spec_formula(st)
('a & F b', '')
"""

from __future__ import annotations

import math

from planner import ltlvis
from planner.errors import SpecError
from planner.ltl import parse

from eltlvis_web.session import derive
from eltlvis_web.session.hits import nearest_node
from eltlvis_web.session.state import State
from eltlvis_web.session.step import Step, World, edit

def _spec(st: State) -> ltlvis.SpecGraph:
    return st.spec if st.spec is not None else ltlvis.SpecGraph()


def _edited(st: State, world: World, graph: ltlvis.SpecGraph, **changes: object) -> Step[None]:
    return Step(edit(st, world, spec=graph, spec_auto=False, **changes))


def add_spec_node(st: State, world: World, x: float, y: float, label: str | None = None,
                  color: str = "green") -> Step[str]:
    """Add a green or red graph node at (x, y); its label defaults to the propositions of the
    nearest roadmap node (``true`` on an empty roadmap). The first node is the start v0."""
    if not (math.isfinite(x) and math.isfinite(y)):
        raise SpecError("graph node", f"({x}, {y})", "coordinates must be finite numbers")
    if label is None:
        near = nearest_node(st, x, y)
        label = " & ".join(st.roadmap.node(near).props) if near is not None else "true"
    graph = ltlvis.add_node(_spec(st), label, float(x), float(y), color)  # type: ignore[arg-type]
    new_id = graph.nodes[-1].id
    return Step(_edited(st, world, graph, spec_selected=("node", new_id)).state, result=new_id)


def move_spec_node(st: State, world: World, id: str, x: float, y: float) -> Step[None]:
    """Move a graph node (its position does not change the formula)."""
    return _edited(st, world, ltlvis.move_node(_spec(st), id, float(x), float(y)))


def set_spec_node(st: State, world: World, id: str, label: str | None = None, color: str | None = None,
                  start: bool = False) -> Step[None]:
    """Change a graph node's label (a formula, usually one proposition), colour or make it v0."""
    graph = _spec(st)
    graph.node(id)
    if label is not None:
        graph = ltlvis.set_node_label(graph, id, label)
    if color is not None:
        if color not in ("green", "red"):
            raise SpecError("colour", repr(color), "a graph node is green (visit) or red (avoid)")
        graph = ltlvis.set_node_color(graph, id, color)  # type: ignore[arg-type]
    if start:
        graph = ltlvis.set_start(graph, id)
    return _edited(st, world, graph)


def remove_spec_node(st: State, world: World, id: str) -> Step[None]:
    """Delete a graph node and its edges."""
    return _edited(st, world, ltlvis.remove_node(_spec(st), id), spec_selected=None)


def add_spec_edge(st: State, world: World, u: str, v: str) -> Step[None]:
    """Add the edge u→v with the default label (into green "then, later", into red "and never")."""
    return _edited(st, world, ltlvis.add_edge(_spec(st), u, v), spec_selected=("edge", (u, v)))


def remove_spec_edge(st: State, world: World, u: str, v: str) -> Step[None]:
    """Delete the edge u→v."""
    return _edited(st, world, ltlvis.remove_edge(_spec(st), u, v), spec_selected=None)


def set_edge_ops(st: State, world: World, u: str, v: str, bo1: str, bo2: str | None, to2: str | None,
                 to1: str | None) -> Step[None]:
    """Set the four operators Λ(u→v) = (BO1, BO2, TO2, TO1); ``None`` is ε. A label the
    flowchart forbids raises ``SpecError`` naming the rule."""
    return _edited(st, world, ltlvis.set_edge_ops(_spec(st), u, v, (bo1, bo2, to2, to1)))


def select_spec_node(st: State, world: World, id: str | None) -> Step[None]:
    """Select a graph node for editing (``None`` clears the selection)."""
    if id is None:
        return Step(edit(st, world, spec_selected=None))
    _spec(st).node(id)
    return Step(edit(st, world, spec_selected=("node", id)))


def select_spec_edge(st: State, world: World, u: str, v: str) -> Step[None]:
    """Select the edge u→v for editing its operators."""
    _spec(st).edge(u, v)
    return Step(edit(st, world, spec_selected=("edge", (u, v))))


def default_spec(st: State, world: World) -> Step[None]:
    """Go back to the default specification built from the sketches (the report's Fig. 6)."""
    return Step(edit(st, world, spec_auto=True, spec_selected=None, spec=derive.default_spec(st)))


def set_formula(st: State, world: World, text: str) -> Step[None]:
    """Use a typed LTL formula instead of the graph's (``""`` goes back to the graph).

    A formula that does not parse raises ``FormulaSyntaxError`` with the column; the graph
    and the previous formula stay."""
    text = text.strip()
    if text:
        parse(text)
    return Step(edit(st, world, formula_text=text))


UPDATES = (add_spec_node, move_spec_node, set_spec_node, remove_spec_node, add_spec_edge, remove_spec_edge,
           set_edge_ops, select_spec_node, select_spec_edge, default_spec, set_formula)
"""LTL mode's intents."""
