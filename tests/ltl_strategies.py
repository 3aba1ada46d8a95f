"""Hypothesis strategies for LTL formulas and lasso words, for every engineer's tests.

Use: ``@given(formulas(max_ops=6), words())`` in a test, after ``from ltl_strategies import
formulas, words`` (pytest puts ``tests/`` on the import path).

``formulas(props, max_ops)`` draws a tree with at most ``max_ops`` operators over every operator
of :mod:`planner.ltl.formula` (constants now and then); ``words(props)`` draws a
``(prefix, loop)`` pair of lists of frozensets, the loop non-empty.
"""

from __future__ import annotations

from hypothesis import strategies as st

from planner.ltl.formula import BINARY, FALSE, TRUE, UNARY, Formula, Prop


def formulas(props: tuple[str, ...] = ("a", "b", "c"), max_ops: int = 12) -> st.SearchStrategy[Formula]:
    """Random formulas over ``props`` with at most ``max_ops`` operators."""
    leaves = st.one_of(st.sampled_from([Prop(p) for p in props]), st.sampled_from([TRUE, FALSE]))

    @st.composite
    def tree(draw: st.DrawFn, ops: int) -> Formula:
        if ops == 0:
            return draw(leaves)
        op = draw(st.sampled_from(UNARY + BINARY))
        if op in UNARY:
            return Formula(op, (draw(tree(ops - 1)),))
        left = draw(st.integers(0, ops - 1))
        return Formula(op, (draw(tree(left)), draw(tree(ops - 1 - left))))

    return st.integers(0, max_ops).flatmap(tree)


def words(
    props: tuple[str, ...] = ("a", "b", "c"), max_prefix: int = 4, max_loop: int = 4
) -> st.SearchStrategy[tuple[list[frozenset[str]], list[frozenset[str]]]]:
    """Random ultimately periodic words ``(prefix, loop)`` over ``props``."""
    letter = st.frozensets(st.sampled_from(props))
    return st.tuples(
        st.lists(letter, max_size=max_prefix), st.lists(letter, min_size=1, max_size=max_loop)
    )
