"""Live execution: the robot drives its plan and replans when the world changes (docs/design/algorithms.md §7).

:class:`LiveRun` plans, then drives the pymunk TurtleBot step by step (the browser calls
:meth:`LiveRun.step` once per frame and :meth:`LiveRun.apply` when the user closes a door, drops
a box or pushes the robot); :func:`execute` runs it headless for a given time with a list of
timed events and returns an :class:`Execution`.

What the run has achieved is kept by LTL progression (:func:`planner.ltl.progress`): the word
is the label of each node the robot enters, and the formula progressed through it is exactly
what is left to do. A replan plans that formula on the roadmap without its blocked edges:

- from the node the robot last entered, when it is at that node or its current leg is blocked
  (then it drives back there: a closed door sends it back to the node it came from); the
  plan's first letter is that node's, already read, so the formula is progressed through the
  word without its last letter;
- from the node it is driving to when that leg is still open (it finishes the leg; the whole
  word is read), and from the node it came from if there is no plan from there;
- after a push (the robot is off the roadmap), from where it is: it drives back to the roadmap
  through the map's free space keeping its clearance (:mod:`robot_sim.way_back`), to the node
  that makes the whole run cheapest, the drive back counted. One plan decides it: the roadmap
  gets a *hub* node where the robot is, joined to every node it can reach by an edge weighing
  that node's way back, and the formula left to do, φ, becomes X (φ ∧ G ¬hub) (the hub's letter
  is not part of the word, and the run never comes back to it). Any event while it drives back
  replans from where it is then.

When no plan exists, the robot stops safely at the node it last entered (a node already in its
word, so entering it again reads nothing new), or where it is when it is off the roadmap, and
the replan says why in words, naming the closures that cut the run off (or why there is no way
back: put down on an obstacle, in a closed room); a later event (a door that opens) replans and
resumes.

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
import time
from dataclasses import astuple, dataclass
from typing import Sequence

import numpy as np
import pymunk

from planner.errors import NoPlanError, PlannerError, SketchError
from planner.geometry import point_segment_distance
from planner.ltl import FALSE, Formula, parse, progress
from planner.ltl.formula import And, Globally, Next, Not, Prop
from planner.maps.clearance import roadmap_clearance
from planner.maps.occupancy import OccupancyMap
from planner.mission import plan_mission
from planner.plan import Plan
from planner.roadmap import MAX_COORDINATE, Roadmap
from planner.sketch import Match, match_sketch
from planner.ts import TransitionSystem
from planner.buchi import translate
from robot_sim.follower import Stop
from robot_sim.monitor import ConjunctStatus, conjunct_progress
from robot_sim.robot import TurtleBot
from robot_sim.run import COLUMNS, GIVE_UP, WAIT, Driving
from robot_sim.way_back import FIT_MARGIN, Ways, free_space, straight_ways
from robot_sim.world import WALL, Occupancy

__all__ = ["COLUMNS", "MAX_DURATION", "BlockEdge", "Execution", "LiveRun", "Obstacle", "Push", "Replan",
           "UnblockEdge", "event_from_record", "event_record", "execute"]

MAX_DURATION = 3600.0
"""The longest run :func:`execute` drives (s of robot time): its trajectory has 60 rows a second."""


@dataclass(frozen=True)
class BlockEdge:
    """At ``t`` seconds the door on edge u–v closes."""

    t: float
    u: str
    v: str


@dataclass(frozen=True)
class UnblockEdge:
    """At ``t`` seconds the door on edge u–v opens."""

    t: float
    u: str
    v: str


@dataclass(frozen=True)
class Obstacle:
    """At ``t`` seconds a round box of ``radius`` metres appears at (x, y)."""

    t: float
    x: float
    y: float
    radius: float


@dataclass(frozen=True)
class Push:
    """At ``t`` seconds the robot is carried to (x, y)."""

    t: float
    x: float
    y: float


Event = BlockEdge | UnblockEdge | Obstacle | Push


def event_record(event: Event) -> dict:
    """An event as plain JSON data (how session scripts and ``Execution.to_json`` write it).

    >>> event_record(BlockEdge(5.0, "q1", "q3")), event_record(Obstacle(2.0, 1.0, 0.5, 0.2))
    ({'t': 5.0, 'block': ['q1', 'q3']}, {'t': 2.0, 'box': [1.0, 0.5, 0.2]})
    """
    if isinstance(event, (BlockEdge, UnblockEdge)):
        return {"t": event.t, "block" if isinstance(event, BlockEdge) else "unblock": [event.u, event.v]}
    if isinstance(event, Obstacle):
        return {"t": event.t, "box": [event.x, event.y, event.radius]}
    return {"t": event.t, "push": [event.x, event.y]}


def event_from_record(record: dict, where: str = "event") -> Event:
    """The inverse of :func:`event_record`; ``PlannerError`` at ``where`` on anything else.

    >>> event_from_record({"t": 3, "push": [1.5, 2]})
    Push(t=3.0, x=1.5, y=2.0)
    """
    kinds = {"block": 2, "unblock": 2, "box": 3, "push": 2}
    kind = [k for k in kinds if k in record] if isinstance(record, dict) else []
    shape = "{'t': seconds, and one of 'block'/'unblock': [u, v], 'box': [x, y, radius], 'push': [x, y]}"
    if len(kind) != 1 or set(record) != {"t", kind[0]} or not isinstance(record[kind[0]], list) \
            or len(record[kind[0]]) != kinds[kind[0]]:
        raise PlannerError("event", where, f"write {shape}, got {str(record)[:80]}")
    args = record[kind[0]]
    try:
        t = float(record["t"])
        if kind[0] in ("block", "unblock"):
            if not all(isinstance(a, str) for a in args):
                raise ValueError
            return (BlockEdge if kind[0] == "block" else UnblockEdge)(t, *args)
        numbers = [float(a) for a in args]
    except (TypeError, ValueError, OverflowError):  # OverflowError: an integer too large for a float
        raise PlannerError("event", where, f"write {shape}, got {str(record)[:80]}") from None
    if not all(math.isfinite(v) for v in [t, *numbers]):
        raise PlannerError("event", where, f"numbers must be finite, got {str(record)[:80]}")
    return Obstacle(t, *numbers) if kind[0] == "box" else Push(t, *numbers)


@dataclass(frozen=True)
class Replan:
    """One (re)plan: when, why, how long it took, from where, and the new run or why it stopped;
    off the roadmap, ``way`` is the way back to ``start`` (where the robot was, the corners, the
    node last) and ``cost`` counts it; ``start`` is ``""`` when there is no way back."""

    time: float
    reason: str
    ms: float
    start: str
    formula: str
    prefix: tuple[str, ...] = ()
    suffix: tuple[str, ...] = ()
    cost: float | None = None
    stopped: str | None = None
    way: tuple[tuple[float, float], ...] = ()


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
            "events": [event_record(e) for e in self.events],
            "duration": round(self.duration, 3),
        }


def _key(u: str, v: str) -> tuple[str, str]:
    return (u, v) if u <= v else (v, u)


class LiveRun(Driving):
    """A mission being driven and replanned; :meth:`step` it, :meth:`apply` events, read
    :attr:`plan`, :attr:`word` and :meth:`result`.

    ``occupancy_map`` gives the walls (or ``segments`` traced once with
    :func:`robot_sim.world.map_segments`); ``sketches`` (raw strokes or matches) are planned with
    :func:`planner.mission.plan_mission`, each matched again where a closure cuts its path;
    ``clearance`` (default: the roadmap's, :func:`planner.maps.clearance.roadmap_clearance`) is
    how far from a box a roadmap edge must pass to stay drivable, and how far from everything the
    way back to the roadmap keeps after a push (at least the robot's radius + :data:`FIT_MARGIN`).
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
        self.roadmap = roadmap
        self.formula = parse(formula) if isinstance(formula, str) else formula
        self.occupancy_map = occupancy_map
        self.sketches = tuple(sketches)
        self.turtlebot = robot
        self.clearance = roadmap_clearance(roadmap) if clearance is None else clearance
        self.nodes = {node.id: node for node in roadmap.nodes}
        start = roadmap.start if start is None else start
        if start not in self.nodes:
            raise PlannerError("execute", f"start {start!r}", "no such node in the roadmap")
        here = self.nodes[start]
        self._set_up(robot, (here.x, here.y, 0.0), seed, occupancy_map, segments)
        self.ba = translate(self.formula)
        self.word: list[str] = []
        self.times: list[float] = []
        self.left: list[Formula] = [self.formula]
        """``left[k]``: the formula progressed through the first k letters of the word."""
        self.states: list[tuple[float, tuple[int, ...], str]] = []
        self._buchi: set[int] = set(self.ba.initial)
        self.closed: dict[tuple[str, str], float] = {}
        self.boxes: list[Obstacle] = []
        self.events: list[Event] = []
        self.replans: list[Replan] = []
        self.plan: Plan | None = None
        self.stops: list[Stop] = []
        self.index = 0
        self.base = 0
        self._leg_start = (here.x, here.y)
        self.off_roadmap = False
        """Pushed, and not yet back at a roadmap node."""
        self._best, self._best_time, self._waited = math.inf, 0.0, 0.0
        self._rows = [self._row()]
        self._enter(start)
        self._replan("start", [(start, 0)])

    # --- physics and bookkeeping ------------------------------------------------------------

    @property
    def stopped(self) -> str | None:
        """Why the robot is holding still (no plan), or None while it has a plan."""
        return self.replans[-1].stopped if self.replans else None

    @property
    def blocked(self) -> set[tuple[str, str]]:
        """The edges (u, v with u ≤ v) closed by a door or made undrivable by a box."""
        out = set(self.closed)
        for box in self.boxes:
            out |= self._under(box)
        return out

    def _under(self, box: Obstacle) -> set[tuple[str, str]]:
        reach = box.radius + self.clearance
        out = set()
        for e in self.roadmap.edges:
            a, b = self.nodes[e.u], self.nodes[e.v]
            if point_segment_distance((box.x, box.y), (a.x, a.y), (b.x, b.y)) < reach:
                out.add(_key(e.u, e.v))
        return out

    def _enter(self, node: str) -> None:
        """The robot has entered ``node``: one more letter of the word."""
        label = self.nodes[node].props
        self.word.append(node)
        self.times.append(self.time)
        self.left.append(progress(self.left[-1], frozenset(label)))
        letter = self.ba.letter(label)
        self._buchi = {t for s in self._buchi for t in self.ba.successors(s, letter)}
        self.states.append((self.time, tuple(sorted(self._buchi)), str(self.left[-1])))

    # --- planning ---------------------------------------------------------------------------

    def _plan(self, node: str, consumed: int, roadmap: Roadmap) -> Plan:
        sketches = self._drivable_sketches(roadmap, node) if self.sketches else []
        return plan_mission(roadmap, self.left[consumed], sketches, start=node)

    def _drivable_sketches(self, roadmap: Roadmap, node: str) -> list[Match]:
        """The sketches as matches on the roadmap without its blocked edges: a match that drives
        no blocked edge as it is, the others (and raw strokes) matched again on the open
        roadmap; a sketch no open walk can follow is left out."""
        open_edges = {_key(e.u, e.v) for e in roadmap.edges}
        ts = None
        out = []
        for sketch in self.sketches:
            if isinstance(sketch, Match) and all(a == b or _key(a, b) in open_edges
                                                 for a, b in zip(sketch.path, sketch.path[1:])):
                out.append(sketch)
                continue
            ts = ts or TransitionSystem.from_roadmap(roadmap, node)
            try:
                out.append(match_sketch(ts, sketch.samples if isinstance(sketch, Match) else sketch))
            except SketchError:
                continue
        return out

    def _open_roadmap(self, blocked: set[tuple[str, str]], start: str) -> Roadmap:
        edges = tuple(e for e in self.roadmap.edges if _key(e.u, e.v) not in blocked)
        return self.roadmap.model_copy(update={"edges": edges, "start": start})

    def _why(self, node: str, consumed: int, blocked: set[tuple[str, str]], why: str) -> str:
        """``why`` there is no plan, with the closures that cut the run off (those whose removal
        alone would give a plan, else all of them when removing all would)."""
        if self.left[consumed] == FALSE:
            return f"the run so far already violates the specification: {why}"
        causes = [(t, f"{u}–{v} closed at {t:.1f} s", {(u, v)}) for (u, v), t in self.closed.items()]
        causes += [(b.t, f"a box at ({b.x:.2f}, {b.y:.2f}) at {b.t:.1f} s", self._under(b))
                   for b in self.boxes if self._under(b) & blocked]
        causes.sort(key=lambda c: c[0])

        def plannable(without: set[tuple[str, str]]) -> bool:
            try:
                self._plan(node, consumed, self._open_roadmap(blocked - without, node))
            except NoPlanError:
                return False
            return True

        single = [text for _, text, edges in causes if plannable(edges)]
        if single:
            return f"{why} since {' or '.join(single)}"
        if causes and plannable(blocked):
            return f"{why} since {' and '.join(text for _, text, _ in causes)}"
        return why

    def _replan(self, reason: str, origins: list[tuple[str, int]]) -> None:
        """Plan from the first origin (node, letters of the word read) that has a plan; else stop."""
        clock = time.perf_counter()
        blocked = self.blocked
        failure = None
        for node, consumed in origins:
            try:
                plan = self._plan(node, consumed, self._open_roadmap(blocked, node))
            except NoPlanError as error:
                failure = (node, consumed, error.why)
                continue
            ms = (time.perf_counter() - clock) * 1e3
            self._follow(plan, consumed)
            self.replans.append(Replan(self.time, reason, ms, node, str(self.left[consumed]), tuple(plan.prefix),
                                       tuple(plan.suffix), plan.cost.total))
            return
        ms = (time.perf_counter() - clock) * 1e3
        node, consumed, why = failure
        self.plan = None
        self._hold()
        self.replans.append(Replan(self.time, reason, ms, node, str(self.left[consumed]),
                                   stopped=self._why(node, consumed, blocked, why)))

    def _replan_back(self, reason: str) -> None:
        """Off the roadmap: drive back to it where the whole run is cheapest, the way back counted
        (see the module docstring), or stop where the robot is, saying why."""
        clock = time.perf_counter()
        x, y, _ = self.pose
        ways = self.ways(x, y)
        consumed = len(self.word)
        blocked = self.blocked
        if not ways.lengths:
            self._stop_off(reason, clock, "", consumed, f"no way back to the roadmap: {ways.why}")
            return
        nearest = min(ways.lengths, key=lambda n: (ways.lengths[n], n))
        roadmap = self._open_roadmap(blocked, nearest)
        sketches = self._drivable_sketches(roadmap, nearest) if self.sketches else []
        try:
            plan = self._plan_from_hub(roadmap, ways, nearest, consumed, sketches)
        except NoPlanError:
            try:
                self._plan(nearest, consumed, roadmap)
                why = f"no run from {nearest} or any other node it can drive back to satisfies the specification"
            except NoPlanError as error:
                why = self._why(nearest, consumed, blocked, error.why)
            self._stop_off(reason, clock, nearest, consumed, why)
            return
        node = plan.run()[1]
        back = ways.lengths[node]
        rest = plan.model_copy(update={
            "start": node, "prefix": plan.prefix[1:], "formula": str(self.left[consumed]),
            "cost": plan.cost.model_copy(update={"prefix": plan.cost.prefix - back, "total": plan.cost.total - back})})
        way = ((x, y), *ways.route(node))
        self._follow(rest, consumed, way)
        ms = (time.perf_counter() - clock) * 1e3
        self.replans.append(Replan(self.time, f"{reason}; back to the roadmap at {node}, {back:.2f} m through free space",
                                   ms, node, str(self.left[consumed]), tuple(rest.prefix),
                                   tuple(rest.suffix), plan.cost.total, way=way))

    def _plan_from_hub(self, roadmap: Roadmap, ways: Ways, nearest: str, consumed: int,
                       sketches: list[Match]) -> Plan:
        """The cheapest run from a hub node at ``ways.origin`` joined to each node n it reaches by
        an edge weighing the way to n, reading φ = ``left[consumed]`` from n on and never back at
        the hub: X (φ ∧ G ¬hub).

        That formula is the exact core's slow case for goals without G F (docs/live.md), so when
        φ does not care about a first letter that makes every proposition false (progressing it
        through the empty letter gives φ back), φ itself is planned first, from a hub of that
        letter with M, the cost of the run through the nearest node, added to every hub edge: a
        run that leaves the hub once pays M once, one that comes back pays 3 M > M + (the
        cheapest), so unless the cheapest penalised run stays at the hub for ever (φ holds
        there, a safety), it is the answer, M taken off again."""
        phi = self.left[consumed]
        hub = "hub"
        while hub in self.nodes or hub in self.formula.props() or any(hub in n.props for n in self.roadmap.nodes):
            hub += "_"
        (x, y) = ways.origin

        def joined(props: list[str], extra: float) -> Roadmap:
            return roadmap.replace(
                nodes=[n.model_dump(exclude_none=True) for n in roadmap.nodes]
                + [{"id": hub, "x": x, "y": y, "props": props}],
                edges=[e.model_dump(exclude_none=True) for e in roadmap.edges]
                + [{"u": hub, "v": n, "weight": max(length, 1e-6) + extra} for n, length in sorted(ways.lengths.items())],
                start=hub)

        if progress(phi, frozenset()) == phi:
            try:
                bound = ways.lengths[nearest] + self._plan(nearest, consumed, roadmap).cost.total
            except NoPlanError:
                bound = None
            if bound is not None:
                plan = plan_mission(joined([], bound), phi, sketches, start=hub)
                if plan.prefix and hub not in plan.prefix[1:] + plan.suffix:
                    cost = plan.cost
                    return plan.model_copy(update={"cost": cost.model_copy(
                        update={"prefix": cost.prefix - bound, "total": cost.total - bound})})
        return plan_mission(joined([hub], 0.0), Next(And(phi, Globally(Not(Prop(hub))))), sketches, start=hub)

    def _stop_off(self, reason: str, clock: float, node: str, consumed: int, why: str) -> None:
        """Off the roadmap and no way on: hold still where the robot is."""
        self.plan = None
        self._hold()
        self.replans.append(Replan(self.time, reason, (time.perf_counter() - clock) * 1e3, node,
                                   str(self.left[consumed]), stopped=why))

    def ways(self, x: float, y: float) -> Ways:
        """The ways back to the roadmap from (x, y) now: through the map's free space with the
        boxes (:mod:`robot_sim.way_back`, built once per set of boxes), or straight without a map."""
        keep = max(self.clearance, self.turtlebot.radius + FIT_MARGIN)
        boxes = tuple((b.x, b.y, b.radius) for b in self.boxes)
        if not isinstance(self.occupancy_map, OccupancyMap):
            return straight_ways(x, y, self.roadmap.nodes, keep, boxes)
        nodes = tuple((node.id, node.x, node.y) for node in self.roadmap.nodes)
        return free_space(self.occupancy_map, nodes, keep, self.turtlebot.radius, boxes).ways(x, y)

    def _follow(self, plan: Plan, consumed: int, way: tuple[tuple[float, float], ...] = ()) -> None:
        """Drive ``plan`` (its first letter is word position ``consumed``), after the corners of
        ``way`` (the way back: where the robot is, its corners, then the plan's first node), which
        read no letter."""
        self.plan = plan
        self.stops = []
        self._extend()
        corners = [Stop(self.stops[0].node, x, y) for x, y in way[1:-1]]
        self.stops[:0] = corners
        self.base = consumed - len(corners)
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

    # --- events -----------------------------------------------------------------------------

    def _origins(self, leg_blocked: bool) -> list[tuple[str, int]]:
        """Where to replan from on the roadmap (see the module docstring)."""
        last = self.word[-1]
        if self.index < len(self.stops):
            target = self.stops[self.index].node
            x, y, _ = self.pose
            here = self.nodes[last]
            at_last = math.dist((x, y), (here.x, here.y)) <= self.params.tolerance
            if target != last and not at_last and not leg_blocked and len(self.word) < self.base + self.index + 1:
                return [(target, len(self.word)), (last, len(self.word) - 1)]
        return [(last, len(self.word) - 1)]

    @property
    def way(self) -> tuple[tuple[float, float], ...]:
        """The way back being driven (where it began, its corners, the node last); () on the roadmap."""
        return self.replans[-1].way if self.off_roadmap and self.replans else ()

    @property
    def leg(self) -> tuple[str, str] | None:
        """The edge (u, v with u ≤ v) the robot is driving along now, if any."""
        if self.index < len(self.stops) and self.stops[self.index].node != self.word[-1] and not self.off_roadmap:
            return _key(self.word[-1], self.stops[self.index].node)
        return None

    def apply(self, event: Event) -> None:
        """Apply ``event`` now (its ``t`` is only when :func:`execute` applies it) and replan."""
        if isinstance(event, (Obstacle, Push)) and not all(abs(v) <= MAX_COORDINATE for v in astuple(event)[1:]):
            raise PlannerError("event", f"at ({event.x:g}, {event.y:g})",
                               f"a place and a radius are at most {MAX_COORDINATE:g} m, as a roadmap's coordinates")
        if isinstance(event, (BlockEdge, UnblockEdge)):
            for name in (event.u, event.v):
                if name not in self.nodes:
                    raise PlannerError("event", f"edge {event.u},{event.v}", f"node {name!r} is not in the roadmap")
            edge = _key(event.u, event.v)
            if not any(_key(e.u, e.v) == edge for e in self.roadmap.edges):
                raise PlannerError("event", f"edge {event.u},{event.v}", "no such edge in the roadmap")
            if isinstance(event, BlockEdge):
                self.closed.setdefault(edge, self.time)
                reason = f"{event.u}–{event.v} closed"
            else:
                self.closed.pop(edge, None)
                reason = f"{event.u}–{event.v} opened"
        elif isinstance(event, Obstacle):
            if not (event.radius > 0):
                raise PlannerError("event", f"box at ({event.x}, {event.y})", "the radius must be positive")
            self.boxes.append(event)
            body = pymunk.Circle(self.space.static_body, event.radius, (event.x, event.y))
            body.collision_type = WALL
            self.space.add(body)
            cut = sorted(self._under(event))
            reason = (f"a box at ({event.x:.2f}, {event.y:.2f}) blocks "
                      + (", ".join(f"{u}–{v}" for u, v in cut) if cut else "no edge"))
        else:
            self.robot.put_down(event.x, event.y)
            self.off_roadmap = True
            reason = f"pushed to ({event.x:.2f}, {event.y:.2f})"
        self.events.append(event)
        if self.off_roadmap:
            self._replan_back(reason)
            return
        leg = self.leg
        self._replan(reason, self._origins(leg is not None and leg in self.blocked))

    def _give_up(self, node: str) -> None:
        """The robot has not come closer to ``node`` for :data:`GIVE_UP` s: the leg it drives is
        treated as a closed door (something the roadmap does not know is in the way), the robot
        goes back and replans; opening that door (:class:`UnblockEdge`) lets it try again. Off the
        roadmap it stops where it is (the next event looks for a way back again)."""
        if self.off_roadmap:
            target = self.stops[self.index]
            self._stop_off(f"could not get closer to ({target.x:.2f}, {target.y:.2f}) on the way back to {node} "
                           f"for {GIVE_UP:.0f} s", time.perf_counter(), node, len(self.word),
                           "the way back is blocked by something the map does not show")
            return
        leg = self.leg
        if leg is not None:
            self.closed.setdefault(leg, self.time)
        self._replan(f"could not get closer to {node} for {GIVE_UP:.0f} s"
                     + (f": {leg[0]}–{leg[1]} taken as closed" if leg is not None else ""), self._origins(True))

    # --- driving ----------------------------------------------------------------------------

    def _advance(self, dt: float) -> None:
        """Move on when the current stop is reached; give up on one the robot cannot get closer to."""
        while self.index < len(self.stops):
            target = self.stops[self.index]
            x, y, _ = self.pose
            distance = math.dist((x, y), (target.x, target.y))
            if distance <= self.params.tolerance:
                if self._waited < target.wait:
                    self._waited += dt
                    return
                if len(self.word) < self.base + self.index + 1:
                    self._enter(target.node)
                    self.off_roadmap = False
            elif distance < self._best - 0.02:
                self._best, self._best_time = distance, self.time
                return
            elif self.time - self._best_time < GIVE_UP:
                return
            else:
                self._give_up(target.node)
                return
            self._leg_start = (target.x, target.y)
            self.index += 1
            self._best, self._best_time, self._waited = math.inf, self.time, 0.0
            if self.plan is not None and self.index >= len(self.stops) - 1:
                self._extend()
            dt = 0.0

    def step(self, dt: float = 1 / 60) -> None:
        """Advance the run by ``dt`` seconds of robot time."""
        self._drive(dt)
        self._advance(dt)

    @property
    def monitor(self) -> list[ConjunctStatus]:
        """Each top-level conjunct of the specification on the word so far."""
        return conjunct_progress(self.formula, [self.nodes[n].props for n in self.word], self.times)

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
