"""ROS 2 messages as plain dicts, in the ``map`` frame (docs/ros.md, "Topics").

A dict holds a message's fields by their ROS names, as rosbridge carries them in JSON;
:mod:`robot_link.cdr` turns the same dict into CDR for MCAP and Foxglove. Times are seconds
(``stamp``) turned into ``builtin_interfaces/Time``.

>>> pose_stamped(1.0, 2.0, 0.0, 3.5)["header"]
{'stamp': {'sec': 3, 'nanosec': 500000000}, 'frame_id': 'map'}
>>> [w["pose"]["position"]["x"] for w in path([(0.0, 0.0, 0.0), (1.0, 0.0, 0.0)], 0.0)["poses"]]
[0.0, 1.0]
"""

from __future__ import annotations

import json
import math
from typing import Any, Sequence

import numpy as np

from planner.maps.occupancy import OccupancyMap
from planner.roadmap import Roadmap
from robot_link.frame import MapFrame, quaternion

Message = dict[str, Any]
MAP_FRAME = "map"

OCCUPANCY_GRID = "nav_msgs/msg/OccupancyGrid"
PATH = "nav_msgs/msg/Path"
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
MARKER_ARRAY = "visualization_msgs/msg/MarkerArray"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
STRING = "std_msgs/msg/String"

GREEN = {"r": 0.18, "g": 0.62, "b": 0.25, "a": 1.0}
RED = {"r": 0.85, "g": 0.16, "b": 0.16, "a": 1.0}
GREY = {"r": 0.35, "g": 0.35, "b": 0.4, "a": 1.0}
BLUE = {"r": 0.15, "g": 0.35, "b": 0.85, "a": 1.0}
ARROW, SPHERE, LINE_LIST, SPHERE_LIST, TEXT, DELETEALL = 0, 2, 5, 7, 9, 3
"""``visualization_msgs/Marker`` types and the DELETEALL action."""


def stamp(t: float) -> Message:
    """``builtin_interfaces/Time`` of ``t`` seconds.

    >>> stamp(1.25)
    {'sec': 1, 'nanosec': 250000000}
    """
    sec = math.floor(t)
    return {"sec": int(sec), "nanosec": min(int(round((t - sec) * 1e9)), 999_999_999)}


def header(t: float, frame_id: str = MAP_FRAME) -> Message:
    return {"stamp": stamp(t), "frame_id": frame_id}


def pose(x: float, y: float, theta: float) -> Message:
    """``geometry_msgs/Pose`` on the floor (z = 0) heading ``theta``."""
    return {"position": {"x": float(x), "y": float(y), "z": 0.0}, "orientation": quaternion(theta)}


def pose_stamped(x: float, y: float, theta: float, t: float, frame_id: str = MAP_FRAME) -> Message:
    """``geometry_msgs/PoseStamped`` in the ``map`` frame."""
    return {"header": header(t, frame_id), "pose": pose(x, y, theta)}


def path(poses: Sequence[tuple[float, float, float]], t: float) -> Message:
    """``nav_msgs/Path`` through ``poses`` (x, y, heading in the ``map`` frame)."""
    return {"header": header(t), "poses": [pose_stamped(x, y, th, t) for x, y, th in poses]}


def occupancy_grid(occupancy_map: OccupancyMap, t: float = 0.0) -> Message:
    """``nav_msgs/OccupancyGrid`` of the map as map_server publishes it: 100 occupied, 0 free,
    -1 unknown, row 0 the image's bottom row, the origin turned by the YAML's yaw."""
    grid = np.zeros(occupancy_map.occupied.shape, dtype=np.int8)
    grid[occupancy_map.occupied] = 100
    grid[occupancy_map.unknown] = -1
    ox, oy = occupancy_map.origin
    return {
        "header": header(t),
        "info": {
            "map_load_time": stamp(t),
            "resolution": float(occupancy_map.resolution),
            "width": occupancy_map.width,
            "height": occupancy_map.height,
            "origin": {"position": {"x": float(ox), "y": float(oy), "z": 0.0},
                       "orientation": quaternion(occupancy_map.yaw)},
        },
        "data": np.flipud(grid).ravel(),
    }


def marker(t: float, ns: str, marker_id: int, kind: int, color: Message, *, scale: float = 0.1,
           at: tuple[float, float] = (0.0, 0.0), points: Sequence[tuple[float, float]] = (),
           text: str = "", action: int = 0) -> Message:
    """One ``visualization_msgs/Marker`` in the ``map`` frame."""
    return {
        "header": header(t), "ns": ns, "id": marker_id, "type": kind, "action": action,
        "pose": pose(at[0], at[1], 0.0),
        "scale": {"x": scale, "y": scale, "z": scale}, "color": color,
        "points": [{"x": float(x), "y": float(y), "z": 0.0} for x, y in points],
        "text": text,
    }


def roadmap_markers(roadmap: Roadmap, frame: MapFrame, t: float = 0.0,
                    blocked: set[tuple[str, str]] = frozenset()) -> Message:
    """``/roadmap``: the nodes as spheres with their ids, open edges grey, blocked ones red."""
    at = {n.id: frame.to_map(n.x, n.y) for n in roadmap.nodes}
    closed = [e for e in roadmap.edges if (e.u, e.v) in blocked or (e.v, e.u) in blocked]
    open_ = [e for e in roadmap.edges if e not in closed]
    markers = [marker(t, "roadmap", 0, SPHERE, GREY, action=DELETEALL)]
    markers.append(marker(t, "nodes", 1, SPHERE_LIST, BLUE, scale=0.15, points=list(at.values())))
    markers.append(marker(t, "edges", 2, LINE_LIST, GREY, scale=0.03,
                          points=[p for e in open_ for p in (at[e.u], at[e.v])]))
    markers.append(marker(t, "blocked", 3, LINE_LIST, RED, scale=0.05,
                          points=[p for e in closed for p in (at[e.u], at[e.v])]))
    markers += [marker(t, "ids", 10 + i, TEXT, GREY, scale=0.2, at=(x, y + 0.15), text=node)
                for i, (node, (x, y)) in enumerate(at.items())]
    return {"markers": markers}


def ltlvis_markers(spec: Any, frame: MapFrame, t: float = 0.0) -> Message:
    """``/ltlvis``: the LTLvis graph's nodes green or red with their labels, its edges as arrows
    with their operators (:class:`planner.ltlvis.SpecGraph`; ``None`` gives an empty array)."""
    markers = [marker(t, "ltlvis", 0, SPHERE, GREY, action=DELETEALL)]
    if spec is None:
        return {"markers": markers}
    at = {n.id: frame.to_map(n.x, n.y) for n in spec.nodes}
    for i, node in enumerate(spec.nodes):
        color = GREEN if node.color == "green" else RED
        markers.append(marker(t, "spec nodes", 100 + i, SPHERE, color, scale=0.3, at=at[node.id]))
        markers.append(marker(t, "spec labels", 200 + i, TEXT, color, scale=0.2,
                              at=(at[node.id][0], at[node.id][1] + 0.3), text=node.label))
    for i, edge in enumerate(spec.edges):
        (ax, ay), (bx, by) = at[edge.u], at[edge.v]
        ops = " ".join(op for op in edge.label if op)
        markers.append(marker(t, "spec edges", 300 + i, ARROW, GREY, scale=0.05, points=[(ax, ay), (bx, by)]))
        markers.append(marker(t, "spec ops", 400 + i, TEXT, GREY, scale=0.15,
                              at=((ax + bx) / 2, (ay + by) / 2), text=ops))
    return {"markers": markers}


def transform(parent: str, child: str, x: float, y: float, theta: float, t: float) -> Message:
    """``geometry_msgs/TransformStamped``: where frame ``child`` lies in frame ``parent``."""
    return {"header": header(t, parent), "child_frame_id": child,
            "transform": {"translation": {"x": float(x), "y": float(y), "z": 0.0}, "rotation": quaternion(theta)}}


def tf_message(robot: str, x: float, y: float, theta: float, t: float) -> Message:
    """``tf2_msgs/TFMessage`` with the one transform ``map → <robot>/base_link``."""
    return {"transforms": [transform(MAP_FRAME, f"{robot}/base_link", x, y, theta, t)]}


def string(data: Any) -> Message:
    """``std_msgs/String`` carrying ``data`` as JSON text."""
    return {"data": json.dumps(data, ensure_ascii=False, sort_keys=True)}
