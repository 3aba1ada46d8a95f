"""The report's table (Alg. 1–2): one walk per node (not exact; kept to show the difference).

>>> from planner.roadmap import Roadmap
>>> from planner.planning.ts import TransitionSystem
>>> ts = TransitionSystem.from_roadmap(Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0},
...     {"id": "b", "x": 2, "y": 0}], "edges": [{"u": "a", "v": "b"}]}))
>>> _paper(_Graph(ts, 0), np.array([(0, 0), (0.2, 0.1), (1.9, 0.1), (2, 0)]), 1)[1]   # ties to the lowest j
[0, 1, 0, 1]
"""

from __future__ import annotations

import math

import numpy as np

from planner.sketch.grid import _Graph

def _paper_small(graph: _Graph, samples: np.ndarray) -> tuple[list[float], list[list[int]]]:
    """Alg. 1–2 as printed, on lists: per node j one walk (its value and its state)."""
    m = graph.m
    values = [math.inf] * m
    values[graph.start] = 0.0
    state = list(range(m))
    out: list[list[tuple[int, int]]] = [[] for _ in range(m)]
    for st in range(m, graph.k * m):
        if graph.left_list[st] != m:
            out[graph.left_list[st]].append((st % m, st))
    out = [sorted(moves) for moves in out]
    rows = []
    for cost in graph.costs(samples).tolist():
        new = [math.inf] * m
        new_state = list(state)
        source = list(range(m))
        for j in range(m):
            if values[j] == math.inf:
                continue
            candidate = values[j] + cost[graph.column_list[state[j]]]
            if candidate < new[j]:
                new[j], new_state[j], source[j] = candidate, state[j], j
            for k, st in out[j]:
                candidate = values[j] + cost[graph.column_list[st]]
                if candidate < new[k]:
                    new[k], new_state[k], source[k] = candidate, st, j
        values, state = new, new_state
        rows.append(source)
    return values, rows


def _paper_numpy(graph: _Graph, samples: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
    """``_paper_small`` vectorized over the states, with the same ties. Slot 0 of the grid
    holds each node's waiting candidate, the other slots the moves into the node."""
    k, m = graph.k, graph.m
    values = np.full(m + 1, np.inf)
    values[graph.start] = 0.0
    state = graph.own.copy()
    slot_of = np.arange(k).repeat(m)
    source = np.where(graph.left == m, m, graph.left).ravel()
    source[:m] = graph.own
    key_base = source * k + slot_of
    rows = []
    for cost in graph.cost_rows(samples):
        candidates = np.take(values, graph.left_flat, mode="clip")
        candidates += np.take(cost, graph.column_flat, mode="clip")
        candidates[:m] = values[:m] + cost[graph.column_flat[state]]
        grid = candidates.reshape(k, m)
        best = np.minimum.reduce(grid, axis=0)
        key = np.where(grid == best, key_base.reshape(k, m), np.iinfo(np.int64).max).min(axis=0)
        src, slot = np.divmod(key, k)
        state = np.where(slot == 0, state, slot * m + graph.own)
        values[:m] = best
        rows.append(src.astype(graph.node_dtype))
    return values[:m], rows


def _paper(graph: _Graph, samples: np.ndarray, end: int) -> tuple[float, list[int]]:
    """The report's table method, with erratum 1 fixed (a move from q_j to q_k extends the walk
    that ends at q_j) and U-turns allowed (docs/design/algorithms.md §5). Candidates for a node are
    compared in the order of Alg. 2's loop over j with a strict ``<``: ties go to the lowest j.
    Not exact: walks that reach a node through different edges are merged."""
    values, rows = (_paper_small if graph.small else _paper_numpy)(graph, samples[1:])
    if not math.isfinite(values[end]):
        return math.inf, []
    walk = [end]
    for source in reversed(rows):
        walk.append(int(source[walk[-1]]))
    return float(values[end]), walk[::-1]
