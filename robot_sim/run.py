"""The run loop: drive a plan with the simulated TurtleBot on the map (docs/design/algorithms.md §7).

:class:`Simulation` is the stepping API (:meth:`Simulation.step`, then :attr:`Simulation.pose`);
:func:`simulate` steps it to the end headless, much faster than real time (the browser plays the
trajectory of that :class:`Run` back). The robot is a parameter (:class:`TurtleBot`, the
report's by default) and the :class:`Run` keeps it, so a picture draws the robot that drove.

Each step runs the follower once, then pymunk in substeps of at most :data:`MAX_SUBSTEP` seconds
(the robot moves a few millimetres per substep, far less than its radius, so it cannot tunnel
through a wall). A collision is a new contact with a wall: the robot
goes from touching no wall to touching one.

A target the robot cannot get closer to for :data:`GIVE_UP` seconds (say, behind a wall) is
skipped; the monitor then reports the run as violated at that step.

>>> from planner.planning.plan import Cost
>>> rm = Roadmap.model_validate({"format": "eltlvis-roadmap", "version": 1,
...     "nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 1, "y": 0}],
...     "edges": [{"u": "a", "v": "b"}]})
>>> plan = Plan(formula="a & G F b", start="a", prefix=["a"], suffix=["b", "a"],
...             cost=Cost(prefix=0, suffix=2, total=2))
>>> run = simulate(rm, plan)
>>> run.reached, run.collisions, str(run.monitor)
(('a', 'b', 'a', 'b'), 0, 'satisfied so far')
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, Sequence

import numpy as np
import pymunk

from planner.errors import PlannerError
from planner.planning.plan import Plan
from planner.roadmap import Roadmap
from robot_sim.follower import Pursuit, Stop, pursuit, start_pose, stops, turn_at
from robot_sim.monitor import Verdict, check_word
from robot_sim.robot import ROBOT, Robot, TurtleBot
from robot_sim.world import WALL, Occupancy, add_walls, map_segments

#: The longest physics substep (s).
MAX_SUBSTEP = 1 / 120
#: How long the robot waits at a node the run repeats (s).
WAIT = 1.0
#: A target the robot has not come 2 cm closer to for this long (s) is skipped.
GIVE_UP = 6.0
#: Trajectory columns.
COLUMNS = ("t", "x", "y", "theta", "v", "omega")
#: The most times a run drives a plan's loop (the interface's Loops field stops there too).
MAX_LOOPS = 100


def check_loops(loops: int) -> int:
    """``loops`` if it is a whole number from 1 to :data:`MAX_LOOPS`, else a ``PlannerError``.

    >>> check_loops(1000)
    Traceback (most recent call last):
    ...
    planner.errors.PlannerError: loops: 1000: a plan's loop is driven 1 to 100 times
    """
    if isinstance(loops, bool) or not isinstance(loops, int) or not 1 <= loops <= MAX_LOOPS:
        raise PlannerError("loops", str(loops)[:20], f"a plan's loop is driven 1 to {MAX_LOOPS} times")
    return loops


def wheel_slip(seed: int) -> np.random.Generator:
    """The random source of a run's wheel slip; a ``PlannerError`` unless ``seed`` is a whole
    number of at least 0 (numpy's seeds).

    >>> wheel_slip(-1)
    Traceback (most recent call last):
    ...
    planner.errors.PlannerError: seed: -1: a seed is a whole number of at least 0
    """
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise PlannerError("seed", str(seed)[:20], "a seed is a whole number of at least 0")
    return np.random.default_rng(seed)


@dataclass(frozen=True)
class Run:
    """What a simulated run did: trajectory rows (t, x, y, θ, v, ω), nodes reached, and metrics."""

    trajectory: np.ndarray
    planned: tuple[str, ...]
    reached: tuple[str, ...]
    skipped: tuple[str, ...]
    collisions: int
    distance: float
    duration: float
    monitor: Verdict
    finished: bool
    robot: TurtleBot = TurtleBot()
    """The robot that drove (its size and limits)."""


Arrival = Literal["moving", "waiting", "reached", "stuck"]
"""How the robot stands to its current stop (:meth:`Driving.arrival`)."""


def walled_space(occupancy_map: Occupancy | None, segments: list[tuple[float, float, float, float]] | None
                 ) -> pymunk.Space:
    """A pymunk space with the walls: ``segments``, else traced from ``occupancy_map``, else none."""
    space = pymunk.Space()
    if segments is None and occupancy_map is not None:
        segments = map_segments(occupancy_map)
    if segments:
        add_walls(space, segments)
    return space


def count_wall_contacts(space: pymunk.Space, drivers: Sequence[Driving]) -> None:
    """Count each driver's wall contacts in ``space``: a new one when its robot, touching no
    wall, touches one."""
    owner = {driver.robot.shape: driver for driver in drivers}

    def split(arbiter: pymunk.Arbiter) -> tuple[Driving, pymunk.Shape]:
        robot, wall = sorted(arbiter.shapes, key=lambda shape: shape.collision_type != ROBOT)
        return owner[robot], wall

    def begin(arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        driver, wall = split(arbiter)
        if not driver.touching:
            driver.collisions += 1
        driver.touching.add(wall)

    def separate(arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        driver, wall = split(arbiter)
        driver.touching.discard(wall)

    space.on_collision(ROBOT, WALL, begin=begin, separate=separate)


def step_space(space: pymunk.Space, robots: Sequence[Robot], dt: float) -> None:
    """Let the robots drive for ``dt`` seconds: pymunk in substeps of at most :data:`MAX_SUBSTEP`."""
    substeps = max(1, math.ceil(dt / MAX_SUBSTEP - 1e-9))
    for _ in range(substeps):
        for robot in robots:
            robot.drive()
        space.step(dt / substeps)


class Driving:
    """One robot driving along stops, whatever decides the stops (:class:`Simulation` a fixed
    plan, :class:`robot_sim.live.LiveRun` a replanned one, :class:`robot_sim.team.TeamSimulation`
    a team's schedule): the robot's body ``robot`` in the pymunk ``space`` (its own, or the
    team's), the wall contacts it counts as ``collisions``, the clock ``time`` and the trajectory
    rows; :meth:`steer` steers it towards ``stops[index]``, :meth:`arrival` says how it
    stands to that stop and :meth:`next_stop` moves on to the next. The run that uses it reacts."""

    turtlebot: TurtleBot
    """The robot's size and limits (:attr:`robot` is its body in the physics space)."""
    robot: Robot
    space: pymunk.Space
    params: Pursuit
    stops: list[Stop]
    index: int
    collisions: int
    """Wall contacts so far (:func:`count_wall_contacts`)."""
    touching: set[pymunk.Shape]
    time: float

    def _set_up(self, robot: TurtleBot, pose: tuple[float, float, float], rng: np.random.Generator,
                space: pymunk.Space) -> None:
        """The robot's body at ``pose`` in ``space`` with the wheel slip of ``rng``, the follower's
        limits for ``robot``, no stops, no wall contact yet, and the clock at 0."""
        self.turtlebot = robot
        self.params = Pursuit.of(robot)
        self.space = space
        self.robot = Robot(space, robot, pose, rng)
        self.touching = set()
        self.collisions = 0
        self.time = 0.0
        self.stops = []
        self.index = 0
        self._leg_start = (pose[0], pose[1])
        self._best, self._best_time, self._waited = math.inf, 0.0, 0.0
        self._rows = [self._row()]

    def _set_up_alone(self, robot: TurtleBot, pose: tuple[float, float, float], seed: int,
                      occupancy_map: Occupancy | None,
                      segments: list[tuple[float, float, float, float]] | None) -> None:
        """:meth:`_set_up` for a robot alone on the map, with the walls of ``segments`` or
        ``occupancy_map`` (:func:`walled_space`) and the slip of ``seed``."""
        self._set_up(robot, pose, wheel_slip(seed), walled_space(occupancy_map, segments))
        count_wall_contacts(self.space, [self])

    def _row(self) -> tuple[float, ...]:
        return (self.time, *self.robot.pose, *self.robot.velocity)

    @property
    def pose(self) -> tuple[float, float, float]:
        """The robot's (x, y, θ) now."""
        return self.robot.pose

    @property
    def trajectory(self) -> np.ndarray:
        """Rows (t, x, y, θ, v, ω), one per step, starting at t = 0."""
        return np.array(self._rows, dtype=float)

    def trail(self, points: int = 400) -> np.ndarray:
        """About ``points`` (x, y) positions of the run so far, evenly spaced in time, the current one
        last: what a trail is drawn from each frame, without copying the whole trajectory."""
        rows = self._rows[:: max(1, len(self._rows) // points)] + self._rows[-1:]
        return np.array([(row[1], row[2]) for row in rows], dtype=float)

    def steer(self, dt: float) -> None:
        """Ask the robot for the follower's command for the next ``dt`` seconds: along the
        current leg, still while waiting at a stop or after the last one."""
        if self.index >= len(self.stops):
            v, w = 0.0, 0.0
        else:
            target = self.stops[self.index]
            if target.wait > 0 and self._waited > 0:
                v, w = 0.0, 0.0
            else:
                v, w = pursuit(self.pose, self._leg_start, (target.x, target.y),
                               turn_at(self.stops, self.index), self.params, self.robot.v)
        self.robot.command(v, w, dt)

    def hold_still(self, dt: float) -> None:
        """Stand still for the next ``dt`` seconds without giving up on the current stop (the
        robot waits for others)."""
        self._best_time = self.time
        self.robot.command(0.0, 0.0, dt)

    def tick(self, dt: float) -> None:
        """The clock moves on by ``dt``; one more trajectory row."""
        self.time += dt
        self._rows.append(self._row())

    def _drive(self, dt: float) -> None:
        """Follow the current leg alone for ``dt`` seconds: the follower once, then pymunk."""
        self.steer(dt)
        step_space(self.space, [self.robot], dt)
        self.tick(dt)

    def arrival(self, dt: float) -> Arrival:
        """How the robot stands to the current stop after a step of ``dt``: reached (and done
        waiting there), waiting there, moving (it came 2 cm closer within :data:`GIVE_UP` s), or
        stuck."""
        target = self.stops[self.index]
        x, y, _ = self.pose
        distance = math.dist((x, y), (target.x, target.y))
        if distance <= self.params.tolerance:
            if self._waited < target.wait:
                self._waited += dt
                return "waiting"
            return "reached"
        if distance < self._best - 0.02:
            self._best, self._best_time = distance, self.time
            return "moving"
        return "moving" if self.time - self._best_time < GIVE_UP else "stuck"

    def next_stop(self) -> None:
        """On to the next stop, the leg starting at the one dealt with."""
        target = self.stops[self.index]
        self._leg_start = (target.x, target.y)
        self.index += 1
        self._best, self._best_time, self._waited = math.inf, self.time, 0.0


class Simulation(Driving):
    """A plan being driven; call :meth:`step` until :attr:`done`, then :meth:`result`.

    ``robot`` is the robot that drives; ``occupancy_map`` gives the walls (none if absent), unless
    ``segments`` (from :func:`robot_sim.world.map_segments`, to trace a map once for many runs)
    are given; ``seed`` drives the wheel slip.
    """

    def __init__(
        self,
        roadmap: Roadmap,
        plan: Plan,
        *,
        robot: TurtleBot = TurtleBot(),
        occupancy_map: Occupancy | None = None,
        loops: int = 1,
        seed: int = 0,
        segments: list[tuple[float, float, float, float]] | None = None,
    ) -> None:
        planned = stops(roadmap, plan, check_loops(loops), WAIT)
        begin = roadmap.node(plan.start)
        self._set_up_alone(robot, start_pose([Stop(begin.id, begin.x, begin.y), *planned]), seed, occupancy_map,
                           segments)
        self.stops = planned
        self.word = [roadmap.node(s.node).props for s in self.stops]
        self.labels = {node.id: node.props for node in roadmap.nodes}
        self.reached: list[str] = []
        self.skipped: list[str] = []

    @property
    def finished(self) -> bool:
        """Every stop has been reached or skipped."""
        return self.index >= len(self.stops)

    @property
    def done(self) -> bool:
        """Every stop is dealt with and the robot has come to rest."""
        v, w = self.robot.velocity
        return self.finished and abs(v) < 1e-3 and abs(w) < 1e-3

    @property
    def progress(self) -> float:
        """How much of the run is done, 0..1 (stops dealt with, plus the part of the current leg)."""
        if self.finished:
            return 1.0
        target = self.stops[self.index]
        x, y, _ = self.pose
        leg = math.dist(self._leg_start, (target.x, target.y))
        part = 1 - math.dist((x, y), (target.x, target.y)) / leg if leg > 0 else 0.0
        return (self.index + min(1.0, max(0.0, part))) / len(self.stops)

    @property
    def monitor(self) -> Verdict:
        """The labels of the nodes reached, checked against the plan's word."""
        return check_word(self.word, [self.labels[n] for n in self.reached], finished=self.finished)

    def _advance(self, dt: float) -> None:
        """Move on to the next stop when the current one is reached (or hopeless)."""
        while not self.finished:
            arrival = self.arrival(dt)
            if arrival in ("moving", "waiting"):
                return
            (self.reached if arrival == "reached" else self.skipped).append(self.stops[self.index].node)
            self.next_stop()
            dt = 0.0

    def step(self, dt: float = 1 / 60) -> None:
        """Advance the simulation by ``dt`` seconds of robot time."""
        self._drive(dt)
        self._advance(dt)

    def result(self) -> Run:
        """The run so far as a :class:`Run`."""
        trajectory = self.trajectory
        steps = np.diff(trajectory[:, 1:3], axis=0)
        return Run(
            trajectory=trajectory,
            planned=tuple(s.node for s in self.stops),
            reached=tuple(self.reached),
            skipped=tuple(self.skipped),
            collisions=self.collisions,
            distance=float(np.hypot(steps[:, 0], steps[:, 1]).sum()),
            duration=self.time,
            monitor=self.monitor,
            finished=self.finished,
            robot=self.turtlebot,
        )


def simulate(
    roadmap: Roadmap,
    plan: Plan,
    *,
    robot: TurtleBot = TurtleBot(),
    occupancy_map: Occupancy | None = None,
    loops: int = 1,
    seed: int = 0,
    dt: float = 1 / 60,
    segments: list[tuple[float, float, float, float]] | None = None,
) -> Run:
    """``robot`` drives ``plan`` (prefix, then the suffix ``loops`` times) on the map; returns the
    run (``segments``: the map's walls traced once, as for :class:`Simulation`)."""
    sim = Simulation(roadmap, plan, robot=robot, occupancy_map=occupancy_map, loops=loops, seed=seed,
                     segments=segments)
    while not sim.done:
        sim.step(dt)
    return sim.result()
