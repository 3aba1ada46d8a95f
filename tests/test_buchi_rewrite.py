"""The translator's rewriting of chains (docs/buchi.md, step 1): same language, any order, any length.

``planner.buchi.rewrite.chain`` simplifies an ``&`` / ``|`` chain at once and compares a part
only with the parts that share a proposition with it; these tests check that it keeps the
language (random lassos against ``holds``), that the order of a chain's parts changes nothing,
and that the reductions still reach parts a thousand positions apart.
"""

from __future__ import annotations

import random
from functools import reduce

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from conftest import examples
from ltl_strategies import formulas, words

from planner.budget import BudgetError
from planner.buchi import translate
from planner.buchi.rewrite import chain, nnf
from planner.ltl import holds, parse
from planner.ltl.formula import And, Formula, Or, Prop

PARTS = st.lists(formulas(props=("a", "b", "c", "d"), max_ops=4), min_size=2, max_size=7)


def _joined(parts: list[Formula], op: str) -> Formula:
    return reduce(And if op == "&" else Or, parts)


@settings(max_examples=examples(400), deadline=None)
@given(formulas(max_ops=12), st.lists(words(), min_size=1, max_size=4))
def test_the_rewritten_formula_has_the_same_models(formula, lassos):
    rewritten = nnf(formula)
    for prefix, loop in lassos:
        assert holds(rewritten, prefix, loop) == holds(formula, prefix, loop), (str(formula), str(rewritten))


@settings(max_examples=examples(400), deadline=None)
@given(PARTS, st.sampled_from("&|"), st.lists(words(("a", "b", "c", "d")), min_size=1, max_size=4))
def test_a_rewritten_chain_has_the_same_models(parts, op, lassos):
    formula = _joined(parts, op)
    rewritten = nnf(formula)
    for prefix, loop in lassos:
        assert holds(rewritten, prefix, loop) == holds(formula, prefix, loop), (str(formula), str(rewritten))


@settings(max_examples=examples(300), deadline=None)
@given(PARTS, st.sampled_from("&|"), st.randoms(use_true_random=False))
def test_a_shuffled_chain_is_rewritten_alike_and_gives_the_same_automaton(parts, op, rng):
    shuffled = list(parts)
    rng.shuffle(shuffled)
    formula, other = _joined(parts, op), _joined(shuffled, op)
    assert nnf(formula) == nnf(other)
    assert translate(formula).num_states == translate(other).num_states


def test_reductions_reach_parts_far_apart_in_a_long_chain():
    names = [f"p{i}" for i in range(1000)]
    random.Random(0).shuffle(names)
    props = [Prop(n) for n in names]
    weaker = Or(Prop("p500"), Prop("x"))
    assert chain([*props, weaker], "&") == chain(props, "&")
    assert chain([Formula("!", (Prop("p500"),)), *props], "&").op == "false"
    assert chain([*props, Formula("!", (Prop("p7"),))], "|").op == "true"
    assert chain([And(Prop("p3"), Prop("x")), *props], "|") == chain(props, "|")
    assert str(chain(props[:3], "&")) == " & ".join(sorted(names[:3]))
    # a conjunction of several parts implies a part (not one of them alone)
    assert nnf(parse("p1 & p900 & (p1 & p900 | q)")) == parse("p1 & p900")
    assert nnf(parse("p1 | p900 | p1 U p900")) == parse("p1 | p900")


def test_recurrences_merge_across_a_chain():
    assert nnf(parse("G F a | c | G F b")) == parse("c | G F (a | b)")
    assert nnf(parse("F G a & c & F G b")) == parse("c & F G (a & b)")
    assert translate("G F b | G F a").num_states == 2  # Spot's size (5 before)


@pytest.mark.parametrize("op, kind, states", [("&", "{}", 2), ("|", "{}", 2), ("|", "F {}", 2)])
def test_a_thousand_distinct_parts_translate(op, kind, states):
    names = [f"p{i}" for i in range(1000)]
    ba = translate(f" {op} ".join(kind.format(n) for n in names))
    assert ba.num_states == states
    everything, one = set(names), {"p123"}
    assert ba.accepts([everything], [set()])
    assert ba.accepts([one], [set()]) == (op == "|")
    assert not ba.accepts([], [set()])


def test_exponential_chains_stop_at_a_size_budget():
    for formula in (" & ".join(f"F p{i}" for i in range(1000)), " & ".join(f"G F p{i}" for i in range(1000))):
        with pytest.raises(BudgetError, match="budget: terms: "):
            translate(formula)
