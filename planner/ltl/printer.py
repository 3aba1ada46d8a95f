"""Formula → text (docs/design/algorithms.md §2).

:func:`to_string` (also ``str(formula)``) prints Spot syntax with the fewest parentheses that
still parse back to the same tree under Spot's precedence (see :mod:`planner.ltl.parser`):
``parse(to_string(f)) == f`` for every formula. :func:`to_spin` prints every binary operator in
parentheses, with the ``&& || [] <>`` spellings, for LTL2BA and spin, whose precedence differs
from Spot's (there ``a || b && c`` means ``(a || b) && c``).

Both walk the tree bottom-up without recursion, each shared sub-tree printed once.

>>> from planner.ltl.parser import parse
>>> f = parse("(a U b) U c & !(d -> e)")
>>> to_string(f)
'(a U b) U c & !(d -> e)'
>>> to_spin(f)
'(((a U b) U c) && !(d -> e))'
"""

from __future__ import annotations

from typing import Callable

from planner.ltl.formula import Formula, postorder
from planner.ltl.parser import PRECEDENCE, RIGHT_ASSOCIATIVE

ATOM_LEVEL = 7
UNARY_LEVEL = 6


def _level(f: Formula) -> int:
    if not f.args:
        return ATOM_LEVEL
    if len(f.args) == 1:
        return UNARY_LEVEL
    return PRECEDENCE[f.op]


def _bottom_up(f: Formula, show: Callable[[Formula, list[str]], str]) -> str:
    """``show(node, texts of its children)`` for every node, children first, each node once.

    A left-nested chain of ``&`` or ``|`` (``a1 & … & a1000``) is one node whose children are
    its operands (:func:`_children`), so its text is joined once, not rebuilt at each link."""
    done: dict[Formula, str] = {}
    for node in postorder(f, _children):
        done[node] = show(node, [done[child] for child in _children(node)])
    return done[f]


def _children(f: Formula) -> list[Formula]:
    """The arguments of ``f``; for ``&`` and ``|``, the operands of its left spine (a nest on
    the right is one operand, printed in parentheses)."""
    if f.op not in ("&", "|"):
        return list(f.args)
    op, rights = f.op, []
    while f.op == op:
        f, right = f.args
        rights.append(right)
    return [f, *reversed(rights)]


def _show_spot(f: Formula, texts: list[str]) -> str:
    if f.op == "ap":
        return f.name
    if not f.args:
        return f.op
    if len(f.args) == 1:
        (arg,) = f.args
        text = texts[0] if _level(arg) >= UNARY_LEVEL else f"({texts[0]})"
        return f"!{text}" if f.op == "!" else f"{f.op} {text}"
    level = PRECEDENCE[f.op]
    right_assoc = f.op in RIGHT_ASSOCIATIVE
    first, *rights = _children(f)
    out = [texts[0] if not (_level(first) < level or (_level(first) == level and right_assoc)) else f"({texts[0]})"]
    for right, text in zip(rights, texts[1:]):
        out.append(text if not (_level(right) < level or (_level(right) == level and not right_assoc)) else f"({text})")
    return f" {f.op} ".join(out)


SPIN_NAMES = {"!": "!", "X": "X", "F": "<>", "G": "[]", "&": "&&", "|": "||", "R": "V"}


def _show_spin(f: Formula, texts: list[str]) -> str:
    if f.op == "ap":
        return f.name
    if not f.args:
        return f.op
    name = SPIN_NAMES.get(f.op, f.op)
    if len(f.args) == 1:
        return f"{name}{texts[0]}" if name in ("!", "<>", "[]") else f"{name} {texts[0]}"
    if f.op in ("&", "|"):  # a chain: ((a && b) && c), each link in parentheses
        first, *rest = texts
        return "(" * len(rest) + first + "".join(f" {name} {text})" for text in rest)
    a, b = texts
    if f.op == "W":
        return f"({b} V ({b} || {a}))"
    if f.op == "M":
        return f"({b} U ({b} && {a}))"
    return f"({a} {name} {b})"


def to_string(f: Formula) -> str:
    """Spot syntax with minimal parentheses: ``q0 & G F (q1 & F q2)``.

    >>> from planner.ltl.formula import And, Finally, Not, Prop
    >>> to_string(And(Prop("q0"), Finally(Not(Prop("obs")))))
    'q0 & F !obs'
    """
    return _bottom_up(f, _show_spot)


def to_spin(f: Formula) -> str:
    """LTL2BA / spin syntax, every binary operator parenthesised: ``(q0 && []<>q1)``.

    LTL2BA and spin have no ``W`` or ``M``: ``a W b`` is printed as ``b V (b || a)`` and
    ``a M b`` as ``b U (b && a)``, which mean the same.

    >>> from planner.ltl.parser import parse
    >>> to_spin(parse("q0 & G F q1"))
    '(q0 && []<>q1)'
    """
    return _bottom_up(f, _show_spin)
