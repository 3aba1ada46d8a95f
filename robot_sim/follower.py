"""Pure pursuit along the plan's polyline (docs/design/algorithms.md §7).

The plan becomes a list of :class:`Stop` s: the node positions of the prefix, then the suffix
``loops`` times, each loop closed back to ``suffix[0]``. A node repeated in the run is a wait
(the robot stays put for ``wait`` seconds). :func:`pursuit` steers toward a look-ahead point on
the current leg (never past the leg's end, so every node is really visited), turns in place when
the heading error is large, and slows down before a node so that it arrives no faster than the
next turn allows (a full stop before a corner of more than 15°, a wait or the end).

The tuning keeps the robot's centre within about 2 cm of the roadmap's edges, so that the
clearance a roadmap keeps (robot radius + 8 cm) is what the robot keeps. Three things used to
take it 10–14 cm off its path on the real maps: passing corners of up to 60° at speed (pure
pursuit then overshoots the new leg while the turn rate, limited to 4 rad/s², catches up), a
braking profile that planned to stop *at* the node although the node counts as reached 8 cm
before it (so the robot swept through sharp corners at 0.3 m/s), and setting off on a new leg
with up to 60° of heading error (an arc that bulges off the leg). Now the robot stops before
any corner above 15°, brakes to reach the arrival speed where the node counts as reached (2 cm
from it), and, starting from rest, turns in place until it faces the leg within 3°.

>>> import math
>>> pursuit((0.0, 0.0, 0.0), (0.0, 0.0), (2.0, 0.0), 0.0, Pursuit())   # straight ahead, far away
(0.5, 0.0)
>>> v, w = pursuit((0.0, 0.0, math.pi), (0.0, 0.0), (2.0, 0.0), 0.0, Pursuit())
>>> v, w > 0                                                           # facing away: turn in place
(0.0, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from planner.errors import RoadmapError
from planner.planning.plan import Plan
from planner.roadmap import Roadmap
from robot_sim.robot import TurtleBot

BRAKING = 0.5
"""The fraction of the robot's acceleration limit that the speed profile brakes with."""


@dataclass(frozen=True)
class Stop:
    """One position of the driven run: a roadmap node, where it is, and how long to wait there."""

    node: str
    x: float
    y: float
    wait: float = 0.0


@dataclass(frozen=True)
class Pursuit:
    """The follower's tuning (metres, seconds, radians) and the robot's limits it plans with
    (:meth:`of` a robot)."""

    lookahead: float = 0.25
    #: A node is reached when the robot's centre comes this close while it is the target.
    tolerance: float = 0.02
    #: Above this heading error the robot stops and turns in place.
    turn_in_place: float = math.pi / 12
    #: A robot at rest (slower than ``min_speed``) turns in place until its heading error is below this.
    align: float = 0.05
    #: Proportional gain of the in-place turn (rad/s per rad).
    turn_gain: float = 3.0
    #: The robot's limits (:class:`~robot_sim.robot.TurtleBot`'s, the report's by default).
    max_speed: float = TurtleBot.max_speed
    max_turn_rate: float = TurtleBot.max_turn_rate
    #: The deceleration the speed profile plans with (a fraction :data:`BRAKING` of the robot's
    #: limit, so it is met).
    braking: float = BRAKING * TurtleBot.max_accel
    #: The slowest forward speed while driving (so the last centimetres do not take forever).
    min_speed: float = 0.03

    @classmethod
    def of(cls, robot: TurtleBot) -> Pursuit:
        """The tuning with ``robot``'s limits.

        >>> Pursuit.of(TurtleBot()) == Pursuit(), Pursuit.of(TurtleBot(max_speed=0.3)).max_speed
        (True, 0.3)
        """
        return cls(max_speed=robot.max_speed, max_turn_rate=robot.max_turn_rate, braking=BRAKING * robot.max_accel)


def driven_nodes(plan: Plan, loops: int) -> list[str]:
    """The nodes the robot drives: prefix, suffix ``loops`` times, then back to ``suffix[0]``.

    >>> from planner.planning.plan import Cost
    >>> p = Plan(formula="", start="q0", prefix=["q0", "q1"], suffix=["q2", "q1"],
    ...          cost=Cost(prefix=0, suffix=0, total=0))
    >>> driven_nodes(p, 2)
    ['q0', 'q1', 'q2', 'q1', 'q2', 'q1', 'q2']
    """
    return plan.run(loops) + [plan.suffix[0]]


def stops(roadmap: Roadmap, plan: Plan, loops: int = 1, wait: float = 1.0) -> list[Stop]:
    """The plan as stops on the roadmap; a node equal to the one before is a wait of ``wait`` s.

    Raises :class:`RoadmapError` naming the plan position of a node the roadmap lacks.
    """
    if loops < 1:
        raise RoadmapError("simulate", "loops", f"drive the suffix at least once (got {loops})")
    known = {node.id: node for node in roadmap.nodes}
    for part in ("start", "prefix", "suffix"):
        names = [plan.start] if part == "start" else getattr(plan, part)
        for i, name in enumerate(names):
            if name not in known:
                where = "plan start" if part == "start" else f"plan {part}[{i}]"
                raise RoadmapError("simulate", where, f"node {name!r} is not in the roadmap")
    out = []
    previous = None
    for name in driven_nodes(plan, loops):
        node = known[name]
        out.append(Stop(name, node.x, node.y, wait if name == previous else 0.0))
        previous = name
    return out


def start_pose(stops: list[Stop]) -> tuple[float, float, float]:
    """Where a run along ``stops`` starts: at the first, facing the first stop elsewhere.

    >>> start_pose([Stop("a", 0, 0), Stop("a", 0, 0, 1.0), Stop("b", 0, 2)])
    (0, 0, 1.5707963267948966)
    """
    x, y = stops[0].x, stops[0].y
    ahead = next((s for s in stops if (s.x, s.y) != (x, y)), None)
    return x, y, math.atan2(ahead.y - y, ahead.x - x) if ahead else 0.0


def wrap(angle: float) -> float:
    """``angle`` in (-π, π].

    >>> round(wrap(3 * math.pi / 2), 6)
    -1.570796
    """
    return math.pi - (math.pi - angle) % (2 * math.pi)


def arrival_speed(turn: float, params: Pursuit) -> float:
    """The fastest speed at which to pass a node where the path turns by ``turn`` radians.

    Zero where the robot will turn in place (and for a wait or the end, ``turn = π``).

    >>> arrival_speed(0.0, Pursuit()), arrival_speed(math.pi / 2, Pursuit())
    (0.5, 0.0)
    """
    return params.max_speed * max(0.0, 1 - abs(turn) / params.turn_in_place)


def pursuit(
    pose: tuple[float, float, float],
    start: tuple[float, float],
    goal: tuple[float, float],
    turn: float,
    params: Pursuit,
    speed: float = 0.0,
) -> tuple[float, float]:
    """The command ``(v, w)`` that drives from ``pose`` along the leg ``start``→``goal``.

    ``turn`` is the path's turn at ``goal`` (π for a stop); ``speed`` is the robot's forward speed
    now (at rest it first turns to within ``align`` of the look-ahead point). Pure pursuit: the
    look-ahead point is ``lookahead`` metres past the robot's projection on the leg, clipped at
    ``goal``; the arc to it has curvature 2·sin α / d (α the heading error, d its distance). The
    speed brakes at ``braking`` to reach ``arrival_speed(turn)`` ``tolerance`` before ``goal``.
    """
    x, y, theta = pose
    sx, sy = start
    gx, gy = goal
    dx, dy = gx - sx, gy - sy
    length = math.hypot(dx, dy)
    if length > 1e-9:
        ux, uy = dx / length, dy / length
        along = max(0.0, min(length, (x - sx) * ux + (y - sy) * uy))
        ahead = min(length, along + params.lookahead)
        lx, ly = sx + ux * ahead, sy + uy * ahead
    else:
        lx, ly = gx, gy
    distance = math.hypot(lx - x, ly - y)
    if distance < 1e-9:
        return 0.0, 0.0
    alpha = wrap(math.atan2(ly - y, lx - x) - theta)
    if abs(alpha) > params.turn_in_place or (speed < params.min_speed and abs(alpha) > params.align):
        return 0.0, max(-params.max_turn_rate, min(params.max_turn_rate, params.turn_gain * alpha))
    to_goal = math.hypot(gx - x, gy - y)
    room = max(0.0, to_goal - params.tolerance)
    v = min(params.max_speed, math.sqrt(arrival_speed(turn, params) ** 2 + 2 * params.braking * room))
    v = max(params.min_speed, v * math.cos(alpha))
    w = v * 2 * math.sin(alpha) / distance
    if abs(w) > params.max_turn_rate:
        v *= params.max_turn_rate / abs(w)
        w = math.copysign(params.max_turn_rate, w)
    return v, w


def turn_at(stops: list[Stop], i: int) -> float:
    """The path's turn (radians, ≥ 0) at stop ``i``: π when the robot must stop there.

    >>> s = [Stop("a", 0, 0), Stop("b", 1, 0), Stop("c", 2, 1), Stop("c", 2, 1, wait=1.0)]
    >>> round(turn_at(s, 1), 4), turn_at(s, 2), turn_at(s, 3)
    (0.7854, 3.141592653589793, 3.141592653589793)
    """
    if i + 1 >= len(stops) or i == 0 or stops[i + 1].wait > 0:
        return math.pi
    a, b, c = stops[i - 1], stops[i], stops[i + 1]
    if (a.x, a.y) == (b.x, b.y) or (b.x, b.y) == (c.x, c.y):
        return math.pi
    return abs(wrap(math.atan2(c.y - b.y, c.x - b.x) - math.atan2(b.y - a.y, b.x - a.x)))
