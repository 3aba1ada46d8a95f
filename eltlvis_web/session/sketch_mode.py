"""DrawnSketch mode's update functions: keep a stroke as a sketch, delete sketches, set d_m and θ_m.

Each is an update ``f(st, world, **arguments) -> Step`` (:mod:`~eltlvis_web.session.step`); a
sketch is matched on ``world.graph(st.roadmap)``. The stroke being drawn, whose best matching
path follows each point live, is the session's (``Session.begin_stroke``): it becomes a
:func:`sketch` when it ends.

>>> from eltlvis_web.session.roadmap_mode import add_edge, add_node
>>> world = World()
>>> st = add_node(add_node(State(), world, 0.0, 0.0).state, world, 2.0, 0.0).state
>>> st = add_edge(st, world, "q0", "q1").state
>>> sketch(st, world, [[0.0, 0.1], [1.0, 0.1], [2.0, 0.0]]).result.match.nodes
('q0', 'q1')
"""

from __future__ import annotations

import math

from planner.errors import SketchError
from planner.sketch import match_sketch

from eltlvis_web.session.state import DrawnSketch, State
from eltlvis_web.session.step import CancelStroke, Step, World, edit


def sketch(st: State, world: World, points: list[list[float]]) -> Step[DrawnSketch]:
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
    match = match_sketch(world.graph(st.roadmap), list(pts), distance=st.distance, angle_deg=st.angle_deg)
    made = DrawnSketch(points=pts, match=match)
    return Step(edit(st, world, sketches=st.sketches + (made,)), result=made)


def remove_sketch(st: State, world: World, index: int) -> Step[None]:
    """Delete sketch number ``index`` (0-based)."""
    sketches = st.sketches
    if not 0 <= index < len(sketches):
        raise SketchError("sketch", f"number {index}", f"no such sketch (there are {len(sketches)})")
    return Step(edit(st, world, sketches=sketches[:index] + sketches[index + 1 :]))


def clear_sketches(st: State, world: World) -> Step[None]:
    """Delete every sketch (and the stroke being drawn)."""
    return Step(edit(st, world, sketches=()) if st.sketches else st, (CancelStroke(),))


def set_sketch_settings(st: State, world: World, distance: float | None = None,
                        angle_deg: float | None = None) -> Step[None]:
    """Set d_m (metres; ``None`` keeps it) and θ_m (degrees); every sketch is matched again."""
    new_distance = st.distance if distance is None else float(distance)
    new_angle = st.angle_deg if angle_deg is None else float(angle_deg)
    if new_distance is not None and not (math.isfinite(new_distance) and new_distance > 0):
        raise SketchError("d_m", repr(distance), "the sample spacing must be a positive number of metres")
    if not (math.isfinite(new_angle) and 0 < new_angle <= 180):
        raise SketchError("θ_m", repr(angle_deg), "the angle must be between 0 and 180 degrees")
    return Step(edit(st, world, distance=new_distance, angle_deg=new_angle))


UPDATES = (sketch, remove_sketch, clear_sketches, set_sketch_settings)
"""DrawnSketch mode's intents."""
