"""The LTL syntax tree: immutable, hashable formulas (docs/design/algorithms.md §2).

One class, :class:`Formula`, with an operator name ``op``, a tuple of sub-formulas ``args``
and, for atomic propositions, a ``name``. Equal trees are equal and hash alike, so formulas
can key dicts and sets (the Büchi translator relies on this).

Operators (``op``): ``"ap"`` atomic proposition, ``"true"``, ``"false"``, ``"!"`` not,
``"&"`` and, ``"|"`` or, ``"->"`` implies, ``"<->"`` equivalent, ``"X"`` next,
``"F"`` eventually, ``"G"`` always, ``"U"`` until, ``"R"`` release, ``"W"`` weak until,
``"M"`` strong release. Binary operators have exactly two arguments.

>>> f = And(Prop("q0"), Finally(Prop("q2")))
>>> f.op, f.args[1].args[0].name
('&', 'q2')
>>> f == And(Prop("q0"), Finally(Prop("q2")))
True
"""

from __future__ import annotations

from typing import Callable, Iterator, Sequence

CONSTANTS = ("true", "false")
UNARY = ("!", "X", "F", "G")
BOOLEAN_BINARY = ("&", "|", "->", "<->")
TEMPORAL_BINARY = ("U", "R", "W", "M")
BINARY = BOOLEAN_BINARY + TEMPORAL_BINARY
OPERATORS = ("ap",) + CONSTANTS + UNARY + BINARY


LONG_WALK = 4096
"""Pairs of nodes an equality test expands before it remembers the pairs it has expanded."""


class Formula:
    """An LTL formula node. Build with the helper constructors below, not directly."""

    __slots__ = ("op", "args", "name", "_hash")

    op: str
    args: tuple["Formula", ...]
    name: str

    def __init__(self, op: str, args: tuple["Formula", ...] = (), name: str = "") -> None:
        if op not in OPERATORS:
            raise ValueError(f"unknown LTL operator {op!r}")
        arity = 0 if op == "ap" or op in CONSTANTS else 1 if op in UNARY else 2
        if len(args) != arity:
            raise ValueError(f"operator {op!r} takes {arity} argument(s), got {len(args)}")
        object.__setattr__(self, "op", op)
        object.__setattr__(self, "args", tuple(args))
        object.__setattr__(self, "name", name)
        object.__setattr__(self, "_hash", hash((op, self.args, name)))

    def __setattr__(self, key: str, value: object) -> None:
        raise AttributeError("Formula is immutable")

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        if self is other:
            return True
        if not isinstance(other, Formula) or self._hash != other._hash:
            return False
        if self.op != other.op or self.name != other.name:
            return False
        # compared without recursion, so on any depth; past LONG_WALK pairs each pair of shared
        # sub-trees is expanded once, so the walk is linear in the DAG (p0 <-> … <-> p15 in NNF
        # is a tree of 2^16 leaves and a DAG of a few hundred nodes)
        pairs = list(zip(self.args, other.args))
        seen: set[tuple[int, int]] = set()
        steps = 0
        while pairs:
            a, b = pairs.pop()
            if a is b:
                continue
            if a._hash != b._hash or a.op != b.op or a.name != b.name:
                return False
            if not a.args:
                continue
            steps += 1
            if steps > LONG_WALK:
                if (id(a), id(b)) in seen:
                    continue
                seen.add((id(a), id(b)))
            pairs.extend(zip(a.args, b.args))
        return True

    def __reduce__(self) -> tuple:
        return (Formula, (self.op, self.args, self.name))

    def __repr__(self) -> str:
        if self.op == "ap":
            return f"Prop({self.name!r})"
        if self.op in CONSTANTS:
            return self.op.upper()
        return f"Formula({self.op!r}, {self.args!r})"

    def __str__(self) -> str:
        from planner.ltl.printer import to_string

        return to_string(self)

    def subformulas(self) -> Iterator["Formula"]:
        """Every sub-formula, this one included, children before parents (post-order), without
        recursion.

        >>> [str(g) for g in And(Prop("a"), Prop("a")).subformulas()]
        ['a', 'a', 'a & a']
        """
        stack: list[tuple[Formula, bool]] = [(self, False)]
        while stack:
            node, expanded = stack.pop()
            if expanded:
                yield node
            else:
                stack.append((node, True))
                stack.extend((arg, False) for arg in reversed(node.args))

    def unique_subformulas(self) -> list["Formula"]:
        """Each distinct sub-formula once, children before parents, without recursion.

        The order for bottom-up algorithms (printing, evaluation, rewriting) on any depth.

        >>> [str(g) for g in And(Prop("a"), Next(Prop("a"))).unique_subformulas()]
        ['a', 'X a', 'a & X a']
        """
        return postorder(self, lambda node: node.args)

    def props(self) -> frozenset[str]:
        """The names of the atomic propositions that occur in the formula."""
        return frozenset(f.name for f in self.unique_subformulas() if f.op == "ap")


def postorder(root: Formula, children: Callable[[Formula], Sequence[Formula]]) -> list[Formula]:
    """Each distinct node reached from ``root`` through ``children`` once, children before
    parents, without recursion (:meth:`Formula.unique_subformulas` follows ``args``; the printer
    follows a chain's operands).

    >>> [str(g) for g in postorder(Next(Prop("a")), lambda node: node.args)]
    ['a', 'X a']
    """
    done: set[Formula] = set()
    order: list[Formula] = []
    stack = [root]
    while stack:
        node = stack[-1]
        if node in done:
            stack.pop()
            continue
        pending = [child for child in reversed(children(node)) if child not in done]
        if pending:
            stack.extend(pending)
            continue
        stack.pop()
        done.add(node)
        order.append(node)
    return order


def operands(f: Formula, op: str) -> list[Formula]:
    """The operands of a nest of ``op`` (``&`` or ``|``), left to right, without recursion.

    >>> [str(g) for g in operands(Or(Or(Prop("a"), Prop("b")), And(Prop("c"), Prop("a"))), "|")]
    ['a', 'b', 'c & a']
    """
    out, todo = [], [f]
    while todo:
        g = todo.pop()
        if g.op == op:
            todo.extend(reversed(g.args))
        else:
            out.append(g)
    return out


def conjuncts(f: Formula) -> list[Formula]:
    """The top-level conjuncts of ``f``, left to right, each once.

    >>> [str(c) for c in conjuncts(And(And(Prop("a"), Finally(Prop("b"))), Prop("a")))]
    ['a', 'F b']
    """
    return list(dict.fromkeys(operands(f, "&")))


TRUE = Formula("true")
FALSE = Formula("false")


def Prop(name: str) -> Formula:
    """The atomic proposition ``name``."""
    return Formula("ap", (), name)


def Not(f: Formula) -> Formula:
    return Formula("!", (f,))


def And(a: Formula, b: Formula) -> Formula:
    return Formula("&", (a, b))


def Or(a: Formula, b: Formula) -> Formula:
    return Formula("|", (a, b))


def Implies(a: Formula, b: Formula) -> Formula:
    return Formula("->", (a, b))


def Equiv(a: Formula, b: Formula) -> Formula:
    return Formula("<->", (a, b))


def Next(f: Formula) -> Formula:
    return Formula("X", (f,))


def Finally(f: Formula) -> Formula:
    return Formula("F", (f,))


def Globally(f: Formula) -> Formula:
    return Formula("G", (f,))


def Until(a: Formula, b: Formula) -> Formula:
    return Formula("U", (a, b))


def Release(a: Formula, b: Formula) -> Formula:
    return Formula("R", (a, b))


def WeakUntil(a: Formula, b: Formula) -> Formula:
    return Formula("W", (a, b))


def StrongRelease(a: Formula, b: Formula) -> Formula:
    return Formula("M", (a, b))


RESERVED_NAMES = frozenset(
    {"true", "false", "True", "False", "X", "F", "G", "U", "R", "V", "W", "M"}
)
"""Words the parser reads as constants or operators, so never as proposition names."""
