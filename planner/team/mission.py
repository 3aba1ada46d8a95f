"""A team mission's parts: the tasks to share out, and the rules every robot keeps.

The mission is one formula over the map's propositions. Its top-level conjuncts
(:func:`planner.ltl.formula.conjuncts`) are of two kinds:

- a **rule** is a conjunct that is a safety property by its syntax and has a temporal operator:
  in negation normal form it uses no ``F``, ``U`` or ``M`` (only ``G``, ``R``, ``W``, ``X`` and
  Boolean connectives), e.g. ``G !o`` or ``G (door -> X !door)``. A bad thing a rule forbids must
  not happen to any robot, so every robot's share includes every rule;
- every other conjunct is a **task** (a visit, a sequence, a patrol, a reaction, or a
  condition on the first position such as ``q0``), done by the one robot it is allocated to.

The team satisfies the mission when each task holds on the run of the robot it is allocated to
and every rule holds on every robot's run.

>>> from planner.ltl.parser import parse
>>> tasks, rules = split_mission(parse("G F a & G F b & G !o & F (c & F d)"))
>>> [str(t) for t in tasks], [str(r) for r in rules]
(['G F a', 'G F b', 'F (c & F d)'], ['G !o'])
"""

from __future__ import annotations

from planner.ltl.formula import Formula, conjuncts
from planner.ltl.nnf import to_nnf

LIVENESS_OPERATORS = frozenset({"F", "U", "M"})
TEMPORAL_OPERATORS = frozenset({"X", "F", "G", "U", "R", "W", "M"})


def is_rule(f: Formula) -> bool:
    """Whether ``f`` is a syntactic safety formula with a temporal operator (a rule for every robot).

    >>> from planner.ltl.parser import parse
    >>> is_rule(parse("G !o")), is_rule(parse("G F a")), is_rule(parse("q0")), is_rule(parse("!(F o)"))
    (True, False, False, True)
    """
    ops = {g.op for g in to_nnf(f).unique_subformulas()}
    return not ops & LIVENESS_OPERATORS and bool(ops & TEMPORAL_OPERATORS)


def split_mission(formula: Formula) -> tuple[list[Formula], list[Formula]]:
    """``(tasks, rules)``: the mission's top-level conjuncts, in order, by kind (module docstring)."""
    parts = conjuncts(formula)
    return [f for f in parts if not is_rule(f)], [f for f in parts if is_rule(f)]
