"""The LTLvis graphical language: a graph of green and red nodes becomes an LTL formula.

The report's §"Graphical Language for LTL" defines the specification graph
G = (V, E, v0, c, L, Λ, x) but not its translation; ``docs/design/ltlvis-language.md`` is
this project's exact definition, and this module implements it: the ``eltlvis-spec`` file
(:class:`SpecGraph`, docs/design/contracts.md), the allowed edge labels (the flowchart), the translation
:func:`to_formula`, the default specification of sketched paths, and small pure editing
functions for the interface (graphs are immutable; every edit returns a new, validated graph).

An edge label Λ(e) is the tuple ``(bo1, bo2, to2, to1)`` of operator names, ``None`` for ε.

>>> g = SpecGraph.model_validate({"format": "eltlvis-spec", "version": 1,
...     "nodes": [{"id": "n0", "label": "q0"}, {"id": "n1", "label": "q1"},
...               {"id": "n2", "label": "q2"}],
...     "start": "n0",
...     "edges": [{"u": "n0", "v": "n1", "bo1": "AND", "bo2": "IMPLIES", "to2": "NEXT"},
...               {"u": "n0", "v": "n2", "bo1": "AND", "bo2": "AND", "to2": "FUTURE"}]})
>>> to_formula(g)
'(q0 -> X q1) & (q0 & F q2)'
"""

from __future__ import annotations

import itertools
from typing import ClassVar, Literal, Mapping, Sequence

from pydantic import Field, ValidationInfo, field_validator, model_validator

from planner.budget import check
from planner.errors import FormulaSyntaxError, SpecError
from planner.io.fileformat import FileModel, LocatedError, Part
from planner.ltl.parser import parse
from planner.roadmap import Roadmap, check_identifier

Label = tuple[str, str | None, str | None, str | None]
"""An edge label Λ(e) = (BO1, BO2, TO2, TO1); ``None`` is ε."""

SLOTS = ("bo1", "bo2", "to2", "to1")
"""The four operator slots of an edge label, in the flowchart's order."""

DOMAINS: dict[str, tuple[str | None, ...]] = {
    "bo1": ("AND", "OR"),
    "bo2": ("AND", "OR", "IMPLIES", None),
    "to2": (None, "FUTURE", "ALWAYS", "NEXT", "UNTIL"),
    "to1": (None, "FUTURE", "ALWAYS"),
}
"""The operator set of each slot (docs/design/ltlvis-language.md, "The graph")."""

SYMBOL = {"AND": "&", "OR": "|", "IMPLIES": "->", "FUTURE": "F", "ALWAYS": "G", "NEXT": "X", "UNTIL": "U"}

DUPLICATE_PAIRS = {
    (None, "FUTURE"): ("FUTURE", None),
    (None, "ALWAYS"): ("ALWAYS", None),
    ("FUTURE", "FUTURE"): ("FUTURE", None),
    ("ALWAYS", "ALWAYS"): ("ALWAYS", None),
}
"""Rule 4: the refused (TO2, TO1) pairs, each with the allowed pair it duplicates."""

GREEN_DEFAULT: Label = ("AND", "AND", "FUTURE", None)
"""The label of a new edge into a green node: "then, later"."""
RED_DEFAULT: Label = ("AND", "AND", "ALWAYS", None)
"""The label of a new edge into a red node: "and never"."""

MAX_EXPANSIONS = 500
"""The most node expansions one translation may make (a node reached twice is expanded twice)."""
MAX_LABEL = 10_000
"""The longest label L(v) (as the panel's text fields): each is drawn as a label on the map."""

Color = Literal["green", "red"]


def _name(value: str | None) -> str:
    return "ε" if value is None else value


def operator_problem(slot: str, value: object) -> str:
    """Why ``value`` is not in the operator set of ``slot``; ``""`` if it is.

    >>> operator_problem("bo2", "XOR")
    "bo2 must be AND, OR, IMPLIES or null (ε), got 'XOR'"
    """
    if value in DOMAINS[slot]:
        return ""
    names = [v for v in DOMAINS[slot] if v is not None]
    if None in DOMAINS[slot]:
        choices = ", ".join(names) + " or null (ε)"
    else:
        choices = ", ".join(names[:-1]) + " or " + names[-1]
    got = "null" if value is None else repr(value)
    rule = "rule 1: " if slot == "bo1" else ""
    return f"{rule}{slot} must be {choices}, got {got}"


def rule_broken(label: Sequence[str | None]) -> str:
    """Why ``label`` is not an allowed edge label, naming the flowchart rule; ``""`` if allowed.

    >>> rule_broken(("AND", "AND", "FUTURE", None))
    ''
    >>> print(rule_broken(("AND", "AND", "UNTIL", None)))
    rule 2: bo2 is ε exactly when to2 is UNTIL (UNTIL is binary and takes the Boolean's place); got bo2=AND with to2=UNTIL
    """
    if len(label) != 4:
        return f"an edge label has four operators (bo1, bo2, to2, to1), got {len(label)}"
    for slot, value in zip(SLOTS, label):
        if value not in DOMAINS[slot]:
            return operator_problem(slot, value)
    _, bo2, to2, to1 = label
    if (bo2 is None) != (to2 == "UNTIL"):
        return (
            "rule 2: bo2 is ε exactly when to2 is UNTIL (UNTIL is binary and takes the Boolean's "
            f"place); got bo2={_name(bo2)} with to2={_name(to2)}"
        )
    if to2 == "UNTIL":
        if to1 not in (None, "ALWAYS"):
            return f"rule 3: with UNTIL, to1 is ε or ALWAYS; got to1={_name(to1)}"
        return ""
    if (to2, to1) in DUPLICATE_PAIRS:
        same = DUPLICATE_PAIRS[(to2, to1)]
        return (
            f"rule 4: (to2, to1) = ({_name(to2)}, {_name(to1)}) means the same as the allowed "
            f"({_name(same[0])}, {_name(same[1])}); use that"
        )
    return ""


def check_label(label: Sequence[str | None]) -> Label:
    """``label`` as a tuple if it is allowed, else :class:`SpecError` naming the rule it breaks."""
    why = rule_broken(label)
    if why:
        raise SpecError("edge label", "(" + ", ".join(map(_name, label)) + ")", why)
    return tuple(label)  # type: ignore[return-value]


def allowed_labels() -> tuple[Label, ...]:
    """The 52 allowed edge labels, in the order of the operator sets.

    >>> len(allowed_labels()), allowed_labels()[0]
    (52, ('AND', 'AND', None, None))
    """
    every = itertools.product(*(DOMAINS[slot] for slot in SLOTS))
    return tuple(label for label in every if not rule_broken(label))


def next_choices(partial: Mapping[str, str | None] | Sequence[str | None]) -> dict[str, tuple[str | None, ...]]:
    """For each slot ``partial`` leaves open, the values some allowed label completes it with.

    ``partial`` fixes some slots: a mapping ``{slot: value}`` or a tuple of the first values in
    flowchart order (bo1, bo2, to2, to1). The result keeps that order, so its first key is the
    next slot to choose; a slot gets ``()`` when the fixed values admit no allowed label.

    >>> next_choices(("AND", None))
    {'to2': ('UNTIL',), 'to1': (None, 'ALWAYS')}
    >>> next_choices({"to2": "NEXT"})["to1"]
    (None, 'FUTURE', 'ALWAYS')
    """
    if not isinstance(partial, Mapping) and len(partial) > len(SLOTS):
        raise SpecError("edge label", "choice", f"at most four operators, got {len(partial)}")
    fixed = dict(partial) if isinstance(partial, Mapping) else dict(zip(SLOTS, partial))
    for slot, value in fixed.items():
        if slot not in DOMAINS:
            raise SpecError("edge label", repr(slot), "unknown slot: the slots are bo1, bo2, to2, to1")
        if value not in DOMAINS[slot]:
            raise SpecError("edge label", slot, operator_problem(slot, value))
    matching = [
        label for label in allowed_labels()
        if all(label[SLOTS.index(slot)] == value for slot, value in fixed.items())
    ]
    return {
        slot: tuple(v for v in DOMAINS[slot] if any(label[i] == v for label in matching))
        for i, slot in enumerate(SLOTS) if slot not in fixed
    }


def complete_label(wanted: Sequence[str | None]) -> Label:
    """The allowed label that keeps each slot's ``wanted`` operator (flowchart order bo1, bo2,
    to2, to1) while the earlier slots allow it, and takes the first allowed one otherwise (what
    the edge editor does when one of its four dropdowns changes).

    >>> complete_label(("AND", None, "FUTURE", None))
    ('AND', None, 'UNTIL', None)
    >>> complete_label(("AND", "AND", None, None))
    ('AND', 'AND', None, None)
    """
    label: list[str | None] = []
    for slot, value in zip(SLOTS, wanted):
        choices = next_choices(tuple(label))[slot]
        label.append(value if value in choices else choices[0])
    return check_label(label)


TEMPORAL_PHRASES: dict[tuple[str | None, str | None], tuple[str, str]] = {
    (None, None): ("at the same time", "at the same time not"),
    ("FUTURE", None): ("later", "later not"),
    ("ALWAYS", None): ("always", "never"),
    ("NEXT", None): ("next", "next not"),
    ("ALWAYS", "FUTURE"): ("again and again", "again and again not"),
    ("FUTURE", "ALWAYS"): ("eventually forever", "eventually never again"),
    ("NEXT", "FUTURE"): ("after this step, later", "after this step, later not"),
    ("NEXT", "ALWAYS"): ("from the next step on, always", "from the next step on, never"),
    ("UNTIL", None): ("until", "until not"),
    ("UNTIL", "ALWAYS"): ("until, from then on always", "until, from then on never"),
}
"""How (TO2, TO1) reads, into a green node and into a red one."""


def explain(label: Sequence[str | None], color: Color = "green") -> str:
    """A short phrase for an edge label into a node of ``color``, for the interface.

    BO1 (how the edge's branch joins its siblings) is not part of the phrase.

    >>> explain(GREEN_DEFAULT), explain(RED_DEFAULT, "red")
    ('then, later', 'and never')
    >>> explain(("AND", "IMPLIES", "NEXT", None))
    'if so, next'
    """
    _, bo2, to2, to1 = check_label(label)
    temporal = TEMPORAL_PHRASES[(to2, to1)][color == "red"]
    if bo2 is None:
        return temporal
    if bo2 == "AND":
        connective = "then," if to2 in ("FUTURE", "NEXT") else "and"
    else:
        connective = {"OR": "or", "IMPLIES": "if so,"}[bo2]
    return f"{connective} {temporal}"


def default_label(color: Color) -> Label:
    """The label a new edge into a node of ``color`` gets: ``GREEN_DEFAULT`` or ``RED_DEFAULT``."""
    return RED_DEFAULT if color == "red" else GREEN_DEFAULT


class SpecNode(Part):
    """A node v: id, label L(v) (formula text), colour c(v) and map position x(v)."""

    id: str
    label: str
    color: Color = "green"
    x: float = Field(default=0.0, allow_inf_nan=False)
    y: float = Field(default=0.0, allow_inf_nan=False)

    @field_validator("id")
    @classmethod
    def _id(cls, value: str) -> str:
        return check_identifier(value, "node id")

    @field_validator("label")
    @classmethod
    def _label(cls, value: str) -> str:
        text = value.strip()
        if len(text) > MAX_LABEL:
            raise ValueError(f"a label is a formula of at most {MAX_LABEL:,} characters, got {len(text):,}")
        try:
            parse(text)
        except FormulaSyntaxError as exc:
            raise ValueError(f"not a formula: {exc.where}: {exc.why}") from None
        return text


class SpecEdge(Part):
    """A directed edge e = (u, v) with its label Λ(e); ``None`` (JSON ``null``) is ε."""

    u: str
    v: str
    bo1: Literal["AND", "OR"]
    bo2: Literal["AND", "OR", "IMPLIES"] | None = None
    to2: Literal["FUTURE", "ALWAYS", "NEXT", "UNTIL"] | None = None
    to1: Literal["FUTURE", "ALWAYS"] | None = None

    @field_validator(*SLOTS, mode="before")
    @classmethod
    def _operator(cls, value: object, info: ValidationInfo) -> object:
        why = operator_problem(str(info.field_name), value)
        if why:
            raise ValueError(why)
        return value

    @property
    def label(self) -> Label:
        """Λ(e) as a tuple (bo1, bo2, to2, to1)."""
        return (self.bo1, self.bo2, self.to2, self.to1)


class SpecGraph(FileModel):
    """The ``eltlvis-spec`` file: nodes, start node v0 and labelled edges (docs/design/contracts.md).

    An empty graph (no nodes, no start) is valid, so the interface can begin with one; it has
    no formula.
    """

    FORMAT: ClassVar[str] = "eltlvis-spec"
    ERROR: ClassVar[type[SpecError]] = SpecError
    WHAT: ClassVar[str] = "specification"

    format: Literal["eltlvis-spec"] = "eltlvis-spec"
    version: int = 1
    nodes: tuple[SpecNode, ...] = ()
    start: str | None = None
    edges: tuple[SpecEdge, ...] = ()

    @model_validator(mode="after")
    def _check_graph(self) -> "SpecGraph":
        first_at: dict[str, int] = {}
        for i, node in enumerate(self.nodes):
            if node.id in first_at:
                raise LocatedError(
                    f"nodes[{i}].id", f"duplicate node id {node.id!r} (first at nodes[{first_at[node.id]}])"
                )
            first_at[node.id] = i
        if self.start is None and self.nodes:
            raise LocatedError("start", "required: name the start node v0")
        if self.start is not None and self.start not in first_at:
            raise LocatedError("start", f"unknown node {self.start!r}")
        seen: dict[tuple[str, str], int] = {}
        for i, edge in enumerate(self.edges):
            for end in ("u", "v"):
                if getattr(edge, end) not in first_at:
                    raise LocatedError(f"edges[{i}].{end}", f"unknown node {getattr(edge, end)!r}")
            if (edge.u, edge.v) in seen:
                raise LocatedError(
                    f"edges[{i}]", f"duplicate edge {edge.u}→{edge.v} (first at edges[{seen[(edge.u, edge.v)]}])"
                )
            seen[(edge.u, edge.v)] = i
            why = rule_broken(edge.label)
            if why:
                raise LocatedError(f"edges[{i}]", why)
        return self

    def node(self, node_id: str) -> SpecNode:
        """The node with this id; :class:`SpecError` if there is none."""
        for node in self.nodes:
            if node.id == node_id:
                return node
        raise SpecError("specification", f"node {node_id!r}", "no such node")

    def edge(self, u: str, v: str) -> SpecEdge:
        """The edge u→v; :class:`SpecError` if there is none."""
        for edge in self.edges:
            if (edge.u, edge.v) == (u, v):
                return edge
        raise SpecError("specification", f"edge {u}→{v}", "no such edge")


def _rebuild(graph: SpecGraph, **changes: object) -> SpecGraph:
    data = {"nodes": graph.nodes, "start": graph.start, "edges": graph.edges}
    data.update(changes)
    return SpecGraph.model_validate(data)


def _fresh_id(graph: SpecGraph) -> str:
    used = {node.id for node in graph.nodes}
    k = len(graph.nodes)
    while f"n{k}" in used:
        k += 1
    return f"n{k}"


def add_node(
    graph: SpecGraph, label: str, x: float, y: float, color: Color = "green", node_id: str | None = None
) -> SpecGraph:
    """``graph`` with a new last node (id ``n<k>`` unless given); the first node becomes v0.

    >>> g = add_node(add_node(SpecGraph(), "q0", 0.3, 0.4), "obs", 1.0, 1.0, "red")
    >>> [n.id for n in g.nodes], g.start
    (['n0', 'n1'], 'n0')
    """
    new_id = node_id or _fresh_id(graph)
    node = {"id": new_id, "label": label, "color": color, "x": x, "y": y}
    return _rebuild(graph, nodes=graph.nodes + (node,), start=graph.start or new_id)


def _replace_node(graph: SpecGraph, node_id: str, **changes: object) -> SpecGraph:
    graph.node(node_id)
    nodes = tuple({**n.model_dump(), **changes} if n.id == node_id else n for n in graph.nodes)
    return _rebuild(graph, nodes=nodes)


def move_node(graph: SpecGraph, node_id: str, x: float, y: float) -> SpecGraph:
    """``graph`` with node ``node_id`` at (x, y)."""
    return _replace_node(graph, node_id, x=x, y=y)


def set_node_label(graph: SpecGraph, node_id: str, label: str) -> SpecGraph:
    """``graph`` with L(``node_id``) = ``label`` (formula text; refused if it does not parse)."""
    return _replace_node(graph, node_id, label=label)


def set_node_color(graph: SpecGraph, node_id: str, color: Color) -> SpecGraph:
    """``graph`` with c(``node_id``) = ``color``; existing edges keep their labels."""
    return _replace_node(graph, node_id, color=color)


def set_start(graph: SpecGraph, node_id: str) -> SpecGraph:
    """``graph`` with v0 = ``node_id``."""
    graph.node(node_id)
    return _rebuild(graph, start=node_id)


def remove_node(graph: SpecGraph, node_id: str) -> SpecGraph:
    """``graph`` without ``node_id`` and its edges; if it was v0, v0 becomes the first remaining node.

    >>> g = add_edge(add_node(add_node(SpecGraph(), "a", 0, 0), "b", 1, 0), "n0", "n1")
    >>> h = remove_node(g, "n0")
    >>> h.start, h.edges
    ('n1', ())
    """
    graph.node(node_id)
    nodes = tuple(n for n in graph.nodes if n.id != node_id)
    edges = tuple(e for e in graph.edges if node_id not in (e.u, e.v))
    start = graph.start if graph.start != node_id else (nodes[0].id if nodes else None)
    return _rebuild(graph, nodes=nodes, edges=edges, start=start)


def add_edge(graph: SpecGraph, u: str, v: str, label: Sequence[str | None] | None = None) -> SpecGraph:
    """``graph`` with a new last edge u→v; its label defaults to :func:`default_label` of v's colour."""
    ops = check_label(label) if label is not None else default_label(graph.node(v).color)
    edge = dict(zip(("u", "v", *SLOTS), (u, v, *ops)))
    return _rebuild(graph, edges=graph.edges + (edge,))


def remove_edge(graph: SpecGraph, u: str, v: str) -> SpecGraph:
    """``graph`` without the edge u→v."""
    graph.edge(u, v)
    return _rebuild(graph, edges=tuple(e for e in graph.edges if (e.u, e.v) != (u, v)))


def set_edge_ops(graph: SpecGraph, u: str, v: str, label: Sequence[str | None]) -> SpecGraph:
    """``graph`` with Λ(u→v) = ``label``; a label the flowchart forbids raises :class:`SpecError`."""
    graph.edge(u, v)
    ops = dict(zip(SLOTS, check_label(label)))
    edges = tuple({**e.model_dump(), **ops} if (e.u, e.v) == (u, v) else e for e in graph.edges)
    return _rebuild(graph, edges=edges)


def literal(node: SpecNode) -> str:
    """lit(v): the label, bracketed unless atomic, with ``!`` in front for a red node.

    >>> literal(SpecNode(id="n0", label="a | b", color="red"))
    '!(a | b)'
    """
    atomic = parse(node.label).op in ("ap", "true", "false")
    text = node.label if atomic else f"({node.label})"
    return "!" + text if node.color == "red" else text


def reachable(graph: SpecGraph) -> set[str]:
    """The ids of the nodes reachable from v0 along edges (v0 included)."""
    if graph.start is None:
        return set()
    seen, todo = {graph.start}, [graph.start]
    while todo:
        u = todo.pop()
        for edge in graph.edges:
            if edge.u == u and edge.v not in seen:
                seen.add(edge.v)
                todo.append(edge.v)
    return seen


def to_formula(graph: SpecGraph) -> str:
    """formula(G) of docs/design/ltlvis-language.md ("Translation"): LTL text in Spot / LTL2BA / spin syntax.

    T(v0) is followed by `` & F lit(v)`` (green) or `` & G lit(v)`` (red) for every node not
    reachable from v0, in creation order. The output never relies on operator precedence
    between binary operators (only on prefix operators binding tightest), and it always parses:
    a graph whose formula would nest deeper than the parser reads is refused.

    >>> g = add_node(add_node(SpecGraph(), "q0", 0, 0), "obs", 1, 1, "red")
    >>> to_formula(g), to_formula(add_edge(g, "n0", "n1"))
    ('q0 & G !obs', 'q0 & G !obs')
    """
    if graph.start is None:
        raise SpecError("specification", "nodes", "the graph is empty: add a start node first")
    lits = {node.id: literal(node) for node in graph.nodes}
    out: dict[str, list[SpecEdge]] = {node.id: [] for node in graph.nodes}
    for edge in graph.edges:
        out[edge.u].append(edge)
    budget = [MAX_EXPANSIONS]
    text, atomic = _translate(graph.start, frozenset(), lits, out, budget)
    seen = reachable(graph)
    rest = [node for node in graph.nodes if node.id not in seen]
    if rest and not atomic:
        text = f"({text})"
    for node in rest:
        text += f" & {'G' if node.color == 'red' else 'F'} {lits[node.id]}"
    try:
        parse(text)
    except FormulaSyntaxError as exc:
        raise SpecError(
            "specification", "graph", f"the formula cannot be planned ({exc.why}); shorten the longest chain of edges"
        ) from None
    return text


def _translate(
    v: str, stack: frozenset[str], lits: dict[str, str], out: dict[str, list[SpecEdge]], budget: list[int]
) -> tuple[str, bool]:
    """T(v, stack) and whether it is atomic (a bare literal)."""
    budget[0] -= 1
    if budget[0] < 0:
        raise SpecError(
            "specification", "graph",
            f"the formula would repeat nodes more than {MAX_EXPANSIONS} times (a node reached "
            "along several paths is written once per path); remove some edges",
        )
    if not out[v]:
        return lits[v], True
    parts: list[tuple[str, str]] = []
    written = 0
    for edge in out[v]:
        w = edge.v
        if w == v or w in stack:
            s, atomic = lits[w], True
        else:
            s, atomic = _translate(w, stack | {v}, lits, out, budget)
        operand = s if atomic else f"({s})"
        if edge.to1 is not None:
            operand = f"{SYMBOL[edge.to1]} {operand}"
        if edge.to2 == "UNTIL":
            f_e = f"{lits[v]} U {operand}"
        elif edge.to2 is None:
            f_e = f"{lits[v]} {SYMBOL[edge.bo2]} {operand}"  # type: ignore[index]
        else:
            f_e = f"{lits[v]} {SYMBOL[edge.bo2]} {SYMBOL[edge.to2]} {operand}"  # type: ignore[index]
        parts.append((edge.bo1, f_e))
        written += len(f_e) + 5
        check("spec", written)
    if len(parts) == 1:
        return parts[0][1], False
    acc = f"({parts[0][1]})"
    for i in range(1, len(parts)):
        if i >= 2 and parts[i][0] != parts[i - 1][0]:
            acc = f"({acc})"
        acc = f"{acc} {SYMBOL[parts[i][0]]} ({parts[i][1]})"
    return acc, False


def default_spec(paths: Sequence[Sequence[str]], roadmap: Roadmap) -> SpecGraph:
    """The default specification of matched sketches (docs/design/ltlvis-language.md, "Default specification").

    Each path (roadmap node ids, consecutive repeats collapsed) becomes a chain of green nodes
    joined by default edges, ``r0 & F (r1 & F (... & F rn))``; the first path's first node is v0
    and every later chain hangs off v0 as its own branch (joined by AND), skipping its first
    node when that is v0's. Labels are the roadmap node's propositions (several: their
    conjunction), positions the roadmap node's.

    >>> rm = Roadmap.model_validate({"format": "eltlvis-roadmap", "version": 1, "nodes": [
    ...     {"id": "q0", "x": 0, "y": 0}, {"id": "q1", "x": 1, "y": 0}, {"id": "q2", "x": 2, "y": 0}]})
    >>> to_formula(default_spec([["q0", "q1", "q2"]], rm))
    'q0 & F (q1 & F q2)'
    >>> to_formula(default_spec([["q0", "q1"], ["q2"]], rm))
    '(q0 & F q1) & (q0 & F q2)'
    """
    if not paths:
        raise SpecError("default specification", "paths", "no sketched path to start from")
    known = set(roadmap.ids)
    for k, path in enumerate(paths):
        if not path:
            raise SpecError("default specification", f"paths[{k}]", "the path visits no roadmap node")
        for i, node_id in enumerate(path):
            if node_id not in known:
                raise SpecError("default specification", f"paths[{k}][{i}]", f"unknown roadmap node {node_id!r}")
    nodes: list[dict[str, object]] = []
    edges: list[dict[str, object]] = []

    def chain_node(node_id: str) -> str:
        place = roadmap.node(node_id)
        spec_id = f"n{len(nodes)}"
        nodes.append({"id": spec_id, "label": " & ".join(place.props) or "true", "x": place.x, "y": place.y})
        return spec_id

    start = chain_node(paths[0][0])
    for path in paths:
        previous = start
        for node_id in path[1:] if path[0] == paths[0][0] else path:
            current = chain_node(node_id)
            edges.append(dict(zip(("u", "v", *SLOTS), (previous, current, *GREEN_DEFAULT))))
            previous = current
    return SpecGraph.model_validate({"nodes": nodes, "start": start, "edges": edges})


JOIN: Label = ("AND", "AND", None, None)
"""The label that joins a graph to another one: "and at the same time"."""


def _is_true(node: SpecNode) -> bool:
    return node.label == "true" and node.color == "green"


def conjoin(graph: SpecGraph, other: SpecGraph) -> SpecGraph:
    """``graph`` with ``other`` added beside it so that the formula is the conjunction of both.

    ``other``'s nodes get fresh ids. When v0 of ``graph`` is a green ``true`` node, ``other``'s
    start hangs off it by a new last :data:`JOIN` edge (an edge added last to v0 conjoins its
    branch with everything before it); if ``other``'s start is such a node too, with no edge
    into it and its branches joined by AND, its branches move to v0 instead and it goes.
    Otherwise a new green ``true`` start node gets a :data:`JOIN` edge to each of the two
    starts. Either way formula(result) ≡ formula(graph) & formula(other).

    >>> a = add_node(SpecGraph(), "q0", 0, 0)
    >>> b = add_edge(add_node(add_node(SpecGraph(), "true", 0, 1), "obs", 1, 1, "red"), "n0", "n1")
    >>> to_formula(conjoin(a, b))
    '(true & q0) & (true & (true & G !obs))'
    >>> to_formula(conjoin(b, b))
    '(true & G !obs) & (true & G !obs)'
    """
    if not other.nodes:
        return graph
    if not graph.nodes:
        return other
    root, theirs = graph.node(graph.start), other.node(other.start)  # type: ignore[arg-type]
    branches = [e for e in other.edges if e.u == theirs.id]
    merge = (
        _is_true(root) and _is_true(theirs) and all(e.v != theirs.id for e in other.edges)
        and all(e.bo1 == "AND" for e in branches[1:])
    )
    used = {node.id for node in graph.nodes}
    rename: dict[str, str] = {theirs.id: root.id} if merge else {}
    k = len(graph.nodes)
    for node in other.nodes:
        if node.id in rename:
            continue
        while f"n{k}" in used:
            k += 1
        rename[node.id] = f"n{k}"
        used.add(f"n{k}")
    nodes = list(graph.nodes) + [{**n.model_dump(), "id": rename[n.id]} for n in other.nodes if not (merge and n is theirs)]
    joined = dict(zip(("bo1", "bo2", "to2", "to1"), JOIN))
    edges = list(graph.edges)
    for e in other.edges:
        moved = {**e.model_dump(), "u": rename[e.u], "v": rename[e.v]}
        if merge and e.u == theirs.id:
            moved["bo1"] = "AND"
        edges.append(moved)
    if merge:
        return _rebuild(graph, nodes=nodes, edges=edges)
    if _is_true(root):
        edges.append({"u": root.id, "v": rename[theirs.id], **joined})
        return _rebuild(graph, nodes=nodes, edges=edges)
    while f"n{k}" in used:
        k += 1
    top = {"id": f"n{k}", "label": "true", "x": (root.x + theirs.x) / 2, "y": max(root.y, theirs.y) + 1.0}
    edges += [{"u": top["id"], "v": root.id, **joined}, {"u": top["id"], "v": rename[theirs.id], **joined}]
    return _rebuild(graph, nodes=[*nodes, top], edges=edges, start=top["id"])
