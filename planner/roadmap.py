"""The roadmap: the user's graph of places on the map (the report's ``.spc`` file, docs/design/contracts.md).

Nodes have an id, a position in map metres and the propositions that hold there (``h(q)`` of
the report's TS definition; by default the node's own id). Edges are undirected; an edge's
weight defaults to its Euclidean length (docs/design/algorithms.md §1).

>>> rm = Roadmap.model_validate({"format": "eltlvis-roadmap", "version": 1,
...     "nodes": [{"id": "q0", "x": 0, "y": 0}, {"id": "q1", "x": 3, "y": 4}],
...     "edges": [{"u": "q0", "v": "q1"}]})
>>> rm.start, rm.node("q1").props, rm.weight("q0", "q1")
('q0', ('q1',), 5.0)
"""

from __future__ import annotations

import math
import re
from typing import ClassVar, Literal

import networkx as nx
from pydantic import Field, field_validator, model_validator

from planner.errors import RoadmapError
from planner.io.fileformat import FileModel, LocatedError, Part
from planner.ltl.formula import RESERVED_NAMES

IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")
MAX_IDENTIFIER = 100
"""The longest node id or proposition name: each is drawn as a label (a million letters made the
picture a 448-megapixel image) and quoted in messages."""


def check_identifier(name: str, kind: str) -> str:
    """Return ``name`` if it is a valid node id / proposition name, else raise ``ValueError``.

    >>> check_identifier("q" * 101, "node id")
    Traceback (most recent call last):
    ...
    ValueError: bad node id 'qqqqqqqqqqqqqqqqqqqqqqqqqqqqqq…' (101 characters): at most 100 characters
    """
    if not isinstance(name, str):
        raise ValueError(f"bad {kind}: a text, got {type(name).__name__}")
    shown = repr(name) if len(name) <= 30 else f"{name[:30] + '…'!r} ({len(name)} characters)"
    if len(name) > MAX_IDENTIFIER:
        raise ValueError(f"bad {kind} {shown}: at most {MAX_IDENTIFIER} characters")
    if not IDENTIFIER.match(name):
        raise ValueError(
            f"bad {kind} {shown}: use letters, digits and '_', starting with a letter"
        )
    if name in RESERVED_NAMES:
        raise ValueError(f"bad {kind} {name!r}: it is an LTL keyword")
    return name


MAX_COORDINATE = 1e6
"""The largest coordinate magnitude (m): sums of edge lengths over any run stay finite."""
MAX_WEIGHT = 1e12
"""The largest edge weight: a run's cost (a sum of weights) stays finite."""


class Node(Part):
    """A roadmap node: a place the robot can be, with the propositions true there."""

    id: str
    x: float = Field(allow_inf_nan=False, ge=-MAX_COORDINATE, le=MAX_COORDINATE)
    y: float = Field(allow_inf_nan=False, ge=-MAX_COORDINATE, le=MAX_COORDINATE)
    props: tuple[str, ...] = None  # type: ignore[assignment]  # filled with (id,) when absent

    @field_validator("id")
    @classmethod
    def _id(cls, value: str) -> str:
        return check_identifier(value, "node id")

    @field_validator("props")
    @classmethod
    def _props(cls, value: tuple[str, ...] | None) -> tuple[str, ...] | None:
        if value is None:
            return None
        for name in value:
            check_identifier(name, "proposition")
        return tuple(dict.fromkeys(value))

    @model_validator(mode="after")
    def _default_props(self) -> "Node":
        if self.props is None:
            object.__setattr__(self, "props", (self.id,))
        return self


class Edge(Part):
    """An undirected roadmap edge; ``weight`` defaults to the Euclidean length."""

    u: str
    v: str
    weight: float | None = Field(default=None, gt=0, le=MAX_WEIGHT, allow_inf_nan=False)


class MapRef(Part):
    """The map image a roadmap was drawn on, with its hash so a changed image can be noticed."""

    image: str
    sha256: str = ""
    resolution: float = Field(default=0.01, gt=0, allow_inf_nan=False)
    origin: tuple[float, float] = (0.0, 0.0)

    @field_validator("origin")
    @classmethod
    def _finite_origin(cls, value: tuple[float, float]) -> tuple[float, float]:
        if not all(math.isfinite(c) for c in value):
            raise ValueError("origin must be finite numbers")
        return value


class Roadmap(FileModel):
    """A roadmap file: nodes, undirected edges, start node and the map it belongs to."""

    FORMAT: ClassVar[str] = "eltlvis-roadmap"
    ERROR: ClassVar[type[RoadmapError]] = RoadmapError
    WHAT: ClassVar[str] = "roadmap"

    format: Literal["eltlvis-roadmap"] = "eltlvis-roadmap"
    version: int = 1
    map: MapRef | None = None
    nodes: tuple[Node, ...] = ()
    edges: tuple[Edge, ...] = ()
    start: str | None = None
    clearance: float | None = Field(default=None, ge=0, allow_inf_nan=False)
    """Metres every node and edge keeps from anything not free on the map: the robot's radius plus a
    margin (``planner.maps.clearance``; absent: its default, 0.25 m)."""

    @model_validator(mode="after")
    def _check_graph(self) -> "Roadmap":
        first_at: dict[str, int] = {}
        for i, node in enumerate(self.nodes):
            if node.id in first_at:
                raise LocatedError(
                    f"nodes[{i}].id", f"duplicate node id {node.id!r} (first at nodes[{first_at[node.id]}])"
                )
            first_at[node.id] = i
        seen: dict[frozenset[str], int] = {}
        for i, edge in enumerate(self.edges):
            for end in ("u", "v"):
                if getattr(edge, end) not in first_at:
                    raise LocatedError(f"edges[{i}].{end}", f"unknown node {getattr(edge, end)!r}")
            if edge.u == edge.v:
                raise LocatedError(
                    f"edges[{i}]", "an edge joins two different nodes (waiting in place is always allowed)"
                )
            key = frozenset((edge.u, edge.v))
            if key in seen:
                raise LocatedError(f"edges[{i}]", f"duplicate edge {edge.u}-{edge.v} (first at edges[{seen[key]}])")
            seen[key] = i
        if self.start is not None and self.start not in first_at:
            raise LocatedError("start", f"unknown node {self.start!r}")
        if self.start is None and self.nodes:
            object.__setattr__(self, "start", self.nodes[0].id)
        return self

    @property
    def ids(self) -> tuple[str, ...]:
        """Node ids in file order."""
        return tuple(node.id for node in self.nodes)

    def node(self, node_id: str) -> Node:
        """The node with this id; ``RoadmapError`` if there is none."""
        for node in self.nodes:
            if node.id == node_id:
                return node
        raise RoadmapError("roadmap", f"node {node_id!r}", "no such node")

    def weight(self, u: str, v: str) -> float:
        """The weight of edge u–v: its ``weight`` or else its Euclidean length in metres."""
        for edge in self.edges:
            if {edge.u, edge.v} == {u, v}:
                if edge.weight is not None:
                    return edge.weight
                a, b = self.node(u), self.node(v)
                return math.hypot(a.x - b.x, a.y - b.y)
        raise RoadmapError("roadmap", f"edge {u}-{v}", "no such edge")

    def graph(self) -> nx.Graph:
        """A networkx view: node attributes ``x``, ``y``, ``props``; edge attribute ``weight``."""
        g = nx.Graph()
        for node in self.nodes:
            g.add_node(node.id, x=node.x, y=node.y, props=node.props)
        for edge in self.edges:
            a, b = g.nodes[edge.u], g.nodes[edge.v]
            w = edge.weight if edge.weight is not None else math.hypot(a["x"] - b["x"], a["y"] - b["y"])
            g.add_edge(edge.u, edge.v, weight=w)
        return g

    def replace(self, **changes: object) -> "Roadmap":
        """A validated copy with some fields changed (roadmaps are immutable)."""
        data = self.model_dump(exclude_none=True)
        data.update(changes)
        return Roadmap.model_validate(data)
