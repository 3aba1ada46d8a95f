"""The mission on a real robot: ROS 2 and nav2 through rosbridge, with roslibpy (docs/ros.md).

:class:`RobotLink` connects to a rosbridge server, reads the robot's pose (``/amcl_pose``, or
``/tf`` composing ``map → odom → base_link``), and drives :class:`robot_link.mission.Mission`
one leg at a time: each next node goes to nav2 as a one-pose ``navigate_through_poses`` goal
(``follow_waypoints`` if that is the action offered) when rosbridge offers actions (2.0 and
later: ``/rosapi/action_servers`` answers), else as a ``geometry_msgs/PoseStamped`` on
``/goal_pose``. A goal nav2 aborts, or one the robot comes no closer to for ``stall`` seconds
of ROS time, is the robot stuck on its leg (:meth:`Mission.stuck`): the planner closes the leg
and replans (:func:`planner.planning.replan.replan`); :meth:`RobotLink.stop` cancels the goal, which
stops the robot. The plan goes out on ``/eltlvis/plan``
(``nav_msgs/Path``) at every replan and the monitor on ``/eltlvis/status``.

Goal shapes differ by distribution (:func:`goal_message`): Humble and Jazzy take
``poses: PoseStamped[]``, Kilted and later ``poses: nav_msgs/Goals``; Jazzy's
``follow_waypoints`` has ``number_of_loops`` and ``goal_index`` too.

roslibpy 2.1 hands rosbridge's ``status`` messages to no callback (it logs them as an
unknown operation), so the link puts its own handler in the connection's table of operations,
a private seam: roslibpy's version is pinned below 2.2.

What goes wrong is one line on the log (stderr), never a traceback: no rosbridge at the URL
(retried with back-off up to :data:`MAX_BACKOFF` s), a lost connection (the same, and the
goal sent again), a refused goal or an action of the wrong type (then goals go to
``/goal_pose``), a pose topic of another type, no pose for :data:`POSE_SILENCE` s.

>>> goal_message("navigate_through_poses", [(1.0, 2.0, 0.0)], "kilted", 0.0)["poses"]["goals"][0]["pose"]["position"]
{'x': 1.0, 'y': 2.0, 'z': 0.0}
>>> sorted(goal_message("follow_waypoints", [(1.0, 2.0, 0.0)], "jazzy", 0.0))
['goal_index', 'number_of_loops', 'poses']
"""

from __future__ import annotations

import logging
import math
import queue
import sys
import time
from typing import Any, Callable
from urllib.parse import urlsplit

import numpy as np
import roslibpy

from planner.errors import PlannerError
from robot_link import messages as msg
from robot_link.frame import MapFrame, yaw_of
from robot_link.mission import Mission
from robot_link.recording import plan_poses
from robot_sim.run import WAIT

DISTROS = ("humble", "jazzy", "kilted")
ACTIONS = {"navigate_through_poses": "nav2_msgs/action/NavigateThroughPoses",
           "follow_waypoints": "nav2_msgs/action/FollowWaypoints"}
AMCL_TYPE = "geometry_msgs/msg/PoseWithCovarianceStamped"
STALL = 20.0
"""Seconds of ROS time without coming 5 cm closer to the goal before its leg is taken as closed."""
PROGRESS = 0.05
"""Metres closer that count as progress."""
TOLERANCE = 0.25
"""Metres from a node that count as there on ``/goal_pose`` (nav2's default xy goal tolerance)."""
MAX_BACKOFF = 30.0
"""The longest wait between two attempts to reach rosbridge."""
POSE_SILENCE = 10.0
"""Wall seconds without a pose before the log says so."""
SUCCEEDED, CANCELED, ABORTED = 4, 5, 6


def goal_message(action: str, poses: list[tuple[float, float, float]], distro: str, t: float) -> dict[str, Any]:
    """The goal of nav2's ``action`` through ``poses`` (x, y, heading in the map frame) for ROS 2 ``distro``."""
    stamped = [msg.pose_stamped(x, y, th, t) for x, y, th in poses]
    if action == "navigate_through_poses":
        if distro in ("humble", "jazzy"):
            return {"poses": stamped, "behavior_tree": ""}
        return {"poses": {"header": msg.header(t), "goals": stamped}, "behavior_tree": ""}
    if distro == "humble":
        return {"poses": stamped}
    return {"number_of_loops": 0, "goal_index": 0, "poses": stamped}


def parse_url(url: str) -> tuple[str, int]:
    """Host and port of a rosbridge URL ``ws://HOST:PORT``.

    >>> parse_url("ws://turtlebot.local:9090")
    ('turtlebot.local', 9090)
    """
    try:
        parts = urlsplit(url)
        port = parts.port or 9090
    except ValueError as exc:
        raise PlannerError("robot", url, f"not a rosbridge URL: {exc}") from None
    if parts.scheme not in ("ws", "wss") or not parts.hostname:
        raise PlannerError("robot", url, "write the rosbridge URL as ws://HOST:PORT (rosbridge listens on 9090)")
    return parts.hostname, port


def _stamp(message: dict[str, Any]) -> float:
    stamp = message.get("header", {}).get("stamp", {})
    return float(stamp.get("sec", stamp.get("secs", 0))) + float(stamp.get("nanosec", stamp.get("nsecs", 0))) * 1e-9


def _compose(a: tuple[float, float, float], b: tuple[float, float, float]) -> tuple[float, float, float]:
    """The planar transform ``a ∘ b`` (b expressed in a's frame)."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])


def _planar(transform: dict[str, Any]) -> tuple[float, float, float]:
    t = transform.get("translation", {})
    return (float(t.get("x", 0.0)), float(t.get("y", 0.0)), yaw_of(transform.get("rotation", {})))


class _Quiet(logging.Handler):
    """roslibpy's and Twisted's log records as one line each on the link's log (no traceback)."""

    def __init__(self, say: Callable[[str], None]) -> None:
        super().__init__(logging.WARNING)
        self.say = say

    def emit(self, record: logging.LogRecord) -> None:
        self.say(f"rosbridge client: {record.getMessage().splitlines()[0]}")


class RobotLink:
    """Drive ``mission`` on the robot behind the rosbridge server at ``url``."""

    def __init__(self, url: str, mission: Mission, frame: MapFrame, *, distro: str = "humble",
                 pose: str = "amcl", stall: float = STALL, log: Callable[[str], None] | None = None) -> None:
        if distro not in DISTROS:
            raise PlannerError("robot", f"--ros-distro {distro}", f"write one of {', '.join(DISTROS)}")
        self.url = url
        self.host, self.port = parse_url(url)
        self.mission = mission
        self.frame = frame
        self.distro = distro
        self.pose_source = pose
        self.stall = stall
        self.log = log or (lambda line: print(f"robot: {line}", file=sys.stderr, flush=True))
        self.events: queue.Queue = queue.Queue()
        self.rows: list[tuple[float, float, float, float]] = []
        """Every pose read: (ROS time, x, y, θ) in the planner's frame."""
        self.ros: Any = None
        self.action: str | None = None
        """The nav2 action goals go to, or None for ``/goal_pose``."""
        self.goal_id: str | None = None
        self.goal_sent: tuple[str, float] | None = None
        """(node, wall time) of the goal being driven."""
        self._client: Any = None
        self._proto: Any = None
        """The connection last made (roslibpy's protocol object; a new one at each reconnect)."""
        self._goal_topic: Any = None
        self._plan_topic: Any = None
        self._status_topic: Any = None
        self._best = (math.inf, 0.0)
        self._tf: dict[str, tuple[float, float, float]] = {}
        self._ready_once = False
        self._detected = False

    # --- the connection --------------------------------------------------------------------

    def _connect(self) -> None:
        handler = _Quiet(self.log)
        for name in ("roslibpy", "twisted"):
            logger = logging.getLogger(name)
            logger.handlers = [handler]
            logger.propagate = False
        self.ros = roslibpy.Ros(self.host, self.port)
        self.ros.factory.maxDelay = MAX_BACKOFF
        self.ros.factory.on("ready", lambda proto: self.events.put(("ready", proto)))
        # It may have connected already (the reactor runs from an earlier link): a second callback
        # (not the same function, which removing the one-off listener would take away too).
        self.ros.factory.on_ready(lambda proto: self.events.put(("ready", proto)))
        self.ros.on("close", lambda *_: self.events.put(("closed", None)))
        self.ros.factory.manager.run()

    def _on_ready(self, proto: Any) -> None:
        if proto is self._proto:
            return
        self._proto = proto
        proto._message_handlers["status"] = lambda m: self.events.put(("status", dict(m)))
        if not self._ready_once:
            self._ready_once = True
            self.log(f"connected to rosbridge at {self.url}")
            pose_topic = (roslibpy.Topic(self.ros, "/amcl_pose", AMCL_TYPE) if self.pose_source == "amcl"
                          else roslibpy.Topic(self.ros, "/tf", "tf2_msgs/msg/TFMessage"))
            pose_topic.subscribe(lambda m: self.events.put(("pose", dict(m))))
            self._goal_topic = roslibpy.Topic(self.ros, "/goal_pose", "geometry_msgs/msg/PoseStamped")
            self._plan_topic = roslibpy.Topic(self.ros, "/eltlvis/plan", "nav_msgs/msg/Path", latch=True)
            self._status_topic = roslibpy.Topic(self.ros, "/eltlvis/status", "std_msgs/msg/String", latch=True)
            self.ros.get_action_servers(lambda r: self.events.put(("actions", list(r.get("action_servers", [])))),
                                        lambda e: self.events.put(("actions", None)))
        else:
            self.log(f"connected to rosbridge at {self.url} again")
            self.goal_sent = None
            self._send_goal()

    # --- goals -----------------------------------------------------------------------------

    def _send_goal(self) -> None:
        """Send the mission's next node to nav2 (nothing while the kind of goal is not known yet,
        or when the robot holds)."""
        target = self.mission.target
        if not self._detected or self.ros is None or not self.ros.is_connected or self.goal_sent is not None:
            return
        if target is None:
            return
        t = self.rows[-1][0] if self.rows else 0.0
        if target == self.mission.here:
            if t - self.mission.progress.times[-1] >= WAIT:  # a wait at the node: its letter again, after WAIT s
                self.mission.reached(t)
                self.log(f"waited at {target} ({t:.1f} s)")
            return
        here = self.mission.nodes[self.mission.here]
        pose = plan_poses(self.mission.roadmap, [here.id, target], self.frame)[1]
        self.goal_sent = (target, time.monotonic())
        self._best = (math.inf, t)
        if self.action is not None:
            self._client = roslibpy.ActionClient(self.ros, f"/{self.action}", ACTIONS[self.action])
            ident: list[str] = []
            self.goal_id = self._client.send_goal(
                roslibpy.Goal(goal_message(self.action, [pose], self.distro, t)),
                lambda r: self.events.put(("result", (ident[0], int(r["status"].value)))),
                lambda f: None,
                lambda e: self.events.put(("result", (ident[0], int(e["status"].value)))))
            ident.append(self.goal_id)
        else:
            self.goal_id = None
            self._goal_topic.publish(roslibpy.Message(msg.pose_stamped(*pose, t)))
        self.log(f"goal {target} ({pose[0]:.2f}, {pose[1]:.2f}) via "
                 f"{self.action or '/goal_pose'}")

    def _reached(self, t: float) -> None:
        node = self.mission.reached(t)
        self.goal_sent, self.goal_id = None, None
        self.log(f"at {node} ({t:.1f} s); left to do: {self.mission.progress.left[-1]}")
        self._publish_status()
        self._send_goal()

    def _blocked(self, t: float, why: str) -> None:
        target = self.mission.target
        self.goal_sent, self.goal_id = None, None
        if target is None or target == self.mission.here:
            return
        replan = self.mission.stuck(t, why)
        self.log(f"replanned: {replan.reason}; " + (f"stopped: {replan.stopped}" if replan.stopped else
                                                     f"run {' '.join(replan.prefix)} ({' '.join(replan.suffix)})ω"))
        self._publish_plan(t)
        self._send_goal()

    def _publish_plan(self, t: float) -> None:
        plan = self.mission.plan
        if plan is None or self._plan_topic is None:
            return
        nodes = [self.mission.here, *self.mission.route]
        self._plan_topic.publish(roslibpy.Message(msg.path(plan_poses(self.mission.roadmap, nodes, self.frame), t)))

    def _publish_status(self) -> None:
        if self._status_topic is not None:
            self._status_topic.publish(roslibpy.Message(msg.string(self.status())))

    def status(self) -> dict[str, Any]:
        """The run so far as plain data (what ``eltlvis robot`` prints)."""
        m = self.mission
        return {"word": list(m.word), "times": [round(t, 3) for t in m.progress.times],
                "left": str(m.progress.left[-1]),
                "replans": [{"time": round(r.time, 3), "reason": r.reason, "start": r.start, "prefix": list(r.prefix),
                             "suffix": list(r.suffix), "cost": r.cost, "stopped": r.stopped} for r in m.replans],
                "blocked": [list(e) for e in sorted(m.closed)],
                "monitor": [{"conjunct": c.conjunct, "status": c.status, "time": c.time} for c in m.monitor()]}

    # --- events ----------------------------------------------------------------------------

    def _pose(self, message: dict[str, Any]) -> None:
        if self.pose_source == "amcl":
            p = message.get("pose", {}).get("pose", {})
            position = p.get("position", {})
            pose_map = (float(position.get("x", 0.0)), float(position.get("y", 0.0)), yaw_of(p.get("orientation", {})))
            t = _stamp(message)
        else:
            t = None
            for transform in message.get("transforms", []):
                child = str(transform.get("child_frame_id", "")).split("/")[-1]
                self._tf[child] = _planar(transform.get("transform", {}))
                t = _stamp(transform)
            base = next((self._tf[name] for name in ("base_link", "base_footprint") if name in self._tf), None)
            if t is None or base is None or "odom" not in self._tf:
                return
            pose_map = _compose(self._tf["odom"], base)
        x, y = self.frame.from_map(pose_map[0], pose_map[1])
        if not self.rows and len(self.mission.word) == 1:
            self.mission.begin(t)
        self.rows.append((t, x, y, self.frame.heading_from_map(pose_map[2])))
        self._progress(t, x, y)

    def _progress(self, t: float, x: float, y: float) -> None:
        if self.goal_sent is None:
            self._send_goal()
            return
        node = self.mission.nodes[self.goal_sent[0]]
        distance = math.hypot(node.x - x, node.y - y)
        if self.action is None and distance <= TOLERANCE:
            self._reached(t)
        elif distance < self._best[0] - PROGRESS:
            self._best = (distance, t)
        elif t - self._best[1] > self.stall:
            self._cancel()
            self._blocked(t, f"no progress towards {node.id} for {self.stall:g} s")

    def _result(self, ident: str, status: int) -> None:
        if ident != self.goal_id:
            return
        t = self.rows[-1][0] if self.rows else 0.0
        if status == SUCCEEDED:
            self._reached(t)
        elif status == ABORTED:
            self._blocked(t, "nav2 aborted the goal")
        else:
            self.log(f"nav2 ended the goal with status {status}; sending it again")
            self.goal_sent, self.goal_id = None, None
            self._send_goal()

    def _status(self, message: dict[str, Any]) -> None:
        text = str(message.get("msg", "")).splitlines()[0] if message.get("msg") else "(no message)"
        self.log(f"rosbridge {message.get('level', 'status')}: {text}")
        if self.goal_id is not None and message.get("id") == self.goal_id and self.action is not None:
            self.log(f"nav2 refused the goal on {self.action} (is --ros-distro {self.distro} right?); "
                     "sending goals to /goal_pose instead")
            self.action, self.goal_sent, self.goal_id = None, None, None
            self._send_goal()

    def _actions(self, servers: list[str] | None) -> None:
        offered = {s.lstrip("/") for s in servers or []}
        self.action = next((name for name in ACTIONS if name in offered), None)
        if servers is None:
            self.log("rosbridge offers no actions (before 2.0?): goals go to /goal_pose")
        elif self.action is None:
            self.log("no nav2 navigate_through_poses or follow_waypoints action: goals go to /goal_pose")
        self._detected = True
        self._publish_plan(self.rows[-1][0] if self.rows else 0.0)
        self._send_goal()

    def _cancel(self) -> None:
        """Stop the robot: cancel the nav2 goal, or send its own pose as the goal on ``/goal_pose``."""
        if self.goal_sent is None or self.ros is None or not self.ros.is_connected:
            return
        self.log(f"goal {self.goal_sent[0]} canceled")
        if self.goal_id is not None and self._client is not None:
            self._client.cancel_goal(self.goal_id)
        elif self.action is None and self.rows:
            t, x, y, theta = self.rows[-1]
            mx, my = self.frame.to_map(x, y)
            self._goal_topic.publish(roslibpy.Message(msg.pose_stamped(mx, my, self.frame.heading_to_map(theta), t)))

    # --- the loop --------------------------------------------------------------------------

    def stop(self) -> None:
        """End :meth:`run` (thread-safe): it cancels the goal and closes the connection."""
        self.events.put(("stop", None))

    def run(self, duration: float | None = None, until: Callable[[Mission], bool] | None = None) -> None:
        """Drive until ``duration`` seconds of ROS time have passed since the first pose, ``until``
        (called after each event) is true, or :meth:`stop`; then cancel the goal and close."""
        self._connect()
        backoff, waited_since = 1.0, time.monotonic()
        last_pose = time.monotonic()
        handlers = {"pose": self._pose, "actions": self._actions, "status": self._status,
                    "ready": self._on_ready}
        try:
            while True:
                try:
                    kind, data = self.events.get(timeout=0.5)
                except queue.Empty:
                    kind, data = None, None
                now = time.monotonic()
                if kind == "stop":
                    break
                if kind == "closed":
                    self.log(f"lost the connection to {self.url}; reconnecting (back-off up to {MAX_BACKOFF:g} s)")
                    self.goal_sent, self.goal_id = None, None
                elif kind == "result":
                    self._result(*data)
                elif kind is not None:
                    handlers[kind](data)
                    if kind == "pose":
                        last_pose = now
                if not self.ros.is_connected and now - waited_since > backoff:
                    self.log(f"no rosbridge at {self.url} (is rosbridge_server running?); trying again "
                             f"with back-off up to {MAX_BACKOFF:g} s")
                    waited_since, backoff = now, min(MAX_BACKOFF, backoff * 2)
                elif self.ros.is_connected:
                    backoff = 1.0
                    if now - last_pose > POSE_SILENCE:
                        self.log(f"no pose on {'/amcl_pose' if self.pose_source == 'amcl' else '/tf'} for "
                                 f"{POSE_SILENCE:g} s (is localisation running?)")
                        last_pose = now
                if until is not None and until(self.mission):
                    break
                if duration is not None and self.rows and self.rows[-1][0] - self.rows[0][0] >= duration:
                    break
        finally:
            self._cancel()
            if self.ros.is_connected:
                self.ros.close()

    def trajectory(self) -> np.ndarray:
        """The poses read as trajectory rows (t, x, y, θ, v, ω), speeds left 0."""
        rows = np.zeros((len(self.rows), 6))
        if self.rows:
            rows[:, :4] = np.asarray(self.rows)
        return rows
