"""Several TurtleBots in one pymunk world, each driving its share of a team plan, never meeting.

The schedule (:func:`planner.team.schedule_team`) fixes, for every pair of robots that pass
close to each other, who goes first, and keeps it as "robot r starts its move of step t once
robot o has completed its move of step s" (:attr:`planner.team.Schedule.needs`). Each robot
drives its route as a single robot does (:class:`robot_sim.run.Driving`: the pure pursuit
follower, the same arrival and give-up rule), waiting on the spot while a move it needs is not
completed; a robot given a detour drives the detour. Contacts are counted apart: robot–robot
contacts (a new touch between two robots) and wall contacts (a robot that touched no wall
touches one).

>>> from planner.roadmap import Roadmap
>>> from planner.team import plan_team, schedule_team
>>> line = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": i, "y": 0} for i in range(4)]
...     + [{"id": "s", "x": 1, "y": 1}], "edges": [{"u": f"q{i}", "v": f"q{i + 1}"} for i in range(3)]
...     + [{"u": "q1", "v": "s"}]})
>>> team = plan_team(line, {"a": "q0", "b": "q3"}, tasks={"a": "F q3", "b": "F s"})
>>> run = simulate_team(line, team, schedule_team(line, team))
>>> run.robot_contacts, run.finished, run.runs["a"].reached[-1], run.runs["b"].reached[-1]
(0, True, 'q3', 's')
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pymunk

from planner.ltl.monitor import ConjunctStatus
from planner.planning.plan import Plan
from planner.planning.replan import Progress
from planner.roadmap import Roadmap
from planner.team import Schedule, TeamPlan
from robot_sim.follower import Stop, start_pose
from robot_sim.monitor import Verdict, check_word
from robot_sim.robot import ROBOT, TurtleBot
from robot_sim.run import COLUMNS, WAIT, Driving, count_wall_contacts, step_space, walled_space, wheel_slip
from robot_sim.world import Occupancy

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


class _Member(Driving):
    """One robot of the team driving its schedule positions ``path`` in the team's ``space``:
    stop k is ``path[k]`` (a repeat is a step it waits for the others), ``index`` the move
    of step ``index - 1`` it drives; its ``progress`` is the word it reached and what is left of
    its share."""

    def __init__(self, space: pymunk.Space, robot: TurtleBot, roadmap: Roadmap, path: tuple[str, ...],
                 rng: np.random.Generator, share: str) -> None:
        where = {n.id: n for n in roadmap.nodes}
        self.labels = {n.id: frozenset(n.props) for n in roadmap.nodes}
        self.path = path
        planned = [Stop(name, where[name].x, where[name].y, WAIT if k and path[k - 1] == name else 0.0)
                   for k, name in enumerate(path)]
        self._set_up(robot, start_pose(planned), rng, space)
        self.stops = planned
        self.index = 1
        self.progress = Progress.begin(share).enter(path[0], self.labels[path[0]], 0.0)
        self.skipped: list[str] = []
        self.waited = 0.0

    @property
    def done(self) -> int:
        """Steps of the schedule completed."""
        return self.index - 1

    @property
    def finished(self) -> bool:
        return self.index >= len(self.stops)

    def skip_waits(self) -> None:
        """A schedule step spent where it is needs no driving."""
        while not self.finished and self.stops[self.index].wait > 0:
            self.next_stop()


class TeamSimulation:
    """A team's ``schedule`` (:func:`planner.team.schedule_team`) being driven: :meth:`step` until
    :attr:`done`, then :meth:`result`."""

    def __init__(
        self,
        roadmap: Roadmap,
        team: TeamPlan,
        schedule: Schedule,
        *,
        occupancy_map: Occupancy | None = None,
        seed: int = 0,
        robot: TurtleBot = TurtleBot(),
        segments: list[tuple[float, float, float, float]] | None = None,
    ) -> None:
        self.schedule = schedule
        self.needs = schedule.needs
        self.team = team
        self.robot = robot
        self.labels = {n.id: n.props for n in roadmap.nodes}
        self.space = walled_space(occupancy_map, segments)
        rngs = wheel_slip(seed).spawn(len(team.plans))
        self.members = {name: _Member(self.space, robot, roadmap, schedule.positions[name], rng, team.shares[name])
                        for name, rng in zip(team.plans, rngs)}
        count_wall_contacts(self.space, list(self.members.values()))
        self._pairs: set[frozenset[pymunk.Shape]] = set()
        self.robot_contacts = 0
        self.space.on_collision(ROBOT, ROBOT, begin=self._robot_begin, separate=self._robot_separate)
        self.time = 0.0
        self._last_progress = 0.0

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
        return {name: m.pose for name, m in self.members.items()}

    def _may_move(self, name: str, member: _Member) -> bool:
        return all(self.members[other].done > step for other, step in self.needs.get((name, member.done), ()))

    def _command(self, name: str, member: _Member, dt: float) -> None:
        member.skip_waits()
        if member.finished or self.stalled:
            member.robot.command(0.0, 0.0, dt)
        elif not self._may_move(name, member):
            member.waited += dt
            member.hold_still(dt)
        else:
            member.steer(dt)

    def _advance(self, member: _Member) -> None:
        if member.finished:
            return
        arrival = member.arrival(0.0)
        if arrival == "moving":
            return
        target = member.stops[member.index].node
        if arrival == "reached":
            member.progress = member.progress.enter(target, member.labels[target], self.time)
        else:
            member.skipped.append(target)
        member.next_stop()
        self._last_progress = self.time

    def step(self, dt: float = 1 / 60) -> None:
        """Advance every robot by ``dt`` seconds."""
        for name, member in self.members.items():
            self._command(name, member, dt)
        step_space(self.space, [m.robot for m in self.members.values()], dt)
        self.time += dt
        for member in self.members.values():
            member.tick(dt)
            self._advance(member)

    def result(self) -> TeamRun:
        """The team's run so far."""
        runs = {}
        for name, m in self.members.items():
            route = _collapse(m.path)
            runs[name] = RobotRun(
                trajectory=m.trajectory, route=route, reached=m.progress.word, times=m.progress.times,
                skipped=tuple(m.skipped), wall_contacts=m.collisions, waited=m.waited,
                verdict=check_word([self.labels[n] for n in route], m.progress.labels, finished=self.finished),
                progress=tuple(m.progress.monitor()),
            )
        return TeamRun(runs, self.robot_contacts, sum(r.wall_contacts for r in runs.values()), self.time,
                       self.finished, self.stalled and not self.finished, self.schedule.steps, self.robot,
                       dict(self.schedule.detours))


def simulate_team(
    roadmap: Roadmap,
    team: TeamPlan,
    schedule: Schedule,
    *,
    occupancy_map: Occupancy | None = None,
    seed: int = 0,
    dt: float = 1 / 60,
    robot: TurtleBot = TurtleBot(),
    segments: list[tuple[float, float, float, float]] | None = None,
) -> TeamRun:
    """Drive every robot's part of ``schedule`` (its prefix, then its loop the schedule's number of
    rounds; a robot with a detour drives the detour) together, headless.

    The schedule keeps the robots apart by its clearance (:func:`planner.team.schedule_team`,
    default :data:`planner.team.DEFAULT_SEPARATION`, two of the report's robots and
    :data:`MARGIN` between them).
    """
    sim = TeamSimulation(roadmap, team, schedule, occupancy_map=occupancy_map, seed=seed, robot=robot,
                         segments=segments)
    while not sim.done:
        sim.step(dt)
    return sim.result()
