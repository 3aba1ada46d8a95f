"""Roadmap mode's update functions (the report's Fig. 2): nodes, edges, propositions, the start node.

Each is an update ``f(st, world, **arguments) -> Step`` (:mod:`~eltlvis_web.session.step`): it
checks what it changes and raises :class:`~planner.errors.RoadmapError` otherwise; nodes and edges
are checked against the clearance of ``world.map`` when there is one.

>>> from eltlvis_web.session.step import World
>>> world = World()
>>> step = add_node(State(), world, 0.0, 0.0); step.result
'q0'
>>> step = add_node(step.state, world, 1.0, 0.0, id="door"); step.result
'door'
>>> st = toggle_edge(step.state, world, "q0", "door").state
>>> [(e.u, e.v) for e in st.roadmap.edges]
[('q0', 'door')]
"""

from __future__ import annotations

import math
import numbers
from typing import Any

from planner.errors import RoadmapError
from planner.maps.autoroadmap import auto_roadmap as build_roadmap
from planner.maps.clearance import check_edge, check_node, roadmap_clearance
from planner.roadmap import Edge, Node, Roadmap, check_identifier

from eltlvis_web.session.intents import SessionError
from eltlvis_web.session.state import State
from eltlvis_web.session.step import Notice, Step, World, edit


SPACING_RANGE = (0.05, 50.0)
"""The auto roadmap's grid spacing (m), on the server as in the panel: a finer grid of a
building's free space has tens of thousands of nodes."""


def _check_inside(world: World, x: float, y: float, what: str) -> None:
    if not (_finite(x) and _finite(y)):
        raise RoadmapError(what, f"({x}, {y})", "coordinates must be finite numbers")
    if world.map is None:
        return
    x0, y0, x1, y1 = world.map.bounds
    if not (x0 <= x <= x1 and y0 <= y <= y1):
        raise RoadmapError(
            what, f"({x:.2f}, {y:.2f})", f"outside the map ({x0:.2f}..{x1:.2f} m x {y0:.2f}..{y1:.2f} m)"
        )


def _check_drivable(st: State, world: World, node: Node, edges: tuple[Edge, ...] = ()) -> None:
    """Refuse a node the robot does not fit on, or edges of it that pass too close to an
    obstacle (:mod:`planner.maps.clearance`, with the numbers); nothing to check without a map."""
    if world.map is None:
        return
    rm = st.roadmap
    need = roadmap_clearance(rm)
    check_node(world.map, node, need)
    for edge in edges:
        u, v = (node if end == node.id else rm.node(end) for end in (edge.u, edge.v))
        check_edge(world.map, u, v, need)


def _new_id(st: State) -> str:
    ids = set(st.roadmap.ids)
    n = len(ids)
    while f"q{n}" in ids:
        n += 1
    while n > 0 and f"q{n - 1}" not in ids:
        n -= 1
    return f"q{n}"


def add_node(st: State, world: World, x: float, y: float, id: str | None = None) -> Step[str]:
    """Add a roadmap node at (x, y) metres; its id defaults to the next free ``q<n>``."""
    _check_inside(world, x, y, "node")
    rm = st.roadmap
    node_id = id if id is not None else _new_id(st)
    try:
        check_identifier(node_id, "node id")
    except ValueError as exc:
        raise RoadmapError("node", repr(node_id), str(exc)) from None
    if node_id in rm.ids:
        raise RoadmapError("node", repr(node_id), "a node with this id exists already")
    node = Node(id=node_id, x=x, y=y)
    _check_drivable(st, world, node)
    return Step(edit(st, world, roadmap=_edit(rm, nodes=rm.nodes + (node,))), result=node_id)


def move_node(st: State, world: World, id: str, x: float, y: float) -> Step[None]:
    """Move a roadmap node to (x, y) metres (edges without a set weight follow its length).

    The node and its edges are checked again at the new place (a move that breaks the
    clearance is refused, and the node stays where it was)."""
    _check_inside(world, x, y, "node")
    rm = st.roadmap
    old = rm.node(id)
    if old.x == x and old.y == y:
        return Step(st)
    moved = old.model_copy(update={"x": float(x), "y": float(y)})
    _check_drivable(st, world, moved, tuple(e for e in rm.edges if id in (e.u, e.v)))
    return Step(edit(st, world, roadmap=_edit(rm, nodes=tuple(moved if n.id == id else n for n in rm.nodes))))


def remove_node(st: State, world: World, id: str) -> Step[None]:
    """Delete a roadmap node and its edges."""
    rm = st.roadmap
    rm.node(id)
    return Step(edit(st, world, roadmap=_edit(
        rm,
        nodes=tuple(n for n in rm.nodes if n.id != id),
        edges=tuple(e for e in rm.edges if id not in (e.u, e.v)),
        start=None if rm.start == id else rm.start,
    )))


def rename_node(st: State, world: World, id: str, new_id: str) -> Step[None]:
    """Give a node a new id; propositions that were just the old id follow the new one."""
    rm = st.roadmap
    node = rm.node(id)
    if new_id == id:
        return Step(st)
    if new_id in rm.ids:
        raise RoadmapError("rename", repr(new_id), "a node with this id exists already")
    props = (new_id,) if node.props == (id,) else node.props
    try:
        renamed = Node(id=new_id, x=node.x, y=node.y, props=props)
    except ValueError as exc:
        raise RoadmapError("rename", repr(new_id), _pydantic_why(exc)) from None
    swap = {id: new_id}
    return Step(edit(
        st, world,
        roadmap=_edit(
            rm,
            nodes=tuple(renamed if n.id == id else n for n in rm.nodes),
            edges=tuple(Edge(u=swap.get(e.u, e.u), v=swap.get(e.v, e.v), weight=e.weight) for e in rm.edges),
            start=swap.get(rm.start, rm.start),
        ),
        selected=swap.get(st.selected, st.selected),
    ))


def set_node_props(st: State, world: World, id: str, props: list[str]) -> Step[None]:
    """Set the propositions true at a node (``h(q)``), e.g. ``["q3", "kitchen"]``."""
    rm = st.roadmap
    node = rm.node(id)
    try:
        changed = Node(id=id, x=node.x, y=node.y, props=tuple(props))
    except ValueError as exc:
        raise RoadmapError("propositions", f"node {id!r}", _pydantic_why(exc)) from None
    return Step(edit(st, world, roadmap=_edit(rm, nodes=tuple(changed if n.id == id else n for n in rm.nodes))))


def set_start(st: State, world: World, id: str) -> Step[None]:
    """Make ``id`` the robot's start node."""
    st.roadmap.node(id)
    return Step(edit(st, world, roadmap=_edit(st.roadmap, start=id)))


def add_edge(st: State, world: World, u: str, v: str, weight: float | None = None) -> Step[None]:
    """Join two nodes by an undirected edge (weight: its length unless given)."""
    rm = st.roadmap
    rm.node(u), rm.node(v)
    if u == v:
        raise RoadmapError("edge", f"{u}-{v}", "an edge joins two different nodes")
    if any({e.u, e.v} == {u, v} for e in rm.edges):
        raise RoadmapError("edge", f"{u}-{v}", "these nodes are joined already")
    try:
        edge = Edge(u=u, v=v, weight=weight)
    except ValueError as exc:
        raise RoadmapError("edge", f"{u}-{v}", _pydantic_why(exc)) from None
    if world.map is not None:
        check_edge(world.map, rm.node(u), rm.node(v), roadmap_clearance(rm))
    return Step(edit(st, world, roadmap=_edit(rm, edges=rm.edges + (edge,))))


def remove_edge(st: State, world: World, u: str, v: str) -> Step[None]:
    """Delete the edge between two nodes."""
    rm = st.roadmap
    kept = tuple(e for e in rm.edges if {e.u, e.v} != {u, v})
    if len(kept) == len(rm.edges):
        raise RoadmapError("edge", f"{u}-{v}", "no such edge")
    return Step(edit(st, world, roadmap=_edit(rm, edges=kept)))


def toggle_edge(st: State, world: World, u: str, v: str) -> Step[None]:
    """Add the edge u-v if it is missing, else remove it (the report's Fig. 2 gesture)."""
    if any({e.u, e.v} == {u, v} for e in st.roadmap.edges):
        return remove_edge(st, world, u, v)
    return add_edge(st, world, u, v)


def set_clearance(st: State, world: World, clearance: float) -> Step[None]:
    """Set the roadmap's clearance (metres: the robot's radius plus a margin). Nodes and edges
    that break the new value stay, drawn as breaches and left out of planning."""
    if not _finite(clearance) or clearance < 0:
        raise RoadmapError("clearance", repr(clearance), "must be a distance of at least 0 m")
    return Step(edit(st, world, roadmap=_edit(st.roadmap, clearance=float(clearance))))


def auto_roadmap(st: State, world: World, spacing: float | None = None, clearance: float | None = None) -> Step[None]:
    """Replace the roadmap by one built from the map's free space (a grid of ``spacing`` m)."""
    if world.map is None:
        raise SessionError("auto roadmap", "", "open a map first: the roadmap is built from its free space")
    low, high = SPACING_RANGE
    if spacing is not None and not low <= spacing <= high:
        raise SessionError("auto roadmap", f"spacing {spacing:g}", f"must be from {low:g} to {high:g} m (as in the panel)")
    if clearance is None:
        clearance = roadmap_clearance(st.roadmap)
    built = build_roadmap(world.map, spacing=spacing, clearance=clearance)
    notices = tuple(Notice(f"auto roadmap: {warning}") for warning in built.warnings)
    return Step(edit(st, world, roadmap=built.roadmap, selected=None), notices)


def select(st: State, world: World, id: str | None) -> Step[None]:
    """Select a roadmap node (``None`` clears the selection)."""
    if id is not None:
        st.roadmap.node(id)
    return Step(edit(st, world, selected=id))


UPDATES = (add_node, move_node, remove_node, rename_node, set_node_props, set_start, add_edge, remove_edge,
           toggle_edge, set_clearance, auto_roadmap, select)
"""Roadmap mode's intents."""


def _finite(value: Any) -> bool:
    """``value`` is a finite real number (a bool or a string is not)."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)


def _pydantic_why(exc: Exception) -> str:
    errors = getattr(exc, "errors", None)
    if callable(errors):
        return str(errors()[0]["msg"]).removeprefix("Value error, ")
    return str(exc)


def _edit(roadmap: Roadmap, **changes: Any) -> Roadmap:
    """``roadmap`` with some fields changed, without validating again what did not change.

    ``Roadmap.replace`` dumps and validates every node and edge (about 10 ms on a 1,000-node
    roadmap, on every click). The intents check what they change before calling this: new
    nodes and edges are built validated (``Node(...)``, ``Edge(...)``), ids are checked to be
    new, edge ends to exist and differ, edges to be new, coordinates to be finite. As the
    validator does, a roadmap without a start starts at its first node.

    >>> rm = _edit(Roadmap(), nodes=(Node(id="a", x=0, y=0),))
    >>> rm.start, rm == Roadmap.model_validate(rm.model_dump())
    ('a', True)
    """
    fields = {name: getattr(roadmap, name) for name in Roadmap.model_fields}
    fields.update(changes)
    if fields["start"] is None and fields["nodes"]:
        fields["start"] = fields["nodes"][0].id
    return Roadmap.model_construct(**fields)

