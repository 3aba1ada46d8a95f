"""Live execution: the robot drives its plan and replans when the world changes (docs/live.md;
docs/design/algorithms.md §7).

:class:`LiveRun` drives the pymunk TurtleBot step by step (the browser calls :meth:`LiveRun.step`
once per frame and :meth:`LiveRun.apply` when the user closes a door, drops a box or pushes the
robot); :func:`execute` runs it headless for a given time with a list of timed events and
returns an :class:`Execution`. What to drive after each event is the planner's:
:func:`planner.planning.replan.replan` takes the mission, the progress so far, the world and where the
robot is, and returns the new plan with its reason; this module keeps the physics (the box as
a static circle, the robot carried to where it is pushed) and drives the plan it gets, the way
back's corners first. When there is no plan the robot stops safely at the node it last entered
(a node already in its word, so entering it again reads nothing new), or where it is when it is
off the roadmap.

>>> rm = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": i, "y": 0} for i in range(3)],
...     "edges": [{"u": "q0", "v": "q1"}, {"u": "q1", "v": "q2"}]})
>>> ex = execute(rm, "F q2", duration=8.0, events=[BlockEdge(1.0, "q1", "q2")])
>>> ex.word, ex.replans[-1].stopped
(('q0',), 'q2 is not reachable from q0 since q1–q2 closed at 1.0 s')
>>> execute(rm, "F q2", duration=12.0, events=[BlockEdge(1.0, "q1", "q2"),
...                                          UnblockEdge(3.0, "q1", "q2")]).word
('q0', 'q1', 'q2')
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pymunk

from planner.errors import NoPlanError, PlannerError
from planner.planning.events import BlockEdge, Event, Obstacle, Push, Stuck, UnblockEdge
from planner.ltl import Formula
from planner.ltl.monitor import ConjunctStatus
from planner.planning.plan import Plan
from planner.planning.replan import Mission, Progress, Replan, Where, World, replan
from planner.roadmap import Roadmap
from robot_sim.follower import Stop
from robot_sim.robot import TurtleBot
from robot_sim.run import COLUMNS, GIVE_UP, WAIT, Driving
from robot_sim.world import WALL, Occupancy

__all__ = ["COLUMNS", "MAX_DURATION", "BlockEdge", "Execution", "LiveRun", "Obstacle", "Push", "Replan", "UnblockEdge",
           "execute"]

MAX_DURATION = 3600.0
"""The longest run :func:`execute` drives (s of robot time): its trajectory has 60 rows a second."""


@dataclass(frozen=True, eq=False)
class Execution:
    """A live run: trajectory rows (t, x, y, θ, v, ω), the word of entered nodes with their times,
    the automaton state after each letter, every replan, wall/box collisions and the monitor."""

    trajectory: np.ndarray
    word: tuple[str, ...]
    times: tuple[float, ...]
    states: tuple[tuple[float, tuple[int, ...], str], ...]
    """After each letter: (time, Büchi states of the formula's automaton, formula left to do)."""
    replans: tuple[Replan, ...]
    collisions: int
    monitor: tuple[ConjunctStatus, ...]
    events: tuple[Event, ...]
    blocked: tuple[tuple[str, str], ...]
    duration: float

    def to_json(self) -> dict:
        """The execution as plain JSON data (the trajectory left out: it goes to a CSV)."""
        return {
            "word": list(self.word),
            "times": [round(t, 3) for t in self.times],
            "states": [{"time": round(t, 3), "buchi": list(s), "left": left} for t, s, left in self.states],
            "replans": [{"time": round(r.time, 3), "reason": r.reason, "ms": round(r.ms, 3), "start": r.start,
                         "formula": r.formula, "prefix": list(r.prefix), "suffix": list(r.suffix),
                         "cost": r.cost, "stopped": r.stopped, "way": [[round(x, 3), round(y, 3)] for x, y in r.way]}
                        for r in self.replans],
            "collisions": self.collisions,
            "monitor": [{"conjunct": c.conjunct, "status": c.status, "time": c.time, "left": c.left}
                        for c in self.monitor],
            "blocked": [list(e) for e in self.blocked],
            "events": [e.record() for e in self.events],
            "duration": round(self.duration, 3),
        }


class LiveRun(Driving):
    """A mission being driven and replanned; :meth:`step` it, :meth:`apply` events, read
    :attr:`plan`, :attr:`word` and :meth:`result`.

    ``occupancy_map`` gives the walls (or ``segments`` traced once with
    :func:`robot_sim.world.map_segments`) and the free space of the way back after a push;
    ``sketches`` (raw strokes or matches) and ``clearance`` are the mission's
    (:class:`planner.planning.replan.Mission`). :attr:`mission`, :attr:`progress` and :attr:`world` are
    what :func:`planner.planning.replan.replan` reads.
    """

    def __init__(
        self,
        roadmap: Roadmap,
        formula: str | Formula,
        *,
        start: str | None = None,
        occupancy_map: Occupancy | None = None,
        sketches: Sequence = (),
        seed: int = 0,
        robot: TurtleBot = TurtleBot(),
        clearance: float | None = None,
        segments: list[tuple[float, float, float, float]] | None = None,
    ) -> None:
        self.nodes = {node.id: node for node in roadmap.nodes}
        start = roadmap.start if start is None else start
        if start not in self.nodes:
            raise PlannerError("execute", f"start {start!r}", "no such node in the roadmap")
        self.mission = Mission(roadmap, formula, sketches, occupancy_map, clearance, robot.radius)
        self.roadmap = roadmap
        self.formula: Formula = self.mission.formula
        here = self.nodes[start]
        self._set_up_alone(robot, (here.x, here.y, 0.0), seed, occupancy_map, segments)
        self.progress = Progress.begin(self.mission.formula)
        self.world = World()
        self.events: list[Event] = []
        self.replans: list[Replan] = []
        self.plan: Plan | None = None
        self.base = 0
        self.off_roadmap = False
        """Pushed, and not yet back at a roadmap node."""
        self._enter(start)
        self._adopt(*replan(self.mission, self.progress, self.world, Where(), None, self.time))

    # --- what the planner keeps -------------------------------------------------------------

    @property
    def word(self) -> tuple[str, ...]:
        """The nodes entered so far."""
        return self.progress.word

    @property
    def times(self) -> tuple[float, ...]:
        """When each node of :attr:`word` was entered."""
        return self.progress.times

    @property
    def left(self) -> tuple[Formula, ...]:
        """``left[k]``: the formula progressed through the first k letters of the word."""
        return self.progress.left

    @property
    def states(self) -> tuple[tuple[float, tuple[int, ...], str], ...]:
        """After each letter: (time, Büchi states of the formula's automaton, formula left to do)."""
        return self.progress.states

    @property
    def closed(self) -> dict[tuple[str, str], float]:
        """The closed doors (u, v with u ≤ v) and when each closed."""
        return dict(self.world.closed)

    @property
    def boxes(self) -> tuple[Obstacle, ...]:
        """The boxes dropped so far."""
        return self.world.boxes

    @property
    def blocked(self) -> set[tuple[str, str]]:
        """The edges (u, v with u ≤ v) closed by a door or made undrivable by a box."""
        return set(self.world.blocked)

    @property
    def stopped(self) -> str | None:
        """Why the robot is holding still (no plan), or None while it has a plan."""
        return self.replans[-1].stopped if self.replans else None

    @property
    def way(self) -> tuple[tuple[float, float], ...]:
        """The way back being driven (where it began, its corners, the node last); () on the roadmap."""
        return self.replans[-1].way if self.off_roadmap and self.replans else ()

    @property
    def leg(self) -> tuple[str, str] | None:
        """The edge (u, v with u ≤ v) the robot is driving along now, if any."""
        if self.index < len(self.stops) and self.stops[self.index].node != self.word[-1] and not self.off_roadmap:
            u, v = self.word[-1], self.stops[self.index].node
            return (u, v) if u <= v else (v, u)
        return None

    @property
    def monitor(self) -> list[ConjunctStatus]:
        """Each top-level conjunct of the specification on the word so far."""
        return self.progress.monitor()

    def _enter(self, node: str) -> None:
        """The robot has entered ``node``: one more letter of the word."""
        self.progress = self.progress.enter(node, frozenset(self.nodes[node].props), self.time)

    def _where(self) -> Where:
        """Where the robot is, for the planner: off the roadmap at its position, or on the leg to
        a node it has not entered yet (not still at the node it left)."""
        x, y, _ = self.pose
        if self.off_roadmap:
            return Where(off=(x, y))
        last = self.nodes[self.word[-1]]
        if self.index < len(self.stops):
            target = self.stops[self.index].node
            at_last = math.dist((x, y), (last.x, last.y)) <= self.params.tolerance
            if target != last.id and not at_last and len(self.word) < self.base + self.index + 1:
                return Where(target=target)
        return Where()

    # --- driving what the planner says ------------------------------------------------------

    def _adopt(self, world: World, replanned: Replan) -> None:
        """Drive the replan's plan (the way back's corners first), or stop safely without one."""
        self.world = world
        self.replans.append(replanned)
        self.plan = replanned.plan
        if replanned.plan is None:
            self._hold()
        else:
            self._follow(replanned.plan, replanned.read, replanned.way)

    def _follow(self, plan: Plan, read: int, way: tuple[tuple[float, float], ...] = ()) -> None:
        """Drive ``plan`` (its first letter is word position ``read``), after the corners of
        ``way`` (the way back: where the robot is, its corners, then the plan's first node), which
        read no letter."""
        self.stops = []
        self._extend()
        corners = [Stop(self.stops[0].node, x, y) for x, y in way[1:-1]]
        self.stops[:0] = corners
        self.base = read - len(corners)
        self._start_leg()

    def _hold(self) -> None:
        """Stop safely: back to the node last entered, unless the robot is off the roadmap."""
        self.base = len(self.word) - 1
        if not self.off_roadmap:
            node = self.nodes[self.word[-1]]
            self.stops = [Stop(node.id, node.x, node.y)]
        else:
            self.stops = []
        self._start_leg()

    def _start_leg(self) -> None:
        self.index = 0
        x, y, _ = self.pose
        self._leg_start = (x, y)
        self._best, self._best_time, self._waited = math.inf, self.time, 0.0

    def _extend(self) -> None:
        """Append the plan's stops up to one more round of the suffix (the run repeats it forever)."""
        plan = self.plan
        names = list(plan.prefix) + list(plan.suffix) if not self.stops else list(plan.suffix)
        if self.stops and len(plan.suffix) == 1:
            return
        previous = self.stops[-1].node if self.stops else None
        for name in names:
            node = self.nodes[name]
            self.stops.append(Stop(name, node.x, node.y, WAIT if name == previous else 0.0))
            previous = name

    def apply(self, event: Event) -> None:
        """Apply ``event`` now (its ``t`` is only when :func:`execute` applies it) and replan."""
        world, replanned = replan(self.mission, self.progress, self.world, self._where(), event, self.time)
        if isinstance(event, Obstacle):
            body = pymunk.Circle(self.space.static_body, event.radius, (event.x, event.y))
            body.collision_type = WALL
            self.space.add(body)
        elif isinstance(event, Push):
            self.robot.put_down(event.x, event.y)
            self.off_roadmap = True
        self.events.append(event)
        self._adopt(world, replanned)

    def _give_up(self, node: str) -> None:
        """The robot has not come closer to its target on the way to ``node`` for :data:`GIVE_UP` s:
        the planner takes the leg as a closed door (something the roadmap does not know is in the
        way) and the robot goes back and replans; opening that door (:class:`UnblockEdge`) lets it
        try again. Off the roadmap it stops where it is (the next event looks for a way back)."""
        target = self.stops[self.index]
        why = (f"could not get closer to ({target.x:.2f}, {target.y:.2f}) on the way back to {node} for {GIVE_UP:.0f} s"
               if self.off_roadmap else f"could not get closer to {node} for {GIVE_UP:.0f} s")
        self._adopt(*replan(self.mission, self.progress, self.world, self._where(), Stuck(self.time, node, why),
                            self.time))

    # --- driving ----------------------------------------------------------------------------

    def _advance(self, dt: float) -> None:
        """Move on when the current stop is reached (a new letter unless the word has it); give
        up on one the robot cannot get closer to."""
        while self.index < len(self.stops):
            arrival = self.arrival(dt)
            if arrival in ("moving", "waiting"):
                return
            target = self.stops[self.index]
            if arrival == "stuck":
                self._give_up(target.node)
                return
            if len(self.word) < self.base + self.index + 1:
                self._enter(target.node)
                self.off_roadmap = False
            self.next_stop()
            if self.plan is not None and self.index >= len(self.stops) - 1:
                self._extend()
            dt = 0.0

    def step(self, dt: float = 1 / 60) -> None:
        """Advance the run by ``dt`` seconds of robot time."""
        self._drive(dt)
        self._advance(dt)

    def result(self) -> Execution:
        """The run so far as an :class:`Execution`."""
        return Execution(
            trajectory=self.trajectory,
            word=tuple(self.word),
            times=tuple(self.times),
            states=tuple(self.states),
            replans=tuple(self.replans),
            collisions=self.collisions,
            monitor=tuple(self.monitor),
            events=tuple(self.events),
            blocked=tuple(sorted(self.blocked)),
            duration=self.time,
        )


def execute(
    roadmap: Roadmap,
    formula: str | Formula,
    *,
    start: str | None = None,
    occupancy_map: Occupancy | None = None,
    sketches: Sequence = (),
    duration: float = 60.0,
    events: Sequence[Event] = (),
    seed: int = 0,
    robot: TurtleBot = TurtleBot(),
    clearance: float | None = None,
    dt: float = 1 / 60,
    segments: list[tuple[float, float, float, float]] | None = None,
) -> Execution:
    """Plan ``formula`` on ``roadmap``, drive it for ``duration`` seconds and replan at each of the
    ``events`` (applied in time order, each at the step nearest to its ``t``).

    Raises :class:`~planner.errors.NoPlanError` when there is no plan at the start, and the
    package's other errors on bad input (an event naming an edge the roadmap lacks, a
    ``duration`` that is not a number of seconds from 0 to :data:`MAX_DURATION`).
    """
    if isinstance(duration, bool) or not isinstance(duration, (int, float)) or not 0 < duration <= MAX_DURATION:
        raise PlannerError("duration", str(duration)[:20], f"a live run lasts more than 0 and at most {MAX_DURATION:g} s")
    run = LiveRun(roadmap, formula, start=start, occupancy_map=occupancy_map, sketches=sketches, seed=seed,
                  robot=robot, clearance=clearance, segments=segments)
    if run.stopped is not None:
        raise NoPlanError(run.stopped)
    pending = sorted(events, key=lambda e: e.t)
    while run.time < duration - 1e-9:
        while pending and pending[0].t <= run.time + dt / 2:
            run.apply(pending.pop(0))
        left = duration - run.time
        run.step(dt if left > dt - 1e-9 else left)
    return run.result()
