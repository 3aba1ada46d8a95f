"""What a point on the map hits, read from the state and the world: nodes, edges, operator labels.

Distances are map metres and scale with the drawn node radius (:func:`~eltlvis_web.geometry.node_radius`
of the map's extent, or of the roadmap's when there is no map), as the browser draws them.

>>> from eltlvis_web.session.roadmap_mode import add_node
>>> st = add_node(add_node(State(), World(), 0.0, 0.0).state, World(), 1.0, 0.0).state
>>> node_at(st, World(), 0.01, 0.0), node_at(st, World(), 0.5, 0.0), nearest_node(st, 5.0, 0.0)
('q0', None, 'q1')
"""

from __future__ import annotations

from planner.geometry import point_segment_distance

from eltlvis_web.geometry import edge_anchor, nearest, node_radius, padded_bounds
from eltlvis_web.session.state import State
from eltlvis_web.session.step import World


def bounds(st: State, world: World) -> tuple[float, float, float, float]:
    """``(xmin, ymin, xmax, ymax)`` of the map in metres, or of the roadmap when bare."""
    if world.map is not None:
        return world.map.bounds
    return padded_bounds((n.x, n.y) for n in st.roadmap.nodes)


def radius(st: State, world: World) -> float:
    """Drawn radius of a roadmap node in metres."""
    return node_radius(bounds(st, world))


def node_at(st: State, world: World, x: float, y: float) -> str | None:
    """The roadmap node under the point (within 1.5 node radii), nearest first."""
    return nearest([(n.id, n.x, n.y) for n in st.roadmap.nodes], x, y, 1.5 * radius(st, world))


def nearest_node(st: State, x: float, y: float) -> str | None:
    """The roadmap node nearest to the point, at any distance (``None`` if there are none)."""
    return nearest([(n.id, n.x, n.y) for n in st.roadmap.nodes], x, y, float("inf"))


def spec_node_at(st: State, world: World, x: float, y: float) -> str | None:
    """The LTLvis graph node under the point (its discs are twice a roadmap node)."""
    if st.spec is None:
        return None
    return nearest([(n.id, n.x, n.y) for n in st.spec.nodes], x, y, 2.5 * radius(st, world))


def spec_edge_at(st: State, world: World, x: float, y: float) -> tuple[str, str] | None:
    """The LTLvis edge whose operator label (where the browser drew it, ``world.edge_labels``, else
    at :func:`~eltlvis_web.geometry.edge_anchor`) is under the point."""
    spec = st.spec
    if spec is None:
        return None
    r = radius(st, world)
    anchors = [(f"{e.u}\t{e.v}", *world.edge_labels.get((e.u, e.v), edge_anchor(spec, e.u, e.v, r)))
               for e in spec.edges]
    hit = nearest(anchors, x, y, 2.5 * r)
    if hit is None:
        return None
    u, v = hit.split("\t")
    return (u, v)


def edge_at(st: State, world: World, x: float, y: float) -> tuple[str, str] | None:
    """The roadmap edge under the point (within 1.5 node radii of its segment, off its end
    nodes), nearest first."""
    if node_at(st, world, x, y) is not None:
        return None
    r = 1.5 * radius(st, world)
    best = None
    for e in st.roadmap.edges:
        a, b = st.roadmap.node(e.u), st.roadmap.node(e.v)
        d = point_segment_distance((x, y), (a.x, a.y), (b.x, b.y))
        if d <= r and (best is None or d < best[0]):
            best = (d, (e.u, e.v))
    return None if best is None else best[1]
