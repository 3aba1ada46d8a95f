"""Shortest-path trees with deterministic ties, on graphs given as edge arrays (docs/design/algorithms.md §3:
"ties broken by node order, so the same input always gives the same plan").

>>> src, dst, w = np.array([0, 0, 1, 2]), np.array([1, 2, 3, 3]), np.ones(4)
>>> walk_back(path_tree(4, src, dst, w, np.array([0.0, 1, 1, 2]), [0]), 3)
[0, 1, 3]
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra


def csr(n: int, src: np.ndarray, dst: np.ndarray, w: np.ndarray) -> csr_matrix:
    """An n×n CSR matrix of the edges, sorted by (src, dst); zero costs stay explicit edges."""
    order = np.lexsort((dst, src))
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(src, minlength=n), out=indptr[1:])
    return csr_matrix((w[order], dst[order], indptr), shape=(n, n))


TIE = 1e-9
"""Relative tolerance under which two costs count as equal (then the lower node order wins)."""


def tied(values: np.ndarray, best: float) -> np.ndarray:
    return values <= best + TIE * max(1.0, abs(best))


def path_tree(n: int, src: np.ndarray, dst: np.ndarray, w: np.ndarray, dist: np.ndarray, sources) -> np.ndarray:
    """Shortest-path predecessors with ties broken by node order (-1: none).

    Among the edges u → v that are tight (``dist[u] + w = dist[v]``), keep those that also lie
    on a fewest-steps path from ``sources`` in the tight subgraph, and give v the lowest such
    u. So the path to any node is a cheapest one, then a shortest one in steps (no needless
    zero-cost waits), then the one whose nodes come first, read backwards.

    >>> src, dst, w = np.array([0, 0, 1, 2]), np.array([1, 2, 3, 3]), np.ones(4)
    >>> path_tree(4, src, dst, w, np.array([0.0, 1, 1, 2]), [0]).tolist()
    [-1, 0, 0, 1]
    """
    reached = np.isfinite(dist[src]) & np.isfinite(dist[dst])
    tight = reached & (dist[src] + w <= dist[dst] + TIE * np.maximum(1.0, np.abs(dist[dst])))
    unit = csr(n, src[tight], dst[tight], np.ones(int(tight.sum())))
    hops = dijkstra(unit, indices=np.asarray(sources), min_only=True)
    useful = tight.copy()
    useful[tight] = hops[src[tight]] + 1 == hops[dst[tight]]
    pred = np.full(n, n, dtype=np.int64)
    np.minimum.at(pred, dst[useful], src[useful])
    pred[pred == n] = -1
    pred[np.asarray(sources)] = -1
    return pred


def walk_back(pred: np.ndarray, end: int) -> list[int]:
    """The tree's path to ``end``, read backwards through ``pred`` (a negative entry: a root)."""
    path = [end]
    while pred[path[-1]] >= 0:
        path.append(int(pred[path[-1]]))
    return path[::-1]
