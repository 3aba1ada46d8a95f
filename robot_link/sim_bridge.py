"""A rosbridge server in front of the simulated TurtleBot: nav2 as seen through rosbridge, without
ROS (docs/ros.md, "Trying it without a robot"; rosbridge's ROSBRIDGE_PROTOCOL.md, v2.0).

It speaks the operations a nav2 client needs: ``subscribe`` / ``unsubscribe`` (``/amcl_pose``
as ``geometry_msgs/msg/PoseWithCovarianceStamped``, ``/tf`` as ``map → odom → base_link``),
``advertise`` / ``publish`` (a ``geometry_msgs/msg/PoseStamped`` on ``/goal_pose`` is a goal),
``call_service`` (``/rosapi/action_servers``), ``send_action_goal`` (``navigate_through_poses``
and ``follow_waypoints`` with the goal shape of ``distro``), ``action_feedback``,
``action_result`` and ``cancel_action_goal``, and ``status`` for what it refuses (a wrong
message type, a goal of another distribution's shape, an operation it lacks). Goals are driven
by this project's pymunk TurtleBot and path follower (:class:`robot_sim.run.Driving`), faster
than real time by ``speed``; poses are stamped with the simulated time. A closed door
(:meth:`SimBridge.close_door`) is a wall across its roadmap edge, and a goal whose straight way
crosses it is aborted as nav2's planner aborts one it finds no path for. Without ``actions``
it is a rosbridge before 2.0: goals only on ``/goal_pose``.

>>> from planner.roadmap import Roadmap
>>> rm = Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0}], "edges": []})
>>> bridge = SimBridge(rm)
>>> bridge.pose()[:2]
(0.0, 0.0)
"""

from __future__ import annotations

import asyncio
import json
import math
import threading
from collections import deque
from typing import Any

from websockets.asyncio.server import ServerConnection, serve
from websockets.exceptions import ConnectionClosed

from planner.geometry import point_segment_distance
from planner.maps.occupancy import OccupancyMap
from planner.roadmap import Roadmap
from robot_link import messages as msg
from robot_link.frame import MapFrame
from robot_sim.follower import Stop
from robot_sim.robot import TurtleBot
from robot_sim.run import Driving
from robot_sim.world import add_walls

SUCCEEDED, CANCELED, ABORTED = 4, 5, 6
"""``action_msgs/GoalStatus`` values."""
ACTIONS = {"navigate_through_poses": "nav2_msgs/action/NavigateThroughPoses",
           "follow_waypoints": "nav2_msgs/action/FollowWaypoints"}
POSE_TOPICS = {"/amcl_pose": "geometry_msgs/msg/PoseWithCovarianceStamped", "/tf": "tf2_msgs/msg/TFMessage"}
GOAL_TOPIC, GOAL_TYPE = "/goal_pose", "geometry_msgs/msg/PoseStamped"
ODOM = (0.5, -0.25, 0.3)
"""Where the ``odom`` frame lies in ``map`` (x, y, yaw): not the identity, so a TF reader must compose."""
DOOR_HALF_WIDTH = 0.4
"""Half the width of a door across its edge, metres."""
TICK = 0.02
"""Wall seconds between two physics updates (and pose messages)."""
STEP = 1 / 60
"""Simulated seconds of one physics step."""


class _Drive(Driving):
    """The TurtleBot driving to a list of stops (the poses of the current goal)."""

    def __init__(self, pose: tuple[float, float, float], occupancy_map: OccupancyMap | None) -> None:
        self._set_up_alone(TurtleBot(), pose, 0, occupancy_map, None)
        self.stops: list[Stop] = []
        self.index = 0
        self._leg_start = pose[:2]
        self._waited = 0.0
        self._rows = deque([self._row()], maxlen=1)

    def go(self, points: list[tuple[float, float]]) -> None:
        self.stops = [Stop("goal", x, y) for x, y in points]
        self.index = 0
        self._leg_start = self.pose[:2]

    def halt(self) -> None:
        self.stops, self.index = [], 0

    def step(self, dt: float) -> bool:
        """Drive ``dt`` seconds; True when the last stop was reached this step."""
        self._drive(dt)
        if self.index < len(self.stops):
            target = self.stops[self.index]
            if math.dist(self.pose[:2], (target.x, target.y)) <= self.params.tolerance:
                self._leg_start = (target.x, target.y)
                self.index += 1
                return self.index == len(self.stops)
        return False


class SimBridge:
    """The server; :meth:`start` it (it listens on ``host``, loopback by default), :meth:`stop` it."""

    def __init__(self, roadmap: Roadmap, occupancy_map: OccupancyMap | None = None, *, start: str | None = None,
                 distro: str = "humble", actions: bool = True, speed: float = 4.0,
                 host: str = "127.0.0.1", port: int = 0) -> None:
        self.roadmap = roadmap
        self.frame = MapFrame.of(occupancy_map)
        self.distro = distro
        self.actions = actions
        self.speed = speed
        self.host, self.port = host, port
        node = roadmap.node(start if start is not None else roadmap.start or roadmap.nodes[0].id)
        self.drive = _Drive((node.x, node.y, 0.0), occupancy_map)
        self.doors: dict[tuple[str, str], Any] = {}
        self.goals: list[dict[str, Any]] = []
        """Every goal received: {"via": action or topic, "poses": map frame (x, y), "t": sim time,
        "end": how it ended (SUCCEEDED, CANCELED, ABORTED; None while driven or on /goal_pose)}."""
        self.moved_at: list[tuple[float, float]] = []
        """(wall time a goal arrived, wall time the robot first moved for it, turning or driving),
        both on the monotonic clock."""
        self._goal: dict[str, Any] | None = None
        self._clients: dict[ServerConnection, dict[str, str]] = {}
        self._loop: asyncio.AbstractEventLoop | None = None
        self._thread: threading.Thread | None = None
        self._ready = threading.Event()
        self._server = None

    # --- the simulated world ---------------------------------------------------------------

    @property
    def time(self) -> float:
        return self.drive.time

    def pose(self) -> tuple[float, float, float]:
        """The robot's pose in the ``map`` frame."""
        x, y, theta = self.drive.pose
        return (*self.frame.to_map(x, y), self.frame.heading_to_map(theta))

    def close_door(self, u: str, v: str) -> None:
        """A door closes across edge u–v (a wall; goals whose way crosses it are aborted)."""
        self._call(self._close_door, u, v)

    def open_door(self, u: str, v: str) -> None:
        self._call(self._open_door, u, v)

    def drop_clients(self) -> None:
        """Close every client's connection (a lost network)."""
        self._call(self._drop)

    def _door(self, u: str, v: str) -> tuple[tuple[float, float], tuple[float, float]]:
        a, b = self.roadmap.node(u), self.roadmap.node(v)
        mx, my = (a.x + b.x) / 2, (a.y + b.y) / 2
        length = math.hypot(b.x - a.x, b.y - a.y) or 1.0
        nx, ny = -(b.y - a.y) / length * DOOR_HALF_WIDTH, (b.x - a.x) / length * DOOR_HALF_WIDTH
        return (mx - nx, my - ny), (mx + nx, my + ny)

    def _close_door(self, u: str, v: str) -> None:
        key = tuple(sorted((u, v)))
        if key not in self.doors:
            (ax, ay), (bx, by) = self._door(u, v)
            self.doors[key] = add_walls(self.drive.space, [(ax, ay, bx, by)])

    def _open_door(self, u: str, v: str) -> None:
        shapes = self.doors.pop(tuple(sorted((u, v))), None)
        if shapes:
            self.drive.space.remove(*shapes)

    def _blocked(self, points: list[tuple[float, float]]) -> bool:
        """The straight way from the robot through ``points`` crosses a closed door."""
        way = [self.drive.pose[:2], *points]
        for key in self.doors:
            door_a, door_b = self._door(*key)
            for p, q in zip(way, way[1:]):
                if _crosses(p, q, door_a, door_b):
                    return True
        return False

    # --- the server ------------------------------------------------------------------------

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self.port}"

    def start(self) -> str:
        """Listen (on a free port if ``port`` is 0) and start the world; returns the URL."""
        self._thread = threading.Thread(target=self._run, name="sim-bridge", daemon=True)
        self._thread.start()
        self._ready.wait(10)
        return self.url

    def stop(self) -> None:
        if self._loop is not None and self._server is not None:
            self._loop.call_soon_threadsafe(self._server.close)
        if self._thread is not None:
            self._thread.join(10)

    def _call(self, function: Any, *args: Any) -> None:
        if self._loop is None:
            function(*args)
        else:
            self._loop.call_soon_threadsafe(function, *args)

    def _run(self) -> None:
        asyncio.run(self._main())

    async def _main(self) -> None:
        self._loop = asyncio.get_running_loop()
        async with serve(self._client, self.host, self.port) as server:
            self._server = server
            self.port = server.sockets[0].getsockname()[1]
            self._ready.set()
            world = asyncio.create_task(self._world())
            await server.wait_closed()
            world.cancel()

    def _drop(self) -> None:
        for ws in list(self._clients):
            asyncio.ensure_future(ws.close())

    async def _client(self, ws: ServerConnection) -> None:
        self._clients[ws] = {}
        try:
            async for text in ws:
                await self._handle(ws, json.loads(text))
        except ConnectionClosed:
            pass
        finally:
            self._clients.pop(ws, None)
            if self._goal is not None and self._goal["ws"] is ws:
                self._goal = None
                self.drive.halt()

    async def _send(self, ws: ServerConnection, message: dict[str, Any]) -> None:
        try:
            await ws.send(json.dumps(message))
        except ConnectionClosed:
            pass

    async def _status(self, ws: ServerConnection, text: str, ident: str | None = None) -> None:
        message = {"op": "status", "level": "error", "msg": text}
        if ident is not None:
            message["id"] = ident
        await self._send(ws, message)

    async def _handle(self, ws: ServerConnection, m: dict[str, Any]) -> None:
        op = m.get("op")
        if op == "subscribe":
            topic, kind = m.get("topic", ""), m.get("type")
            if topic in POSE_TOPICS and kind not in (None, "", POSE_TOPICS[topic]):
                await self._status(ws, f"subscribe: {topic} has type {POSE_TOPICS[topic]}, not {kind}", m.get("id"))
                return
            self._clients[ws][topic] = kind or POSE_TOPICS.get(topic, "")
        elif op == "unsubscribe":
            self._clients[ws].pop(m.get("topic", ""), None)
        elif op == "advertise":
            if m.get("topic") == GOAL_TOPIC and m.get("type") != GOAL_TYPE:
                await self._status(ws, f"advertise: {GOAL_TOPIC} has type {GOAL_TYPE}, not {m.get('type')}", m.get("id"))
        elif op == "publish":
            if m.get("topic") == GOAL_TOPIC:
                pose = m.get("msg", {}).get("pose", {}).get("position", {})
                self._new_goal(ws, None, "goal_pose", [(float(pose.get("x", 0.0)), float(pose.get("y", 0.0)))])
        elif op == "call_service":
            await self._service(ws, m)
        elif op == "send_action_goal" and self.actions:
            await self._action_goal(ws, m)
        elif op == "cancel_action_goal" and self.actions:
            goal = self._goal
            if goal is not None and goal["id"] == m.get("id"):
                self.drive.halt()
                await self._result(goal, CANCELED)
        elif op in ("unadvertise", "set_level"):
            pass
        else:
            await self._status(ws, f"unknown operation: {op}", m.get("id"))

    async def _service(self, ws: ServerConnection, m: dict[str, Any]) -> None:
        reply = {"op": "service_response", "id": m.get("id"), "service": m.get("service")}
        if m.get("service") == "/rosapi/action_servers" and self.actions:
            reply |= {"values": {"action_servers": [f"/{name}" for name in ACTIONS]}, "result": True}
        else:
            reply |= {"values": f"Service {m.get('service')} does not exist", "result": False}
        await self._send(ws, reply)

    async def _action_goal(self, ws: ServerConnection, m: dict[str, Any]) -> None:
        name = str(m.get("action", "")).lstrip("/")
        ident = m.get("id")
        if ACTIONS.get(name) != m.get("action_type"):
            await self._status(ws, f"send_action_goal: no action server {m.get('action')} of type {m.get('action_type')}",
                               ident)
            return
        args = m.get("args") or {}
        poses = args.get("poses")
        if self.distro not in ("humble", "jazzy") and name == "navigate_through_poses":
            poses = poses.get("goals") if isinstance(poses, dict) else None
        if not isinstance(poses, list) or not all(isinstance(p, dict) and "pose" in p for p in poses):
            await self._status(ws, f"send_action_goal: the goal does not fit {m.get('action_type')} of ROS 2 "
                                   f"{self.distro} (poses: {type(args.get('poses')).__name__})", ident)
            return
        points = [(float(p["pose"]["position"]["x"]), float(p["pose"]["position"]["y"])) for p in poses]
        self._new_goal(ws, ident, name, points)

    def _new_goal(self, ws: ServerConnection, ident: str | None, via: str, points_map: list[tuple[float, float]]) -> None:
        previous = self._goal
        if previous is not None and previous["id"] is not None and previous["id"] != ident:
            asyncio.ensure_future(self._result(previous, ABORTED))
        points = [self.frame.from_map(x, y) for x, y in points_map]
        record = {"via": via, "poses": points_map, "t": self.time, "end": None}
        self.goals.append(record)
        self._goal = {"id": ident, "ws": ws, "action": via, "points": points, "since": self.time, "record": record,
                      "arrived": asyncio.get_running_loop().time(), "moved": False}
        if ident is not None and self._blocked(points):
            self._goal["abort_at"] = self.time + 0.5
        else:
            self.drive.go(points)

    async def _result(self, goal: dict[str, Any], status: int) -> None:
        goal["record"]["end"] = status
        if self._goal is goal:
            self._goal = None
        if goal["id"] is None:
            return
        values = {"error_code": 0 if status == SUCCEEDED else 205, "error_msg": "" if status == SUCCEEDED else
                  "no valid path: a door is closed" if status == ABORTED else "canceled"}
        await self._send(goal["ws"], {"op": "action_result", "id": goal["id"], "action": f"/{goal['action']}",
                                      "values": values, "status": status, "result": status == SUCCEEDED})

    async def _world(self) -> None:
        """Step the physics, finish goals and publish poses, every :data:`TICK` wall seconds."""
        loop = asyncio.get_running_loop()
        feedback_at = 0.0
        while True:
            await asyncio.sleep(TICK)
            reached = False
            for _ in range(max(1, round(TICK * self.speed / STEP))):
                reached = self.drive.step(STEP) or reached
            goal = self._goal
            if goal is not None:
                if not goal["moved"] and max(abs(self.drive.robot.v), abs(self.drive.robot.w)) > 1e-3:
                    goal["moved"] = True
                    self.moved_at.append((goal["arrived"], loop.time()))
                if "abort_at" in goal and self.time >= goal["abort_at"]:
                    await self._result(goal, ABORTED)
                elif reached:
                    await self._result(goal, SUCCEEDED)
                elif goal["id"] is not None and self.time >= feedback_at:
                    feedback_at = self.time + 0.5
                    await self._feedback(goal)
            await self._publish_pose()

    async def _feedback(self, goal: dict[str, Any]) -> None:
        x, y, theta = self.pose()
        left = goal["points"][self.drive.index:] if self.drive.stops else []
        gx, gy = self.frame.to_map(*goal["points"][-1])
        await self._send(goal["ws"], {"op": "action_feedback", "id": goal["id"], "action": f"/{goal['action']}",
                                      "values": {"current_pose": msg.pose_stamped(x, y, theta, self.time),
                                                 "distance_remaining": math.hypot(gx - x, gy - y),
                                                 "number_of_poses_remaining": len(left)}})

    async def _publish_pose(self) -> None:
        x, y, theta = self.pose()
        t = self.time
        amcl = {"header": msg.header(t), "pose": {"pose": msg.pose(x, y, theta), "covariance": [0.0] * 36}}
        ox, oy, oyaw = ODOM
        c, s = math.cos(-oyaw), math.sin(-oyaw)
        bx, by = c * (x - ox) - s * (y - oy), s * (x - ox) + c * (y - oy)
        tf = {"transforms": [
            msg.transform("map", "odom", ox, oy, oyaw, t),
            msg.transform("odom", "base_link", bx, by, theta - oyaw, t)]}
        for ws, topics in list(self._clients.items()):
            if "/amcl_pose" in topics:
                await self._send(ws, {"op": "publish", "topic": "/amcl_pose", "msg": amcl})
            if "/tf" in topics:
                await self._send(ws, {"op": "publish", "topic": "/tf", "msg": tf})


def _crosses(p: tuple[float, float], q: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> bool:
    """Segments p–q and a–b intersect (or touch within a centimetre)."""
    def side(o: tuple[float, float], u: tuple[float, float], w: tuple[float, float]) -> float:
        return (u[0] - o[0]) * (w[1] - o[1]) - (u[1] - o[1]) * (w[0] - o[0])

    if (side(p, q, a) > 0) != (side(p, q, b) > 0) and (side(a, b, p) > 0) != (side(a, b, q) > 0):
        return True
    return min(point_segment_distance(a, p, q), point_segment_distance(b, p, q),
               point_segment_distance(p, a, b), point_segment_distance(q, a, b)) < 0.01

