"""The allocation past the exact range (planner.team.allocate, docs/team.md): the threshold
search against a brute force over every allocation, and the lower bound it states when stopped.

Oracle: every allocation tried in turn (``brute_force``) on random costs that never drop when a
task is added, as a share's cheapest lasso's never does.
"""

from __future__ import annotations

import random

from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import examples
from planner.team import allocate
from test_team import brute_force, monotone_cost


@settings(max_examples=examples(150), deadline=None, derandomize=True)
@given(st.integers(0, 10**6), st.integers(1, 5), st.integers(0, 7), st.integers(0, 400))
def test_a_search_of_any_budget_is_exact_or_brackets_the_optimum(seed: int, n_robots: int, n_tasks: int,
                                                                 budget: int) -> None:
    robots, tasks = [f"r{i}" for i in range(n_robots)], [f"t{j}" for j in range(n_tasks)]
    cost = monotone_cost(seed, robots, tasks)
    optimum = brute_force(robots, tasks, cost)
    result = allocate(robots, tasks, cost, exact_limit=0, budget=budget)
    assert result.lower_bound <= optimum[0] <= result.max_cost
    assert (result.max_cost, result.sum_cost) == (max(result.costs.values()), sum(result.costs.values()))
    if result.exact:
        assert (result.max_cost, result.sum_cost) == optimum
        assert result.lower_bound == optimum[0]


@settings(max_examples=examples(30), deadline=None, derandomize=True)
@given(st.integers(0, 10**6))
def test_interchangeable_robots_leave_the_optimum_unchanged(seed: int) -> None:
    rng = random.Random(seed)
    robots, tasks = [f"r{i}" for i in range(4)], [f"t{j}" for j in range(6)]
    kind = {r: rng.randrange(2) for r in robots}
    cost = monotone_cost(seed, ["k0", "k1"], tasks)

    def by_kind(robot: str, share: frozenset[str]) -> float:
        return cost(f"k{kind[robot]}", share)

    result = allocate(robots, tasks, by_kind, kinds=kind, exact_limit=0)
    assert result.exact
    assert (result.max_cost, result.sum_cost) == brute_force(robots, tasks, by_kind)


def test_the_stated_bound_is_the_optimum_where_a_task_must_share_a_robot() -> None:
    # Three tasks, two robots: some robot takes two, and any two cost 10 where one costs 1. A
    # bound of each task's cheapest robot alone says 1; the threshold rounds prove 10, the
    # optimum, and a bound that overestimated by any amount would state more than the optimum.
    def cost(robot: str, share: frozenset[str]) -> float:
        return {0: 0, 1: 1}.get(len(share), 10)

    stopped = [allocate(["a", "b"], ["x", "y", "z"], cost, exact_limit=0, budget=budget) for budget in range(40)]
    assert all(r.lower_bound <= 10 == r.max_cost for r in stopped)
    assert any(not r.exact and r.lower_bound == 10 for r in stopped)
    result = allocate(["a", "b"], ["x", "y", "z"], cost, exact_limit=0)
    assert result.exact and result.lower_bound == 10 and result.sum_cost == 10


@settings(max_examples=examples(10), deadline=None, derandomize=True)
@given(st.integers(0, 10**6))
def test_five_robots_and_twelve_tasks_are_solved_exactly_within_the_budget(seed: int) -> None:
    robots, tasks = [f"r{i}" for i in range(5)], [f"t{j}" for j in range(12)]
    cost = monotone_cost(seed, robots, tasks)
    heuristic = allocate(robots, tasks, cost, exact_limit=0, budget=0)
    result = allocate(robots, tasks, cost, exact_limit=0)
    assert result.exact and result.lower_bound == result.max_cost
    assert (result.max_cost, result.sum_cost) <= (heuristic.max_cost, heuristic.sum_cost)


def test_the_search_keeps_the_optima_that_a_bound_one_percent_too_high_would_cut() -> None:
    # Among these instances (seeds 15 and 34) are optima whose branches the bound reaches exactly:
    # a node's bound on max raised by 1 % cuts them, and the search then returns a dearer sum.
    robots, tasks = ["r0", "r1", "r2"], [f"t{j}" for j in range(6)]
    for seed in range(40):
        cost = monotone_cost(seed, robots, tasks)
        result = allocate(robots, tasks, cost, exact_limit=0)
        assert result.exact and (result.max_cost, result.sum_cost) == brute_force(robots, tasks, cost), seed
