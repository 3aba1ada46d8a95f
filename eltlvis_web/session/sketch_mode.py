"""Sketch mode's intents: draw a stroke (its best matching path follows live), keep it as a
sketch, delete sketches, set d_m and θ_m.

Mixed into :class:`~eltlvis_web.session.Session`.

>>> from eltlvis_web.session import Session
>>> s = Session()
>>> s.add_node(0.0, 0.0), s.add_node(2.0, 0.0)
('q0', 'q1')
>>> s.add_edge("q0", "q1")
>>> s.begin_stroke(0.0, 0.1); s.extend_stroke(1.0, 0.1); s.extend_stroke(2.0, 0.0)
>>> s.end_stroke().match.nodes
('q0', 'q1')
"""

from __future__ import annotations

import math

from planner.errors import SketchError
from planner.sketch import Match, SketchMatcher, match_sketch

from eltlvis_web.session.intents import IntentMachine, action
from eltlvis_web.session.state import Point, Sketch, State


class SketchIntents(IntentMachine):
    """The sketching intents of a :class:`~eltlvis_web.session.Session`."""

    def _match(self, points: tuple[Point, ...], st: State) -> Match:
        return match_sketch(self._graph(st.roadmap), list(points), distance=st.distance, angle_deg=st.angle_deg)

    def begin_stroke(self, x: float, y: float) -> None:
        """Start drawing a stroke at (x, y): the live best matching path follows each point."""
        with self._lock:
            st = self._state
            self.stroke = ((float(x), float(y)),)
            self.stroke_match = None
            self._matcher = None
            if st.roadmap.nodes:
                self._matcher = SketchMatcher(self._graph(st.roadmap), distance=st.distance, angle_deg=st.angle_deg)
                self._matcher.extend(self.stroke[0])
            self._touch("stroke")

    def extend_stroke(self, x: float, y: float) -> None:
        """Add a point to the stroke and update its live best matching path."""
        with self._lock:
            if not self.stroke:
                self.begin_stroke(x, y)
                return
            self.stroke = self.stroke + ((float(x), float(y)),)
            if self._matcher is not None:
                self._matcher.extend(self.stroke[-1])
                self.stroke_match = self._matcher.current
            self._touch("stroke")

    def end_stroke(self) -> Sketch | None:
        """Finish the stroke: it becomes a sketch (recorded as ``sketch(points)``)."""
        with self._lock:
            points = self.stroke
            self.cancel_stroke()
            if len(points) < 2:
                return None
            return self.sketch([list(p) for p in points])

    def cancel_stroke(self) -> None:
        """Drop the stroke being drawn."""
        with self._lock:
            if self.stroke or self.stroke_match is not None:
                self.stroke, self.stroke_match, self._matcher = (), None, None
                self._touch("stroke")

    @action
    def sketch(self, points: list[list[float]]) -> Sketch:
        """Add a whole stroke (map metres); its best matching path joins the preferred path set."""
        for i, p in enumerate(points):
            if len(p) != 2:
                raise SketchError("sketch", f"points[{i}]", f"a point is two numbers [x, y], got {len(p)}")
        pts = tuple((float(p[0]), float(p[1])) for p in points)
        if len(pts) < 2:
            raise SketchError("sketch", f"{len(pts)} point(s)", "draw a stroke from one node to another")
        for x, y in pts:
            if not (math.isfinite(x) and math.isfinite(y)):
                raise SketchError("sketch", f"({x}, {y})", "coordinates must be finite numbers")
        made = Sketch(points=pts, match=self._match(pts, self._state))
        self._set(sketches=self._state.sketches + (made,))
        return made

    @action
    def remove_sketch(self, index: int) -> None:
        """Delete sketch number ``index`` (0-based)."""
        sketches = self._state.sketches
        if not 0 <= index < len(sketches):
            raise SketchError("sketch", f"number {index}", f"no such sketch (there are {len(sketches)})")
        self._set(sketches=sketches[:index] + sketches[index + 1 :])

    @action
    def clear_sketches(self) -> None:
        """Delete every sketch (and the stroke being drawn)."""
        self.cancel_stroke()
        if self._state.sketches:
            self._set(sketches=())

    @action
    def set_sketch_settings(self, distance: float | None = None, angle_deg: float | None = None) -> None:
        """Set d_m (metres; ``None`` keeps it) and θ_m (degrees); every sketch is matched again."""
        st = self._state
        new_distance = st.distance if distance is None else float(distance)
        new_angle = st.angle_deg if angle_deg is None else float(angle_deg)
        if new_distance is not None and not (math.isfinite(new_distance) and new_distance > 0):
            raise SketchError("d_m", repr(distance), "the sample spacing must be a positive number of metres")
        if not (math.isfinite(new_angle) and 0 < new_angle <= 180):
            raise SketchError("θ_m", repr(angle_deg), "the angle must be between 0 and 180 degrees")
        self._set(distance=new_distance, angle_deg=new_angle)
