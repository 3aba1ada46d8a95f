"""The automaton reading robot walks on a roadmap, with the lap relations of
:mod:`planner.planning.laps` (docs/design/exact-lasso.md; the extended planner's use in
docs/design/algorithms.md §6).

The convention is the exact planner's: the automaton state kept with a node is the one *before*
the node's label is read, and a move (or a wait) reads the label of the node it leaves. So a
walk q0 … qk from state s reads the labels of q0 … q(k-1) and ends at qk in the states of
``R_walk`` from s.

A pair (node q, state s) is **live** when some robot run from q, the automaton in s, is accepted:
in the product of the roadmap (waits included) and the pruned TGBA, (q, s) reaches a cycle
that stays in one accepting component of the automaton and collects all its relevant marks.

>>> from planner.ltl.parser import parse
>>> from planner.roadmap import Roadmap
>>> rm = Roadmap.model_validate({"nodes": [{"id": "q0", "x": 0, "y": 0}, {"id": "q1", "x": 1, "y": 0, "props": ["o"]},
...     {"id": "q2", "x": 2, "y": 0, "props": ["a"]}, {"id": "q3", "x": 0, "y": 1, "props": ["a"]}],
...     "edges": [{"u": "q0", "v": "q1"}, {"u": "q1", "v": "q2"}, {"u": "q0", "v": "q3"}]})
>>> ts = TransitionSystem.from_roadmap(rm)
>>> reader = WalkReader(ts, Laps(parse("F a & G !o")))
>>> reader.ends(0, [0, 1, 2])
(set(), 1)
>>> reader.live[:, 0].tolist()
[True, False, False, True]
"""

from __future__ import annotations

from functools import cached_property
from typing import Sequence

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components

from planner.planning.laps import Laps
from planner.budget import check
from planner.planning.paths import csr
from planner.planning.product import expand_ranges, moves_with_waits
from planner.planning.ts import TransitionSystem


class WalkReader:
    """``laps``' automaton reading walks of ``ts``: per node its label's relation (``gen``),
    the product graph of the (node, state) pairs reachable from (start, initial state)
    (``src``, ``dst``, ``weight``: pair q·S + s, waits included) and which of them are live
    (``live``, an (nodes, states) bool array; unreachable pairs are not live).

    Built breadth first with numpy, as :func:`planner.planning.product.build_product` builds its
    product, under the same budgets (``pairs``, ``product``)."""

    def __init__(self, ts: TransitionSystem, laps: Laps) -> None:
        self.ts, self.laps = ts, laps
        self.size = size = laps.num_states
        of_label = {label: laps.step(laps.letter(label)) for label in dict.fromkeys(ts.labels)}
        self.gen = [of_label[label] for label in ts.labels]
        n = ts.num_states
        local = {g: k for k, g in enumerate(sorted(set(self.gen)))}
        gen_of_node = np.array([local[g] for g in self.gen], dtype=np.int64)
        counts, targets, marks = [], [], []
        for g in sorted(local):
            for row in laps.relations[g] if size else ():
                counts.append(len(row))
                targets += [t for t, _ in row]
                marks += [_union(masks) for _, masks in row]
        succ_ptr = np.zeros(len(counts) + 1, dtype=np.int64)
        np.cumsum(counts, out=succ_ptr[1:])
        succ_dst, succ_marks = np.array(targets, dtype=np.int64), np.array(marks, dtype=np.int64)
        move_ptr, move_dst, move_cost = moves_with_waits(ts)
        check("pairs", n * size)
        seen = np.zeros(n * size, dtype=bool)
        frontier = np.array([ts.init * size] if size else [], dtype=np.int64)
        seen[frontier] = True
        parts: list[tuple[np.ndarray, ...]] = []
        reached = len(frontier)
        while len(frontier):
            check("product", reached)
            node, state = np.divmod(frontier, size)
            key = gen_of_node[node] * size + state
            owner, succ = expand_ranges(succ_ptr[key], succ_ptr[key + 1] - succ_ptr[key])
            owner2, move = expand_ranges(move_ptr[node[owner]], move_ptr[node[owner] + 1] - move_ptr[node[owner]])
            dst = move_dst[move] * size + succ_dst[succ][owner2]
            parts.append((frontier[owner][owner2], dst, move_cost[move], succ_marks[succ][owner2]))
            fresh = np.unique(dst[~seen[dst]])
            seen[fresh] = True
            frontier = fresh
            reached += len(fresh)
        if parts:
            self.src, self.dst, self.weight, found = (np.concatenate(x) for x in zip(*parts))
        else:
            self.src = self.dst = found = np.zeros(0, dtype=np.int64)
            self.weight = np.zeros(0)
        self.live = _live(n * size, self.src, self.dst, found, laps).reshape(n, size)

    @cached_property
    def graph(self) -> csr_matrix:
        """The product graph of the pairs as a sparse matrix (for shortest walks), built once."""
        return csr(self.ts.num_states * self.size, self.src, self.dst, self.weight)

    def relation(self, walk: Sequence[int], states: Sequence[int] | None = None) -> int:
        """The relation id of ``walk`` (its labels but the last), from ``states`` only if given."""
        word = self.laps.word(self.laps.letter(self.ts.labels[q]) for q in walk[:-1])
        return word if states is None else self.laps.restrict(word, states)

    def ends(self, state: int, walk: Sequence[int]) -> tuple[set[int], int]:
        """Read ``walk`` from ``state`` at ``walk[0]``, keeping live pairs only: (the live states
        at its end, the first position whose node has no live state left, or ``len(walk)``)."""
        if not self.live[walk[0], state]:
            return set(), 0
        runs = {state}
        for k in range(1, len(walk)):
            succ = self.laps.successors(self.gen[walk[k - 1]])
            runs = {t for b in runs for t in succ[b] if self.live[walk[k], t]}
            if not runs:
                return set(), k
        return runs, len(walk)

    def accepts(self, prefix: Sequence[int], loop: Sequence[int]) -> bool:
        """Whether the lasso prefix·loop^ω (TS nodes, the knot ``loop[0]``) is accepted."""
        word = self.laps.word(self.laps.letter(self.ts.labels[q]) for q in prefix)
        after = {t for t, _ in self.laps.relations[word][0]} if self.size else set()
        valid = self.laps.valid(self.relation(list(loop) + [loop[0]]))
        return any(valid >> s & 1 for s in after)


def _union(masks: Sequence[int]) -> int:
    total = 0
    for m in masks:
        total |= m
    return total


def _live(num: int, src: np.ndarray, dst: np.ndarray, marks: np.ndarray, laps: Laps) -> np.ndarray:
    """(num,) bool: the pairs that reach an accepting cycle of the product graph."""
    live = np.zeros(num, dtype=bool)
    if num == 0 or len(src) == 0:
        return live
    graph = csr(num, src, dst, np.ones(len(src)))
    _, comp = connected_components(graph, directed=True, connection="strong")
    size = laps.num_states
    inner = comp[src] == comp[dst]
    collected = np.zeros(comp.max() + 1, dtype=np.int64)
    np.bitwise_or.at(collected, comp[src[inner]], marks[inner])
    cyclic = np.zeros(comp.max() + 1, dtype=bool)
    cyclic[comp[src[inner]]] = True
    required = np.array(laps.required, dtype=np.int64)[np.arange(num) % size]
    good = cyclic[comp] & (required >= 0) & (collected[comp] & np.maximum(required, 0) == np.maximum(required, 0))
    if not good.any():
        return live
    back = csr(num + 1, np.concatenate([dst, np.full(int(good.sum()), num)]),
               np.concatenate([src, np.flatnonzero(good)]), np.ones(len(src) + int(good.sum())))
    reached = breadth_first_order(back, num, directed=True, return_predecessors=False)
    live[reached[reached < num]] = True
    return live
