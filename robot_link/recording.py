"""A run as timed ROS 2 messages on the topics of docs/ros.md ("Topics"), in the ``map`` frame.

``/map`` (``nav_msgs/OccupancyGrid``, latched), ``/roadmap`` and ``/ltlvis``
(``visualization_msgs/MarkerArray``, latched; ``/roadmap`` again whenever edges close or open),
``/plan`` (``nav_msgs/Path``, again at every replan), each robot's ``/<robot>/pose``
(``geometry_msgs/PoseStamped``) and ``/tf`` (``map → <robot>/base_link``), and as
``std_msgs/String`` JSON ``/replans`` (each replan: why, from where, the run or why it stopped)
and ``/monitor`` (the runtime monitor's status). :mod:`robot_link.mcap_file` writes a recording,
:mod:`robot_link.foxglove` streams one. Times are the run's seconds.

>>> from planner.roadmap import Roadmap
>>> rm = Roadmap.model_validate({"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 1, "y": 1}],
...                              "edges": [{"u": "a", "v": "b"}]})
>>> [(round(x, 3), round(y, 3), round(th, 3)) for x, y, th in plan_poses(rm, ["a", "b"], MapFrame())]
[(0.0, 0.0, 0.785), (1.0, 1.0, 0.785)]
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from planner.maps.occupancy import OccupancyMap
from planner.planning.plan import Plan
from planner.roadmap import Roadmap
from robot_link import messages as msg
from robot_link.frame import MapFrame
from robot_sim.follower import driven_nodes

POSE_RATE = 10.0
"""Poses per second of robot time that a recording keeps of a trajectory."""
ROBOT = "robot"
"""The name of the one robot of ``simulate`` and ``execute``."""


@dataclass(frozen=True)
class Topic:
    """A ROS topic of a recording: its name, message type, and whether it is latched
    (transient-local: a subscriber that comes later still gets the last message)."""

    name: str
    typename: str
    latched: bool = False


@dataclass
class Recording:
    """Topics and the messages on them, each at a time in seconds."""

    topics: dict[str, Topic] = field(default_factory=dict)
    samples: list[tuple[float, str, msg.Message]] = field(default_factory=list)

    def add(self, t: float, name: str, typename: str, message: msg.Message, latched: bool = False) -> None:
        self.topics.setdefault(name, Topic(name, typename, latched))
        self.samples.append((float(t), name, message))

    def in_order(self) -> list[tuple[float, str, msg.Message]]:
        """The samples by time (the order of adding among equal times)."""
        return sorted(self.samples, key=lambda s: s[0])


def topic_name(robot: str) -> str:
    """A robot's name as a ROS name part: letters, digits and ``_``, not starting with a digit.

    >>> topic_name("robot 1"), topic_name("2nd")
    ('robot_1', 'r2nd')
    """
    name = re.sub(r"[^A-Za-z0-9_]", "_", robot) or "robot"
    return name if not name[0].isdigit() else "r" + name


def plan_poses(roadmap: Roadmap, nodes: Sequence[str], frame: MapFrame) -> list[tuple[float, float, float]]:
    """The nodes as ``map`` frame poses, each heading towards the next different node (the last
    keeps the heading it arrived with)."""
    at = {n.id: frame.to_map(n.x, n.y) for n in roadmap.nodes}
    points = [at[n] for n in nodes]
    headings = []
    for i, (x, y) in enumerate(points):
        ahead = next(((px, py) for px, py in points[i + 1:] if (px, py) != (x, y)), None)
        if ahead is not None:
            headings.append(math.atan2(ahead[1] - y, ahead[0] - x))
        else:
            headings.append(headings[-1] if headings else frame.heading_to_map(0.0))
    return [(x, y, th) for (x, y), th in zip(points, headings)]


def add_scene(rec: Recording, roadmap: Roadmap, frame: MapFrame, occupancy_map: OccupancyMap | None = None,
              spec: Any = None, t: float = 0.0) -> None:
    """The latched topics: the map (if any), the roadmap and the LTLvis graph."""
    if occupancy_map is not None:
        rec.add(t, "/map", msg.OCCUPANCY_GRID, msg.occupancy_grid(occupancy_map, t), latched=True)
    rec.add(t, "/roadmap", msg.MARKER_ARRAY, msg.roadmap_markers(roadmap, frame, t), latched=True)
    rec.add(t, "/ltlvis", msg.MARKER_ARRAY, msg.ltlvis_markers(spec, frame, t), latched=True)


def add_plan(rec: Recording, roadmap: Roadmap, nodes: Sequence[str], frame: MapFrame, t: float,
             topic: str = "/plan") -> None:
    rec.add(t, topic, msg.PATH, msg.path(plan_poses(roadmap, nodes, frame), t), latched=True)


def add_trajectory(rec: Recording, robot: str, trajectory: np.ndarray, frame: MapFrame,
                   rate: float = POSE_RATE) -> None:
    """``/<robot>/pose`` and ``/tf`` at ``rate`` per second of the trajectory rows (t, x, y, θ, …),
    its last row always kept."""
    name = topic_name(robot)
    if len(trajectory) == 0:
        return
    keep = np.unique(np.append(np.searchsorted(trajectory[:, 0], np.arange(trajectory[0, 0], trajectory[-1, 0],
                                                                              1.0 / rate)), len(trajectory) - 1))
    for t, x, y, theta in trajectory[keep, :4]:
        mx, my = frame.to_map(x, y)
        heading = frame.heading_to_map(theta)
        rec.add(t, f"/{name}/pose", msg.POSE_STAMPED, msg.pose_stamped(mx, my, heading, t))
        rec.add(t, "/tf", msg.TF_MESSAGE, msg.tf_message(name, mx, my, heading, t))


def add_status(rec: Recording, topic: str, t: float, data: Any) -> None:
    """A ``std_msgs/String`` JSON status on ``/replans`` or ``/monitor``."""
    rec.add(t, topic, msg.STRING, msg.string(data))


def run_recording(roadmap: Roadmap, run: Any, occupancy_map: OccupancyMap | None = None,
                  spec: Any = None) -> Recording:
    """A simulated run (:class:`robot_sim.Run`): the nodes it planned to drive on ``/plan``."""
    frame = MapFrame.of(occupancy_map)
    rec = Recording()
    add_scene(rec, roadmap, frame, occupancy_map, spec)
    add_plan(rec, roadmap, run.planned, frame, 0.0)
    add_trajectory(rec, ROBOT, run.trajectory, frame)
    add_status(rec, "/monitor", run.duration, {"robot": ROBOT, "satisfied": run.monitor.satisfied,
                                               "verdict": str(run.monitor), "reached": list(run.reached)})
    return rec


def execution_recording(roadmap: Roadmap, execution: Any, occupancy_map: OccupancyMap | None = None,
                        spec: Any = None) -> Recording:
    """A live run (:class:`robot_sim.Execution`): its replans, the closures as they happen, and
    the formula left to do after each letter of the word."""
    frame = MapFrame.of(occupancy_map)
    rec = Recording()
    add_scene(rec, roadmap, frame, occupancy_map, spec)
    blocked: set[tuple[str, str]] = set()
    for event in execution.events:
        kind = type(event).__name__
        if kind in ("BlockEdge", "UnblockEdge"):
            (blocked.add if kind == "BlockEdge" else blocked.discard)(tuple(sorted((event.u, event.v))))
            rec.add(event.t, "/roadmap", msg.MARKER_ARRAY, msg.roadmap_markers(roadmap, frame, event.t, set(blocked)),
                    latched=True)
    for replan in execution.replans:
        add_replan(rec, roadmap, frame, replan)
    add_trajectory(rec, ROBOT, execution.trajectory, frame)
    for (t, buchi, left), node in zip(execution.states, execution.word):
        add_status(rec, "/monitor", t, {"robot": ROBOT, "entered": node, "left": left, "buchi": list(buchi)})
    add_status(rec, "/monitor", execution.duration, {
        "robot": ROBOT, "conjuncts": [{"conjunct": c.conjunct, "status": c.status, "time": c.time, "left": c.left}
                                      for c in execution.monitor]})
    return rec


def add_replan(rec: Recording, roadmap: Roadmap, frame: MapFrame, replan: Any) -> None:
    """A replan (:class:`planner.planning.replan.Replan`) on ``/replans``, and its run on ``/plan``."""
    add_status(rec, "/replans", replan.time, {
        "reason": replan.reason, "start": replan.start, "formula": replan.formula,
        "prefix": list(replan.prefix), "suffix": list(replan.suffix), "cost": replan.cost,
        "stopped": replan.stopped})
    nodes = [*replan.prefix, *replan.suffix, *replan.suffix[:1]] if replan.suffix else [replan.start]
    add_plan(rec, roadmap, [n for n in nodes if n], frame, replan.time)


def team_recording(roadmap: Roadmap, team_run: Any, occupancy_map: OccupancyMap | None = None) -> Recording:
    """A team's simulated run (:class:`robot_sim.team.TeamRun`): each robot's route on
    ``/<robot>/plan``, its poses, and its monitor at the end."""
    frame = MapFrame.of(occupancy_map)
    rec = Recording()
    add_scene(rec, roadmap, frame, occupancy_map)
    for robot, run in team_run.runs.items():
        add_plan(rec, roadmap, run.route, frame, 0.0, f"/{topic_name(robot)}/plan")
        add_trajectory(rec, robot, run.trajectory, frame)
        add_status(rec, "/monitor", team_run.duration, {"robot": robot, "verdict": str(run.verdict),
                                                        "progress": [str(c) for c in run.progress]})
    return rec


def state_recording(roadmap: Roadmap, occupancy_map: OccupancyMap | None = None, spec: Any = None,
                    plan: Plan | None = None, run: Any = None, execution: Any = None,
                    team_run: Any = None) -> Recording:
    """What a session holds: its live run if it has one, else its simulated run, else its team's
    run, else the scene and the plan (a replayed session script)."""
    if execution is not None:
        return execution_recording(roadmap, execution, occupancy_map, spec)
    if run is not None:
        return run_recording(roadmap, run, occupancy_map, spec)
    if team_run is not None:
        return team_recording(roadmap, team_run, occupancy_map)
    frame = MapFrame.of(occupancy_map)
    rec = Recording()
    add_scene(rec, roadmap, frame, occupancy_map, spec)
    if plan is not None:
        add_plan(rec, roadmap, driven_nodes(plan, 1), frame, 0.0)
    return rec


def mission_recording(roadmap: Roadmap, replans: Sequence[Any], word: Sequence[str], times: Sequence[float],
                      trajectory: np.ndarray, occupancy_map: OccupancyMap | None = None, spec: Any = None) -> Recording:
    """A run on a real robot (:class:`robot_link.mission.Mission` and the poses read): its replans,
    its poses, and the node it entered at each letter of the word."""
    frame = MapFrame.of(occupancy_map)
    rec = Recording()
    add_scene(rec, roadmap, frame, occupancy_map, spec)
    for replan in replans:
        add_replan(rec, roadmap, frame, replan)
    add_trajectory(rec, ROBOT, trajectory, frame)
    for t, node in zip(times, word):
        add_status(rec, "/monitor", t, {"robot": ROBOT, "entered": node})
    return rec
