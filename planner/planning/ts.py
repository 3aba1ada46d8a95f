"""The transition system of a roadmap, as arrays for the hot loops (docs/design/algorithms.md §1).

States are the roadmap's nodes, numbered in file order. Transitions are the edges in both
directions (weight = the edge's weight or its Euclidean length) plus a zero-cost wait at every
node, which is implicit here: ``neighbors(i)`` lists only the moves to other nodes. ``labels[i]``
is ``h(q_i)``, the set of propositions true at node i (the report's TS definition).

>>> from planner.roadmap import Roadmap
>>> rm = Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 0, "y": 2}],
...                              "edges": [{"u": "a", "v": "b"}]})
>>> ts = TransitionSystem.from_roadmap(rm)
>>> ts.index["b"], ts.neighbors(0).tolist(), ts.neighbor_weights(0).tolist()
(1, [1], [2.0])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.errors import RoadmapError
from planner.roadmap import Roadmap


@dataclass(frozen=True, eq=False)
class TransitionSystem:
    """``T = (Q, q_init, δ, Π, h, w)`` of the report, with δ in compressed sparse rows."""

    ids: tuple[str, ...]
    index: dict[str, int]
    pos: np.ndarray
    """(M, 2) float array of node positions in map metres."""
    labels: tuple[frozenset[str], ...]
    init: int
    indptr: np.ndarray
    """(M+1,) int array: the moves out of node i are ``indices[indptr[i]:indptr[i+1]]``."""
    indices: np.ndarray
    weights: np.ndarray
    edge_u: np.ndarray
    """(E,) int arrays ``edge_u``, ``edge_v`` and float ``edge_w``: each undirected edge once."""
    edge_v: np.ndarray
    edge_w: np.ndarray

    @classmethod
    def from_roadmap(cls, roadmap: Roadmap, start: str | None = None) -> "TransitionSystem":
        """Build the TS of ``roadmap``; ``start`` (default: the roadmap's start) is ``q_init``."""
        if not roadmap.nodes:
            raise RoadmapError("roadmap", "nodes", "the roadmap has no nodes; add some in Roadmap mode")
        ids = roadmap.ids
        index = {node_id: i for i, node_id in enumerate(ids)}
        start = start if start is not None else roadmap.start
        if start not in index:
            raise RoadmapError("roadmap", f"start {start!r}", "no such node")
        pos = np.array([(n.x, n.y) for n in roadmap.nodes], dtype=float).reshape(-1, 2)
        m = len(ids)
        eu = np.array([index[e.u] for e in roadmap.edges], dtype=np.int64)
        ev = np.array([index[e.v] for e in roadmap.edges], dtype=np.int64)
        length = np.hypot(*(pos[eu] - pos[ev]).T) if len(eu) else np.zeros(0)
        given = np.array([np.nan if e.weight is None else e.weight for e in roadmap.edges], dtype=float)
        ew = np.where(np.isnan(given), length, given) if len(eu) else np.zeros(0)
        src = np.concatenate([eu, ev])
        dst = np.concatenate([ev, eu])
        w = np.concatenate([ew, ew])
        order = np.lexsort((dst, src))
        src, dst, w = src[order], dst[order], w[order]
        indptr = np.zeros(m + 1, dtype=np.int64)
        np.cumsum(np.bincount(src, minlength=m), out=indptr[1:])
        return cls(
            ids=ids,
            index=index,
            pos=pos,
            labels=tuple(frozenset(n.props) for n in roadmap.nodes),
            init=index[start],
            indptr=indptr,
            indices=dst,
            weights=w,
            edge_u=eu,
            edge_v=ev,
            edge_w=ew,
        )

    @property
    def num_states(self) -> int:
        return len(self.ids)

    def neighbors(self, i: int) -> np.ndarray:
        """Node indices one move away from node ``i`` (waiting not included)."""
        return self.indices[self.indptr[i] : self.indptr[i + 1]]

    def neighbor_weights(self, i: int) -> np.ndarray:
        """The weights of the moves ``neighbors(i)``, in the same order."""
        return self.weights[self.indptr[i] : self.indptr[i + 1]]

    def weight(self, i: int, j: int) -> float:
        """The cost of the step i → j: 0 for a wait, the edge weight for a move."""
        if i == j:
            return 0.0
        nbrs = self.neighbors(i)
        k = np.searchsorted(nbrs, j)
        if k >= len(nbrs) or nbrs[k] != j:
            raise RoadmapError("roadmap", f"step {self.ids[i]}->{self.ids[j]}", "no such edge")
        return float(self.neighbor_weights(i)[k])

    def walk_cost(self, walk: list[str] | tuple[str, ...]) -> float:
        """The summed cost of a walk given as node ids (waits cost 0)."""
        idx = [self.index[q] for q in walk]
        return sum(self.weight(a, b) for a, b in zip(idx, idx[1:]))
