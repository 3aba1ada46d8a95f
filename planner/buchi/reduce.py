"""Smaller Büchi automata with the same language: direct and reverse simulation, then pruning.

*Direct simulation* (Dill, Hu & Wong 1991; Somenzi & Bloem 2000 §4): ``t`` simulates ``s`` when
``s`` accepting implies ``t`` accepting and every edge ``s -α-> s'`` is matched, letter by letter,
by edges ``t -β-> t'`` with ``t'`` simulating ``s'``. It is computed as a greatest fixpoint on
guards (cube covering, never letters). Then:

- states that simulate each other are merged (the quotient keeps the language);
- an edge ``q -α-> s`` is dropped when ``q`` has an edge ``q -β-> t`` with ``α ⊆ β`` and ``t``
  strictly simulating ``s`` ("little brothers"), and likewise for initial states;
- states that reverse-simulate each other (same acceptance, initial alike, matching incoming
  edges) are merged too;
- states that are unreachable, or that reach no accepting cycle, are removed, and the states
  are renumbered in breadth-first order from the initial states.

The passes repeat while they remove states.

Simulation on guards needs about (number of edges)² guard checks, so it is skipped on automata
with more than :data:`SIMULATION_LIMIT` edges; up to :data:`LETTER_LIMIT` propositions it is
played on letter classes with bit sets, and skipped only above :data:`LETTER_SIMULATION_LIMIT`
edges (such as ``F p1 & … & F p8``, whose 256 states are needed).

>>> from planner.buchi.automaton import BuchiAutomaton
>>> t = ((0, 0),)
>>> ba = BuchiAutomaton(("a",), 3, (0,), frozenset({1, 2}), ((0, t, 1), (0, t, 2), (1, t, 1), (2, t, 2)))
>>> reduce_automaton(ba).num_states
2
"""

from __future__ import annotations

from collections import deque

from planner.buchi.automaton import BuchiAutomaton, Guard
from planner.buchi.cubes import guard_implies, letter_classes, simplify_guard
from planner.buchi.scc import can_reach, strongly_connected_components
from planner.budget import check

SIMULATION_LIMIT = 500
LETTER_LIMIT = 8
LETTER_SIMULATION_LIMIT = 2000


def reduce_automaton(ba: BuchiAutomaton) -> BuchiAutomaton:
    """``ba`` with simulation-equivalent states merged, dominated edges and useless states gone.

    An automaton too large for simulation is returned as it is: the callers pass the output of
    degeneralization, which has no unreachable or useless state (renumbering the 59,049 edges
    of ``F p1 & … & F p10`` took a fifth of its translation)."""
    if not simulation_applies(ba):
        return ba
    ba = prune(ba)
    while ba.num_states > 1 and simulation_applies(ba):
        before = ba.num_states
        ba = prune(_use_simulation(ba, direct_simulation(ba)))
        if len(ba.aps) <= LETTER_LIMIT:
            ba = prune(_merge(ba, reverse_simulation(ba)))
        if ba.num_states == before:
            break
    return ba


def simulation_applies(ba: BuchiAutomaton) -> bool:
    """Whether ``ba`` is small enough for the simulations (see the limits above)."""
    limit = LETTER_SIMULATION_LIMIT if len(ba.aps) <= LETTER_LIMIT else SIMULATION_LIMIT
    return ba.num_edges <= limit


def direct_simulation(ba: BuchiAutomaton) -> list[set[int]]:
    """``sim[s]``: the states that directly simulate ``s`` (``s`` itself included).

    Up to :data:`LETTER_LIMIT` propositions the game is played on letter classes with bit sets
    of successors; beyond, on guards by cube covering."""
    n = ba.num_states
    sim = [{t for t in range(n) if s not in ba.accepting or t in ba.accepting} for s in range(n)]
    if len(ba.aps) <= LETTER_LIMIT:
        return _simulation_on_letters(ba, sim)
    out = [ba.out_edges(s) for s in range(n)]
    changed = True
    while changed:
        changed = False
        for s in range(n):
            check("automaton")
            for t in sorted(sim[s]):
                if t != s and not _matches(out[s], out[t], sim):
                    sim[s].discard(t)
                    changed = True
    return sim


def _simulation_on_letters(ba: BuchiAutomaton, sim: list[set[int]]) -> list[set[int]]:
    n = ba.num_states
    _, letters = letter_classes(len(ba.aps), [ba])
    succ = [[sum(1 << t for t in ba.successors(s, letter)) for letter in letters] for s in range(n)]
    spread = [[_bits(mask) for mask in row] for row in succ]
    return _refine([sum(1 << t for t in sim[s]) for s in range(n)], succ, spread)


def _refine(above: list[int], moves: list[list[int]], spread: list[list[list[int]]]) -> list[set[int]]:
    """The greatest simulation inside ``above`` (bit masks): ``t`` stays above ``s`` while every
    move of ``s`` on letter class ``c`` to ``s2`` (``spread[s][c]``) is matched by a move of ``t``
    on ``c`` (``moves[t][c]``, a mask) into a state above ``s2``."""
    changed = True
    while changed:
        changed = False
        for s in range(len(above)):
            check("automaton")
            for t in _bits(above[s]):
                if t != s and not all(
                    moves[t][c] & above[s2] for c, targets in enumerate(spread[s]) for s2 in targets
                ):
                    above[s] &= ~(1 << t)
                    changed = True
    return [set(_bits(mask)) for mask in above]


def reverse_simulation(ba: BuchiAutomaton) -> list[set[int]]:
    """``co[s]``: the states that reverse-simulate ``s`` (Somenzi & Bloem 2000 §4): ``t`` is
    accepting and initial if ``s`` is, and every edge ``s' -α-> s`` is matched, letter by
    letter, by an edge ``t' -β-> t`` with ``t'`` reverse-simulating ``s'``."""
    n = ba.num_states
    _, letters = letter_classes(len(ba.aps), [ba])
    pred = [[0] * len(letters) for _ in range(n)]
    for q in range(n):
        for c, letter in enumerate(letters):
            for t in ba.successors(q, letter):
                pred[t][c] |= 1 << q
    spread = [[_bits(mask) for mask in row] for row in pred]
    initial = set(ba.initial)
    above = [
        sum(1 << t for t in range(n)
            if (s not in ba.accepting or t in ba.accepting) and (s not in initial or t in initial))
        for s in range(n)
    ]
    return _refine(above, pred, spread)


def _merge(ba: BuchiAutomaton, sim: list[set[int]]) -> BuchiAutomaton:
    """The quotient by mutual (reverse) simulation: every edge of every member kept."""
    rep = [min(t for t in sim[s] if s in sim[t]) for s in range(ba.num_states)]
    edges: dict[tuple[int, int], list] = {}
    for src, guard, dst in ba.edges:
        edges.setdefault((rep[src], rep[dst]), []).extend(guard)
    return BuchiAutomaton(
        ba.aps,
        ba.num_states,
        tuple(sorted({rep[s] for s in ba.initial})),
        frozenset(rep[s] for s in ba.accepting),
        tuple((s, simplify_guard(g), d) for (s, d), g in sorted(edges.items())),
        ba.formula,
    )


def _bits(mask: int) -> list[int]:
    return [i for i in range(mask.bit_length()) if mask >> i & 1]


def _matches(mine: tuple, theirs: tuple, sim: list[set[int]]) -> bool:
    """Whether every edge in ``mine`` is covered by edges in ``theirs`` to simulating states."""
    for guard, dst in mine:
        cover = tuple(cube for g, t in theirs if t in sim[dst] for cube in g)
        if not guard_implies(guard, cover):
            return False
    return True


def _use_simulation(ba: BuchiAutomaton, sim: list[set[int]]) -> BuchiAutomaton:
    n = ba.num_states
    rep = [min(t for t in sim[s] if s in sim[t]) for s in range(n)]

    def strictly_below(s: int, t: int) -> bool:
        return rep[s] != rep[t] and t in sim[s]

    edges: dict[tuple[int, int], list] = {}
    for src in range(n):
        if rep[src] != src:
            continue
        out = [(guard, rep[dst]) for guard, dst in ba.out_edges(src)]
        for guard, dst in out:
            if not any(strictly_below(dst, t) and guard_implies(guard, g) for g, t in out):
                edges.setdefault((src, dst), []).extend(guard)
    initial = sorted({rep[s] for s in ba.initial})
    initial = [s for s in initial if not any(strictly_below(s, t) for t in initial)]
    return BuchiAutomaton(
        ba.aps,
        n,
        tuple(initial),
        frozenset(rep[s] for s in ba.accepting),
        tuple((s, simplify_guard(g), d) for (s, d), g in sorted(edges.items())),
        ba.formula,
    )


def prune(ba: BuchiAutomaton) -> BuchiAutomaton:
    """Keep the states reachable from an initial state that can reach an accepting cycle;
    number them in breadth-first order. An empty language gives one rejecting state."""
    n = ba.num_states
    succ: list[list[int]] = [[] for _ in range(n)]
    for src, _, dst in ba.edges:
        succ[src].append(dst)
    comp = strongly_connected_components(succ)
    good = {comp[s] for s, _, d in ba.edges if comp[s] == comp[d] and s in ba.accepting}
    alive = can_reach(succ, [comp[s] in good for s in range(n)])
    order: dict[int, int] = {}
    queue = deque(s for s in ba.initial if alive[s])
    for s in queue:
        order.setdefault(s, len(order))
    while queue:
        s = queue.popleft()
        for guard, dst in ba.out_edges(s):
            if alive[dst] and dst not in order:
                order[dst] = len(order)
                queue.append(dst)
    if not order:
        return BuchiAutomaton(ba.aps, 1, (0,), frozenset(), (), ba.formula)
    edges: list[tuple[int, Guard, int]] = sorted(
        (order[s], g, order[d]) for s, g, d in ba.edges if s in order and d in order
    )
    return BuchiAutomaton(
        ba.aps,
        len(order),
        tuple(sorted(order[s] for s in ba.initial if s in order)),
        frozenset(order[s] for s in ba.accepting if s in order),
        tuple(edges),
        ba.formula,
    )
