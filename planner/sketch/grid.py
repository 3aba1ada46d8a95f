"""The dynamic programs' states, in a (slot, node) grid, and their integer keys (docs/design/algorithms.md §5).

>>> from planner.roadmap import Roadmap
>>> ts = TransitionSystem.from_roadmap(Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0},
...     {"id": "b", "x": 2, "y": 0}], "edges": [{"u": "a", "v": "b"}]}))
>>> grid = _Graph(ts, 0)
>>> grid.k, grid.m, list(grid.states_at(1))
(2, 2, [1, 3])
"""

from __future__ import annotations

from typing import Iterator

import numpy as np

from planner import sketch as settings
from planner.geometry import segment_distance
from planner.planning.ts import TransitionSystem

COST_STEP = 2.0**-30
"""The DP rounds each sample's distance to a multiple of this (about a nanometre, in metres):
sums of such distances are exact, so equal CWPDs compare equal whatever order they are added
in and the lexicographic order (CWPD, moves) is well defined; and the last-bit noise of the
projection (a sample on a segment costing 2e-16) does not split a tie."""
_ROUNDER = COST_STEP * 2.0**52
"""Adding and subtracting it rounds a distance below 2**22 m to a multiple of ``COST_STEP``."""
MOVE_BITS = 16
"""The DP keeps a walk's (CWPD, moves) as one integer key, ``CWPD / COST_STEP * 2**MOVE_BITS +
moves``: integer order is the lexicographic order, and extending a walk adds the sample's cost
key (and 1 for a move)."""
MAX_SAMPLES = 1 << MOVE_BITS
"""At most this many samples (so a walk has fewer than ``2**MOVE_BITS`` moves)."""
UNREACHED = 1 << 61
"""The key of a state no walk reaches; costs are capped at it, so int64 sums do not overflow.
It stands for a CWPD of 2**15 m (32 km): a walk whose CWPD reaches it is not matched."""
_KEY_SCALE = 2.0**MOVE_BITS / COST_STEP


class _Graph:
    """The DP states of a TS as a K×M grid (K = 1 + the largest degree). Column v holds the
    states whose current node is v: slot 0 "resting at v" (the walk has not moved yet), slot
    k ≥ 1 "at v, came from the k-th neighbour of v" (neighbours in increasing order), and unused
    slots (value ∞ for ever). A state's number is ``slot * M + node``. Each state has a segment
    column: the roadmap's edges 0…E-1, and E for the start node as a point: only the resting
    state at ``start`` is ever reached, so resting and unused slots all use column E. The numpy
    DP keeps slots 1…K-1 in arrays and the one resting state that matters as a number."""

    def __init__(self, ts: TransitionSystem, start: int) -> None:
        m, e = ts.num_states, len(ts.edge_u)
        degree = np.diff(ts.indptr)
        k = 1 + int(degree.max(initial=0))
        self.m, self.e, self.k, self.start = m, e, k, start
        rows = np.repeat(np.arange(m), degree)
        slots = np.arange(len(ts.indices)) - ts.indptr[rows] + 1
        edge_key = np.minimum(ts.edge_u, ts.edge_v) * m + np.maximum(ts.edge_u, ts.edge_v)
        order = np.argsort(edge_key)
        csr_key = np.minimum(rows, ts.indices) * m + np.maximum(rows, ts.indices)
        self.left = np.full((k, m), m)
        """The node each state's walk left last; ``m`` (no node) for resting and unused slots."""
        self.left[slots, rows] = ts.indices
        self.column = np.full((k, m), e)
        self.column[slots, rows] = order[np.searchsorted(edge_key[order], csr_key)]
        a = np.concatenate([ts.pos[ts.edge_u], ts.pos[start : start + 1]])
        delta = np.concatenate([ts.pos[ts.edge_v] - ts.pos[ts.edge_u], np.zeros((1, 2))])
        length2 = (delta**2).sum(axis=1)
        self.ax, self.ay = a[:, 0].copy(), a[:, 1].copy()
        self.dx, self.dy = delta[:, 0].copy(), delta[:, 1].copy()
        self.length2 = np.where(length2 > 0, length2, 1.0)
        """Squared segment lengths, 1 for a point (its ``dx = dy = 0`` make the projection 0).
        Dividing by it (not multiplying by its inverse) makes a sample at either end of a
        segment cost exactly 0, so waiting at a node and going out and back tie exactly."""
        self.degree = degree.tolist()
        self.small = k * m <= settings.SMALL_STATES
        self.left_flat = self.left.ravel()
        self.column_flat = self.column.ravel()
        self.left_list = self.left_flat.tolist()
        self.column_list = self.column_flat.tolist()
        self.node_dtype = np.uint16 if m < 2**16 else np.uint32
        self.own = np.arange(m)
        if self.small:
            self.moving = [(st, self.left_list[st], self.column_list[st])
                           for st in range(m, k * m) if self.left_list[st] != m]
            """The states of the walks that have moved: (state, last node left, segment column)."""
            self.columns = [slice(v, (self.degree[v] + 1) * m, m) for v in range(m)]
            """The used states at each node, as a slice of the grid."""
        else:
            self.moving_left = self.left_flat[m:]
            self.moving_column = self.column_flat[m:]
            cells = (k - 1) * m
            self._row = [np.empty(e + 1) for _ in range(4)]
            self._keys = np.empty(e + 1, dtype=np.int64)
            self._cells = np.empty(cells, dtype=np.int64)
            self._flags = np.empty(cells, dtype=bool)
            self._mins = np.empty(m + 1, dtype=np.int64)

    def states_at(self, v: int) -> range:
        """The used states at node ``v``, slot 0 first."""
        return range(v, (self.degree[v] + 1) * self.m, self.m)

    def costs(self, samples: np.ndarray, columns: slice | list[int] = slice(None)) -> np.ndarray:
        """dist(p, segment) for every sample (rows) and segment column (all, or ``columns``),
        rounded to ``COST_STEP``."""
        rx = segment_distance(samples[:, 0:1], samples[:, 1:2], self.ax[columns], self.ay[columns],
                              self.dx[columns], self.dy[columns], self.length2[columns])
        rx += _ROUNDER
        rx -= _ROUNDER
        return rx

    def cost_rows(self, samples: np.ndarray, keys: bool = False) -> Iterator[np.ndarray]:
        """``costs`` row by row (as DP keys, ``_keys_of``, if ``keys``), computed in blocks small
        enough to stay in cache. On a big roadmap each row is computed into the same buffers:
        use it before taking the next."""
        rows = settings.CHUNK_CELLS // (self.e + 1)
        if rows <= 1:
            for sample in samples:
                cost = self._cost_row(float(sample[0]), float(sample[1]))
                if keys:
                    cost *= _KEY_SCALE
                    np.minimum(cost, UNREACHED, out=cost)
                    np.copyto(self._keys, cost, casting="unsafe")
                    cost = self._keys
                yield cost
            return
        for first in range(0, len(samples), rows):
            block = self.costs(samples[first : first + rows])
            yield from _keys_of(block) if keys else block

    def _cost_row(self, px: float, py: float) -> np.ndarray:
        """``costs`` of one sample, in preallocated buffers (the same arithmetic)."""
        rx = segment_distance(px, py, self.ax, self.ay, self.dx, self.dy, self.length2, out=self._row)
        rx += _ROUNDER
        rx -= _ROUNDER
        return rx


_Keys = list[int] | tuple[np.ndarray, int]
"""The DP's key per state. Small graphs: a list over the grid. Numpy: an int64 array over
slots 1…K-1 (state ``s`` at index ``s - M``), and the key of resting at the start."""


def _cwpd_of(key: int) -> float:
    return (key >> MOVE_BITS) * COST_STEP


def _keys_of(costs: np.ndarray) -> np.ndarray:
    """The keys of distances (multiples of ``COST_STEP``, no moves), capped at ``UNREACHED``."""
    return np.minimum(costs * _KEY_SCALE, UNREACHED).astype(np.int64)
