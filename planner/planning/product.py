"""The product automaton P = TS × BA over its reachable states (report Def. "PA", docs/design/algorithms.md §3).

A product state is a pair (q, s) of a roadmap node and a Büchi state, coded as the integer
``q·|S| + s`` and numbered compactly in code order (so by node, then by Büchi state). The
automaton reads the label of the node being *entered*: (q, s) → (q', s') is a transition when
q → q' is a move or a wait (cost 0) of the TS and s' is a successor of s on ``h(q')``. The
initial states are (q_init, s') for every s' reachable from an initial Büchi state on
``h(q_init)``, so the word of a run is ``h(q_0) h(q_1) …`` and the start node's label is read
first. A product state is accepting when its Büchi state is.

The product is built on the fly from the initial states, one breadth-first layer at a time, with
numpy arrays: the moves of every TS node (waits included) and the Büchi successors of every
(state, letter) pair are tabulated once (one letter per distinct node label), then each layer is
expanded by array indexing.

>>> from planner.roadmap import Roadmap
>>> from planner.planning.ts import TransitionSystem
>>> from planner.buchi.automaton import BuchiAutomaton
>>> rm = Roadmap.model_validate({"nodes": [{"id": "q0", "x": 0, "y": 0}, {"id": "q1", "x": 1, "y": 0}],
...                              "edges": [{"u": "q0", "v": "q1"}]})
>>> ba = BuchiAutomaton(aps=("q1",), num_states=2, initial=(0,), accepting=frozenset({1}),
...                     edges=((0, ((0, 1),), 0), (0, ((1, 0),), 1), (1, ((0, 0),), 1)))  # F q1
>>> p = build_product(TransitionSystem.from_roadmap(rm), ba)
>>> [p.pair(i) for i in range(p.num_states)], p.num_edges
([(0, 0), (0, 1), (1, 1)], 6)
>>> p.init.tolist(), p.accepting.tolist()
([0], [False, True, True])
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy.sparse import csr_matrix

from planner.buchi import translate
from planner.buchi.automaton import BuchiAutomaton
from planner.budget import check
from planner.ltl.formula import Formula
from planner.ltl.simplify import assume_false
from planner.planning.ts import TransitionSystem


@dataclass(frozen=True, eq=False)
class Product:
    """The reachable part of TS × BA as edge arrays, sorted by (source, target), without repeats."""

    ts: TransitionSystem
    ba: BuchiAutomaton
    codes: np.ndarray
    """(N,) sorted int64 codes ``q·|S| + s`` of the reachable product states; state i has code ``codes[i]``."""
    init: np.ndarray
    """Sorted indices of the initial product states."""
    accepting: np.ndarray
    """(N,) bool: the state's Büchi state is accepting."""
    src: np.ndarray
    dst: np.ndarray
    weight: np.ndarray

    @property
    def num_states(self) -> int:
        return len(self.codes)

    @property
    def num_edges(self) -> int:
        return len(self.src)

    def node(self, i: int) -> int:
        """The TS node (index into ``ts.ids``) of product state ``i``."""
        return int(self.codes[i]) // self.ba.num_states

    def pair(self, i: int) -> tuple[int, int]:
        """Product state ``i`` as (TS node, Büchi state)."""
        return divmod(int(self.codes[i]), self.ba.num_states)

    def index(self, node: int, state: int) -> int:
        """The index of product state (node, state), or -1 when it is not reachable."""
        code = node * self.ba.num_states + state
        k = int(np.searchsorted(self.codes, code))
        return k if k < len(self.codes) and self.codes[k] == code else -1

    def states_at(self, node: int) -> np.ndarray:
        """Indices of the reachable product states whose TS node is ``node`` (by Büchi state)."""
        size = self.ba.num_states
        lo, hi = np.searchsorted(self.codes, [node * size, (node + 1) * size])
        return np.arange(lo, hi)

    def graph(self) -> csr_matrix:
        """The product as an N×N sparse matrix of edge costs; zero-cost edges are explicit entries."""
        n = self.num_states
        indptr = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(np.bincount(self.src, minlength=n), out=indptr[1:])
        return csr_matrix((self.weight, self.dst, indptr), shape=(n, n))

    def walk(self, states: Sequence[int]) -> list[int]:
        """The TS nodes of a product path."""
        return [self.node(a) for a in states]


def moves_with_waits(ts: TransitionSystem) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The TS moves with a zero-cost wait at every node, in CSR form: (indptr, target, cost)."""
    m = ts.num_states
    src = np.concatenate([np.repeat(np.arange(m), np.diff(ts.indptr)), np.arange(m)])
    dst = np.concatenate([ts.indices, np.arange(m)])
    cost = np.concatenate([ts.weights, np.zeros(m)])
    order = np.lexsort((dst, src))
    indptr = np.zeros(m + 1, dtype=np.int64)
    np.cumsum(np.bincount(src, minlength=m), out=indptr[1:])
    return indptr, dst[order], cost[order]


def _successor_table(ts: TransitionSystem, ba: BuchiAutomaton) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Büchi successors per (state, letter), one letter per distinct node label.

    Returns ``(letter_of_node, indptr, target)``: the successors of state s on the letter of
    node q are ``target[indptr[k]:indptr[k+1]]`` with ``k = s·L + letter_of_node[q]``.
    """
    letter_ids: dict[int, int] = {}
    letter_of_node = np.empty(ts.num_states, dtype=np.int64)
    for q, label in enumerate(ts.labels):
        letter_of_node[q] = letter_ids.setdefault(ba.letter(label), len(letter_ids))
    letters = list(letter_ids)
    counts, targets = [], []
    for s in range(ba.num_states):
        for letter in letters:
            succ = ba.successors(s, letter)
            counts.append(len(succ))
            targets.extend(succ)
    indptr = np.zeros(len(counts) + 1, dtype=np.int64)
    np.cumsum(counts, out=indptr[1:])
    return letter_of_node, indptr, np.array(targets, dtype=np.int64)


def expand_ranges(starts: np.ndarray, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For ranges ``[starts[i], starts[i] + counts[i])``: each position's owner i and the positions."""
    owner = np.repeat(np.arange(len(starts)), counts)
    first = np.cumsum(counts) - counts
    return owner, starts[owner] + (np.arange(len(owner)) - first[owner])


def formula_for(ts: TransitionSystem, formula: Formula) -> Formula:
    """``formula`` as it holds on the runs of ``ts``: a proposition on no node of ``ts`` is false
    at every step of every run, so it is replaced by ``false`` (``F p0 & … & F p29`` with p0…p29
    on no node is ``false``, not an automaton of 2^30 states)."""
    absent = formula.props() - frozenset().union(*ts.labels)
    return assume_false(formula, absent) if absent else formula


def automaton_for(ts: TransitionSystem, formula: Formula) -> BuchiAutomaton:
    """The Büchi automaton of :func:`formula_for` ``(ts, formula)``."""
    return translate(formula_for(ts, formula))


def build_product(ts: TransitionSystem, ba: BuchiAutomaton) -> Product:
    """The product of ``ts`` (from its ``init`` node) and ``ba``, reachable states only.

    Breadth-first from the initial states; each layer is expanded with array operations, so the
    work is linear in the number of reachable product edges. Memory: one flag per (node, Büchi
    state) pair plus the reachable edges.
    """
    size = ba.num_states
    letter_of_node, succ_ptr, succ_dst = _successor_table(ts, ba)
    num_letters = int(letter_of_node.max()) + 1
    move_ptr, move_dst, move_cost = moves_with_waits(ts)
    check("pairs", ts.num_states * size)
    seen = np.zeros(ts.num_states * size, dtype=bool)
    first = {s2 for s in ba.initial for s2 in ba.successors(s, ba.letter(ts.labels[ts.init]))}
    frontier = np.array(sorted(ts.init * size + s for s in first), dtype=np.int64)
    seen[frontier] = True
    init_codes = frontier
    parts_src, parts_dst, parts_w = [], [], []
    reached = len(frontier)
    while len(frontier):
        check("product", reached)
        node, state = np.divmod(frontier, size)
        owner, move = expand_ranges(move_ptr[node], move_ptr[node + 1] - move_ptr[node])
        node2 = move_dst[move]
        key = state[owner] * num_letters + letter_of_node[node2]
        owner2, succ = expand_ranges(succ_ptr[key], succ_ptr[key + 1] - succ_ptr[key])
        src = frontier[owner][owner2]
        dst = node2[owner2] * size + succ_dst[succ]
        parts_src.append(src)
        parts_dst.append(dst)
        parts_w.append(move_cost[move][owner2])
        fresh = np.unique(dst[~seen[dst]])
        seen[fresh] = True
        frontier = fresh
        reached += len(fresh)
    codes = np.flatnonzero(seen)
    src = np.searchsorted(codes, np.concatenate(parts_src)) if parts_src else np.zeros(0, dtype=np.int64)
    dst = np.searchsorted(codes, np.concatenate(parts_dst)) if parts_dst else np.zeros(0, dtype=np.int64)
    weight = np.concatenate(parts_w) if parts_w else np.zeros(0)
    order = np.lexsort((dst, src))
    accepting_states = np.zeros(size, dtype=bool)
    accepting_states[sorted(ba.accepting)] = True
    return Product(
        ts=ts,
        ba=ba,
        codes=codes,
        init=np.searchsorted(codes, init_codes),
        accepting=accepting_states[codes % size],
        src=src[order],
        dst=dst[order],
        weight=weight[order],
    )
