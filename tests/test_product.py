"""The product TS × BA (docs/design/algorithms.md §3) against a naive product built pair by pair."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import examples
from planner.buchi.automaton import BuchiAutomaton
from planner.planning.product import build_product
from planner.roadmap import Roadmap
from planner.planning.ts import TransitionSystem

PROPS = ("a", "b", "c")


@st.composite
def roadmaps(draw: st.DrawFn, max_nodes: int = 6) -> Roadmap:
    """Small random roadmaps with random labels, integer weights and a random start."""
    n = draw(st.integers(1, max_nodes))
    nodes = [
        {"id": f"q{i}", "x": float(i), "y": float(i % 2), "props": sorted(draw(st.frozensets(st.sampled_from(PROPS))))}
        for i in range(n)
    ]
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    chosen = draw(st.lists(st.sampled_from(pairs), unique=True)) if pairs else []
    edges = [{"u": f"q{i}", "v": f"q{j}", "weight": draw(st.integers(1, 5))} for i, j in chosen]
    return Roadmap.model_validate({"nodes": nodes, "edges": edges, "start": f"q{draw(st.integers(0, n - 1))}"})


@st.composite
def automata(draw: st.DrawFn, max_states: int = 4) -> BuchiAutomaton:
    """Random Büchi automata over ``a``, ``b`` with random cube guards."""
    n = draw(st.integers(1, max_states))
    cube = st.tuples(st.integers(0, 3), st.integers(0, 3)).filter(lambda c: c[0] & c[1] == 0)
    edges = []
    for s in range(n):
        for t in range(n):
            guard = draw(st.lists(cube, max_size=2, unique=True))
            if guard:
                edges.append((s, tuple(guard), t))
    initial = tuple(sorted(draw(st.sets(st.integers(0, n - 1), min_size=1))))
    accepting = frozenset(draw(st.sets(st.integers(0, n - 1))))
    return BuchiAutomaton(aps=("a", "b"), num_states=n, initial=initial, accepting=accepting, edges=tuple(edges))


def naive_product(ts: TransitionSystem, ba: BuchiAutomaton) -> tuple[set, set, dict]:
    """Initial pairs, reachable pairs and edges {(pair, pair): cost}, by a plain search."""
    letter = [ba.letter(label) for label in ts.labels]
    init = {(ts.init, t) for s in ba.initial for t in ba.successors(s, letter[ts.init])}
    seen, todo, edges = set(init), list(init), {}
    while todo:
        q, s = todo.pop()
        for q2 in [q, *map(int, ts.neighbors(q))]:
            for s2 in ba.successors(s, letter[q2]):
                edges[((q, s), (q2, s2))] = ts.weight(q, q2)
                if (q2, s2) not in seen:
                    seen.add((q2, s2))
                    todo.append((q2, s2))
    return init, seen, edges


@settings(max_examples=examples(150), deadline=None)
@given(roadmaps(), automata())
def test_product_equals_the_naive_product(roadmap: Roadmap, ba: BuchiAutomaton) -> None:
    ts = TransitionSystem.from_roadmap(roadmap)
    p = build_product(ts, ba)
    init, seen, edges = naive_product(ts, ba)
    pairs = [p.pair(i) for i in range(p.num_states)]
    assert pairs == sorted(seen)
    assert {pairs[i] for i in p.init} == init
    got = {(pairs[a], pairs[b]): w for a, b, w in zip(p.src.tolist(), p.dst.tolist(), p.weight.tolist())}
    assert got == edges and p.num_edges == len(edges)
    assert p.accepting.tolist() == [s in ba.accepting for _, s in pairs]
    order = np.lexsort((p.dst, p.src))
    assert (order == np.arange(p.num_edges)).all()
    for q in range(ts.num_states):
        assert [pairs[i] for i in p.states_at(q)] == [x for x in pairs if x[0] == q]
        for s in range(ba.num_states):
            assert p.index(q, s) == (pairs.index((q, s)) if (q, s) in seen else -1)
    graph = p.graph()
    assert graph.nnz == p.num_edges
    for a, b, w in zip(p.src, p.dst, p.weight):
        assert graph[a, b] == w


def line(n: int) -> Roadmap:
    return Roadmap.model_validate(
        {
            "nodes": [{"id": f"q{i}", "x": float(i), "y": 0.0} for i in range(n)],
            "edges": [{"u": f"q{i}", "v": f"q{i + 1}"} for i in range(n - 1)],
        }
    )


TRUE_BA = BuchiAutomaton(aps=(), num_states=1, initial=(0,), accepting=frozenset({0}), edges=((0, ((0, 0),), 0),))


def test_waits_are_zero_cost_self_loops_and_the_start_label_is_read_first() -> None:
    ts = TransitionSystem.from_roadmap(line(3))
    p = build_product(ts, TRUE_BA)
    assert p.num_states == 3 and p.init.tolist() == [0]
    waits = p.src == p.dst
    assert waits.sum() == 3 and (p.weight[waits] == 0).all()
    # "q1" (the robot starts in q1) read from q0: no initial state at all.
    starts_in_q1 = BuchiAutomaton(aps=("q1",), num_states=1, initial=(0,), accepting=frozenset({0}),
                                  edges=((0, ((1, 0),), 0),))
    assert build_product(ts, starts_in_q1).num_states == 0
