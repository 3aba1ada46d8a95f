"""A plan and its roadmap in nav2's own files, in the ROS ``map`` frame (docs/ros.md, "Exports").

- :func:`waypoints_yaml`: the RViz nav2 panel's waypoint file (``waypoints: waypointN: pose
  [x, y, z], orientation [w, x, y, z]``, numbers written with a decimal point and nine places,
  as YAML 1.1 readers take ``1e-05`` for a string), each waypoint heading towards the next, the
  suffix driven ``loops`` times and closed back to its first node;
- :func:`route_geojson`: the roadmap as a nav2_route graph: a ``Point`` feature per node
  (``id``, ``frame``, the roadmap name in ``metadata``) and a ``MultiLineString`` feature per
  direction of each edge (``id``, ``startid``, ``endid``, ``cost``), the edges the plan drives
  marked, closed doors listed as the edge ids nav2_route's dynamic edges service closes;
- :func:`path_message`: the plan as a ``nav_msgs/Path`` (JSON, the shape rosbridge publishes).

>>> from planner.planning.plan import Cost, Plan
>>> from planner.roadmap import Roadmap
>>> rm = Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 2, "y": 0}],
...                              "edges": [{"u": "a", "v": "b"}]})
>>> plan = Plan(formula="G F b", start="a", prefix=["a"], suffix=["b", "a"], cost=Cost(prefix=0, suffix=4, total=4))
>>> for line in waypoints_yaml(rm, plan, MapFrame()).splitlines()[:4]:
...     print(line)
waypoints:
  waypoint0:
    pose: [0.000000000, 0.000000000, 0.0]
    orientation: [1.000000000, 0.000000000, 0.000000000, 0.000000000]
>>> [f["properties"]["cost"] for f in route_geojson(rm, plan, MapFrame())["features"][2:]]
[2.0, 2.0]
"""

from __future__ import annotations

import json
from typing import Any, Iterable

from planner.errors import PlannerError
from planner.planning.plan import Plan
from planner.roadmap import Roadmap
from robot_link import messages as msg
from robot_link.frame import MapFrame, quaternion
from robot_link.recording import plan_poses
from robot_sim.follower import driven_nodes

FORMATS = ("nav2-waypoints", "nav2-route", "path")


def driven(roadmap: Roadmap, plan: Plan, loops: int = 1) -> list[str]:
    """The nodes the robot drives: prefix, suffix ``loops`` times, back to the suffix's first."""
    nodes = driven_nodes(plan, loops)
    known = set(roadmap.ids)
    missing = next((n for n in nodes if n not in known), None)
    if missing is not None:
        raise PlannerError("export", f"plan node {missing!r}", "is not in the roadmap")
    return [n for i, n in enumerate(nodes) if i == 0 or nodes[i - 1] != n]


def waypoints_yaml(roadmap: Roadmap, plan: Plan, frame: MapFrame, loops: int = 1) -> str:
    """The RViz nav2 panel's waypoints YAML of the plan."""
    lines = ["waypoints:"]
    for i, (x, y, theta) in enumerate(plan_poses(roadmap, driven(roadmap, plan, loops), frame)):
        q = quaternion(theta)
        lines += [f"  waypoint{i}:", f"    pose: [{x:.9f}, {y:.9f}, 0.0]",
                  f"    orientation: [{q['w']:.9f}, {q['x']:.9f}, {q['y']:.9f}, {q['z']:.9f}]"]
    return "\n".join(lines) + "\n"


def route_geojson(roadmap: Roadmap, plan: Plan | None, frame: MapFrame,
                  closed: Iterable[tuple[str, str]] = ()) -> dict[str, Any]:
    """The roadmap as a nav2_route GeoJSON graph (node ids 0 … n-1, edge ids from n on)."""
    ids = {node.id: i for i, node in enumerate(roadmap.nodes)}
    closed_pairs = {frozenset(pair) for pair in closed}
    for pair in closed_pairs:
        for name in pair:
            if name not in ids:
                raise PlannerError("export", f"closed edge {'–'.join(sorted(pair))}", f"no node {name!r} in the roadmap")
    nodes = driven(roadmap, plan) if plan is not None else []
    in_plan = {frozenset(step) for step in zip(nodes, nodes[1:])}
    at = {node.id: frame.to_map(node.x, node.y) for node in roadmap.nodes}
    features: list[dict[str, Any]] = [
        {"type": "Feature",
         "properties": {"id": ids[node.id], "frame": msg.MAP_FRAME,
                        "metadata": {"name": node.id, "props": list(node.props)}},
         "geometry": {"type": "Point", "coordinates": list(at[node.id])}}
        for node in roadmap.nodes]
    closed_ids = []
    next_id = len(ids)
    for edge in roadmap.edges:
        for u, v in ((edge.u, edge.v), (edge.v, edge.u)):
            if frozenset((u, v)) in closed_pairs:
                closed_ids.append(next_id)
            features.append({
                "type": "Feature",
                "properties": {"id": next_id, "startid": ids[u], "endid": ids[v],
                               "cost": float(roadmap.weight(u, v)),
                               "metadata": {"name": f"{u}-{v}", "in_plan": frozenset((u, v)) in in_plan}},
                "geometry": {"type": "MultiLineString", "coordinates": [[list(at[u]), list(at[v])]]}})
            next_id += 1
    return {"type": "FeatureCollection", "name": "graph", "features": features, "closed_edges": closed_ids}


def path_message(roadmap: Roadmap, plan: Plan, frame: MapFrame, loops: int = 1) -> dict[str, Any]:
    """The plan as a ``nav_msgs/Path`` dict in the ``map`` frame."""
    return msg.path(plan_poses(roadmap, driven(roadmap, plan, loops), frame), 0.0)


def export_text(kind: str, roadmap: Roadmap, plan: Plan, frame: MapFrame, loops: int = 1,
                closed: Iterable[tuple[str, str]] = ()) -> str:
    """The file ``kind`` (one of :data:`FORMATS`) as text."""
    if kind == "nav2-waypoints":
        return waypoints_yaml(roadmap, plan, frame, loops)
    if kind == "nav2-route":
        return json.dumps(route_geojson(roadmap, plan, frame, closed), indent=1) + "\n"
    if kind == "path":
        return json.dumps(path_message(roadmap, plan, frame, loops), indent=1) + "\n"
    raise PlannerError("export", f"--to {kind}", f"write one of {', '.join(FORMATS)}")
