"""Corridor contraction with a settling letter (docs/design/exact-lasso.md, "The search"): the
cheapest run is the same whether the corridor nodes are those of a relation E with
E^p = E^(p+1) (walks through them read E^min(k, p), knots inside them by layer) or only the
nodes whose letter is the identity, as before. Checked on random roadmaps with long corridors
and formulas with ``X``, too big for the brute-force oracle of ``test_exact.py``; both plans must
also be real lassos that satisfy the formula, at the cost they report."""

from __future__ import annotations

import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st
from conftest import examples
from ltl_strategies import formulas
from test_plan import check_plan

import planner.planning.exact
from planner.errors import NoPlanError
from planner.planning.laps import Laps
from planner.ltl.formula import Formula
from planner.ltl.parser import parse
from planner.planning.plan import optimal_plan
from planner.roadmap import Roadmap

WITH_X = [
    "F c & G (a -> X !a)", "G (a -> X b) & G F a", "F (a & X X b)", "X a & G F b", "G (a -> X !a) & G F a",
    "F (a & X b)", "G (a -> X X !a) & G F b", "G F a & G (b -> X (!b U a))", "F (a & X (!a U b)) & G F c",
    "G (a -> X !b) & F G !a", "X X a | G F b", "G ((a & X !a) -> X X b) & G F a",
]


@st.composite
def corridor_roadmaps(draw: st.DrawFn) -> Roadmap:
    """Connected roadmaps of 2–12 nodes, most with one common label, often none (so most of the
    map is corridor, with corridors of several nodes), integer weights, a random start."""
    n = draw(st.integers(2, 12))
    common = draw(st.sampled_from([[], [], ["a"], ["b"]]))
    label = st.one_of(st.just(common), st.just(common), st.just(common),
                      st.lists(st.sampled_from("abc"), max_size=2, unique=True))
    nodes = [{"id": f"q{i}", "x": float(i), "y": float(i % 3), "props": draw(label)} for i in range(n)]
    pairs = {(draw(st.integers(max(0, i - 3), i - 1)), i) for i in range(1, n)}
    pairs |= {(i := draw(st.integers(0, n - 2)), draw(st.integers(i + 1, n - 1))) for _ in range(draw(st.integers(0, 3)))}
    edges = [{"u": f"q{i}", "v": f"q{j}", "weight": draw(st.integers(1, 3))} for i, j in sorted(pairs)]
    return Roadmap.model_validate({"nodes": nodes, "edges": edges, "start": f"q{draw(st.integers(0, n - 1))}"})


def cost_of(roadmap: Roadmap, formula: Formula, lam: float) -> float | None:
    try:
        plan = optimal_plan(roadmap, formula, suffix_weight=lam)
    except NoPlanError:
        return None
    check_plan(roadmap, formula, plan, lam)
    return plan.cost.total


def check_same_cost(roadmap: Roadmap, formula: Formula, lam: float) -> None:
    laps = Laps(formula)
    blank = laps.step(laps.letter(())) if laps.num_states else 0
    _, index = planner.planning.exact.corridor_relation(laps, [blank])
    event(f"the unlabelled letter settles after {index} letters" if blank else "the unlabelled letter is the identity")
    contracted = cost_of(roadmap, formula, lam)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(planner.planning.exact, "corridor_relation", lambda laps, relations: (0, 0))
        plain = cost_of(roadmap, formula, lam)
    assert (contracted is None) == (plain is None), (str(formula), contracted, plain)
    if plain is not None:
        assert contracted == pytest.approx(plain), (str(formula), contracted, plain)


@settings(max_examples=examples(150), deadline=None, derandomize=True)
@given(corridor_roadmaps(), st.sampled_from(WITH_X), st.sampled_from([0.5, 1.0, 2.0]))
def test_corridors_of_a_settling_letter_keep_the_cheapest_cost(roadmap: Roadmap, text: str, lam: float) -> None:
    check_same_cost(roadmap, parse(text), lam)


@settings(max_examples=examples(100), deadline=None, derandomize=True)
@given(corridor_roadmaps(), formulas(max_ops=5), st.sampled_from([0.5, 1.0, 2.0]))
def test_corridors_keep_the_cheapest_cost_on_random_formulas(roadmap: Roadmap, formula: Formula, lam: float) -> None:
    check_same_cost(roadmap, formula, lam)
