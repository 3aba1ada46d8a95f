"""Replanning a mission while it is driven (docs/live.md; docs/design/algorithms.md §7).

One function, :func:`replan`, for every robot that drives a mission live (the simulated one,
:class:`robot_sim.live.LiveRun`, and a real one): it takes the mission, the progress so far,
what is known of the world, where the robot is and what just happened, and returns the world
after the event and the new plan with its reason (or why the robot must stop). Everything it
reads and returns is plain data.

What the run has achieved is kept by LTL progression (:func:`planner.ltl.progress`) in
:class:`Progress`: the word is the node of each letter the robot entered, and the formula
progressed through it is exactly what is left to do. A replan plans that formula on the roadmap
without its blocked edges (:attr:`World.blocked`: closed doors, and edges a box comes within the
clearance of):

- from the node the robot last entered, when it is at that node or its current leg is blocked
  (then it drives back there: a closed door sends it back to the node it came from); the
  plan's first letter is that node's, already read, so the formula is progressed through the
  word without its last letter;
- from the node it is driving to (:attr:`Where.target`) when that leg is still open (it
  finishes the leg; the whole word is read), and from the node it came from if there is no plan
  from there;
- off the roadmap (pushed, :attr:`Where.off`), from where it is: it drives back to the roadmap
  through the map's free space keeping its clearance (:mod:`planner.maps.way_back`), to the node
  that makes the whole run cheapest, the drive back counted. One plan decides it: the roadmap
  gets a *hub* node where the robot is, joined to every node it can reach by an edge weighing
  that node's way back, and the formula left to do, φ, becomes X (φ ∧ G ¬hub) (the hub's letter
  is not part of the word, and the run never comes back to it).

Sketches take part in every replan from where the robot is along them: a sketch whose first
nodes the robot has just driven is followed from its node there on, and dropped (the replan's
reason says so) when that rest drives a blocked edge, so a closure never sends the robot back to
a sketch's start or into the dead end again; a sketch not begun (or driven to its end) is
followed whole, matched again on the open roadmap when its path drives a blocked edge.

When no plan exists, the replan says why in words, naming the closures that cut the run off (or
why there is no way back: put down on an obstacle, in a closed room), and the robot stops
safely; a later event (a door that opens) replans and resumes.

>>> from planner.roadmap import Roadmap
>>> rm = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": i, "y": 0} for i in range(3)],
...     "edges": [{"u": "q0", "v": "q1"}, {"u": "q1", "v": "q2"}]})
>>> mission = Mission(rm, "F q2")
>>> progress = Progress.begin(mission.formula).enter("q0", frozenset({"q0"}), 0.0)
>>> world, first = replan(mission, progress, World(), Where(), None, 0.0)
>>> first.reason, first.prefix, first.suffix
('start', ('q0', 'q1'), ('q2',))
>>> world, second = replan(mission, progress, world, Where(target="q1"), BlockEdge(1.0, "q1", "q2"), 1.0)
>>> second.stopped
'q2 is not reachable from q0 since q1–q2 closed at 1.0 s'
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import astuple, dataclass, field

from planner.buchi import BuchiAutomaton, translate
from planner.errors import NoPlanError, PlannerError, SketchError
from planner.planning.events import BlockEdge, Event, Obstacle, Push, Stuck, UnblockEdge
from planner.geometry import point_segment_distance
from planner.ltl import FALSE, Formula, parse, progress
from planner.ltl.formula import And, Globally, Next, Not, Prop
from planner.ltl.monitor import ConjunctStatus, conjunct_progress
from planner.maps.clearance import roadmap_clearance
from planner.maps.occupancy import OccupancyMap
from planner.maps.way_back import FIT_MARGIN, Ways, free_space, straight_ways
from planner.planning.mission import plan_mission
from planner.planning.plan import Plan
from planner.roadmap import MAX_COORDINATE, Roadmap
from planner.sketch import Match, cwpd, match_sketch
from planner.planning.ts import TransitionSystem

__all__ = ["Mission", "Progress", "Replan", "Where", "World", "replan", "ways_back"]

Edge = tuple[str, str]


def _key(u: str, v: str) -> Edge:
    return (u, v) if u <= v else (v, u)


@dataclass(frozen=True)
class Mission:
    """What does not change while the mission is driven: the ``roadmap``, the ``formula`` (text is
    parsed), the ``sketches`` (matches, or raw strokes, which are matched on the roadmap once; one
    that matches nothing takes no part), the map whose free space the way back searches (without
    one, straight ways), the ``clearance`` a box keeps from an edge that stays drivable (default:
    the roadmap's) and the robot's ``radius``."""

    roadmap: Roadmap
    formula: Formula | str
    sketches: Sequence[Match | Sequence[Sequence[float]]] = ()
    occupancy_map: OccupancyMap | None = None
    clearance: float | None = None
    radius: float = 0.17

    def __post_init__(self) -> None:
        if isinstance(self.formula, str):
            object.__setattr__(self, "formula", parse(self.formula))
        if self.clearance is None:
            object.__setattr__(self, "clearance", roadmap_clearance(self.roadmap))
        matches = []
        ts = None
        for sketch in self.sketches:
            if isinstance(sketch, Match):
                matches.append(sketch)
                continue
            ts = ts or TransitionSystem.from_roadmap(self.roadmap)
            try:
                matches.append(match_sketch(ts, sketch))
            except SketchError:
                continue
        object.__setattr__(self, "sketches", tuple(matches))


@dataclass(frozen=True)
class Progress:
    """The run so far: the ``word`` of entered nodes with their ``labels`` and ``times``;
    ``left[k]`` the formula progressed through the first k letters (``left[0]`` the
    specification); after each letter (time, the states of the specification's Büchi automaton
    ``automaton``, the formula left to do) in ``states``.

    >>> p = Progress.begin("F q1 & G F q0").enter("a", frozenset({"q0"}), 0.0).enter("b", frozenset({"q1"}), 2.5)
    >>> p.word, str(p.left[-1]), [str(c) for c in p.monitor()]
    (('a', 'b'), 'G F q0', ['F q1: met at 2.5 s', 'G F q0: pending'])
    """

    word: tuple[str, ...]
    labels: tuple[frozenset[str], ...]
    times: tuple[float, ...]
    left: tuple[Formula, ...]
    states: tuple[tuple[float, tuple[int, ...], str], ...]
    automaton: BuchiAutomaton = field(compare=False, repr=False)
    buchi: frozenset[int] = frozenset()

    @classmethod
    def begin(cls, formula: Formula | str) -> Progress:
        """Nothing driven yet of ``formula`` (text is parsed)."""
        formula = parse(formula) if isinstance(formula, str) else formula
        automaton = translate(formula)
        return cls((), (), (), (formula,), (), automaton, frozenset(automaton.initial))

    def enter(self, node: str, label: frozenset[str], when: float) -> Progress:
        """The robot has entered ``node`` (labelled ``label``) at ``when`` s: one more letter."""
        left = progress(self.left[-1], label)
        letter = self.automaton.letter(label)
        buchi = frozenset(t for s in self.buchi for t in self.automaton.successors(s, letter))
        return Progress(self.word + (node,), self.labels + (label,), self.times + (when,), self.left + (left,),
                        self.states + ((when, tuple(sorted(buchi)), str(left)),), self.automaton, buchi)

    def monitor(self) -> list[ConjunctStatus]:
        """Each top-level conjunct of the specification on the word so far
        (:func:`planner.ltl.monitor.conjunct_progress`)."""
        return conjunct_progress(self.left[0], self.labels, self.times)


@dataclass(frozen=True)
class World:
    """What is known of the world: the doors ``closed`` (edge u ≤ v → when it closed), the
    ``boxes``, and the edges ``blocked`` by either (kept up by :func:`replan`)."""

    closed: Mapping[Edge, float] = field(default_factory=dict)
    boxes: tuple[Obstacle, ...] = ()
    blocked: frozenset[Edge] = frozenset()


@dataclass(frozen=True)
class Where:
    """Where the robot is beyond the node it last entered (the word's last letter): ``target``,
    the node it drives to along the edge from there when it has left that node and not reached
    this one; ``off``, its position (x, y) when it is off the roadmap (a push sets it)."""

    target: str | None = None
    off: tuple[float, float] | None = None


@dataclass(frozen=True)
class Replan:
    """One (re)plan: when, why, how long it took, from where, and the new run or why it stopped;
    off the roadmap, ``way`` is the way back to ``start`` (where the robot was, the corners, the
    node last) and ``cost`` counts it; ``start`` is ``""`` when there is no way back. ``plan`` is
    the run to drive from ``start`` on (None when stopped), its first letter word position
    ``read``."""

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
    read: int = 0
    plan: Plan | None = field(default=None, compare=False, repr=False)


def replan(mission: Mission, so_far: Progress, world: World, where: Where,
           event: Event | Stuck | None, now: float) -> tuple[World, Replan]:
    """The world after ``event`` (None: the start) at ``now`` s and the plan from there on, for a
    robot that has driven ``so_far`` and is ``where`` (see the module docstring).

    ``so_far`` must hold at least the start node's letter. Raises :class:`PlannerError` on an
    event that names an edge the roadmap lacks (a robot stuck on one too) or a box of no size,
    before anything changes.
    """
    clock = time.perf_counter()
    world, reason, where = _observe(mission, world, where, event, now, so_far.word[-1])
    if isinstance(event, Stuck) and where.off is not None:
        return world, Replan(now, reason, _ms(clock), event.node, str(so_far.left[len(so_far.word)]),
                             stopped="the way back is blocked by something the map does not show",
                             read=len(so_far.word))
    if where.off is not None:
        return world, _back(mission, so_far, world, where.off, reason, now, clock)
    n = len(so_far.word)
    last = so_far.word[-1]
    origins = [(last, n - 1)]
    if where.target is not None and where.target != last and _key(last, where.target) not in world.blocked:
        origins.insert(0, (where.target, n))
    failure: tuple[str, int, str, list[str]] = ("", 0, "", [])
    for node, read in origins:
        roadmap = _open_roadmap(mission, world.blocked, node)
        sketches, dropped = _sketches(mission, roadmap, so_far.word[:read] + (node,))
        try:
            plan = plan_mission(roadmap, so_far.left[read], sketches, start=node)
        except NoPlanError as error:
            failure = (node, read, error.why, dropped)
            continue
        return world, Replan(now, "; ".join([reason, *dropped]), _ms(clock), node, str(so_far.left[read]),
                             tuple(plan.prefix), tuple(plan.suffix), plan.cost.total, read=read, plan=plan)
    node, read, why, dropped = failure
    return world, Replan(now, "; ".join([reason, *dropped]), _ms(clock), node, str(so_far.left[read]),
                         stopped=_why(mission, so_far, world, node, read, why), read=read)


def ways_back(mission: Mission, world: World, x: float, y: float) -> Ways:
    """The ways back to the roadmap from (x, y) now: through the map's free space with the boxes
    (:mod:`planner.maps.way_back`, built once per set of boxes), or straight without a map; they
    keep the clearance, and at least the robot's radius + :data:`FIT_MARGIN`."""
    keep = max(mission.clearance, mission.radius + FIT_MARGIN)
    boxes = tuple((b.x, b.y, b.radius) for b in world.boxes)
    if not isinstance(mission.occupancy_map, OccupancyMap):
        return straight_ways(x, y, mission.roadmap.nodes, keep, boxes)
    nodes = tuple((node.id, node.x, node.y) for node in mission.roadmap.nodes)
    return free_space(mission.occupancy_map, nodes, keep, mission.radius, boxes).ways(x, y)


def _ms(clock: float) -> float:
    return (time.perf_counter() - clock) * 1e3


def _under(mission: Mission, box: Obstacle) -> set[Edge]:
    """The edges that pass within the box's radius + the clearance of its centre."""
    reach = box.radius + mission.clearance
    nodes = {node.id: node for node in mission.roadmap.nodes}
    out = set()
    for e in mission.roadmap.edges:
        a, b = nodes[e.u], nodes[e.v]
        if point_segment_distance((box.x, box.y), (a.x, a.y), (b.x, b.y)) < reach:
            out.add(_key(e.u, e.v))
    return out


def _edge(mission: Mission, u: str, v: str) -> Edge:
    """The roadmap's edge u–v (u ≤ v); ``PlannerError`` when there is none."""
    ids = set(mission.roadmap.ids)
    for name in (u, v):
        if name not in ids:
            raise PlannerError("event", f"edge {u},{v}", f"node {name!r} is not in the roadmap")
    edge = _key(u, v)
    if not any(_key(e.u, e.v) == edge for e in mission.roadmap.edges):
        raise PlannerError("event", f"edge {u},{v}", "no such edge in the roadmap")
    return edge


def _observe(mission: Mission, world: World, where: Where, event: Event | Stuck | None, now: float,
             last: str) -> tuple[World, str, Where]:
    """The world and where the robot is after ``event`` (``last``: the node it last entered), and
    the event in words; a robot stuck on a leg takes the leg as a closed door."""
    closed, boxes = dict(world.closed), world.boxes
    if isinstance(event, (Obstacle, Push)) and not all(abs(v) <= MAX_COORDINATE for v in astuple(event)[1:]):
        raise PlannerError("event", f"at ({event.x:g}, {event.y:g})",
                           f"a place and a radius are at most {MAX_COORDINATE:g} m, as a roadmap's coordinates")
    if event is None:
        reason = "start"
    elif isinstance(event, (BlockEdge, UnblockEdge)):
        edge = _edge(mission, event.u, event.v)
        if isinstance(event, BlockEdge):
            closed.setdefault(edge, now)
            reason = f"{event.u}–{event.v} closed"
        else:
            closed.pop(edge, None)
            reason = f"{event.u}–{event.v} opened"
    elif isinstance(event, Obstacle):
        if not (event.radius > 0):
            raise PlannerError("event", f"box at ({event.x}, {event.y})", "the radius must be positive")
        boxes = boxes + (event,)
        cut = sorted(_under(mission, event))
        reason = (f"a box at ({event.x:.2f}, {event.y:.2f}) blocks "
                  + (", ".join(f"{u}–{v}" for u, v in cut) if cut else "no edge"))
    elif isinstance(event, Push):
        where = Where(off=(event.x, event.y))
        reason = f"pushed to ({event.x:.2f}, {event.y:.2f})"
    elif where.off is not None or event.node == last:
        reason = event.why
    else:
        leg = _edge(mission, last, event.node)
        closed.setdefault(leg, now)
        reason = f"{event.why}: {leg[0]}–{leg[1]} taken as closed"
        where = Where()
    blocked = set(closed)
    for box in boxes:
        blocked |= _under(mission, box)
    return World(closed, boxes, frozenset(blocked)), reason, where


def _open_roadmap(mission: Mission, blocked: set[Edge] | frozenset[Edge], start: str) -> Roadmap:
    edges = tuple(e for e in mission.roadmap.edges if _key(e.u, e.v) not in blocked)
    return mission.roadmap.model_copy(update={"edges": edges, "start": start})


def _collapsed(walk: Sequence[str]) -> list[str]:
    return [n for i, n in enumerate(walk) if i == 0 or walk[i - 1] != n]


def _along(nodes: Sequence[str], walked: Sequence[str]) -> int:
    """How many of a sketch's ``nodes`` the robot has just driven: the largest k with
    ``nodes[:k]`` the end of ``walked`` (0 when it is not at the sketch's first node).

    >>> _along(["q0", "q1", "q3", "q2"], ["q0", "q1", "q0", "q1", "q3"]), _along(["q0", "q1"], ["q1"])
    (3, 0)
    """
    walked = _collapsed(walked)
    return max((k for k in range(1, min(len(nodes), len(walked)) + 1) if list(nodes[:k]) == walked[-k:]),
               default=0)


def _rest(roadmap: Roadmap, match: Match, k: int) -> Match:
    """The part of ``match`` from its ``k``-th node (1-based) on, with its samples."""
    runs = [i for i in range(len(match.path)) if i == 0 or match.path[i - 1] != match.path[i]]
    i = runs[k - 1]
    path, samples = match.path[i:], match.samples[i:]
    return Match(path=path, nodes=tuple(_collapsed(path)), cwpd=cwpd(roadmap, samples, path), samples=samples,
                 start=path[0], end=match.end, method=match.method)


def _sketches(mission: Mission, roadmap: Roadmap, walked: Sequence[str]) -> tuple[list[Match], list[str]]:
    """The sketches to plan with on the open ``roadmap`` for a robot that has driven ``walked``,
    and what became of those left out (see the module docstring)."""
    open_edges = {_key(e.u, e.v) for e in roadmap.edges}

    def cut(path: Sequence[str]) -> Edge | None:
        return next(((a, b) for a, b in zip(path, path[1:]) if a != b and _key(a, b) not in open_edges), None)

    ts = None
    out, dropped = [], []
    for number, match in enumerate(mission.sketches, 1):
        k = _along(match.nodes, walked)
        if 1 < k < len(match.nodes):
            rest = _rest(mission.roadmap, match, k)
            edge = cut(rest.path)
            if edge is None:
                out.append(rest)
            else:
                dropped.append(f"sketch {number} dropped: the rest of it, from {rest.start}, "
                               f"drives {edge[0]}–{edge[1]}, which is blocked")
            continue
        if cut(match.path) is None:
            out.append(match)
            continue
        ts = ts or TransitionSystem.from_roadmap(roadmap)
        try:
            out.append(match_sketch(ts, match.samples))
        except SketchError:
            dropped.append(f"sketch {number} dropped: no open walk follows it")
    return out, dropped


def _plan(mission: Mission, so_far: Progress, node: str, read: int, roadmap: Roadmap) -> Plan:
    """The plan from ``node`` of the formula left after ``read`` letters, on ``roadmap``."""
    sketches, _ = _sketches(mission, roadmap, so_far.word[:read] + (node,))
    return plan_mission(roadmap, so_far.left[read], sketches, start=node)


def _why(mission: Mission, so_far: Progress, world: World, node: str, read: int, why: str) -> str:
    """``why`` there is no plan, with the closures that cut the run off (those whose removal
    alone would give a plan, else all of them when removing all would)."""
    if so_far.left[read] == FALSE:
        return f"the run so far already violates the specification: {why}"
    blocked = world.blocked
    causes = [(t, f"{u}–{v} closed at {t:.1f} s", {(u, v)}) for (u, v), t in world.closed.items()]
    causes += [(b.t, f"a box at ({b.x:.2f}, {b.y:.2f}) at {b.t:.1f} s", _under(mission, b))
               for b in world.boxes if _under(mission, b) & blocked]
    causes.sort(key=lambda c: c[0])

    def plannable(without: set[Edge] | frozenset[Edge]) -> bool:
        try:
            _plan(mission, so_far, node, read, _open_roadmap(mission, blocked - without, node))
        except NoPlanError:
            return False
        return True

    single = [text for _, text, edges in causes if plannable(edges)]
    if single:
        return f"{why} since {' or '.join(single)}"
    if causes and plannable(blocked):
        return f"{why} since {' and '.join(text for _, text, _ in causes)}"
    return why


def _back(mission: Mission, so_far: Progress, world: World, off: tuple[float, float], reason: str,
          now: float, clock: float) -> Replan:
    """Off the roadmap: drive back to it where the whole run is cheapest, the way back counted
    (see the module docstring), or stop where the robot is, saying why."""
    x, y = off
    ways = ways_back(mission, world, x, y)
    read = len(so_far.word)
    formula = str(so_far.left[read])
    if not ways.lengths:
        return Replan(now, reason, _ms(clock), "", formula, stopped=f"no way back to the roadmap: {ways.why}",
                      read=read)
    nearest = min(ways.lengths, key=lambda n: (ways.lengths[n], n))
    roadmap = _open_roadmap(mission, world.blocked, nearest)
    sketches, _ = _sketches(mission, roadmap, ())
    try:
        plan = _plan_from_hub(mission, so_far, roadmap, ways, nearest, sketches)
    except NoPlanError:
        try:
            _plan(mission, so_far, nearest, read, roadmap)
            why = f"no run from {nearest} or any other node it can drive back to satisfies the specification"
        except NoPlanError as error:
            why = _why(mission, so_far, world, nearest, read, error.why)
        return Replan(now, reason, _ms(clock), nearest, formula, stopped=why, read=read)
    node = plan.run()[1]
    back = ways.lengths[node]
    rest = plan.model_copy(update={
        "start": node, "prefix": plan.prefix[1:], "formula": formula,
        "cost": plan.cost.model_copy(update={"prefix": plan.cost.prefix - back, "total": plan.cost.total - back})})
    way = ((x, y), *ways.route(node))
    return Replan(now, f"{reason}; back to the roadmap at {node}, {back:.2f} m through free space", _ms(clock),
                  node, formula, tuple(rest.prefix), tuple(rest.suffix), plan.cost.total, way=way, read=read,
                  plan=rest)


def _plan_from_hub(mission: Mission, so_far: Progress, roadmap: Roadmap, ways: Ways, nearest: str,
                   sketches: list[Match]) -> Plan:
    """The cheapest run from a hub node at ``ways.origin`` joined to each node n it reaches by
    an edge weighing the way to n, reading φ (the formula left to do) from n on and never back
    at the hub: X (φ ∧ G ¬hub).

    That formula is the exact core's slow case for goals without G F (docs/live.md), so when
    φ does not care about a first letter that makes every proposition false (progressing it
    through the empty letter gives φ back), φ itself is planned first, from a hub of that
    letter with M, the cost of the run through the nearest node, added to every hub edge: a
    run that leaves the hub once pays M once, one that comes back pays 3 M > M + (the
    cheapest), so unless the cheapest penalised run stays at the hub for ever (φ holds
    there, a safety), it is the answer, M taken off again."""
    read = len(so_far.word)
    phi = so_far.left[read]
    hub = "hub"
    ids = set(mission.roadmap.ids)
    while hub in ids or hub in mission.formula.props() or any(hub in n.props for n in mission.roadmap.nodes):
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
            bound = ways.lengths[nearest] + plan_mission(roadmap, phi, sketches, start=nearest).cost.total
        except NoPlanError:
            bound = None
        if bound is not None:
            plan = plan_mission(joined([], bound), phi, sketches, start=hub)
            if plan.prefix and hub not in plan.prefix[1:] + plan.suffix:
                cost = plan.cost
                return plan.model_copy(update={"cost": cost.model_copy(
                    update={"prefix": cost.prefix - bound, "total": cost.total - bound})})
    return plan_mission(joined([hub], 0.0), Next(And(phi, Globally(Not(Prop(hub))))), sketches, start=hub)
