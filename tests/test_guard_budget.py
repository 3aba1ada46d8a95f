"""Formulas that would freeze the server stop at a budget with a clear error (docs/security.md).

The formulas are the ones that froze the server: ``F p0 & … & F p29`` (2^30 states),
``G F p0 & … & G F p14`` and ``p0 <-> … <-> p15`` (exponentially many transitions per state),
all with propositions on no roadmap node. Propositions on no node are replaced by ``false``
before translation, which an oracle checks against the semantics.
"""

from __future__ import annotations

import threading
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import examples
from ltl_strategies import formulas, words
from planner.budget import BudgetError, check, limits
from planner.buchi import translate
from planner.errors import NoPlanError
from planner.planning.extended import plan_with_sketches
from planner.ltl import holds, parse
from planner.ltl.simplify import assume_false
from planner.planning.plan import optimal_plan
from planner.planning.product import automaton_for
from planner.roadmap import Roadmap
from planner.planning.ts import TransitionSystem

LAB = Roadmap.load(Path(__file__).resolve().parent.parent / "maps" / "lab" / "lab.roadmap.json")
MANY_F = " & ".join(f"F p{i}" for i in range(30))
MANY_GF = " & ".join(f"G F p{i}" for i in range(15))
CHAIN = " <-> ".join(f"p{i}" for i in range(16))


@settings(max_examples=examples(150), deadline=None)
@given(formulas(max_ops=10), words(), st.sets(st.sampled_from(("a", "b", "c"))))
def test_a_proposition_that_never_holds_can_be_replaced_by_false(f, word, absent) -> None:
    prefix, loop = word
    prefix, loop = [w - absent for w in prefix], [w - absent for w in loop]  # the absent never hold
    assert holds(assume_false(f, absent), prefix, loop) == holds(f, prefix, loop)


def test_thirty_eventualities_stop_at_the_automaton_budget_instead_of_growing() -> None:
    with pytest.raises(BudgetError) as caught:
        translate(MANY_F)
    assert str(caught.value).startswith("budget: ") and "this formula's automaton would pass" in str(caught.value)


@pytest.mark.parametrize("formula", [MANY_F, MANY_GF])
def test_planning_with_propositions_on_no_node_says_which_is_missing(formula: str) -> None:
    with pytest.raises(NoPlanError) as caught:
        optimal_plan(LAB, formula)
    assert "p0 is not on the roadmap" in caught.value.why


def test_a_chain_of_equivalences_over_absent_propositions_is_planned_as_what_it_means() -> None:
    plan = optimal_plan(LAB, CHAIN)  # every p is false: an even chain of false <-> false is true
    assert plan.cost.total == 0.0
    ts = TransitionSystem.from_roadmap(LAB)
    assert automaton_for(ts, parse(CHAIN)).num_states == 1


def test_sketch_planning_uses_the_same_substitution() -> None:
    q0, q1 = LAB.node("q0"), LAB.node("q1")
    stroke = [(q0.x + (q1.x - q0.x) * t / 8, q0.y + (q1.y - q0.y) * t / 8) for t in range(9)]
    with pytest.raises(NoPlanError):
        plan_with_sketches(LAB, MANY_F, [stroke])


def test_a_product_past_its_budget_stops() -> None:
    with limits(product=3), pytest.raises(BudgetError, match="product of the roadmap and the automaton would pass 3 states"):
        optimal_plan(LAB, "G F q1 & G F q3 & G F q5")
    with limits(product=3), pytest.raises(BudgetError, match="would pass 3 states"):
        optimal_plan(LAB, "G F q1 & G F q3", objective="classic")
    with limits(pairs=10), pytest.raises(BudgetError, match="too many nodes"):
        optimal_plan(LAB, "G F q1 & G F q3", objective="classic")
    assert optimal_plan(LAB, "G F q1 & G F q3").suffix  # the budget ends with its block


def test_a_deadline_and_a_cancel_stop_the_work_and_nested_blocks_keep_the_tighter_deadline() -> None:
    with limits(seconds=0.0), pytest.raises(BudgetError, match="took longer than 0 s"):
        translate("G F q1 & G F q2 & F q5")
    cancel = threading.Event()
    cancel.set()
    with limits(cancel=cancel), pytest.raises(BudgetError, match="cancelled"):
        translate("G F q1 & G F q4 & F q6")
    with limits(seconds=0.0), limits(seconds=100.0), pytest.raises(BudgetError, match="0 s"):
        check("automaton")
    check("automaton")  # outside every block: no deadline
