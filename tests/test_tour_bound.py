"""The Held–Karp bound (planner/planning/tour_bound.py) and the missing-mark bound of the exact
planner's loop searches built on it (docs/design/exact-lasso.md) never exceed the cheapest
tour or walk they bound, checked against brute force over every visiting order."""

from __future__ import annotations

import itertools

import numpy as np
from conftest import examples
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import dijkstra

from planner.planning.exact import _Missing
from planner.planning.laps import Laps
from planner.ltl.parser import parse
from planner.planning.paths import csr
from planner.planning.tour_bound import one_tree, penalties, spanning_tree


@st.composite
def graphs(draw: st.DrawFn) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """A connected random graph of 3–6 nodes with integer weights 1–9, both directions."""
    n = draw(st.integers(3, 6))
    pairs = {(draw(st.integers(0, i - 1)), i) for i in range(1, n)}
    pairs |= set(draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)).filter(lambda p: p[0] < p[1]),
                               max_size=6)))
    pairs = sorted(pairs)
    w = np.array([draw(st.integers(1, 9)) for _ in pairs], dtype=float)
    a, b = np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])
    return n, np.concatenate([a, b]), np.concatenate([b, a]), np.concatenate([w, w])


def cheapest_tour(cost: np.ndarray) -> float:
    k = len(cost)
    return min(sum(cost[a, b] for a, b in zip((0, *order), (*order, 0)))
               for order in itertools.permutations(range(1, k)))


@settings(max_examples=examples(100), deadline=None, derandomize=True)
@given(graphs())
def test_the_held_karp_bound_lies_between_the_spanning_tree_and_the_cheapest_tour(graph) -> None:
    n, src, dst, w = graph
    cost = dijkstra(csr(n, src, dst, w))
    bound = one_tree(cost, penalties(cost))
    assert spanning_tree(cost)[0] - 1e-9 <= bound <= cheapest_tour(cost) + 1e-9


@settings(max_examples=examples(100), deadline=None, derandomize=True)
@given(graphs(), st.sampled_from([0.5, 1.0, 2.0]), st.integers(0, 5))
def test_the_missing_mark_bound_never_exceeds_the_cheapest_rest_of_the_loop(graph, lam: float, root: int) -> None:
    """Every node a room (r0 … r(n-1)): from q, having collected ``got``, the loop visits every
    other room and comes back to the root r; no order does it cheaper than the bound."""
    n, src, dst, w = graph
    sym = csr(n, src, dst, w)
    dist = lam * dijkstra(sym)
    laps = Laps(parse(" & ".join(f"G F r{i}" for i in range(n))))
    letters = [laps.step(laps.letter({f"r{i}"})) for i in range(n)]
    missing = _Missing(laps, list(enumerate(letters)), sym, lam)
    r = root % n
    bound = missing.rooted(r)
    for size in range(n):
        for got in itertools.combinations(range(n), size):
            e = 0
            for i in got:
                e = laps.then(e, letters[i])
            rest = [i for i in range(n) if i not in got]
            for q in range(n):
                walk = min(sum(dist[a, b] for a, b in zip((q, *order), (*order, r)))
                           for order in itertools.permutations(rest))
                assert bound(q, e) <= walk + 1e-9
