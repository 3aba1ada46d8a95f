"""Sharing a mission's tasks out among robots: the allocation of least team cost.

A team's cost is ``(max, sum)`` of its robots' costs, compared in that order: the mission ends
when its slowest robot has done its share, and among allocations as fast as that the one that
drives least wins. A robot's cost for a set of tasks is given by ``cost(robot, tasks)``
(in the planner: the cheapest lasso that satisfies all of them, docs/design/exact-lasso.md),
``math.inf`` when no run does them all. Adding a task never makes a robot cheaper (a run that
does more tasks also does fewer), which gives the bounds of the search:

- **exact**: depth-first branch and bound, tasks taken dearest first, a task tried on each robot,
  cheapest first (robots with the same start and no task yet are interchangeable, so only one of
  them is tried). A node's bound on ``max`` counts, for every task still to place, the cheapest
  robot for it on top of what that robot already has, and a branch is cut when that bound or the
  costs it has reached are no better than the best allocation found (at first the heuristic's,
  below). The search runs in rounds under a rising threshold on ``max`` (:func:`_thresholds`):
  a round that finds nothing at most θ proves a lower bound above θ, one that finds an
  allocation is optimal. Each share is planned once (memoised by robot and task set). Up to
  :data:`EXACT_LIMIT` allocations it always ends; beyond, it stops after
  :data:`SEARCH_BUDGET` nodes;
- **heuristic** (where the search stopped): greedy (each task, dearest first, to the robot that
  keeps the team cheapest), then single-task moves and pairwise swaps while one improves, or the
  better allocation the search reached. Its lower bound is the last threshold round's (at least
  ``max`` over tasks of the cheapest robot for it alone), so the gap is known.

>>> def cost(robot, tasks):
...     return sum({"r1": {"a": 1, "b": 5}, "r2": {"a": 4, "b": 2}}[robot][t] for t in tasks)
>>> result = allocate(["r1", "r2"], ["a", "b"], cost)
>>> result.assignment, result.max_cost, result.exact
({'a': 'r1', 'b': 'r2'}, 2, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Hashable, Mapping, Sequence

#: Up to this many allocations (robots ** tasks) the search always runs to its end.
EXACT_LIMIT = 4**10
#: Beyond that, how many nodes the search may visit before it settles for its best so far.
SEARCH_BUDGET = 200_000
#: How much each threshold round raises the threshold at least (a fraction of it).
THRESHOLD_STEP = 0.02

Cost = Callable[[str, frozenset[str]], float]


@dataclass(frozen=True)
class Allocation:
    """Which robot does which task, what each robot's share costs, and how sure that is."""

    assignment: dict[str, str]
    shares: dict[str, frozenset[str]]
    costs: dict[str, float]
    max_cost: float
    sum_cost: float
    exact: bool
    lower_bound: float

    @property
    def gap(self) -> float:
        """How far ``max_cost`` may be above the optimum, relative to the lower bound (0 if exact)."""
        if self.exact or self.max_cost == self.lower_bound:
            return 0.0
        return (self.max_cost - self.lower_bound) / self.lower_bound if self.lower_bound > 0 else math.inf


def _memo(cost: Cost) -> Cost:
    seen: dict[tuple[str, frozenset[str]], float] = {}

    def cached(robot: str, tasks: frozenset[str]) -> float:
        key = (robot, tasks)
        if key not in seen:
            seen[key] = cost(robot, tasks)
        return seen[key]

    return cached


def _result(robots: Sequence[str], shares: dict[str, frozenset[str]], cost: Cost, exact: bool,
            lower_bound: float) -> Allocation:
    costs = {r: cost(r, shares[r]) for r in robots}
    assignment = {t: r for r in robots for t in sorted(shares[r])}
    return Allocation(assignment, dict(shares), costs, max(costs.values()), sum(costs.values()), exact,
                      min(lower_bound, max(costs.values())))


def _key(costs: Mapping[str, float]) -> tuple[float, float]:
    return max(costs.values()), sum(costs.values())


def allocate(
    robots: Sequence[str],
    tasks: Sequence[str],
    cost: Cost,
    *,
    kinds: Mapping[str, Hashable] | None = None,
    exact_limit: int = EXACT_LIMIT,
    budget: int = SEARCH_BUDGET,
) -> Allocation:
    """The allocation of ``tasks`` to ``robots`` of least ``(max, sum)`` cost (module docstring).

    ``kinds`` marks interchangeable robots (same start, same abilities): robots of one kind are
    tried once while they have no task. Every robot gets a share, maybe empty (its cost for no
    task, e.g. the safety rules alone). Up to ``exact_limit`` allocations (robots ** tasks) the
    search always runs to its end; beyond, it stops after ``budget`` search nodes, and the result
    is exact only if it ended within them. Among equally cheap children the earlier robot is
    tried first.
    """
    if not robots:
        raise ValueError("a team needs at least one robot")
    cost = _memo(cost)
    kinds = kinds or {r: r for r in robots}
    alone = {r: cost(r, frozenset()) for r in robots}
    single = {t: min(cost(r, frozenset([t])) for r in robots) for t in tasks}
    order = sorted(tasks, key=lambda t: (-single[t], list(tasks).index(t)))
    incumbent = _improve(robots, _greedy(robots, order, cost), cost)
    nodes = math.inf if len(robots) ** len(tasks) <= exact_limit else budget
    shares, lower_bound, exact = _thresholds(robots, order, cost, kinds, incumbent,
                                             max([*alone.values(), *single.values()]), nodes)
    return _result(robots, shares, cost, exact, lower_bound)


def _thresholds(robots: Sequence[str], order: list[str], cost: Cost, kinds: Mapping[str, Hashable],
                incumbent: dict[str, frozenset[str]], lower_bound: float,
                nodes: float) -> tuple[dict[str, frozenset[str]], float, bool]:
    """``(shares, lower bound, exact)``: branch and bound under rising thresholds on ``max``.

    Each round searches only allocations whose dearest robot costs at most a threshold θ, starting
    at ``lower_bound`` and rising by at least :data:`THRESHOLD_STEP`; a round that finds none
    proves that every allocation costs more than θ, indeed at least the least cost it cut above θ,
    which is the next lower bound (the rising bound of IDA*, Korf 1985). A round that finds one
    has searched every allocation at most θ, so its best is optimal; once θ reaches the incumbent's
    ``max`` the round is a plain branch and bound below it. The rounds share ``nodes``.

    >>> def cost(robot, tasks):
    ...     return len(tasks) * {"r1": 2, "r2": 3}[robot]
    >>> shares, bound, exact = _thresholds(["r1", "r2"], ["a", "b", "c"], cost, {"r1": 1, "r2": 2},
    ...                                    {"r1": frozenset("abc"), "r2": frozenset()}, 1, math.inf)
    >>> sorted(shares["r2"]), bound, exact
    (['b'], 4, True)
    """
    top = max(cost(r, incumbent[r]) for r in robots)
    theta, spent = lower_bound, 0
    while True:
        ceiling = (top, sum(cost(r, incumbent[r]) for r in robots)) if theta >= top else (theta, math.inf)
        found, cut, used, complete = _branch_and_bound(robots, order, cost, kinds, ceiling, nodes - spent)
        spent += used
        if not complete:
            return found or incumbent, lower_bound, False
        if theta >= top:
            return found or incumbent, top if found is None else max(cost(r, found[r]) for r in robots), True
        if found is not None:
            return found, max(cost(r, found[r]) for r in robots), True
        lower_bound = cut
        theta = min(max(cut, theta * (1 + THRESHOLD_STEP)), top)


def _branch_and_bound(robots: Sequence[str], order: list[str], cost: Cost, kinds: Mapping[str, Hashable],
                      ceiling: tuple[float, float],
                      nodes: float) -> tuple[dict[str, frozenset[str]] | None, float, int, bool]:
    """``(best shares or None, least max cut above the ceiling, nodes used, whether it ended)``.

    Depth-first over ``order``, each task on each robot. A node's bound on ``max`` is the dearest
    of its robots' costs and, for each task still to place, the cheapest robot for it *on top of
    what that robot already has* (a share only grows, and a cost with it); its bound on ``sum``
    is the costs reached. A node whose bound is not below the best so far (at first ``ceiling``,
    whose ``max`` is allowed) is cut.
    """
    shares = {r: frozenset() for r in robots}
    costs = {r: cost(r, shares[r]) for r in robots}
    # need[t][r]: what robot r would cost with task t on top of its share.
    need = {t: {r: cost(r, frozenset([t])) for r in robots} for t in order}
    best, best_shares = ceiling, None
    cut, used = math.inf, 0

    def search(i: int) -> bool:
        nonlocal best, best_shares, cut, used
        if used >= nodes:
            return False
        used += 1
        top = max([*costs.values(), *(min(need[t].values()) for t in order[i:])])
        total = sum(costs.values())
        if (top, total) >= best:
            if top > best[0]:
                cut = min(cut, top)
            return True
        if i == len(order):
            best, best_shares = (top, total), dict(shares)
            return True
        task = order[i]
        tried_empty: set[Hashable] = set()
        children = []
        for r in robots:
            if not shares[r]:
                if kinds[r] in tried_empty:
                    continue
                tried_empty.add(kinds[r])
            children.append((need[task][r], robots.index(r), r))
        for c, _, r in sorted(children):
            if c > best[0]:
                cut = min(cut, c)
                continue
            old_share, old_cost, old_need = shares[r], costs[r], {t: need[t][r] for t in order[i + 1:]}
            shares[r], costs[r] = old_share | {task}, c
            for t in order[i + 1:]:
                need[t][r] = cost(r, shares[r] | {t})
            ended = search(i + 1)
            shares[r], costs[r] = old_share, old_cost
            for t, value in old_need.items():
                need[t][r] = value
            if not ended:
                return False
        return True

    ended = search(0)
    return best_shares, cut, used, ended


def _greedy(robots: Sequence[str], order: list[str], cost: Cost) -> dict[str, frozenset[str]]:
    shares = {r: frozenset() for r in robots}
    costs = {r: cost(r, frozenset()) for r in robots}
    for task in order:
        best_robot, best_key = None, (math.inf, math.inf)
        for r in robots:
            c = cost(r, shares[r] | {task})
            key = _key({**costs, r: c})
            if key < best_key:
                best_robot, best_key = r, key
        if best_robot is None:
            best_robot = robots[0]
        shares[best_robot] = shares[best_robot] | {task}
        costs[best_robot] = cost(best_robot, shares[best_robot])
    return shares


def _improve(robots: Sequence[str], shares: dict[str, frozenset[str]], cost: Cost) -> dict[str, frozenset[str]]:
    """Single-task moves and pairwise swaps, the best one at a time, while one improves."""
    shares = dict(shares)
    current = _key({r: cost(r, shares[r]) for r in robots})
    while True:
        best_key, best_shares = current, None
        for a in robots:
            for task in sorted(shares[a]):
                for b in robots:
                    if b == a:
                        continue
                    moves = [(shares[a] - {task}, shares[b] | {task})]
                    moves += [(shares[a] - {task} | {other}, shares[b] - {other} | {task}) for other in sorted(shares[b])]
                    for new_a, new_b in moves:
                        trial = {**shares, a: new_a, b: new_b}
                        key = _key({r: cost(r, trial[r]) for r in robots})
                        if key < best_key:
                            best_key, best_shares = key, trial
        if best_shares is None:
            return shares
        shares, current = best_shares, best_key
