"""The CWPD of a given walk (Eq. 1, with docs/design/algorithms.md §5's errata).

>>> from planner.roadmap import Roadmap
>>> cwpd(Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 2, "y": 0}],
...      "edges": [{"u": "a", "v": "b"}]}), [(0, 0), (1, 0.5), (2, 0)], ["a", "b", "b"])
0.5
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from planner.errors import SketchError
from planner.geometry import segment_distance
from planner.roadmap import Roadmap
from planner.sketch.model import _as_points, _as_ts, _node_index
from planner.planning.ts import TransitionSystem


def cwpd(roadmap: Roadmap | TransitionSystem, samples: Sequence[Sequence[float]] | np.ndarray,
         walk: Sequence[str]) -> float:
    """Σ_i dist(p^0_i, segment(u_i, w_i)) where u_i is the last node the walk left (Eq. 1).

    Sample 0 costs 0 (it is ``q_start`` itself); while the walk has not moved the segment is
    the point ``w_i``. ``walk`` must have one node per sample, each step a wait or an edge.

    >>> from planner.roadmap import Roadmap
    >>> rm = Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 2, "y": 0}],
    ...                              "edges": [{"u": "a", "v": "b"}]})
    >>> cwpd(rm, [(0, 0), (1, 1), (2, 1), (2, 0)], ["a", "b", "b", "b"])
    2.0
    """
    ts = _as_ts(roadmap)
    array = _as_points(samples, "samples")
    if len(walk) != len(array):
        raise SketchError("walk", "", f"has {len(walk)} nodes but there are {len(array)} samples; give one node per sample")
    idx = [_node_index(ts, node, f"walk[{i}]") for i, node in enumerate(walk)]
    lefts = [idx[0]]
    for i in range(1, len(idx)):
        if idx[i] != idx[i - 1]:
            if idx[i] not in ts.neighbors(idx[i - 1]):
                raise SketchError("walk", f"step {i}", f"{walk[i - 1]} and {walk[i]} are not joined by an edge")
            lefts.append(idx[i - 1])
        else:
            lefts.append(lefts[-1])
    a, b = ts.pos[lefts[1:]], ts.pos[idx[1:]]
    delta = b - a
    length2 = (delta**2).sum(axis=1)
    far = segment_distance(array[1:, 0], array[1:, 1], a[:, 0], a[:, 1], delta[:, 0], delta[:, 1],
                           np.where(length2 > 0, length2, 1.0))
    return sum(far.tolist(), 0.0)
