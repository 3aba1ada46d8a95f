"""The live matcher: ``match_sketch`` one raw point at a time, for feedback while the user draws.

>>> from planner.roadmap import Roadmap
>>> rm = Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 2, "y": 0}],
...                              "edges": [{"u": "a", "v": "b"}]})
>>> matcher = SketchMatcher(rm, distance=0.5)
>>> matcher.extend((0.0, 0.1)); matcher.current is None
True
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from planner.errors import SketchError
from planner.roadmap import Roadmap
from planner.sketch.exact import _finish, _start_values, _steps, _walk_back
from planner.sketch.grid import MAX_SAMPLES, UNREACHED, _cwpd_of, _Graph, _Keys
from planner.sketch.match import _make_match, _no_walk, _too_many
from planner.sketch.model import Match, _as_ts, _check_settings
from planner.sketch.resample import DEFAULT_ANGLE_DEG, _gaps, _Resampler, default_distance
from planner.planning.ts import TransitionSystem

class SketchMatcher:
    """``match_sketch`` one raw point at a time, for live feedback while the user draws.

    ``extend(point)`` adds the next raw point of the stroke and advances the exact DP by at most
    one sample, O(E). The *current* match is what ``match_sketch`` (exact) returns for the points
    so far: the best walk from q_start (the node nearest the first point) to q_end (the node
    nearest the latest point), over the samples kept so far plus the latest point, framed by
    ``frame``. ``best()`` gives it (it raises ``SketchError`` while no walk fits, e.g. before the
    second point); ``current`` gives it or ``None``.

    Leading samples within d_m/2 of q_start are never stepped. For the trailing ones, which
    depend on q_end, the matcher remembers, for each node within d_m/2 of the last stepped
    sample, the DP as it was before that node's run of nearby samples began.

    >>> from planner.roadmap import Roadmap
    >>> rm = Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 2, "y": 0}],
    ...                              "edges": [{"u": "a", "v": "b"}]})
    >>> matcher = SketchMatcher(rm, distance=0.5)
    >>> for x in (0.0, 0.6, 1.2, 1.8):
    ...     matcher.extend((x, 0.1))
    >>> matcher.best().nodes
    ('a', 'b')
    """

    def __init__(self, roadmap: Roadmap | TransitionSystem, *, distance: float | None = None,
                 angle_deg: float = DEFAULT_ANGLE_DEG) -> None:
        self.ts = _as_ts(roadmap)
        self.distance = default_distance(self.ts) if distance is None else distance
        self.angle_deg = angle_deg
        _check_settings(self.distance, angle_deg)
        self._radius = self.distance / 2
        self._graph: _Graph | None = None
        self._rule: _Resampler | None = None
        self._start = self._end = 0
        self._values: _Keys = []
        """The DP after the stepped samples."""
        self._rows: list[object] = []
        self._inner: list[tuple[float, float]] = []
        """The stepped samples: the kept points after the leading ones near q_start."""
        self._near: dict[int, tuple[int, _Keys]] = {}
        """For each node within d_m/2 of the last stepped sample: how many stepped samples come
        before its run of samples within d_m/2, and the DP after them."""
        self._latest: tuple[float, float] | None = None
        self._pending: tuple[_Keys, object] | None = None
        """The DP step of the latest point when it is a sample of its own and not kept."""
        self._count = 0
        self._cached: Match | SketchError | None = None

    @property
    def count(self) -> int:
        """How many raw points the stroke has so far."""
        return self._count

    def extend(self, point: Sequence[float] | np.ndarray) -> None:
        """Add the stroke's next raw point (map metres)."""
        p = np.asarray(point, dtype=float).reshape(-1)
        if p.shape != (2,) or not np.isfinite(p).all():
            raise SketchError("sketch", f"points[{self._count}]", f"expected a finite [x, y] point, got {point!r}")
        away = _gaps(self.ts.pos[:, 0], self.ts.pos[:, 1], p[0], p[1])
        if self._graph is None or self._rule is None:
            self._rule = _Resampler(p, float(self.distance), float(self.angle_deg))
            self._start = int(np.argmin(away))
            self._graph = _Graph(self.ts, self._start)
            self._values = _start_values(self._graph)
            kept = True
        else:
            kept = self._rule.offer(p)
        self._end = int(np.argmin(away))
        self._pending = None
        leading = not self._inner and away[self._start] <= self._radius
        if kept and not leading:
            self._near = {q: self._near.get(q, (len(self._rows), self._values))
                          for q in np.flatnonzero(away <= self._radius).tolist()}
            self._values, row = next(_steps(self._graph, self._values, p.reshape(1, 2)))
            self._rows.append(row)
            self._inner.append((float(p[0]), float(p[1])))
        elif not kept and not leading and away[self._end] > self._radius:
            self._pending = next(_steps(self._graph, self._values, p.reshape(1, 2)))
        self._latest = (float(p[0]), float(p[1]))
        self._count += 1
        self._cached = None

    def best(self) -> Match:
        """The current match (see the class); ``SketchError`` if there is none yet."""
        if self._cached is None:
            self._cached = self._compute()
        if isinstance(self._cached, SketchError):
            raise self._cached
        return self._cached

    @property
    def current(self) -> Match | None:
        """The current match, or ``None`` while no walk fits the stroke."""
        try:
            return self.best()
        except SketchError:
            return None

    def _compute(self) -> Match | SketchError:
        if self._count < 2 or self._graph is None or self._latest is None:
            return SketchError(
                "sketch", "points", f"a sketch needs at least 2 points, got {self._count}: drag from one node to another"
            )
        graph, ts, end = self._graph, self.ts, self._end
        if self._pending is not None:
            values, row = self._pending
            rows, inner = self._rows + [row], self._inner + [self._latest]
        else:
            count, values = self._near.get(end, (len(self._rows), self._values))
            rows, inner = self._rows[:count], self._inner[:count]
        samples = np.vstack([ts.pos[self._start], np.array(inner).reshape(-1, 2), ts.pos[end]])
        if len(samples) > MAX_SAMPLES:
            return _too_many(len(samples))
        key, final, previous = _finish(graph, values, end, ts.pos[end])
        if key >= UNREACHED:
            return _no_walk(ts, self._start, end, len(samples))
        walk = _walk_back(graph, final, previous, rows)
        return _make_match(ts, walk, _cwpd_of(key), samples, self._start, end, "exact")
