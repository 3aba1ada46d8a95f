"""Clicks and drags on the map, read as the current mode reads them (the report's gestures).

Each is an update ``f(st, world, **arguments) -> Step`` (:mod:`~eltlvis_web.session.step`) that
becomes the update of its mode's intent (what it hits is read by :mod:`~eltlvis_web.session.hits`).
A drag in the browser is three session calls, ``press``, ``drag_to`` (as the pointer moves) and
``release``, by pointer (one per browser); what the press starts is :func:`read_press`'s plain
reading of the mode and what lies under it, a :class:`Drag`.

>>> world, st = World(), State()
>>> for x, y in [(0.0, 0.0), (1.0, 0.0), (0.0, 0.0), (1.0, 0.0)]:
...     st = click(st, world, x, y).state   # two new nodes; select q0, then toggle the edge q0-q1
>>> [(e.u, e.v) for e in st.roadmap.edges]
[('q0', 'q1')]
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

from eltlvis_web.session.hits import node_at, spec_edge_at, spec_node_at
from eltlvis_web.session.ltl_mode import add_spec_edge, add_spec_node, move_spec_node, select_spec_edge, select_spec_node
from eltlvis_web.session.pattern_picks import location_label, pick_location
from eltlvis_web.session.roadmap_mode import add_node, move_node, toggle_edge
from eltlvis_web.session.sketch_mode import sketch
from eltlvis_web.session.state import Mode, Point, State
from eltlvis_web.session.step import Step, World, edit
from eltlvis_web.session.team_mode import add_robot, remove_robot


TOLD = {"node": "moving", "spec": "drags"}
"""What listeners hear when a drag of this kind moves or ends (the other kinds: their intents' changes)."""


@dataclass(frozen=True)
class Drag:
    """A drag in progress, as its press was read (:func:`read_press`).

    ``kind``: ``"stroke"`` (Sketch mode: a stroke), ``"node"`` (Roadmap mode: roadmap node
    ``node`` follows the pointer), ``"spec"`` (LTL mode: an edge out of graph node ``node``, or
    its move) or ``"push"`` (a live run: the robot is pushed). ``start``: where it holds (the
    node's centre, else the press); ``at``: the pointer, ``None`` until it moves.
    """

    kind: Literal["stroke", "node", "spec", "push"]
    start: Point
    node: str | None = None
    at: Point | None = None

    @property
    def moving(self) -> tuple[str, float, float] | None:
        """``(node, x, y)``: the roadmap node this drag moves and where it is now, or ``None``."""
        if self.kind == "node" and self.node is not None and self.at is not None:
            return (self.node, *self.at)
        return None


def read_press(mode: Mode, point: Point, *, on_robot: bool | None, node: tuple[str, Point] | None,
               spec_node: tuple[str, Point] | None) -> Drag | None:
    """What a press at ``point`` starts: in a live run (``on_robot`` not ``None``) a push when it
    is on the robot, else nothing; in LTL mode an edge from the graph node under it (``spec_node``
    = its id and centre); in Sketch mode a stroke, from the centre of the roadmap node under it
    (``node``) if any; in Roadmap mode a move of the node under it. ``None``: nothing to drag.

    >>> read_press("sketch", (0.1, 0.0), on_robot=None, node=("q0", (0.0, 0.0)), spec_node=None)
    Drag(kind='stroke', start=(0.0, 0.0), node=None, at=None)
    >>> read_press("roadmap", (0.1, 0.0), on_robot=None, node=None, spec_node=None) is None
    True
    """
    if on_robot is not None:
        return Drag("push", point) if on_robot else None
    if mode == "ltl":
        return Drag("spec", spec_node[1], spec_node[0]) if spec_node is not None else None
    if mode == "sketch":
        return Drag("stroke", node[1] if node is not None else point)
    return Drag("node", node[1], node[0]) if node is not None else None


def click(st: State, world: World, x: float, y: float) -> Step[None]:
    """A click on the map at (x, y) metres, as the current mode reads it.

    Roadmap mode (the report's Fig. 2): on empty map a new node; on a node, select it; on
    another node while one is selected, add or remove the edge between them; on the selected
    node, unselect it. Sketch mode: on empty map a new node. LTL mode: on empty map a new
    graph node labelled from the nearest roadmap node; on a graph node or an edge's operator
    label, select it; while a mission pattern is armed, on a roadmap node, give the pattern
    that location. In any mode, while robots are being placed (the Robots tab), a click
    on a roadmap node puts a robot there or takes the one standing there away.
    """
    hit = node_at(st, world, x, y)
    if st.robot_pick and hit is not None:
        standing = next((name for name, at in st.robots if at == hit), None)
        return _without_result(add_robot(st, world, hit) if standing is None else remove_robot(st, world, standing))
    if st.mode == "ltl" and st.pattern_pick is not None and hit is not None:
        return pick_location(st, world, location_label(st, hit))
    if st.mode == "ltl":
        graph_node = spec_node_at(st, world, x, y)
        edge = spec_edge_at(st, world, x, y) if graph_node is None else None
        if graph_node is not None:
            return select_spec_node(st, world, graph_node)
        if edge is not None:
            return select_spec_edge(st, world, *edge)
        return _without_result(add_spec_node(st, world, x, y))
    if st.mode == "sketch":
        return Step(st) if hit is not None else _without_result(add_node(st, world, x, y))
    if hit is None:
        added = add_node(st, world, x, y)
        return Step(edit(added.state, world, selected=None), added.effects)
    if st.selected is None:
        return Step(edit(st, world, selected=hit))
    if st.selected == hit:
        return Step(edit(st, world, selected=None))
    return toggle_edge(st, world, st.selected, hit)


def drag(st: State, world: World, x0: float, y0: float, x1: float, y1: float) -> Step[None]:
    """A finished drag from (x0, y0) to (x1, y1), as the current mode reads it.

    Roadmap mode: a drag that starts on a node moves it. LTL mode: from a graph node onto
    another (or onto itself) adds an edge with the default label; onto empty map moves it.
    Sketch mode: the drag is a stroke (see :func:`~eltlvis_web.session.sketch_mode.sketch`).
    """
    if st.mode == "roadmap":
        hit = node_at(st, world, x0, y0)
        return move_node(st, world, hit, x1, y1) if hit is not None else Step(st)
    if st.mode == "ltl":
        graph_node = spec_node_at(st, world, x0, y0)
        if graph_node is None:
            return Step(st)
        target = spec_node_at(st, world, x1, y1)
        if target is None:
            return move_spec_node(st, world, graph_node, x1, y1)
        return add_spec_edge(st, world, graph_node, target)
    return _without_result(sketch(st, world, [[x0, y0], [x1, y1]]))


def _without_result(step: Step[Any]) -> Step[None]:
    return Step(step.state, step.effects)


UPDATES = (click, drag)
"""The gestures."""
