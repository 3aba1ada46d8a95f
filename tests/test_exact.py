"""The exact cheapest robot run (docs/design/exact-lasso.md) against a brute-force oracle: every
lasso of the roadmap up to a number of nodes, in increasing cost, checked with ``holds``.

The plan must be a real lasso of the roadmap that satisfies the formula, with its reported cost;
no lasso the oracle sees may be cheaper; and when the plan itself is short enough for the oracle
to see, its cost must be *equal* to the oracle's optimum. No plan exactly when the oracle finds
no lasso (up to its bound)."""

from __future__ import annotations

import functools
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from conftest import examples
from ltl_strategies import formulas
from test_plan import check_plan

from planner.errors import NoPlanError, PlannerError
from planner.ltl.formula import Formula
from planner.ltl.parser import parse
from planner.ltl.semantics import holds
from planner.planning.plan import optimal_plan
from planner.roadmap import Roadmap
from planner.planning.ts import TransitionSystem

BOUND = 6
"""The oracle sees every lasso of at most this many nodes (prefix and loop together)."""

TEMPLATES = [
    "F a", "G F a", "F G a", "G !a & F b", "F (a & F b)", "F (a & F (b & F c))", "G F a & G F b",
    "G F a & G F b & G F c", "G F a & G F b & G !c", "F (a & F b) & G F c", "F a & G F b & G F c",
    "G (a -> F b) & G F a", "G (a -> X b) & G F a", "!a U b", "(!b U a) & F b & G F c", "F (a & X b)",
    "F G a & F b", "G F (a & F b)", "G (a -> X !a) & G F a", "a & G F b & G F (c | a)",
    "F (a & X X b)", "G F a & F G !b", "G (b -> F c) & G F a & G F b", "X a & G F b",
]


@st.composite
def roadmaps(draw: st.DrawFn, max_nodes: int = 6) -> Roadmap:
    """Sparse small roadmaps (a tree-like backbone and up to two more edges), half of the nodes
    unlabelled (corridors), integer weights, a random start."""
    n = draw(st.integers(1, max_nodes))
    label = st.one_of(st.just([]), st.lists(st.sampled_from("abc"), min_size=1, max_size=2, unique=True))
    nodes = [{"id": f"q{i}", "x": float(i), "y": float(i % 2), "props": draw(label)} for i in range(n)]
    pairs = {(draw(st.integers(0, i - 1)), i) for i in range(1, n) if draw(st.integers(0, 9))}
    pairs |= set(draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)).filter(lambda p: p[0] < p[1]),
                               max_size=2)) if n > 1 else [])
    edges = [{"u": f"q{i}", "v": f"q{j}", "weight": draw(st.integers(1, 3))} for i, j in sorted(pairs)]
    return Roadmap.model_validate({"nodes": nodes, "edges": edges, "start": f"q{draw(st.integers(0, n - 1))}"})


def shortest_word(prefix: list, loop: list) -> tuple[tuple, tuple]:
    """The same ω-word with the loop's shortest period and the prefix's tail folded into it."""
    n = len(loop)
    period = next(p for p in range(1, n + 1) if n % p == 0 and loop == loop[:p] * (n // p))
    loop = loop[:period]
    while prefix and prefix[-1] == loop[-1]:
        loop = [prefix.pop()] + loop[:-1]
    return tuple(prefix), tuple(loop)


def oracle(ts: TransitionSystem, formula: Formula, lam: float) -> float:
    """The cheapest lasso of at most ``BOUND`` nodes that satisfies ``formula`` (inf: none)."""
    steps = [[q, *map(int, ts.neighbors(q))] for q in range(ts.num_states)]
    lassos = []
    walks = [([ts.init], 0.0)]
    for walk, cost in walks:
        costs = [0.0]
        for a, b in zip(walk, walk[1:]):
            costs.append(costs[-1] + ts.weight(a, b))
        for k in range(len(walk)):
            if walk[k] in steps[walk[-1]]:
                close = ts.weight(walk[-1], walk[k])
                lassos.append((costs[k] + lam * (costs[-1] - costs[k] + close), walk[:k], walk[k:]))
        if len(walk) < BOUND:
            walks.extend((walk + [q], 0.0) for q in steps[walk[-1]])
    for cost, prefix, loop in sorted(lassos, key=lambda x: x[0]):
        if holds_on(formula, *shortest_word([ts.labels[q] for q in prefix], [ts.labels[q] for q in loop])):
            return cost
    return math.inf


@functools.lru_cache(maxsize=1 << 18)
def holds_on(formula: Formula, prefix: tuple, loop: tuple) -> bool:
    return holds(formula, list(prefix), list(loop))


def check_against_oracle(roadmap: Roadmap, formula: Formula, lam: float) -> None:
    ts = TransitionSystem.from_roadmap(roadmap)
    want = oracle(ts, formula, lam)
    try:
        plan = optimal_plan(roadmap, formula, suffix_weight=lam)
    except NoPlanError:
        assert math.isinf(want), f"no plan, but a lasso of cost {want} satisfies {formula}"
        return
    check_plan(roadmap, formula, plan, lam)
    assert plan.cost.total <= want + 1e-9, (str(formula), plan.prefix, plan.suffix, want)
    if len(plan.prefix) + len(plan.suffix) <= BOUND:
        assert plan.cost.total == pytest.approx(want), (str(formula), plan.prefix, plan.suffix, want)


@settings(max_examples=examples(800), deadline=None, derandomize=True)
@given(roadmaps(), st.sampled_from(TEMPLATES), st.sampled_from([0.5, 1.0, 2.0]))
def test_mission_templates_cost_the_oracle_optimum(roadmap: Roadmap, text: str, lam: float) -> None:
    check_against_oracle(roadmap, parse(text), lam)


@settings(max_examples=examples(500), deadline=None, derandomize=True)
@given(roadmaps(max_nodes=5), formulas(max_ops=5), st.sampled_from([0.5, 1.0, 2.0]))
def test_random_formulas_cost_the_oracle_optimum(roadmap: Roadmap, formula: Formula, lam: float) -> None:
    check_against_oracle(roadmap, formula, lam)


LINE = Roadmap.model_validate({
    "nodes": [{"id": "q0", "x": 0, "y": 0}, {"id": "q1", "x": 3, "y": 0, "props": ["a"]},
              {"id": "q2", "x": 4, "y": 0}, {"id": "q3", "x": 5, "y": 0, "props": ["a"]}],
    "edges": [{"u": "q0", "v": "q1"}, {"u": "q1", "v": "q2"}, {"u": "q2", "v": "q3"}]})


@pytest.mark.parametrize("objective", ["run", "classic"])
@pytest.mark.parametrize("lam", [1e-6, 0.5, 1.0, 3.0, 1e6])
def test_any_positive_suffix_weight_plans(objective: str, lam: float) -> None:
    plan = optimal_plan(LINE, "F G a", suffix_weight=lam, objective=objective)
    assert plan.suffix == ["q1"] and plan.cost.total == 3.0


@pytest.mark.parametrize("lam", [0, -1.0, math.inf, math.nan])
def test_a_suffix_weight_that_is_not_positive_and_finite_is_refused(lam: float) -> None:
    with pytest.raises(PlannerError, match="suffix weight"):
        optimal_plan(LINE, "F G a", suffix_weight=lam)


def test_the_search_budget_stops_the_search() -> None:
    with pytest.raises(PlannerError, match="search budget"):
        optimal_plan(LINE, "G F a", max_states=1)
