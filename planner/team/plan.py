"""``plan_team``: one mission shared out among robots, or each robot's own tasks.

The report's future work: "the interface can be extended to multiple robots by adding a
cooperation module". A **team mission** is one formula: its tasks are allocated
(:mod:`planner.team.allocate`) so that the team's cost — the dearest robot's plan, then the sum
of all — is least, each robot planning its share (its tasks and every rule,
:mod:`planner.team.mission`) with the single-robot planner. **Own tasks** give each robot its
formula, as P_MAS_TG's local tasks. Either way :func:`planner.team.schedule.schedule` then times
the robots' runs so that they never meet (docs/team.md).

>>> from planner.roadmap import Roadmap
>>> line = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": i, "y": 0} for i in range(5)],
...     "edges": [{"u": f"q{i}", "v": f"q{i + 1}"} for i in range(4)]})
>>> team = plan_team(line, {"r1": "q0", "r2": "q4"}, formula="F q0 & F q4 & G F q1 & G F q3")
>>> team.allocation, team.cost.max
({'F q0': 'r1', 'F q4': 'r2', 'G F q1': 'r1', 'G F q3': 'r2'}, 1.0)
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import ClassVar, Literal, Mapping, Sequence

from planner.errors import NoPlanError, PlannerError
from planner.io.fileformat import FileModel, Part
from planner.ltl.formula import TRUE, And, Formula
from planner.ltl.parser import parse
from planner.planning.mission import plan_mission
from planner.planning.plan import Plan
from planner.roadmap import Roadmap, check_identifier
from planner.sketch import Match
from planner.team.allocate import EXACT_LIMIT, allocate
from planner.team.mission import split_mission
from planner.team.schedule import (DEFAULT_SEPARATION, Conflicts, Schedule, cost, dependencies, element, execution,
                                   prioritised, schedule)

Stroke = Sequence[tuple[float, float]]


class TeamCost(Part):
    """The team's cost: its dearest robot (``max``), the sum, and how sure the allocation is."""

    max: float
    sum: float
    lower_bound: float
    exact: bool


class TeamPlan(FileModel):
    """Who does what (``allocation``: task → robot), each robot's plan, and the team's cost."""

    FORMAT: ClassVar[str] = "eltlvis-team-plan"
    ERROR: ClassVar[type[PlannerError]] = PlannerError
    WHAT: ClassVar[str] = "team plan"

    format: Literal["eltlvis-team-plan"] = "eltlvis-team-plan"
    version: int = 1
    mode: Literal["mission", "tasks"]
    formula: str | None = None
    robots: dict[str, str]
    rules: list[str]
    allocation: dict[str, str]
    shares: dict[str, str]
    plans: dict[str, Plan]
    cost: TeamCost
    planned_shares: int = 0
    timing_ms: dict[str, float]

    def routes(self, loops: int = 1, ends: Mapping[str, int] | None = None) -> dict[str, list[str]]:
        """The nodes each robot drives: its prefix, its loop ``loops`` times, back to the loop's start.

        ``ends`` may cut a robot's loop at another of its positions: the run is the same (a prefix
        that drives the loop up to position k, then the loop from there), only the last node, where
        the robot waits once the rounds are over, changes.
        """
        out = {}
        for r, p in self.plans.items():
            k = (ends or {}).get(r, 0)
            loop = p.suffix[k:] + p.suffix[:k]
            out[r] = list(p.prefix) + list(p.suffix[:k]) + loop * loops + [loop[0]]
        return out


def _conjunction(parts: Sequence[Formula]) -> Formula:
    out = TRUE
    for part in parts:
        out = part if out == TRUE else And(out, part)
    return out


def _check_robots(roadmap: Roadmap, robots: Mapping[str, str]) -> None:
    if not robots:
        raise PlannerError("team", "robots", "name at least one robot and its start node")
    ids = set(roadmap.ids)
    for name, start in robots.items():
        check_identifier(name, "robot name")
        if start not in ids:
            raise PlannerError("team", f"robot {name}", f"start node {start!r} is not in the roadmap")


def plan_team(
    roadmap: Roadmap,
    robots: Mapping[str, str],
    *,
    formula: str | Formula | None = None,
    tasks: Mapping[str, str | Formula] | None = None,
    sketches: Mapping[str, Sequence[Match | Stroke]] | None = None,
    suffix_weight: float = 1.0,
    exact_limit: int = EXACT_LIMIT,
) -> TeamPlan:
    """Plan a team: ``robots`` maps each robot's name to its start node.

    Give ``formula`` (a team mission, shared out) or ``tasks`` (each robot's own formula; a robot
    without one stays where it is). ``sketches`` maps a robot to its strokes (raw, or matched as
    :func:`~planner.planning.mission.plan_mission` takes them). Raises
    :class:`~planner.errors.NoPlanError` when a task no robot can do, or a robot's own task, has
    no run, and :class:`~planner.errors.PlannerError` on bad input.
    """
    _check_robots(roadmap, robots)
    if (formula is None) == (tasks is None):
        raise PlannerError("team", "specification", "give either a team mission (formula) or each robot's tasks")
    sketches = dict(sketches or {})
    for name in sketches:
        if name not in robots:
            raise PlannerError("team", f"sketches of {name}", "no such robot")
    clock = time.perf_counter()

    def plan_for(robot: str, spec: Formula) -> Plan:
        return plan_mission(roadmap, spec, list(sketches.get(robot, ())), start=robots[robot],
                            suffix_weight=suffix_weight)

    if tasks is not None:
        for name in tasks:
            if name not in robots:
                raise PlannerError("team", f"task of {name}", "no such robot")
        specs = {r: parse(tasks[r]) if isinstance(tasks.get(r), str) else tasks.get(r, TRUE) for r in robots}
        plans = {}
        for r in robots:
            try:
                plans[r] = plan_for(r, specs[r])
            except NoPlanError as error:
                raise NoPlanError(error.why, where=f"robot {r}") from None
        costs = [p.cost.total for p in plans.values()]
        return TeamPlan(mode="tasks", robots=dict(robots), rules=[], allocation={},
                        shares={r: str(specs[r]) for r in robots}, plans=plans,
                        cost=TeamCost(max=max(costs), sum=sum(costs), lower_bound=max(costs), exact=True),
                        planned_shares=len(plans),
                        timing_ms={"plan": (time.perf_counter() - clock) * 1e3})

    tree = parse(formula) if isinstance(formula, str) else formula
    task_list, rules = split_mission(tree)
    by_text = {str(t): t for t in task_list}
    plans_seen: dict[tuple[str, frozenset[str]], Plan | None] = {}
    reasons: dict[str, str] = {}

    def share_formula(share: frozenset[str]) -> Formula:
        return _conjunction([by_text[t] for t in sorted(share, key=list(by_text).index)] + rules)

    def cost(robot: str, share: frozenset[str]) -> float:
        key = (robot, share)
        if key not in plans_seen:
            try:
                plans_seen[key] = plan_for(robot, share_formula(share))
            except NoPlanError as error:
                plans_seen[key] = None
                if len(share) == 1:
                    reasons.setdefault(next(iter(share)), error.why)
        found = plans_seen[key]
        return found.cost.total if found is not None else math.inf

    for robot in robots:
        if cost(robot, frozenset()) == math.inf:
            raise NoPlanError(f"robot {robot} cannot keep the rules {' & '.join(map(str, rules))} from "
                              f"{robots[robot]}", where="team")
    for text in by_text:
        if all(cost(r, frozenset([text])) == math.inf for r in robots):
            raise NoPlanError(f"no robot can do the task {text}: {reasons.get(text, 'no run satisfies it')}",
                              where="team")
    kinds = {r: (robots[r], r if sketches.get(r) else "") for r in robots}
    result = allocate(list(robots), list(by_text), cost, kinds=kinds, exact_limit=exact_limit)
    if result.max_cost == math.inf:
        raise NoPlanError("the tasks cannot be shared out so that every robot's share has a run "
                          "(tasks that exclude each other need different robots)", where="team")
    plans = {r: plans_seen[(r, result.shares[r])] for r in robots}
    return TeamPlan(
        mode="mission", formula=str(tree), robots=dict(robots), rules=[str(r) for r in rules],
        allocation={t: result.assignment[t] for t in by_text},
        shares={r: str(share_formula(result.shares[r])) for r in robots},
        plans=plans,
        cost=TeamCost(max=result.max_cost, sum=result.sum_cost, lower_bound=result.lower_bound, exact=result.exact),
        planned_shares=len(plans_seen),
        timing_ms={"plan": (time.perf_counter() - clock) * 1e3},
    )


#: How many times the robots that still wait are offered detours at most (a pass that keeps
#: none ends it): a robot's detour can leave it waiting elsewhere, and the next pass plans around that.
DETOUR_PASSES = 5


def _ends(conflicts: Conflicts, plans: Mapping[str, Plan], routes: Mapping[str, Sequence[str]]) -> dict[str, int]:
    """Where each robot's rounds end: the loop node closest to the fewest of the others' moves."""
    ends = {}
    for robot, plan in plans.items():
        others = {e for r, route in routes.items() if r != robot
                  for e in (element(a, b) for a, b in zip(route, route[1:]))}
        in_the_way = [len(conflicts.near((node,)) & others) for node in plan.suffix]
        ends[robot] = in_the_way.index(min(in_the_way))
    return ends


def _routes(team: TeamPlan, plans: Mapping[str, Plan], loops: int, conflicts: Conflicts) -> dict[str, list[str]]:
    """Each robot's route for ``loops`` rounds of ``plans``, its rounds ending where it is least in the way."""
    driven = team.model_copy(update={"plans": dict(plans)})
    return driven.routes(loops, _ends(conflicts, plans, driven.routes(loops)))


def schedule_team(
    roadmap: Roadmap, team: TeamPlan, *, loops: int = 1, clearance: float = DEFAULT_SEPARATION,
    improve: bool = True,
) -> Schedule:
    """When each robot drives what, for ``loops`` rounds of every loop, so that no two meet.

    Each robot's rounds end where its loop comes least in the others' way (see
    :meth:`TeamPlan.routes`): a robot that has finished waits there, and the others pass it.
    The priority order is the one whose execution costs least (:func:`~planner.team.schedule.cost`);
    then each robot that still waits, longest waits first, is offered a **detour**: its share
    planned again by :func:`~planner.planning.mission.plan_mission` on the roadmap without the edges it
    waited to enter, kept (in :attr:`Schedule.detours`) when the team's execution then costs
    less, in passes while one keeps a detour (at most :data:`DETOUR_PASSES`). Each detour is
    tried in the best order so far; the order is searched again once the detours are chosen. A detour is a plan of the robot's share like any other, so its run
    still satisfies the share; robots that follow sketches keep their plans. ``improve=False``
    is plain prioritised planning: the first order that lets every robot finish, no detours.
    The schedule keeps the moves each move waits for (:attr:`Schedule.needs`), for the robots
    that drive it (:func:`robot_sim.team.simulate_team`).
    """
    if not (isinstance(loops, int) and not isinstance(loops, bool) and loops >= 1):
        raise PlannerError("team", "loops", f"drive each loop at least once (got {loops!r})")
    conflicts = Conflicts(roadmap, clearance)
    plans = dict(team.plans)
    best = schedule(roadmap, _routes(team, plans, loops, conflicts), conflicts=conflicts, search=improve)
    if not improve:
        return replace(best, needs=dependencies(best, conflicts))
    best_cost = cost(best, conflicts)
    for _ in range(DETOUR_PASSES):
        timing = execution(best, conflicts)
        improved = False
        for robot in sorted(timing, key=lambda r: -timing[r].waited):
            if timing[robot].waited == 0 or plans[robot].sketches:
                continue
            blocked = set(timing[robot].blocked)
            kept = [e for e in roadmap.edges if element(e.u, e.v) not in blocked]
            try:
                detour = plan_mission(roadmap.model_copy(update={"edges": kept}), team.shares[robot],
                                      start=team.robots[robot], suffix_weight=plans[robot].cost.suffix_weight)
            except NoPlanError:
                continue
            trial = prioritised(_routes(team, {**plans, robot: detour}, loops, conflicts), best.order, conflicts)
            trial_cost = cost(trial, conflicts) if trial is not None else best_cost
            if trial is not None and trial_cost < best_cost:
                plans[robot], best, best_cost, improved = detour, trial, trial_cost, True
                timing = execution(best, conflicts)
        if not improved:
            break
    if plans != team.plans:
        try:
            again = schedule(roadmap, _routes(team, plans, loops, conflicts), conflicts=conflicts)
        except NoPlanError:
            again = best
        best = min(best, again, key=lambda s: cost(s, conflicts))
    return replace(best, detours={r: p for r, p in plans.items() if p is not team.plans[r]},
                   needs=dependencies(best, conflicts))
