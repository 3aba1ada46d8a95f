"""Negation normal form (docs/design/algorithms.md §2, the first step of LTL2BA's translation).

In the result ``!`` stands only in front of propositions, and the only operators are
``! & | X F G U R W M`` and the constants: ``->`` and ``<->`` are rewritten away and negations
pushed inwards with the dualities

    !X a = X !a      !F a = G !a      !G a = F !a
    !(a U b) = !a R !b      !(a R b) = !a U !b      !(a W b) = !a M !b      !(a M b) = !a W !b
    a -> b = !a | b         a <-> b = (a & b) | (!a & !b)

Each distinct sub-formula is rewritten once in each polarity, children first, without recursion.
The result shares its repeated parts, but written out ``<->`` copies both its sides twice: the
NNF of ``p0 <-> p1 <-> … <-> p199`` is a small graph yet a tree of 2^200 leaves, which every
consumer that prints, compares or expands it would walk. So the written-out size (operators and
propositions, as printed) is counted as it grows and checked against the ``formula`` budget
(:func:`planner.budget.check`): such a chain is refused in milliseconds with
``error: budget: formula: …``.

>>> from planner.ltl.parser import parse
>>> str(to_nnf(parse("!(a U G b) -> c")))
'a U G b | c'
>>> str(to_nnf(parse("!(p <-> X q)")))
'(!p | X !q) & (p | X q)'
"""

from __future__ import annotations

from planner.budget import check
from planner.ltl.formula import FALSE, TRUE, Formula, Not

DUAL = {"&": "|", "|": "&", "X": "X", "F": "G", "G": "F", "U": "R", "R": "U", "W": "M", "M": "W"}


def to_nnf(f: Formula) -> Formula:
    """``f`` in negation normal form (same meaning; see the module docstring)."""
    positive: dict[Formula, Formula] = {}
    negative: dict[Formula, Formula] = {}
    sizes: dict[Formula, tuple[int, int]] = {}
    for g in f.unique_subformulas():
        positive[g], negative[g] = _both(g, positive, negative)
        sizes[g] = _sizes(g, sizes)
        check("formula", max(sizes[g]))
    return positive[f]


def _sizes(g: Formula, sizes: dict[Formula, tuple[int, int]]) -> tuple[int, int]:
    """Written-out sizes of the NNF of ``g`` and of ``!g``, from those of its children (as
    :func:`_both` builds them)."""
    op = g.op
    if op in ("true", "false"):
        return 1, 1
    if op == "ap":
        return 1, 2
    if op == "!":
        pos, neg = sizes[g.args[0]]
        return neg, pos
    children = [sizes[a] for a in g.args]
    if op == "->":
        (pa, na), (pb, nb) = children
        return 1 + na + pb, 1 + pa + nb
    if op == "<->":
        both = 3 + sum(pos + neg for pos, neg in children)
        return both, both
    return 1 + sum(pos for pos, _ in children), 1 + sum(neg for _, neg in children)


def _both(
    g: Formula, positive: dict[Formula, Formula], negative: dict[Formula, Formula]
) -> tuple[Formula, Formula]:
    """NNF of ``g`` and of ``!g``, from those of its children."""
    op = g.op
    if op == "ap":
        return g, Not(g)
    if op == "true":
        return TRUE, FALSE
    if op == "false":
        return FALSE, TRUE
    if op == "!":
        (a,) = g.args
        return negative[a], positive[a]
    pos = [positive[a] for a in g.args]
    neg = [negative[a] for a in g.args]
    if op == "->":
        return Formula("|", (neg[0], pos[1])), Formula("&", (pos[0], neg[1]))
    if op == "<->":
        same = Formula("|", (Formula("&", (pos[0], pos[1])), Formula("&", (neg[0], neg[1]))))
        differ = Formula("&", (Formula("|", (neg[0], neg[1])), Formula("|", (pos[0], pos[1]))))
        return same, differ
    return Formula(op, tuple(pos)), Formula(DUAL[op], tuple(neg))
