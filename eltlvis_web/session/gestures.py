"""Clicks and drags on the map, read as the current mode reads them (the report's gestures).

Mixed into :class:`~eltlvis_web.session.Session`: each gesture becomes the intent of its mode.
A drag in the browser is three calls, :meth:`GestureIntents.press`, :meth:`GestureIntents.drag_to`
(as the pointer moves) and :meth:`GestureIntents.release`, by pointer (one per browser); what
the press starts is :func:`read_press`'s plain reading of the mode and what lies under it, a
:class:`Drag`. The drags in progress are :attr:`GestureIntents.drags`; listeners hear
``"moving"`` when a dragged roadmap node moves or is let go (:attr:`GestureIntents.moving`) and
``"drags"`` when an LTLvis edge being dragged out does, so that the binding draws the preview.

>>> from eltlvis_web.session import Session
>>> s = Session()
>>> s.click(0.0, 0.0); s.click(1.0, 0.0)     # two new nodes
>>> s.click(0.0, 0.0); s.click(1.0, 0.0)     # select q0, then toggle the edge q0-q1
>>> [(e.u, e.v) for e in s.state.roadmap.edges]
[('q0', 'q1')]
>>> s.press(1, 1.0, 0.0); s.drag_to(1, 1.5, 0.5); s.drags[1].moving
Drag(kind='node', start=(1.0, 0.0), node='q1', at=None)
('q1', 1.5, 0.5)
>>> s.release(1, 1.5, 0.5); s.state.roadmap.node("q1").x, s.drags
(1.5, {})
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Literal

from eltlvis_web.session.intents import IntentMachine, action
from eltlvis_web.session.state import Mode, Point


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


class GestureIntents(IntentMachine):
    """The click and drag intents of a :class:`~eltlvis_web.session.Session`."""

    def __init__(self) -> None:
        super().__init__()
        self.drags: dict[int, Drag] = {}
        """The drags in progress, by pointer (a browser)."""

    @action
    def click(self, x: float, y: float) -> None:
        """A click on the map at (x, y) metres, as the current mode reads it.

        Roadmap mode (the report's Fig. 2): on empty map a new node; on a node, select it; on
        another node while one is selected, add or remove the edge between them; on the selected
        node, unselect it. Sketch mode: on empty map a new node. LTL mode: on empty map a new
        graph node labelled from the nearest roadmap node; on a graph node or an edge's operator
        label, select it; while a mission pattern is armed, on a roadmap node, give the pattern
        that location. In any mode, while robots are being placed (the Robots tab), a click
        on a roadmap node puts a robot there or takes the one standing there away.
        """
        st = self._state
        if st.robot_pick:
            place = self.node_at(x, y)
            if place is not None:
                standing = next((name for name, at in st.robots if at == place), None)
                if standing is None:
                    self.add_robot(place)
                else:
                    self.remove_robot(standing)
                return
        if st.mode == "ltl" and st.pattern_pick is not None:
            place = self.node_at(x, y)
            if place is not None:
                self.pick_location(self.location_label(place))
                return
        if st.mode == "ltl":
            hit = self.spec_node_at(x, y)
            edge = self.spec_edge_at(x, y) if hit is None else None
            if hit is not None:
                self.select_spec_node(hit)
            elif edge is not None:
                self.select_spec_edge(*edge)
            else:
                self.add_spec_node(x, y)
            return
        hit = self.node_at(x, y)
        if st.mode == "sketch":
            if hit is None:
                self.add_node(x, y)
            return
        if hit is None:
            self.add_node(x, y)
            self._set(selected=None)
        elif st.selected is None:
            self._set(selected=hit)
        elif st.selected == hit:
            self._set(selected=None)
        else:
            self.toggle_edge(st.selected, hit)

    @action
    def drag(self, x0: float, y0: float, x1: float, y1: float) -> None:
        """A finished drag from (x0, y0) to (x1, y1), as the current mode reads it.

        Roadmap mode: a drag that starts on a node moves it. LTL mode: from a graph node onto
        another (or onto itself) adds an edge with the default label; onto empty map moves it.
        Sketch mode: the drag is a stroke (see :meth:`sketch`).
        """
        st = self._state
        if st.mode == "roadmap":
            hit = self.node_at(x0, y0)
            if hit is not None:
                self.move_node(hit, x1, y1)
        elif st.mode == "ltl":
            hit = self.spec_node_at(x0, y0)
            if hit is None:
                return
            target = self.spec_node_at(x1, y1)
            if target is None:
                self.move_spec_node(hit, x1, y1)
            else:
                self.add_spec_edge(hit, target)
        else:
            self.sketch([(x0, y0), (x1, y1)])

    @property
    def moving(self) -> tuple[str, float, float] | None:
        """The roadmap node being dragged and where the pointer has it now (:attr:`Drag.moving`), or ``None``."""
        return next((d.moving for d in list(self.drags.values()) if d.moving is not None), None)

    def press(self, pointer: int, x: float, y: float) -> Drag | None:
        """``pointer`` presses at (x, y) and starts to drag: what that starts (:func:`read_press`;
        a stroke begins at once). Not recorded: :meth:`release` does the recorded intent."""
        with self._lock:
            st = self._state
            hit = self.node_at(x, y) if st.mode != "ltl" else None
            spec_hit = self.spec_node_at(x, y) if st.mode == "ltl" else None
            node = (hit, (st.roadmap.node(hit).x, st.roadmap.node(hit).y)) if hit is not None else None
            spec_node = (spec_hit, (st.spec.node(spec_hit).x, st.spec.node(spec_hit).y)) if spec_hit is not None else None
            drag = read_press(st.mode, (float(x), float(y)), on_robot=self.robot_at(x, y) if self.live is not None else None,
                              node=node, spec_node=spec_node)
            self.drags.pop(pointer, None)
            if drag is not None:
                self.drags[pointer] = drag
                if drag.kind == "stroke":
                    self.begin_stroke(*drag.start)
            return drag

    def drag_to(self, pointer: int, x: float, y: float) -> None:
        """``pointer``'s drag is at (x, y) now: a stroke grows (its best matching path follows), a
        dragged node or LTLvis edge follows the pointer (listeners hear :data:`TOLD`)."""
        with self._lock:
            drag = self.drags.get(pointer)
            if drag is None:
                return
            self.drags[pointer] = dataclasses.replace(drag, at=(float(x), float(y)))
            if drag.kind == "stroke":
                self.extend_stroke(x, y)
            elif drag.kind in TOLD:
                self._touch(TOLD[drag.kind])

    def release(self, pointer: int, x: float | None = None, y: float | None = None) -> None:
        """``pointer`` lets go at (x, y) (``None``: off the map): the drag ends as its intent. A
        stroke becomes a sketch; a node moves (:meth:`move_node`); an LTLvis drag is a
        :meth:`drag` from its node (an edge, or a move); a pushed live robot is put down
        (:meth:`push_robot`). Released off the map, a stroke ends where it got to and nothing
        else happens."""
        with self._lock, self.batch():
            drag = self.drags.pop(pointer, None)
            if drag is None:
                return
            point = (x, y) if x is not None and y is not None else None
            try:
                if drag.kind == "stroke":
                    if point is not None and self.stroke:
                        self.extend_stroke(*point)
                    self.end_stroke()
                elif point is None:
                    return
                elif drag.kind == "push":
                    self.push_robot(*point)
                elif drag.kind == "spec":
                    self.drag(*drag.start, *point)
                elif drag.node in self._state.roadmap.ids:
                    self.move_node(drag.node, *point)
            finally:
                if drag.kind in TOLD:
                    self._touch(TOLD[drag.kind])

    def place_edge_labels(self, placed: dict[tuple[str, str], Point]) -> None:
        """Where the browser drew each LTLvis edge's operators (map metres), once it placed the
        labels apart: a click there selects the edge (:meth:`spec_edge_at`). Not recorded: it
        follows the view. It takes no lock (one assignment): the binding tells it while it draws,
        which may be while an intent runs."""
        self.edge_labels = dict(placed)
