"""Patrols (``G F r1 & … & G F rk``) planned exactly against an independent Held–Karp oracle
(docs/design/exact-lasso.md, docs/plan.md): the cheapest lasso is a knot x reached from the start
and the cheapest closed walk through x and one node of every room, so its cost is
min over x of d(start, x) + λ·(cheapest such tour), the tour found by Held–Karp over rooms
(the node of each room chosen along the way) on the roadmap's shortest-path distances.

The automaton is built over the roadmap's labels (one room per node), so patrols of more rooms
than propositions the full alphabet allows (2^20 letters) plan too."""

from __future__ import annotations

import itertools
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from conftest import examples
from scipy.sparse.csgraph import dijkstra

from planner.planning.paths import csr

from planner.planning.plan import optimal_plan
from planner.roadmap import Roadmap
from planner.planning.ts import TransitionSystem


def held_karp(dist: np.ndarray, start: int, rooms: list[list[int]], lam: float) -> float:
    """min over knots x of dist[start, x] + λ·(cheapest closed walk from x through one node of
    each room), by Held–Karp over (rooms visited, node of the last room)."""
    k, best = len(rooms), math.inf
    for x in range(len(dist)):
        if not math.isfinite(dist[start, x]):
            continue
        cost: dict[tuple[int, int], float] = {(1 << i, v): dist[x, v] for i, room in enumerate(rooms) for v in room}
        for size in range(2, k + 1):
            for subset in itertools.combinations(range(k), size):
                mask = sum(1 << i for i in subset)
                for i in subset:
                    for v in rooms[i]:
                        cost[(mask, v)] = min(cost.get((mask ^ 1 << i, u), math.inf) + dist[u, v]
                                              for j in subset if j != i for u in rooms[j])
        tour = min(cost[((1 << k) - 1, v)] + dist[v, x] for v in rooms[-1] + [u for r in rooms[:-1] for u in r])
        best = min(best, dist[start, x] + lam * tour)
    return best


@st.composite
def patrols(draw: st.DrawFn) -> tuple[Roadmap, int]:
    """A connected random roadmap of 3–9 nodes, integer weights, 1–5 rooms (a room on one or two
    nodes, some nodes in no room), a random start."""
    n = draw(st.integers(3, 9))
    pairs = {(draw(st.integers(0, i - 1)), i) for i in range(1, n)}
    pairs |= set(draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)).filter(lambda p: p[0] < p[1]),
                               max_size=3)))
    room_of = [draw(st.integers(-1, 4)) for _ in range(n)]
    room_of[0] = max(room_of[0], 0)
    used = sorted({r for r in room_of if r >= 0})
    nodes = [{"id": f"q{i}", "x": float(i), "y": 0.0, "props": [f"r{room_of[i]}"] if room_of[i] >= 0 else []}
             for i in range(n)]
    edges = [{"u": f"q{i}", "v": f"q{j}", "weight": draw(st.integers(1, 4))} for i, j in sorted(pairs)]
    rm = Roadmap.model_validate({"nodes": nodes, "edges": edges, "start": f"q{draw(st.integers(0, n - 1))}"})
    return rm, used


@settings(max_examples=examples(300), deadline=None, derandomize=True)
@given(patrols(), st.sampled_from([0.5, 1.0, 2.0]))
def test_patrol_costs_the_held_karp_optimum(case: tuple[Roadmap, list[int]], lam: float) -> None:
    rm, used = case
    ts = TransitionSystem.from_roadmap(rm)
    src = np.repeat(np.arange(ts.num_states), np.diff(ts.indptr))
    dist = dijkstra(csr(ts.num_states, src, ts.indices, ts.weights))
    rooms = [[q for q, label in enumerate(ts.labels) if f"r{i}" in label] for i in used]
    plan = optimal_plan(rm, " & ".join(f"G F r{i}" for i in used), suffix_weight=lam)
    assert math.isclose(plan.cost.total, held_karp(dist, ts.init, rooms, lam), abs_tol=1e-9)
    assert all(any(f"r{i}" in rm.node(q).props for q in plan.suffix) for i in used)


def test_a_patrol_of_thirty_rooms_on_a_ring_plans() -> None:
    """30 propositions (2^30 letters over all of them): the automaton over the ring's 30 labels
    is one state of 31 edges; the cheapest patrol is once round the ring."""
    n = 30
    nodes = [{"id": f"q{i}", "x": math.cos(i), "y": math.sin(i), "props": [f"r{i}"]} for i in range(n)]
    edges = [{"u": f"q{i}", "v": f"q{(i + 1) % n}", "weight": 1.0} for i in range(n)]
    rm = Roadmap.model_validate({"nodes": nodes, "edges": edges, "start": "q7"})
    plan = optimal_plan(rm, " & ".join(f"G F r{i}" for i in range(n)))
    assert plan.cost.total == n and plan.prefix == [] and sorted(plan.suffix) == sorted(f"q{i}" for i in range(n))
