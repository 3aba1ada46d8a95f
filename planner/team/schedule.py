"""Robots that share a roadmap and never meet: a schedule over time, and the order it fixes.

Each robot has a *route*: the nodes its plan drives (prefix, then the loop some number of
times), consecutive nodes equal (a wait) or adjacent. A schedule gives every robot one route
node per time step; from step t to t + 1 a robot either stays or moves to its route's next node.
During step t a robot *covers* its node (staying) or its edge (moving), and two robots may never
cover, in the same step, elements closer than ``clearance`` (the distance between two robots'
centres at which they touch, plus a margin). That forbids meeting on a node, swapping along an
edge, entering a node another robot is leaving, and passing too close on crossing edges.

**Prioritised planning.** Robots are scheduled one after the other, each following its own
route exactly and inserting waits where an earlier robot covers something too close; a robot
that has finished its route stays on its last node for good. A breadth-first search over
(route position, time) finds each robot's earliest finish. The order matters most: of the
orders tried (every one up to five robots, else pairwise swaps from longest-route-first, up to
:data:`MAX_ORDERS`), the one whose :func:`execution` costs least wins. Waits change when a robot
gets somewhere, never where it goes: every robot still drives the run its plan chose.

**Execution.** Real robots do not keep the schedule's clock (edges differ in length, a robot
slows for corners). :func:`dependencies` turns the schedule into an order that does not depend
on time (an action dependency graph, Hönig et al., "Persistent and robust execution of MAPF
schedules in warehouses", RA-L 2019): a robot starts the move of step t only once every other
robot has completed its last move before t that covered something too close. Dependencies point
to earlier steps only, so they cannot form a cycle: executing them never deadlocks, and robots
wait instead of colliding however late one of them is.

>>> from planner.roadmap import Roadmap
>>> line = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": i, "y": 0} for i in range(4)]
...     + [{"id": "s", "x": 1, "y": 1}], "edges": [{"u": f"q{i}", "v": f"q{i + 1}"} for i in range(3)]
...     + [{"u": "q1", "v": "s"}]})
>>> plan = schedule(line, {"a": ["q0", "q1", "q2", "q3"], "b": ["q3", "q2", "q1", "s"]}, clearance=0.5)
>>> plan.positions["a"], plan.positions["b"]
(('q0', 'q0', 'q0', 'q0', 'q1', 'q2', 'q3'), ('q3', 'q2', 'q1', 's'))
"""

from __future__ import annotations

import bisect
import itertools
import math
from collections import defaultdict
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

from planner.geometry import point_segment_distance
from planner.errors import NoPlanError, PlannerError
from planner.planning.plan import Plan
from planner.roadmap import Roadmap

#: Centre-to-centre distance two TurtleBots (0.34 m across) need, with 6 cm to spare (metres).
DEFAULT_SEPARATION = 0.40

Element = tuple[str, ...]
"""A node ``(id,)`` or an undirected edge ``(u, v)`` with ``u < v``."""


def element(u: str, v: str) -> Element:
    """What a robot covers moving from ``u`` to ``v`` (staying when ``u == v``)."""
    return (u,) if u == v else (min(u, v), max(u, v))


def _cross(ax: float, ay: float, bx: float, by: float, cx: float, cy: float) -> float:
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


def segment_gap(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> float:
    """The least distance between two segments ``(x1, y1, x2, y2)`` (points are segments too).

    >>> segment_gap((0, 0, 2, 0), (1, -1, 1, 1)), segment_gap((0, 0, 1, 0), (0, 2, 1, 2))
    (0.0, 2.0)
    """
    ax, ay, bx, by = a
    cx, cy, dx, dy = b
    d1, d2 = _cross(ax, ay, bx, by, cx, cy), _cross(ax, ay, bx, by, dx, dy)
    d3, d4 = _cross(cx, cy, dx, dy, ax, ay), _cross(cx, cy, dx, dy, bx, by)
    if ((d1 > 0 > d2) or (d1 < 0 < d2)) and ((d3 > 0 > d4) or (d3 < 0 < d4)):
        return 0.0
    a0, a1, b0, b1 = (ax, ay), (bx, by), (cx, cy), (dx, dy)
    return min(point_segment_distance(a0, b0, b1), point_segment_distance(a1, b0, b1),
               point_segment_distance(b0, a0, a1), point_segment_distance(b1, a0, a1))


class Conflicts:
    """Which roadmap elements are too close to be covered by two robots at once (memoised)."""

    def __init__(self, roadmap: Roadmap, clearance: float) -> None:
        if not (math.isfinite(clearance) and clearance >= 0):
            raise PlannerError("clearance", repr(clearance), "must be a distance in metres, at least 0")
        self.clearance = clearance
        self.position = {n.id: (n.x, n.y) for n in roadmap.nodes}
        self.elements: list[Element] = [(n.id,) for n in roadmap.nodes]
        self.elements += [element(e.u, e.v) for e in roadmap.edges]
        self.cell = max(clearance, 1e-9)
        self.grid: dict[tuple[int, int], list[Element]] = defaultdict(list)
        for e in self.elements:
            for key in self._cells(e, 0.0):
                self.grid[key].append(e)
        self._near: dict[Element, frozenset[Element]] = {}

    def segment(self, e: Element) -> tuple[float, float, float, float]:
        (ax, ay), (bx, by) = self.position[e[0]], self.position[e[-1]]
        return ax, ay, bx, by

    def _cells(self, e: Element, pad: float) -> list[tuple[int, int]]:
        ax, ay, bx, by = self.segment(e)
        x0, x1 = math.floor((min(ax, bx) - pad) / self.cell), math.floor((max(ax, bx) + pad) / self.cell)
        y0, y1 = math.floor((min(ay, by) - pad) / self.cell), math.floor((max(ay, by) + pad) / self.cell)
        return [(i, j) for i in range(x0, x1 + 1) for j in range(y0, y1 + 1)]

    def near(self, e: Element) -> frozenset[Element]:
        """Every element closer than the clearance to ``e`` (``e`` itself included)."""
        if e not in self._near:
            mine = self.segment(e)
            found = {e}
            for key in self._cells(e, self.clearance):
                for other in self.grid.get(key, ()):
                    if other not in found and segment_gap(mine, self.segment(other)) < self.clearance:
                        found.add(other)
            self._near[e] = frozenset(found)
        return self._near[e]


@dataclass(frozen=True)
class Schedule:
    """Every robot's node at each time step, until it has finished its route (then it stays).

    ``detours`` holds the plans that robots drive instead of their team plan's, and ``needs``
    the moves each move waits for (:func:`dependencies`), what robots driving the schedule keep
    to (:func:`planner.team.schedule_team` fills both; :func:`schedule` leaves them empty).
    """

    positions: dict[str, tuple[str, ...]]
    order: tuple[str, ...]
    clearance: float
    detours: dict[str, Plan] = field(default_factory=dict)
    needs: dict[tuple[str, int], list[tuple[str, int]]] = field(default_factory=dict)

    @property
    def steps(self) -> int:
        """The step at which the last robot finishes."""
        return max(len(p) for p in self.positions.values()) - 1

    def at(self, robot: str, t: int) -> str:
        """Where ``robot`` is at step ``t`` (its last node once it has finished)."""
        path = self.positions[robot]
        return path[min(t, len(path) - 1)]

    def covers(self, robot: str, t: int) -> Element:
        """What ``robot`` covers from step ``t`` to ``t + 1``."""
        return element(self.at(robot, t), self.at(robot, t + 1))


class _Reserved:
    """What the robots scheduled so far cover: the steps at which each element is too close to
    one of them, and from which step on it is for good (they have parked)."""

    def __init__(self, conflicts: Conflicts) -> None:
        self.conflicts = conflicts
        self.busy: dict[Element, list[int]] = defaultdict(list)
        self.parked: dict[Element, int] = {}

    def add(self, path: Sequence[str]) -> None:
        for t in range(len(path) - 1):
            for e in self.conflicts.near(element(path[t], path[t + 1])):
                steps = self.busy[e]
                i = bisect.bisect_left(steps, t)
                if i == len(steps) or steps[i] != t:
                    steps.insert(i, t)
        for e in self.conflicts.near((path[-1],)):
            self.parked[e] = min(self.parked.get(e, len(path) - 1), len(path) - 1)

    def next_busy(self, e: Element, t: int) -> float:
        """The first step from ``t`` on at which ``e`` is not free (``inf`` when it stays free)."""
        steps = self.busy.get(e, ())
        i = bisect.bisect_left(steps, t)
        return min(steps[i] if i < len(steps) else math.inf, self.parked.get(e, math.inf))

    def next_free(self, e: Element, t: int) -> int | None:
        """The first step from ``t`` on at which ``e`` is free (None when never again)."""
        steps = self.busy.get(e, ())
        i = bisect.bisect_left(steps, t)
        while i < len(steps) and steps[i] == t:
            i, t = i + 1, t + 1
        return t if t < self.parked.get(e, math.inf) else None


def _earliest(route: Sequence[str], reserved: _Reserved) -> tuple[str, ...] | None:
    """The route with waits inserted so that it finishes earliest, or None when it cannot.

    Route position by position, the times the robot can arrive there; a later arrival is dropped
    when the node stays free from an earlier one until then (the robot may as well wait), so a
    position keeps one arrival per stretch of time its node is free: safe interval path planning
    (Phillips and Likhachev, ICRA 2011) along a fixed route. The robot may depart from a position
    at any step its edge is free, as long as its node has stayed free since it arrived, and it
    finishes at an arrival at the last node from which that node stays free for good.
    """
    end = len(route) - 1
    nodes = [(n,) for n in route]
    layers: list[list[tuple[int, int, int]]] = [[(0, 0, 0)]]
    for k in range(end):
        edge = element(route[k], route[k + 1])
        found = []
        for index, (t, _, _) in enumerate(layers[k]):
            stay = reserved.next_busy(nodes[k], t)
            s = reserved.next_free(edge, t)
            while s is not None and s <= stay:
                found.append((s + 1, index, s))
                later = reserved.next_busy(nodes[k + 1], s + 1)
                s = None if later == math.inf else reserved.next_free(edge, int(later))
        kept: list[tuple[int, int, int]] = []
        for arrival in sorted(found):
            if not kept or reserved.next_busy(nodes[k + 1], kept[-1][0]) < arrival[0]:
                kept.append(arrival)
        if not kept:
            return None
        layers.append(kept)
    done = next((i for i, (t, _, _) in enumerate(layers[end]) if reserved.next_busy(nodes[end], t) == math.inf), None)
    if done is None:
        return None
    path: list[str] = []
    k, depart = end, layers[end][done][0]
    while True:
        t, parent, leave = layers[k][done]
        path[:0] = [route[k]] * (depart - t + 1)
        if k == 0:
            return tuple(path)
        k, done, depart = k - 1, parent, leave


#: How many orders of the robots are tried at most.
MAX_ORDERS = 120
#: How much the search over orders may schedule: route positions placed, summed over the orders
#: tried (the first order that lets every robot finish is always had in full).
MAX_WORK = 30_000

Trial = tuple[tuple[float, float], Schedule]
"""A schedule and what its execution costs (:func:`cost`)."""


def _place(routes: Mapping[str, Sequence[str]], order: Sequence[str],
           conflicts: Conflicts) -> tuple[dict[str, tuple[str, ...]], str | None]:
    """Each robot's earliest path in ``order``, and the robot that could not finish (or None)."""
    reserved = _Reserved(conflicts)
    positions: dict[str, tuple[str, ...]] = {}
    for robot in order:
        path = _earliest(routes[robot], reserved)
        if path is None:
            return positions, robot
        positions[robot] = path
        reserved.add(path)
    return positions, None


def prioritised(routes: Mapping[str, Sequence[str]], order: Sequence[str], conflicts: Conflicts) -> Schedule | None:
    """Prioritised planning in one ``order``: each robot, in turn, follows its route with the
    waits that let it finish earliest around the robots before it; None when one cannot finish.

    >>> from planner.roadmap import Roadmap
    >>> line = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": i, "y": 0} for i in range(3)],
    ...     "edges": [{"u": "q0", "v": "q1"}, {"u": "q1", "v": "q2"}]})
    >>> prioritised({"a": ["q0", "q1"], "b": ["q2"]}, ["a", "b"], Conflicts(line, 0.5)).positions
    {'a': ('q0', 'q1'), 'b': ('q2',)}
    >>> prioritised({"a": ["q0", "q1", "q2"], "b": ["q2"]}, ["b", "a"], Conflicts(line, 0.5)) is None
    True
    """
    positions, stuck = _place(routes, order, conflicts)
    if stuck is not None:
        return None
    return Schedule({r: positions[r] for r in routes}, tuple(order), conflicts.clearance)


def schedule(
    roadmap: Roadmap,
    routes: Mapping[str, Sequence[str]],
    *,
    clearance: float = DEFAULT_SEPARATION,
    conflicts: Conflicts | None = None,
    search: bool = True,
) -> Schedule:
    """A schedule on which the robots never cover elements closer than ``clearance`` at once.

    ``routes`` maps each robot to the nodes it drives (module docstring). Of the priority orders
    tried (:func:`_orders`), the one whose execution costs least (:func:`cost`) wins; with
    ``search=False``, the first that lets every robot finish (plain prioritised planning, the
    baseline bench/team.py measures against). Raises :class:`~planner.errors.NoPlanError` when
    two robots start too close, or when no order tried lets every robot finish with waits alone.
    """
    conflicts = conflicts or Conflicts(roadmap, clearance)
    names = list(routes)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            if (routes[b][0],) in conflicts.near((routes[a][0],)):
                gap = math.dist(conflicts.position[routes[a][0]], conflicts.position[routes[b][0]])
                raise NoPlanError(f"robots {a} and {b} start {gap:.2f} m apart at {routes[a][0]} and "
                                  f"{routes[b][0]}; they need {conflicts.clearance:.2f} m", where="team")
    failed: dict[tuple[str, ...], str] = {}

    def trial(order: Sequence[str]) -> tuple[Trial | None, int]:
        positions, blocked = _place(routes, order, conflicts)
        work = sum(map(len, positions.values())) + (len(routes[blocked]) if blocked is not None else 0)
        if blocked is not None:
            failed[tuple(order)] = blocked
            return None, work
        plan = Schedule({r: positions[r] for r in names}, tuple(order), conflicts.clearance)
        return (cost(plan, conflicts), plan), work

    def repair(order: Sequence[str]) -> list[str]:
        """``order`` with the robot that could not finish moved just before the first robot that
        alone stops it (to the front when none does alone)."""
        stuck = failed[tuple(order)]
        i = order.index(stuck)
        j = next((j for j, other in enumerate(order[:i]) if _place(routes, [other, stuck], conflicts)[1]), 0)
        return [*order[:j], stuck, *(r for r in order[j:] if r != stuck)]

    driving = sum(math.dist(conflicts.position[a], conflicts.position[b])
                  for route in routes.values() for a, b in zip(route, route[1:]))
    first = sorted(names, key=lambda r: (-len(routes[r]), names.index(r)))
    found = _orders(first, trial, repair, round(driving, 6) if search else math.inf)
    if found is None:
        stuck = failed[next(reversed(failed))]
        raise NoPlanError(f"robot {stuck} cannot drive its route while the others drive theirs, in any order "
                          "tried: another robot stays on its way", where="team")
    return found


def _orders(first: list[str], trial: Callable[[Sequence[str]], tuple[Trial | None, int]],
            repair: Callable[[Sequence[str]], list[str]], bound: float) -> Schedule | None:
    """The cheapest schedule over priority orders, ``first`` tried first.

    Every order when there are few (five robots or fewer). Else, while an order leaves a robot
    unable to finish, the order ``repair`` makes of it (that robot moved ahead of the one that
    stops it, as prioritised planners raise a failing robot's priority), or the next permutation
    when that order was tried; then pairwise swaps of the best order while one costs less (the
    hill climbing over priority schemes of Bennewitz, Burgard and Thrun, "Finding and optimizing
    solvable priority schemes for decoupled path planning techniques for teams of mobile robots",
    2002). At most :data:`MAX_ORDERS` orders, and once one lets every robot finish, no more than
    :data:`MAX_WORK`. The search ends at a schedule whose robots' finishes sum to ``bound``
    (nobody waits; ``inf`` ends it at the first that finishes).
    """
    tried: dict[tuple[str, ...], Trial | None] = {}
    work = 0
    best: Trial | None = None

    def run(order: Sequence[str]) -> Trial | None:
        nonlocal work
        key = tuple(order)
        if key not in tried:
            tried[key], done = trial(key)
            work += done
        return tried[key]

    def spent() -> bool:
        return len(tried) >= MAX_ORDERS or (best is not None and work >= MAX_WORK)

    if math.factorial(len(first)) <= MAX_ORDERS:
        for order in itertools.chain([first], itertools.permutations(first)):
            if spent() or (best is not None and best[0][0] <= bound + 1e-6):
                break
            result = run(order)
            if result is not None and (best is None or result[0] < best[0]):
                best = result
    else:
        following: list[str] | None = first
        while following is not None and best is None and not spent():
            best = run(following)
            if best is None:
                following = repair(following)
                if tuple(following) in tried:
                    following = next((list(p) for p in itertools.permutations(first) if p not in tried), None)
    improved = best is not None
    while improved and best is not None and bound + 1e-6 < best[0][0] and not spent():
        improved = False
        current = list(best[1].order)
        for i, j in itertools.combinations(range(len(current)), 2):
            if spent():
                break
            swapped = current[:]
            swapped[i], swapped[j] = swapped[j], swapped[i]
            result = run(swapped)
            if result is not None and result[0] < best[0]:
                best, improved = result, True
    return None if best is None else best[1]


@dataclass(frozen=True)
class Timing:
    """One robot's execution: when it finishes, how long it waits, and the moves it waits to make."""

    finish: float
    waited: float
    blocked: tuple[Element, ...]


def execution(plan: Schedule, conflicts: Conflicts) -> dict[str, Timing]:
    """Each robot's :class:`Timing` when the :func:`dependencies` are executed with each move
    taking its length (metres at unit speed) and waits taking no time.

    This is how the robots drive a schedule (waits are skipped; a robot stops only for a move it
    depends on), so it measures a schedule by what its execution costs, not by its steps.

    >>> from planner.roadmap import Roadmap
    >>> line = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": i, "y": 0} for i in range(4)]
    ...     + [{"id": "s", "x": 1, "y": 1}], "edges": [{"u": f"q{i}", "v": f"q{i + 1}"} for i in range(3)]
    ...     + [{"u": "q1", "v": "s"}]})
    >>> plan = schedule(line, {"a": ["q0", "q1", "q2", "q3"], "b": ["q3", "q2", "q1", "s"]}, clearance=0.5)
    >>> execution(plan, Conflicts(line, 0.5))["a"]
    Timing(finish=6.0, waited=3.0, blocked=(('q0', 'q1'),))
    """
    needs = dependencies(plan, conflicts)
    ended: dict[tuple[str, int], float] = {}
    free = {robot: 0.0 for robot in plan.positions}
    waited = {robot: 0.0 for robot in plan.positions}
    blocked: dict[str, list[Element]] = {robot: [] for robot in plan.positions}
    for t in range(plan.steps):
        for robot, path in plan.positions.items():
            if t + 1 < len(path) and path[t] != path[t + 1]:
                ready = max([free[robot]] + [ended[move] for move in needs[(robot, t)]])
                if ready > free[robot]:
                    waited[robot] += ready - free[robot]
                    blocked[robot].append(element(path[t], path[t + 1]))
                free[robot] = ready + math.dist(conflicts.position[path[t]], conflicts.position[path[t + 1]])
                ended[(robot, t)] = free[robot]
    return {robot: Timing(free[robot], waited[robot], tuple(dict.fromkeys(blocked[robot])))
            for robot in plan.positions}


def cost(plan: Schedule, conflicts: Conflicts) -> tuple[float, float]:
    """What a schedule's :func:`execution` costs: the sum of the robots' finishes, then the latest."""
    finishes = [timing.finish for timing in execution(plan, conflicts).values()]
    return round(sum(finishes), 6), round(max(finishes), 6)


def dependencies(plan: Schedule, conflicts: Conflicts) -> dict[tuple[str, int], list[tuple[str, int]]]:
    """For each move ``(robot, step)``: the moves ``(other, step)`` that must be completed first.

    A move of ``robot`` at step t waits for each other robot's last move before t that covered an
    element too close to the one it covers (module docstring). Waits need nothing.
    """
    uses: dict[Element, dict[str, list[int]]] = defaultdict(dict)
    for robot, path in plan.positions.items():
        for t in range(len(path) - 1):
            if path[t] != path[t + 1]:
                uses[element(path[t], path[t + 1])].setdefault(robot, []).append(t)
    out: dict[tuple[str, int], list[tuple[str, int]]] = {}
    for robot, path in plan.positions.items():
        for t in range(len(path) - 1):
            if path[t] == path[t + 1]:
                continue
            latest: dict[str, int] = {}
            for e in conflicts.near(element(path[t], path[t + 1])):
                for other, steps in uses.get(e, {}).items():
                    i = bisect.bisect_left(steps, t)
                    if other != robot and i and steps[i - 1] > latest.get(other, -1):
                        latest[other] = steps[i - 1]
            out[(robot, t)] = sorted(latest.items())
    return out
