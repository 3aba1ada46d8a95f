"""The Held–Karp lower bound of a tour: node penalties π that make the cheapest 1-tree (a
spanning tree of the nodes but one, plus that node's two cheapest edges) as long as they can
(Held and Karp, "The traveling-salesman problem and minimum spanning trees", 1970), found by
subgradient ascent. With the cost of an edge i–j raised to c(i, j) + π_i + π_j, a tour gains
exactly 2·Σπ (every node has two tour edges), so any tree-shaped relaxation of the raised costs
minus 2·Σπ bounds every tour from below, whatever π; the ascent only makes the bound tighter.
The exact planner's loop searches use it to bound the rest of a patrol (docs/design/exact-lasso.md).

>>> square = np.array([[0, 1, 2, 1], [1, 0, 1, 2], [2, 1, 0, 1], [1, 2, 1, 0]], dtype=float)
>>> spanning_tree(square)[0], one_tree(square, penalties(square))
(3.0, 4.0)
"""

from __future__ import annotations

import math

import numpy as np

ROUNDS = 60
"""Subgradient steps of :func:`penalties` (past them the bound gains little on tours of 20–40 rooms)."""


def spanning_tree(cost: np.ndarray) -> tuple[float, np.ndarray]:
    """Prim's minimum spanning tree of the complete graph on the nodes of the symmetric matrix
    ``cost``: its cost and each node's parent in it (-1 for node 0, the tree's root)."""
    k = len(cost)
    parent = np.full(k, -1)
    if k <= 1:
        return 0.0, parent
    far, near = cost[0].copy(), np.zeros(k, dtype=np.int64)
    left = np.ones(k, dtype=bool)
    left[0] = False
    total = 0.0
    for _ in range(k - 1):
        j = int(np.argmin(np.where(left, far, np.inf)))
        total += float(far[j])
        parent[j] = near[j]
        left[j] = False
        closer = cost[j] < far
        far, near = np.where(closer, cost[j], far), np.where(closer, j, near)
    return total, parent


def one_tree(cost: np.ndarray, pi: np.ndarray) -> float:
    """The cheapest 1-tree of ``cost`` raised by the penalties ``pi``, minus 2·Σπ: a lower bound
    on every tour through all nodes."""
    return _one_tree(cost + pi[:, None] + pi[None, :])[0] - 2.0 * float(pi.sum())


def _one_tree(raised: np.ndarray) -> tuple[float, np.ndarray]:
    """The cheapest 1-tree of ``raised`` (node 0 joined by its two cheapest edges) and the degrees."""
    k = len(raised)
    tree, parent = spanning_tree(raised[1:, 1:])
    ends = np.argsort(raised[0, 1:], kind="stable")[:2]
    degree = np.zeros(k)
    np.add.at(degree, parent[1:] + 1, 1.0)
    degree[2:] += 1.0
    degree[0] = 2.0
    degree[ends + 1] += 1.0
    return tree + float(raised[0, 1:][ends].sum()), degree


def penalties(cost: np.ndarray, rounds: int = ROUNDS) -> np.ndarray:
    """The penalties π of the best 1-tree bound found in ``rounds`` subgradient steps (Polyak's
    step towards the nearest-neighbour tour's cost, halved when 5 steps bring no gain); all
    zero for fewer than 3 nodes or when some two nodes are not joined."""
    k = len(cost)
    pi = np.zeros(k)
    if k < 3 or not np.isfinite(cost).all():
        return pi
    upper = _nearest_neighbour_tour(cost)
    best, best_pi, scale, stale = -math.inf, pi, 2.0, 0
    for _ in range(rounds):
        raised, degree = _one_tree(cost + pi[:, None] + pi[None, :])
        bound = raised - 2.0 * float(pi.sum())
        if bound > best:
            best, best_pi, stale = bound, pi, 0
        else:
            stale += 1
            if stale == 5:
                scale, stale = scale / 2.0, 0
        slope = degree - 2.0
        gap = upper - bound
        if not slope.any() or gap <= 1e-9 * max(1.0, upper):
            break
        pi = pi + scale * gap / float(slope @ slope) * slope
    return best_pi


def _nearest_neighbour_tour(cost: np.ndarray) -> float:
    """The cost of the tour from node 0 that always goes to the nearest node not yet visited."""
    left = set(range(1, len(cost)))
    here, total = 0, 0.0
    while left:
        here_next = min(left, key=lambda j: (cost[here, j], j))
        total += float(cost[here, here_next])
        left.remove(here_next)
        here = here_next
    return total + float(cost[here, 0])
