"""The automaton reading robot walks on a roadmap, with the lap relations of
:mod:`planner.laps` (docs/design/exact-lasso.md; the extended planner's use in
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
[True, False, True, True]
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from scipy.sparse.csgraph import breadth_first_order, connected_components

from planner.laps import Laps
from planner.paths import csr
from planner.ts import TransitionSystem


class WalkReader:
    """``laps``' automaton reading walks of ``ts``: per node its label's relation (``gen``),
    the product graph of (node, state) pairs (``src``, ``dst``, ``weight``: pair q·S + s) and
    the live pairs (``live``, an (nodes, states) bool array)."""

    def __init__(self, ts: TransitionSystem, laps: Laps) -> None:
        self.ts, self.laps = ts, laps
        self.size = size = laps.num_states
        of_label = {label: laps.step(laps.letter(label)) for label in set(ts.labels)}
        self.gen = [of_label[label] for label in ts.labels]
        n = ts.num_states
        move_src = np.concatenate([np.repeat(np.arange(n), np.diff(ts.indptr)), np.arange(n)])
        move_dst = np.concatenate([ts.indices, np.arange(n)])
        move_w = np.concatenate([ts.weights, np.zeros(n)])
        parts: list[tuple[np.ndarray, ...]] = []
        gen = np.array(self.gen, dtype=np.int64)
        for relation in set(self.gen):
            pairs = [(s, t, _union(masks)) for s, row in enumerate(laps.relations[relation]) for t, masks in row]
            if not pairs:
                continue
            s, t, m = (np.array(x, dtype=np.int64) for x in zip(*pairs))
            here = np.flatnonzero(gen[move_src] == relation)
            a, b = np.repeat(here, len(s)), np.tile(np.arange(len(s)), len(here))
            parts.append((move_src[a] * size + s[b], move_dst[a] * size + t[b], move_w[a], m[b]))
        if parts:
            self.src, self.dst, self.weight, marks = (np.concatenate(x) for x in zip(*parts))
        else:
            self.src = self.dst = marks = np.zeros(0, dtype=np.int64)
            self.weight = np.zeros(0)
        self.live = _live(n * size, self.src, self.dst, marks, laps).reshape(n, size)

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
