"""The exact core with shortcuts (the extended planner's macro transitions, docs/extended.md)
against a brute-force oracle: every lasso of roadmap moves, waits and whole shortcuts up to a
number of moves, in increasing cost, its word checked with ``holds``.

The run must be made of real moves (roadmap edges, waits, the shortcuts it says it takes, each
whole), satisfy the formula, cost what it says; no lasso the oracle sees may be cheaper, and when
the run itself has few enough moves for the oracle to see, its cost must *equal* the optimum."""

from __future__ import annotations

import math

import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st
from conftest import examples
from test_exact import TEMPLATES, holds_on, roadmaps, shortest_word

from planner.planning.exact import Shortcut, cheapest_run
from planner.planning.laps import Laps
from planner.ltl.parser import parse
from planner.planning.product import formula_for
from planner.roadmap import Roadmap
from planner.planning.ts import TransitionSystem

BOUND = 5
"""The oracle sees every lasso of at most this many moves (prefix and loop together)."""


@st.composite
def shortcuts(draw: st.DrawFn, ts: TransitionSystem) -> list[tuple[tuple[int, ...], float]]:
    """One to three random walks of 2–5 nodes (waits included), often from the start, with costs
    below, at and above the walk's own."""
    found = []
    for _ in range(draw(st.integers(1, 3))):
        walk = [draw(st.one_of(st.just(ts.init), st.integers(0, ts.num_states - 1)))]
        for _ in range(draw(st.integers(1, 4))):
            walk.append(draw(st.sampled_from([walk[-1], *map(int, ts.neighbors(walk[-1]))])))
        found.append((tuple(walk), draw(st.sampled_from([1e-3, 1e-3, 0.5, 1.0, 4.0]))))
    return found


def oracle(ts: TransitionSystem, formula, cuts: list[tuple[tuple[int, ...], float]], lam: float) -> float:
    """The cheapest lasso of at most ``BOUND`` moves that satisfies ``formula`` (inf: none). A
    move is (nodes read, end node, cost): a roadmap move or wait reads its start's label, a
    shortcut its walk's labels but the last."""
    moves = [[((q,), r, ts.weight(q, r)) for r in [q, *map(int, ts.neighbors(q))]] for q in range(ts.num_states)]
    for walk, cost in cuts:
        moves[walk[0]].append((walk[:-1], walk[-1], cost))
    lassos = []
    walks = [([ts.init], [])]
    for at, taken in walks:
        costs = [0.0]
        for _, _, c in taken:
            costs.append(costs[-1] + c)
        for k in range(len(taken)):
            if at[k] == at[-1]:
                read = [q for nodes, _, _ in taken for q in nodes]
                split = sum(len(nodes) for nodes, _, _ in taken[:k])
                lassos.append((costs[k] + lam * (costs[-1] - costs[k]), read[:split], read[split:]))
        if len(taken) < BOUND:
            walks.extend((at + [end], taken + [(nodes, end, c)]) for nodes, end, c in moves[at[-1]])
    for cost, prefix, loop in sorted(lassos, key=lambda x: x[0]):
        if holds_on(formula, *shortest_word([ts.labels[q] for q in prefix], [ts.labels[q] for q in loop])):
            return cost
    return math.inf


def moves_of(ts: TransitionSystem, nodes: list[int], cuts, taken: list[tuple[int, int]], close: bool) -> tuple[int, float]:
    """Check that ``nodes`` (then back to nodes[0] when ``close``) is made of roadmap moves and
    the shortcuts ``taken`` (index, position): the number of moves and their cost."""
    count, cost, i = 0, 0.0, 0
    at = dict((pos, k) for k, pos in taken)
    end = nodes + [nodes[0]] if close else nodes
    while i < len(end) - 1:
        if i in at:
            walk, c = cuts[at[i]]
            assert tuple(end[i:i + len(walk)]) == walk
            i += len(walk) - 1
            cost += c
        else:
            cost += ts.weight(end[i], end[i + 1])
            i += 1
        count += 1
    return count, cost


@settings(max_examples=examples(400), deadline=None, derandomize=True)
@given(roadmaps(max_nodes=5), st.sampled_from(TEMPLATES), st.sampled_from([0.5, 1.0, 2.0]), st.data())
def test_runs_with_shortcuts_cost_the_oracle_optimum(roadmap: Roadmap, text: str, lam: float, data) -> None:
    ts = TransitionSystem.from_roadmap(roadmap)
    formula = parse(text)
    laps = Laps(formula_for(ts, formula))
    cuts = data.draw(shortcuts(ts))
    extra = [Shortcut(walk, cost, laps.word(laps.letter(ts.labels[q]) for q in walk[:-1])) for walk, cost in cuts]
    want = oracle(ts, formula, cuts, lam)
    run = cheapest_run(ts, laps, suffix_weight=lam, shortcuts=extra)
    if run is None:
        event("no run")
        assert math.isinf(want), f"no run, but a lasso of cost {want} satisfies {formula}"
        return
    head = run.prefix + run.loop[:1]
    n_prefix, c_prefix = moves_of(ts, head, cuts, [(k, at) for k, inside, at in run.taken if not inside], False)
    n_loop, c_loop = moves_of(ts, run.loop, cuts, [(k, at) for k, inside, at in run.taken if inside], True)
    assert run.cost == pytest.approx(c_prefix + lam * c_loop)
    assert holds_on(formula, *shortest_word([ts.labels[q] for q in run.prefix], [ts.labels[q] for q in run.loop]))
    assert run.cost <= want + 1e-9, (text, run, want)
    event("takes a shortcut" if run.taken else "takes none")
    if n_prefix + n_loop <= BOUND:
        assert run.cost == pytest.approx(want), (text, run, want)


def test_a_shortcut_read_from_some_states_only_is_taken_from_those() -> None:
    """``F b`` on a line a – x – b: the shortcut a → b is taken for almost nothing; restricted
    to no automaton state it is never taken, and the run drives the roadmap (cost 2)."""
    roadmap = Roadmap.model_validate({
        "nodes": [{"id": "a", "x": 0, "y": 0, "props": ["a"]}, {"id": "x", "x": 1, "y": 0},
                  {"id": "b", "x": 2, "y": 0, "props": ["b"]}],
        "edges": [{"u": "a", "v": "x"}, {"u": "x", "v": "b"}], "start": "a"})
    ts = TransitionSystem.from_roadmap(roadmap)
    laps = Laps(parse("F b"))
    walk = (0, 1, 2)
    whole = laps.word(laps.letter(ts.labels[q]) for q in walk[:-1])
    free = cheapest_run(ts, laps, shortcuts=[Shortcut(walk, 1e-3, whole)])
    assert free is not None and free.taken == ((0, False, 0),) and free.cost == pytest.approx(1e-3)
    none = cheapest_run(ts, laps, shortcuts=[Shortcut(walk, 1e-3, laps.restrict(whole, []))])
    assert none is not None and none.taken == () and none.cost == pytest.approx(2.0)
