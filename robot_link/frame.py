"""The ROS ``map`` frame of a map_server YAML (docs/ros.md, "Frames").

map_server puts the image's lower-left corner at ``origin = [x, y, yaw]`` of the ``map`` frame,
turned by ``yaw`` (counter-clockwise, radians), ``resolution`` metres per pixel. The planner
works in the image's own frame (docs/design/contracts.md, "Coordinates": pixel (u, v) has its
centre at ``(x0 + (u + 0.5)·res, y0 + (H - v - 0.5)·res)``, no rotation); the ``map`` frame is
that frame turned by ``yaw`` about the origin. With ``yaw = 0`` the two are the same.

>>> frame = MapFrame(resolution=0.5, origin=(1.0, 2.0), yaw=math.pi / 2, height=4)
>>> [round(c, 6) for c in frame.to_map(1.5, 2.0)]
[1.0, 2.5]
>>> [round(c, 6) for c in frame.pixel_to_map(0, 3)]
[0.75, 2.25]
>>> [round(c, 6) for c in frame.map_to_pixel(*frame.pixel_to_map(2, 1))]
[2.0, 1.0]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from planner.maps.occupancy import OccupancyMap


@dataclass(frozen=True)
class MapFrame:
    """Where the planner's coordinates lie in the ROS ``map`` frame."""

    resolution: float = 1.0
    origin: tuple[float, float] = (0.0, 0.0)
    yaw: float = 0.0
    height: int = 0
    """The image's height in pixels (rows count from the top)."""

    @classmethod
    def of(cls, occupancy_map: OccupancyMap | None) -> MapFrame:
        """The frame of ``occupancy_map``; without a map, the identity (a bare roadmap's metres)."""
        if occupancy_map is None:
            return cls()
        return cls(occupancy_map.resolution, tuple(occupancy_map.origin), occupancy_map.yaw, occupancy_map.height)

    def to_map(self, x: float, y: float) -> tuple[float, float]:
        """A planner point (image frame, metres) in the ``map`` frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = x - self.origin[0], y - self.origin[1]
        return (self.origin[0] + c * dx - s * dy, self.origin[1] + s * dx + c * dy)

    def from_map(self, x: float, y: float) -> tuple[float, float]:
        """A ``map`` frame point in the planner's frame: the inverse of :meth:`to_map`."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = x - self.origin[0], y - self.origin[1]
        return (self.origin[0] + c * dx + s * dy, self.origin[1] - s * dx + c * dy)

    def heading_to_map(self, theta: float) -> float:
        """A heading in the planner's frame as a heading in the ``map`` frame."""
        return theta + self.yaw

    def heading_from_map(self, theta: float) -> float:
        """A ``map`` frame heading in the planner's frame."""
        return theta - self.yaw

    def pixel_to_map(self, u: float, v: float) -> tuple[float, float]:
        """The ``map`` frame position of pixel (u, v)'s centre (row 0 at the top of the image)."""
        return self.to_map(self.origin[0] + (u + 0.5) * self.resolution,
                           self.origin[1] + (self.height - v - 0.5) * self.resolution)

    def map_to_pixel(self, x: float, y: float) -> tuple[float, float]:
        """Continuous pixel coordinates (u, v) of a ``map`` frame point: the inverse of :meth:`pixel_to_map`."""
        px, py = self.from_map(x, y)
        return ((px - self.origin[0]) / self.resolution - 0.5, self.height - (py - self.origin[1]) / self.resolution - 0.5)


def quaternion(yaw: float) -> dict[str, float]:
    """The ``geometry_msgs/Quaternion`` of a turn by ``yaw`` about z.

    >>> quaternion(0.0)
    {'x': 0.0, 'y': 0.0, 'z': 0.0, 'w': 1.0}
    """
    return {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2), "w": math.cos(yaw / 2)}


def yaw_of(q: dict[str, float]) -> float:
    """The turn about z of a ``geometry_msgs/Quaternion`` (a planar robot's heading).

    >>> round(yaw_of(quaternion(2.0)), 9)
    2.0
    """
    x, y, z, w = (float(q.get(k, 0.0)) for k in ("x", "y", "z", "w"))
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
