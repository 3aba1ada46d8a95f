"""TGBA → state-based Büchi automaton: SCC pruning, then degeneralization by levels.

First the TGBA's strongly connected components are classified (Somenzi & Bloem 2000 §4; Spot's
``scc_filter``): a component is *accepting* when a cycle inside it can visit every acceptance
set, i.e. no eventuality is put off by all of its edges. States that cannot reach an accepting
component are removed; acceptance sets that an accepting component satisfies on every edge are
ignored there, and so are sets implied by another one (whose edges include all edges of that
one) and sets that every cycle meeting the other kept sets meets (the strict ordered patrol's
return rules: 18 states → 13); edges between components carry no acceptance at all.

Then each state ``q`` of an accepting component with ``k`` relevant sets becomes copies
``(q, level)``, ``0 <= level <= k``: an edge advances the level past every set it belongs to,
in order, and the copies at level ``k`` are the accepting states (a copy at level ``k`` moves on
as if at level 0). A component with ``k = 0`` is accepting everywhere; states of the other
components get one non-accepting copy. Entering a component reuses a copy that exists already
(Spot's "level cache"), since any entry level is correct there.

>>> from planner.buchi.tgba import build_tgba
>>> from planner.ltl.formula import Finally, Globally, Prop
>>> ba = degeneralize(build_tgba(Globally(Finally(Prop("a"))), ("a",)))
>>> ba.num_states, sorted(ba.accepting)
(2, [1])
"""

from __future__ import annotations

from typing import Sequence

from planner.buchi.automaton import BuchiAutomaton, Cube, Guard
from planner.buchi.cubes import simplify_guard
from planner.buchi.scc import can_reach, strongly_connected_components
from planner.buchi.tgba import Tgba
from planner.budget import check


def degeneralize(tgba: Tgba, formula: str = "", order: Sequence[int] = ()) -> BuchiAutomaton:
    """The state-based Büchi automaton with the language of ``tgba``; the levels pass the
    acceptance sets in ``order`` (default: by number)."""
    n = len(tgba.states)
    comp, accepting_comp, any_prom, proms, pairs = _components(tgba)
    num_comp = len(proms)
    useful = can_reach(tgba.successors(), [accepting_comp[comp[q]] for q in range(n)])
    if not useful[0]:
        return BuchiAutomaton(tgba.aps, 1, (0,), frozenset(), (), formula)
    sets = [
        _needed([1 << e for e in order or range(tgba.num_sets) if any_prom[c] >> e & 1], proms[c], pairs[c])
        if accepting_comp[c] else []
        for c in range(num_comp)
    ]
    out: list[list[tuple[Guard, int, int]]] = [[] for _ in range(n)]
    put_off = [0] * n
    for src, guard, dst, prom in tgba.edges:
        if useful[src] and useful[dst]:
            out[src].append((guard, dst, prom))
            if comp[src] == comp[dst]:
                put_off[dst] |= prom
    entry = [_skip(sets[comp[q]], 0, put_off[q]) for q in range(n)]

    ids: dict[tuple[int, int], int] = {(0, entry[0]): 0}
    first_copy = {0: entry[0]}
    todo = [(0, entry[0])]
    edges: dict[tuple[int, int], list[Cube]] = {}
    while todo:
        check("automaton", len(ids))
        q, level = todo.pop()
        src = ids[(q, level)]
        c = comp[q]
        relevant = sets[c]
        start = 0 if level == len(relevant) else level
        for guard, dst, prom in out[q]:
            if comp[dst] != c:
                target = (dst, first_copy.get(dst, entry[dst]))
            elif relevant:
                target = (dst, _skip(relevant, start, prom))
            else:
                target = (dst, 0)
            tid = ids.get(target)
            if tid is None:
                tid = ids[target] = len(ids)
                first_copy.setdefault(dst, target[1])
                todo.append(target)
            cubes = edges.get((src, tid))
            if cubes is None:
                edges[(src, tid)] = list(guard)
            else:
                cubes.extend(guard)
    accepting = frozenset(
        i for (q, level), i in ids.items() if accepting_comp[comp[q]] and level == len(sets[comp[q]])
    )
    ba_edges = tuple(
        (src, simplify_guard(cubes) if len(cubes) > 1 else (cubes[0],), dst)
        for (src, dst), cubes in sorted(edges.items())
    )
    return BuchiAutomaton(tgba.aps, len(ids), (0,), accepting, ba_edges, formula)


def needed_sets(tgba: Tgba) -> list[int]:
    """The acceptance sets that degeneralization keeps in some component (by number)."""
    _, accepting_comp, any_prom, proms, pairs = _components(tgba)
    kept = 0
    for c, prom_list in enumerate(proms):
        if accepting_comp[c]:
            for bit in _needed([1 << e for e in range(tgba.num_sets) if any_prom[c] >> e & 1], prom_list, pairs[c]):
                kept |= bit
    return [e for e in range(tgba.num_sets) if kept >> e & 1]


def _components(tgba: Tgba) -> tuple[list[int], list[bool], list[int], list[list[int]], list[list[tuple[int, int]]]]:
    """The component of each state, whether each component is accepting, the sets its edges
    put off, and the promises and the ends of its internal edges."""
    comp = strongly_connected_components(tgba.successors())
    num_comp = max(comp) + 1
    all_prom = [-1] * num_comp
    any_prom = [0] * num_comp
    proms: list[list[int]] = [[] for _ in range(num_comp)]
    pairs: list[list[tuple[int, int]]] = [[] for _ in range(num_comp)]
    for src, _, dst, prom in tgba.edges:
        c = comp[src]
        if comp[dst] == c:
            all_prom[c] &= prom
            any_prom[c] |= prom
            proms[c].append(prom)
            pairs[c].append((src, dst))
    accepting_comp = [bool(proms[c]) and all_prom[c] == 0 for c in range(num_comp)]
    return comp, accepting_comp, any_prom, proms, pairs


def _needed(relevant: list[int], proms: list[int], pairs: list[tuple[int, int]]) -> list[int]:
    """The acceptance sets of a component that no other one implies: a set whose edges include
    all edges of another set is met whenever that one is (Spot's acceptance simplification),
    and a set that every cycle meeting the other kept sets meets is dropped too
    (:func:`_met_by_others`)."""
    members = {e: sum(1 << i for i, prom in enumerate(proms) if not prom & e) for e in relevant}
    kept: list[int] = []
    for e in relevant:
        mine = members[e]
        if not any(
            f != e and members[f] & mine == members[f] and (members[f] != mine or f in kept)
            for f in relevant
        ):
            kept.append(e)
    for e in list(kept):
        if _met_by_others(e, [f for f in kept if f != e], proms, pairs):
            kept.remove(e)
    return kept


def _met_by_others(e: int, others: list[int], proms: list[int], pairs: list[tuple[int, int]]) -> bool:
    """Whether every cycle of the component that meets all sets ``others`` meets set ``e``:
    no component of the edges outside ``e`` has an edge in each of ``others``. Dropping such a
    set keeps the language, and dropping them one after another does too (a cycle that meets
    the sets kept meets each one dropped, last first).

    >>> _met_by_others(1, [2], [0, 1], [(0, 1), (1, 0)])
    True
    """
    local = sorted({q for pair in pairs for q in pair})
    index = {q: i for i, q in enumerate(local)}
    succ: list[list[int]] = [[] for _ in local]
    inside = [(index[src], index[dst], prom) for (src, dst), prom in zip(pairs, proms) if prom & e]
    for src, dst, _ in inside:
        succ[src].append(dst)
    sub = strongly_connected_components(succ)
    met: dict[int, int] = {}
    for src, dst, prom in inside:
        if sub[src] == sub[dst]:
            met[sub[src]] = met.get(sub[src], 0) | ~prom
    want = sum(others)
    return not any(bits & want == want for bits in met.values())


def _skip(relevant: list[int], level: int, prom: int) -> int:
    """The level after an edge with promises ``prom`` from ``level``: past every set in order
    that the edge belongs to (Spot's "degen-lskip")."""
    while level < len(relevant) and not prom & relevant[level]:
        level += 1
    return level
