"""Several TurtleBots in one pymunk world, each driving its share of a team plan, never meeting.

The schedule (:func:`planner.team.schedule_team`) fixes, for every pair of robots that pass
close to each other, who goes first; :func:`planner.team.dependencies` turns that into "robot r
starts its move of step t once robot o has completed its move of step s". Each robot drives its
route with the single robot's pure pursuit follower (:mod:`robot_sim.follower`), waiting on the
spot while a move it needs is not completed; a robot given a detour drives the detour. Contacts are counted apart: robot–robot contacts
(a new touch between two robots) and wall contacts (a robot that touched no wall touches one).

>>> from planner.roadmap import Roadmap
>>> from planner.team import plan_team
>>> line = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": i, "y": 0} for i in range(4)]
...     + [{"id": "s", "x": 1, "y": 1}], "edges": [{"u": f"q{i}", "v": f"q{i + 1}"} for i in range(3)]
...     + [{"u": "q1", "v": "s"}]})
>>> team = plan_team(line, {"a": "q0", "b": "q3"}, tasks={"a": "F q3", "b": "F s"})
>>> run = simulate_team(line, team)
>>> run.robot_contacts, run.finished, run.runs["a"].reached[-1], run.runs["b"].reached[-1]
(0, True, 'q3', 's')
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from planner.ltl.monitor import ConjunctStatus
from planner.plan import Plan
from planner.replan import Progress
from planner.roadmap import Roadmap
from planner.team import Conflicts, Schedule, TeamPlan, dependencies, schedule_team
from robot_sim.follower import Pursuit, pursuit, wrap
from robot_sim.monitor import Verdict, check_word
from robot_sim.robot import ROBOT, Robot, TurtleBot
from robot_sim.run import COLUMNS, GIVE_UP, MAX_SUBSTEP, check_loops, wheel_slip
from robot_sim.world import WALL, Occupancy, add_walls, map_segments

#: Room between two robots' discs that the schedule keeps (metres).
MARGIN = 0.06
#: No robot completing a move for this long (s) ends the run as stalled (it never should).
STALL = 60.0

__all__ = ["COLUMNS", "RobotRun", "TeamRun", "TeamSimulation", "simulate_team"]


@dataclass(frozen=True)
class RobotRun:
    """One robot of the team: trajectory rows (t, x, y, θ, v, ω), nodes reached and when."""

    trajectory: np.ndarray
    route: tuple[str, ...]
    reached: tuple[str, ...]
    times: tuple[float, ...]
    skipped: tuple[str, ...]
    wall_contacts: int
    waited: float
    verdict: Verdict
    progress: tuple[ConjunctStatus, ...]


@dataclass(frozen=True)
class TeamRun:
    """The team's run: each robot's, the contacts, whether everyone finished, and the plans
    that robots drove instead of their team plan's (``detours``)."""

    runs: dict[str, RobotRun]
    robot_contacts: int
    wall_contacts: int
    duration: float
    finished: bool
    stalled: bool
    schedule_steps: int
    robot: TurtleBot
    detours: dict[str, Plan]


def _collapse(route: tuple[str, ...]) -> tuple[str, ...]:
    return tuple(n for i, n in enumerate(route) if i == 0 or route[i - 1] != n)


class _Member:
    """One robot's progress through the schedule: ``done`` steps completed."""

    def __init__(self, space: pymunk.Space, robot: TurtleBot, roadmap: Roadmap, path: tuple[str, ...],
                 rng: np.random.Generator, share: str) -> None:
        self.path = path
        self.where = {n.id: (n.x, n.y) for n in roadmap.nodes}
        self.labels = {n.id: frozenset(n.props) for n in roadmap.nodes}
        x, y = self.where[path[0]]
        nxt = next((self.where[n] for n in path if self.where[n] != (x, y)), None)
        heading = math.atan2(nxt[1] - y, nxt[0] - x) if nxt else 0.0
        self.robot = Robot(space, robot, (x, y, heading), rng)
        self.done = 0
        self.progress = Progress.begin(share).enter(path[0], self.labels[path[0]], 0.0)
        """The nodes reached (its word) and what is left of the robot's share of the mission."""
        self.skipped: list[str] = []
        self.touching: set[pymunk.Shape] = set()
        self.wall_contacts = 0
        self.waited = 0.0
        self.best, self.best_time = math.inf, 0.0
        self.rows = [(0.0, *self.robot.pose, *self.robot.velocity)]

    @property
    def finished(self) -> bool:
        return self.done >= len(self.path) - 1

    def skip_waits(self) -> None:
        while not self.finished and self.path[self.done] == self.path[self.done + 1]:
            self.done += 1

    def turn(self) -> float:
        """How sharply the route turns at the current target (π where it stops there)."""
        k = self.done + 1
        later = next((n for n in self.path[k + 1:] if n != self.path[k]), None)
        waits = k + 1 < len(self.path) and self.path[k + 1] == self.path[k]
        if later is None or waits:
            return math.pi
        (ax, ay), (bx, by), (cx, cy) = self.where[self.path[k - 1]], self.where[self.path[k]], self.where[later]
        return abs(wrap(math.atan2(cy - by, cx - bx) - math.atan2(by - ay, bx - ax)))


class TeamSimulation:
    """A team plan being driven: :meth:`step` until :attr:`done`, then :meth:`result`."""

    def __init__(
        self,
        roadmap: Roadmap,
        team: TeamPlan,
        *,
        occupancy_map: Occupancy | None = None,
        loops: int = 1,
        seed: int = 0,
        robot: TurtleBot = TurtleBot(),
        segments: list[tuple[float, float, float, float]] | None = None,
        improve: bool = True,
    ) -> None:
        clearance = 2 * robot.radius + MARGIN
        self.schedule: Schedule = schedule_team(roadmap, team, loops=check_loops(loops), clearance=clearance,
                                                improve=improve)
        self.needs = dependencies(self.schedule, Conflicts(roadmap, clearance))
        self.team = team
        self.robot = robot
        self.labels = {n.id: n.props for n in roadmap.nodes}
        self.params = Pursuit(max_speed=robot.max_speed, max_turn_rate=robot.max_turn_rate, braking=robot.max_accel / 2)
        self.space = pymunk.Space()
        if segments is None and occupancy_map is not None:
            segments = map_segments(occupancy_map)
        if segments:
            add_walls(self.space, segments)
        rngs = wheel_slip(seed).spawn(len(team.plans))
        self.members = {name: _Member(self.space, robot, roadmap, self.schedule.positions[name], rng, team.shares[name])
                        for name, rng in zip(team.plans, rngs)}
        self._owner = {m.robot.shape: m for m in self.members.values()}
        self._pairs: set[frozenset[pymunk.Shape]] = set()
        self.robot_contacts = 0
        self.space.on_collision(ROBOT, WALL, begin=self._wall_begin, separate=self._wall_separate)
        self.space.on_collision(ROBOT, ROBOT, begin=self._robot_begin, separate=self._robot_separate)
        self.time = 0.0
        self._last_progress = 0.0

    def _wall_begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        member = self._owner[arbiter.shapes[0]]
        if not member.touching:
            member.wall_contacts += 1
        member.touching.add(arbiter.shapes[1])

    def _wall_separate(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        self._owner[arbiter.shapes[0]].touching.discard(arbiter.shapes[1])

    def _robot_begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        pair = frozenset(arbiter.shapes)
        if pair not in self._pairs:
            self._pairs.add(pair)
            self.robot_contacts += 1

    def _robot_separate(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        self._pairs.discard(frozenset(arbiter.shapes))

    @property
    def finished(self) -> bool:
        """Every robot has completed its route."""
        return all(m.finished for m in self.members.values())

    @property
    def stalled(self) -> bool:
        """No robot has completed a move for :data:`STALL` seconds."""
        return self.time - self._last_progress > STALL

    @property
    def done(self) -> bool:
        """Finished (or stalled) and every robot has come to rest."""
        resting = all(abs(v) < 1e-3 and abs(w) < 1e-3 for v, w in (m.robot.velocity for m in self.members.values()))
        return (self.finished or self.stalled) and resting

    def poses(self) -> dict[str, tuple[float, float, float]]:
        """Each robot's (x, y, θ) now."""
        return {name: m.robot.pose for name, m in self.members.items()}

    def _may_move(self, name: str, member: _Member) -> bool:
        return all(self.members[other].done > step for other, step in self.needs.get((name, member.done), ()))

    def _command(self, name: str, member: _Member, dt: float) -> tuple[float, float]:
        member.skip_waits()
        if member.finished or self.stalled:
            return 0.0, 0.0
        if not self._may_move(name, member):
            member.waited += dt
            member.best_time = self.time
            return 0.0, 0.0
        start = member.where[member.path[member.done]]
        goal = member.where[member.path[member.done + 1]]
        return pursuit(member.robot.pose, start, goal, member.turn(), self.params)

    def _advance(self, member: _Member) -> None:
        if member.finished:
            return
        target = member.path[member.done + 1]
        x, y, _ = member.robot.pose
        distance = math.dist((x, y), member.where[target])
        reached = distance <= self.params.tolerance
        if not reached and distance < member.best - 0.02:
            member.best, member.best_time = distance, self.time
            return
        if not reached and self.time - member.best_time < GIVE_UP:
            return
        if reached:
            member.progress = member.progress.enter(target, member.labels[target], self.time)
        else:
            member.skipped.append(target)
        member.done += 1
        member.best, member.best_time = math.inf, self.time
        self._last_progress = self.time

    def step(self, dt: float = 1 / 60) -> None:
        """Advance every robot by ``dt`` seconds."""
        for name, member in self.members.items():
            v, w = self._command(name, member, dt)
            member.robot.command(v, w, dt)
        substeps = max(1, math.ceil(dt / MAX_SUBSTEP - 1e-9))
        for _ in range(substeps):
            for member in self.members.values():
                member.robot.drive()
            self.space.step(dt / substeps)
        self.time += dt
        for member in self.members.values():
            member.rows.append((self.time, *member.robot.pose, *member.robot.velocity))
            self._advance(member)

    def result(self) -> TeamRun:
        """The team's run so far."""
        runs = {}
        for name, m in self.members.items():
            route = _collapse(m.path)
            word = m.progress.labels
            runs[name] = RobotRun(
                trajectory=np.array(m.rows, dtype=float), route=route, reached=m.progress.word,
                times=m.progress.times, skipped=tuple(m.skipped), wall_contacts=m.wall_contacts, waited=m.waited,
                verdict=check_word([self.labels[n] for n in route], word, finished=self.finished),
                progress=tuple(m.progress.monitor()),
            )
        return TeamRun(runs, self.robot_contacts, sum(r.wall_contacts for r in runs.values()), self.time,
                       self.finished, self.stalled and not self.finished, self.schedule.steps, self.robot,
                       dict(self.schedule.detours))


def simulate_team(
    roadmap: Roadmap,
    team: TeamPlan,
    *,
    occupancy_map: Occupancy | None = None,
    loops: int = 1,
    seed: int = 0,
    dt: float = 1 / 60,
    robot: TurtleBot = TurtleBot(),
    segments: list[tuple[float, float, float, float]] | None = None,
    improve: bool = True,
) -> TeamRun:
    """Drive every robot's plan (prefix, then its loop ``loops`` times) together, headless.

    A robot with a detour (:func:`planner.team.schedule_team`) drives the detour's plan instead;
    ``improve=False`` drives the plain prioritised schedule (the baseline of bench/team.py).
    """
    sim = TeamSimulation(roadmap, team, occupancy_map=occupancy_map, loops=loops, seed=seed, robot=robot,
                         segments=segments, improve=improve)
    while not sim.done:
        sim.step(dt)
    return sim.result()
