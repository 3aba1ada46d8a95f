"""A team of robots (planner.team, robot_sim.team, docs/team.md).

Oracles: every allocation tried by brute force (the allocation's optimality; each share is
planned by the single-robot planner, whose own optimality tests/test_plan.py checks against a
brute-force lasso search), the lasso semantics ``holds`` for every robot's share, a sampled
distance check independent of the schedule's geometry, and an asynchronous execution with random
delays for the dependencies.
"""

from __future__ import annotations

import itertools
import json
import math
import random
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import examples
from eltlvis_web.picture import team_lines
from planner.errors import NoPlanError, PlannerError
from planner.ltl.formula import conjuncts
from planner.ltl.parser import parse
from planner.ltl.semantics import holds
from planner.planning.plan import optimal_plan
from planner.roadmap import Roadmap
from planner.team import Conflicts, allocate, dependencies, plan_team, schedule, schedule_team, split_mission
from planner.team.schedule import _earliest, _Reserved, cost, element, execution
from robot_sim.team import simulate_team

ROOT = Path(__file__).resolve().parent.parent
OFFICE = ROOT / "maps" / "office" / "office.roadmap.json"


# --- Allocation ------------------------------------------------------------------------------

def brute_force(robots: list[str], tasks: list[str], cost) -> tuple[float, float]:
    best = (math.inf, math.inf)
    for owners in itertools.product(robots, repeat=len(tasks)):
        shares = {r: frozenset(t for t, o in zip(tasks, owners) if o == r) for r in robots}
        costs = [cost(r, shares[r]) for r in robots]
        best = min(best, (max(costs), sum(costs)))
    return best


def monotone_cost(seed: int, robots: list[str], tasks: list[str]):
    """A random cost that never drops when a task is added (as a share's cheapest lasso)."""
    rng = random.Random(seed)
    base = {r: rng.choice([0, 0, 1, 2]) for r in robots}
    weight = {(r, t): rng.choice([1, 2, 3, 5, 8, math.inf] if rng.random() < 0.2 else [1, 2, 3, 5, 8])
              for r in robots for t in tasks}
    shared = {frozenset(p): rng.choice([0, 0, 1, 2]) for p in itertools.combinations(tasks, 2)}

    def cost(robot: str, share: frozenset[str]) -> float:
        weights = [weight[(robot, t)] for t in share]
        if math.inf in weights:
            return math.inf
        longest = max(weights, default=0)
        pairs = sum(shared[frozenset(p)] for p in itertools.combinations(sorted(share), 2))
        return base[robot] + longest + (sum(weights) - longest) / 2 + pairs

    return cost


@settings(max_examples=examples(100), deadline=None, derandomize=True)
@given(st.integers(0, 10**6), st.integers(1, 4), st.integers(0, 6))
def test_exact_allocation_equals_brute_force(seed: int, n_robots: int, n_tasks: int) -> None:
    robots, tasks = [f"r{i}" for i in range(n_robots)], [f"t{j}" for j in range(n_tasks)]
    cost = monotone_cost(seed, robots, tasks)
    result = allocate(robots, tasks, cost)
    assert result.exact
    assert (result.max_cost, result.sum_cost) == brute_force(robots, tasks, cost)
    assert sorted(result.assignment) == sorted(tasks) if result.max_cost < math.inf else True
    assert result.lower_bound <= result.max_cost


@settings(max_examples=examples(60), deadline=None, derandomize=True)
@given(st.integers(0, 10**6), st.integers(2, 4), st.integers(1, 6))
def test_heuristic_allocation_is_between_its_bound_and_greedy(seed: int, n_robots: int, n_tasks: int) -> None:
    robots, tasks = [f"r{i}" for i in range(n_robots)], [f"t{j}" for j in range(n_tasks)]
    cost = monotone_cost(seed, robots, tasks)
    optimum = brute_force(robots, tasks, cost)
    result = allocate(robots, tasks, cost, exact_limit=0, budget=0)
    assert not result.exact
    assert result.lower_bound <= optimum[0] <= result.max_cost
    assert (result.max_cost, result.sum_cost) == (max(result.costs.values()), sum(result.costs.values()))


def test_interchangeable_robots_are_tried_once_and_the_result_is_the_same() -> None:
    robots, tasks = ["a", "b", "c"], ["t0", "t1", "t2", "t3"]
    cost = monotone_cost(7, robots, tasks)
    same = {"a": 0, "b": 0, "c": 1}
    calls: list[tuple[str, frozenset[str]]] = []

    def symmetric(robot: str, share: frozenset[str]) -> float:
        calls.append((robot, share))
        return cost("a" if same[robot] == 0 else "c", share)

    plain = allocate(robots, tasks, symmetric)
    calls_plain = len(set(calls))
    calls.clear()
    grouped = allocate(robots, tasks, symmetric, kinds=same)
    assert (grouped.max_cost, grouped.sum_cost) == (plain.max_cost, plain.sum_cost)
    assert len(set(calls)) <= calls_plain


# --- Missions and plans ----------------------------------------------------------------------

def test_rules_bind_every_robot_and_tasks_are_shared() -> None:
    tasks, rules = split_mission(parse("q0 & G F a & G !o & G (a -> X !o) & F (b & F c)"))
    assert [str(t) for t in tasks] == ["q0", "G F a", "F (b & F c)"]
    assert [str(r) for r in rules] == ["G !o", "G (a -> X !o)"]


def random_roadmap(rng: random.Random, n: int) -> Roadmap:
    """A connected roadmap on n nodes of a 3-wide grid, some labelled a, b, c, o."""
    cells = rng.sample([(x, y) for x in range(3) for y in range(3)], n)
    nodes = []
    for i, (x, y) in enumerate(cells):
        props = [f"q{i}"] + ([rng.choice("abco")] if rng.random() < 0.5 else [])
        nodes.append({"id": f"q{i}", "x": float(x), "y": float(y), "props": props})
    edges = set()
    order = list(range(n))
    for k in range(1, n):
        j = rng.choice(order[:k])
        edges.add((min(j, k), max(j, k)))
    for _ in range(rng.randint(0, n)):
        i, j = rng.sample(range(n), 2)
        edges.add((min(i, j), max(i, j)))
    return Roadmap.model_validate({"nodes": nodes, "edges": [{"u": f"q{i}", "v": f"q{j}"} for i, j in sorted(edges)]})


MISSIONS = ["G F a & G F b", "F a & F b & F c", "G F a & G F c & G !o", "F (a & F b) & G F c",
            "G F a & F b & G !o", "F a & G F b & G F c"]


def share_holds(roadmap: Roadmap, plan, formula) -> bool:
    labels = {n.id: set(n.props) for n in roadmap.nodes}
    return holds(formula, [labels[q] for q in plan.prefix], [labels[q] for q in plan.suffix])


@settings(max_examples=examples(15), deadline=None, derandomize=True)
@given(st.integers(0, 10**6), st.sampled_from(MISSIONS), st.integers(2, 3))
def test_team_mission_is_optimal_over_every_allocation(seed: int, mission: str, n_robots: int) -> None:
    rng = random.Random(seed)
    roadmap = random_roadmap(rng, rng.randint(4, 7))
    robots = {f"r{i}": s for i, s in enumerate(rng.sample(roadmap.ids, n_robots))}
    try:
        team = plan_team(roadmap, robots, formula=mission)
    except NoPlanError:
        tasks, rules = split_mission(parse(mission))
        for owners in itertools.product(robots, repeat=len(tasks)):
            with pytest.raises(NoPlanError):
                for r in robots:
                    mine = [t for t, o in zip(tasks, owners) if o == r] + rules
                    optimal_plan(roadmap, " & ".join(f"({t})" for t in mine) or "true", start=robots[r])
        return
    tasks, rules = split_mission(parse(mission))
    best = (math.inf, math.inf)
    for owners in itertools.product(robots, repeat=len(tasks)):
        costs = []
        for r in robots:
            mine = [t for t, o in zip(tasks, owners) if o == r] + rules
            try:
                costs.append(optimal_plan(roadmap, " & ".join(f"({t})" for t in mine) or "true",
                                          start=robots[r]).cost.total)
            except NoPlanError:
                costs.append(math.inf)
        best = min(best, (max(costs), sum(costs)))
    assert (team.cost.max, team.cost.sum) == pytest.approx(best)
    for task in tasks:
        owner = team.allocation[str(task)]
        assert share_holds(roadmap, team.plans[owner], task)
    for robot, plan in team.plans.items():
        assert plan.start == robots[robot]
        for rule in rules:
            assert share_holds(roadmap, plan, rule)


def test_own_tasks_and_clear_errors() -> None:
    roadmap = Roadmap.load(OFFICE)
    team = plan_team(roadmap, {"r1": "c1", "r2": "c9"}, tasks={"r1": "G F office1", "r2": "F kitchen"})
    assert team.mode == "tasks" and set(team.plans) == {"r1", "r2"}
    assert "office1" in team.plans["r1"].suffix
    with pytest.raises(PlannerError, match="start node 'nowhere'"):
        plan_team(roadmap, {"r1": "nowhere"}, formula="F office1")
    with pytest.raises(PlannerError, match="either a team mission"):
        plan_team(roadmap, {"r1": "c1"})
    with pytest.raises(NoPlanError, match="no robot can do the task F nowhere_at_all"):
        plan_team(roadmap, {"r1": "c1", "r2": "c9"}, formula="F office1 & F nowhere_at_all")
    with pytest.raises(NoPlanError, match="robot r2"):
        plan_team(roadmap, {"r1": "c1", "r2": "c9"}, tasks={"r2": "G !c9"})


def test_three_robots_share_the_office_patrol() -> None:
    roadmap = Roadmap.load(OFFICE)
    rooms = ["office1", "office2", "meeting", "lab", "kitchen", "office3", "storage", "office4"]
    mission = " & ".join(f"G F {r}" for r in rooms)
    alone = optimal_plan(roadmap, mission, start="c1")
    team = plan_team(roadmap, {"r0": "c1", "r1": "c5", "r2": "c9"}, formula=mission)
    assert max(p.cost.suffix for p in team.plans.values()) <= 0.5 * alone.cost.suffix
    assert sorted(team.allocation) == sorted(str(c) for c in conjuncts(parse(mission)))


# --- Schedules -------------------------------------------------------------------------------

def grid(n: int) -> Roadmap:
    nodes = [{"id": f"g{x}_{y}", "x": float(x), "y": float(y)} for x in range(n) for y in range(n)]
    edges = [{"u": f"g{x}_{y}", "v": f"g{x + 1}_{y}"} for x in range(n - 1) for y in range(n)]
    edges += [{"u": f"g{x}_{y}", "v": f"g{x}_{y + 1}"} for x in range(n) for y in range(n - 1)]
    edges += [{"u": f"g{x}_{y}", "v": f"g{x + 1}_{y + 1}"} for x in range(n - 1) for y in range(n - 1)]
    return Roadmap.model_validate({"nodes": nodes, "edges": edges})


def random_routes(rng: random.Random, roadmap: Roadmap, count: int) -> dict[str, list[str]]:
    graph = roadmap.graph()
    routes = {}
    for i, start in enumerate(rng.sample(roadmap.ids, count)):
        route = [start]
        for _ in range(rng.randint(0, 10)):
            route.append(rng.choice([route[-1], *graph.neighbors(route[-1])]))
        routes[f"r{i}"] = route
    return routes


def sampled_gap(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    """Least distance between two segments by dense sampling (independent of segment_gap)."""
    s = np.linspace(0, 1, 41)
    pa = np.stack([a[0] + s * (a[2] - a[0]), a[1] + s * (a[3] - a[1])], axis=1)
    pb = np.stack([b[0] + s * (b[2] - b[0]), b[1] + s * (b[3] - b[1])], axis=1)
    return float(np.min(np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=2)))


def collapsed(path) -> list[str]:
    return [n for i, n in enumerate(path) if i == 0 or path[i - 1] != n]


def assert_apart(roadmap: Roadmap, plan, clearance: float) -> None:
    """At every step, what any two robots cover keeps the clearance (dense sampling)."""
    where = {n.id: (n.x, n.y) for n in roadmap.nodes}
    for t in range(plan.steps + 1):
        for a, b in itertools.combinations(plan.positions, 2):
            seg_a = (*where[plan.at(a, t)], *where[plan.at(a, t + 1)])
            seg_b = (*where[plan.at(b, t)], *where[plan.at(b, t + 1)])
            assert sampled_gap(seg_a, seg_b) >= clearance - 0.03, (t, a, b)


def assert_executes(roadmap: Roadmap, plan, clearance: float, rng: random.Random) -> None:
    """Robots run the dependencies asynchronously, each move taking a random time: at every
    moment, what the robots hold (a node, or the edge they are on) keeps the clearance, and
    every robot finishes."""
    needs = dependencies(plan, Conflicts(roadmap, clearance))
    where = {n.id: (n.x, n.y) for n in roadmap.nodes}
    done = {r: 0 for r in plan.positions}
    moving: dict[str, float] = {}
    clock = 0.0
    for _ in range(10_000):
        for r, path in plan.positions.items():
            while done[r] < len(path) - 1 and r not in moving and path[done[r]] == path[done[r] + 1]:
                done[r] += 1
            if r not in moving and done[r] < len(path) - 1:
                if all(done[o] > s for o, s in needs[(r, done[r])]):
                    moving[r] = clock + rng.uniform(0.1, 3.0)
        held = {}
        for r, path in plan.positions.items():
            k = min(done[r], len(path) - 1)
            nxt = path[k + 1] if r in moving else path[k]
            held[r] = (*where[path[k]], *where[nxt])
        for a, b in itertools.combinations(held, 2):
            assert sampled_gap(held[a], held[b]) >= clearance - 0.03
        if not moving:
            break
        r = min(moving, key=moving.get)
        clock = moving.pop(r)
        done[r] += 1
    assert all(done[r] >= len(p) - 1 for r, p in plan.positions.items())


@settings(max_examples=examples(80), deadline=None, derandomize=True)
@given(st.integers(0, 10**6), st.integers(2, 4))
def test_scheduled_robots_never_come_too_close(seed: int, count: int) -> None:
    rng = random.Random(seed)
    roadmap = grid(4)
    routes = random_routes(rng, roadmap, count)
    clearance = 0.6
    try:
        plan = schedule(roadmap, routes, clearance=clearance)
    except NoPlanError:
        return
    for robot, path in plan.positions.items():
        assert collapsed(path) == collapsed(routes[robot])
    assert_apart(roadmap, plan, clearance)


@settings(max_examples=examples(60), deadline=None, derandomize=True)
@given(st.integers(0, 10**6), st.integers(2, 4))
def test_execution_with_random_delays_keeps_apart_and_never_deadlocks(seed: int, count: int) -> None:
    rng = random.Random(seed)
    roadmap = grid(4)
    clearance = 0.6
    try:
        plan = schedule(roadmap, random_routes(rng, roadmap, count), clearance=clearance)
    except NoPlanError:
        return
    assert_executes(roadmap, plan, clearance, rng)


def earliest_by_search(route: list[str], busy: dict, parked: dict) -> int | None:
    """The earliest step at which a robot can have driven ``route`` and stay on its last node
    for good, by breadth-first search over (route position, step): the oracle of ``_earliest``."""
    def free(e, t):
        return t not in busy.get(e, ()) and t < parked.get(e, math.inf)

    end = len(route) - 1
    frontier = {0}
    last = max((max(steps) for steps in busy.values() if steps), default=-1)
    for t in range(last + 2 * len(route) + 3):
        if end in frontier and (route[end],) not in parked and t > max(busy.get((route[end],), {-1})):
            return t
        following = {k for k in frontier if free((route[k],), t)}
        following |= {k + 1 for k in frontier if k < end and free(element(route[k], route[k + 1]), t)}
        frontier = following
        if not frontier:
            return None
    return None


@settings(max_examples=examples(100), deadline=None, derandomize=True)
@given(st.integers(0, 10**6), st.integers(2, 5))
def test_earliest_paths_are_those_of_a_breadth_first_search(seed: int, count: int) -> None:
    """Robots placed one after another: each one's path finishes exactly when the search over
    every (position, step) says it can, keeps its route, and covers only what is free."""
    rng = random.Random(seed)
    roadmap = grid(4)
    conflicts = Conflicts(roadmap, 0.6)
    reserved = _Reserved(conflicts)
    busy: dict = defaultdict(set)
    parked: dict = {}
    for route in random_routes(rng, roadmap, count).values():
        path = _earliest(route, reserved)
        expected = earliest_by_search(route, busy, parked)
        assert (path is None) == (expected is None)
        if path is None:
            return
        assert len(path) - 1 == expected and collapsed(path) == collapsed(route)
        for t in range(len(path) - 1):
            covered = element(path[t], path[t + 1])
            assert t not in busy.get(covered, ()) and t < parked.get(covered, math.inf)
        reserved.add(path)
        for t in range(len(path) - 1):
            for e in conflicts.near(element(path[t], path[t + 1])):
                busy[e].add(t)
        for e in conflicts.near((path[-1],)):
            parked[e] = min(parked.get(e, len(path) - 1), len(path) - 1)


def patrol_team(rng: random.Random, roadmap: Roadmap, count: int) -> tuple[dict[str, str], dict[str, str]]:
    """``count`` robots on random nodes, each with its own patrol of two other random nodes."""
    places = rng.sample(roadmap.ids, 3 * count)
    robots = {f"r{i}": places[i] for i in range(count)}
    tasks = {f"r{i}": f"G F {places[count + 2 * i]} & G F {places[count + 2 * i + 1]}" for i in range(count)}
    return robots, tasks


def driven(plan, path, loops: int) -> bool:
    """Whether ``path`` (waits collapsed) is the plan's prefix and ``loops`` rounds of its loop, cut
    at one of the loop's nodes (where the rounds end)."""
    loop = list(plan.suffix)
    return any(collapsed(path) == collapsed(list(plan.prefix) + loop[:k] + (loop[k:] + loop[:k]) * loops
                                            + [(loop[k:] + loop[:k])[0]])
               for k in range(len(loop)))


def check_team_schedule(roadmap: Roadmap, robots: dict[str, str], tasks: dict[str, str], rng: random.Random) -> None:
    """Every robot drives its plan or its detour, each detour starts where the robot does and its
    run satisfies the robot's share (``holds``), the schedule keeps the clearance (sampled) and
    executes with random delays to the end, and it costs no more than plain prioritised planning."""
    clearance, loops = 0.6, 2
    team = plan_team(roadmap, robots, tasks=tasks)
    try:
        plain = schedule_team(roadmap, team, loops=loops, clearance=clearance, improve=False)
    except NoPlanError:
        return
    plan = schedule_team(roadmap, team, loops=loops, clearance=clearance)
    conflicts = Conflicts(roadmap, clearance)
    assert cost(plan, conflicts) <= cost(plain, conflicts)
    for robot, path in plan.positions.items():
        mine = plan.detours.get(robot, team.plans[robot])
        assert mine.start == robots[robot]
        assert share_holds(roadmap, mine, parse(team.shares[robot]))
        assert driven(mine, path, loops), robot
    assert_apart(roadmap, plan, clearance)
    assert_executes(roadmap, plan, clearance, rng)


@settings(max_examples=examples(40), deadline=None, derandomize=True)
@given(st.integers(0, 10**6), st.integers(2, 3))
def test_team_schedules_with_detours_keep_every_guarantee(seed: int, count: int) -> None:
    """Own patrols on a grid whose robots cross (every order tried, detours offered)."""
    rng = random.Random(seed)
    roadmap = grid(4)
    check_team_schedule(roadmap, *patrol_team(rng, roadmap, count), rng)


def test_six_robots_climb_from_the_first_order_and_keep_every_guarantee() -> None:
    """Six crossing patrols on a 5 × 5 grid: past five robots the orders are improved by pairwise
    swaps from the first that finishes, and detours are offered; the guarantees hold all the same."""
    rng = random.Random(1)
    roadmap = grid(5)
    check_team_schedule(roadmap, *patrol_team(rng, roadmap, 6), rng)


def test_a_robot_that_would_wait_long_takes_a_detour() -> None:
    """Two patrols cross on the grid: plain prioritised planning makes the robots wait 7.8 m of
    driving, the detour drives around and they wait 2.8 m; the detour's run satisfies its
    share, and driven in pymunk no robot touches another and every share is kept."""
    roadmap = grid(4)
    robots, tasks = patrol_team(random.Random(38), roadmap, 2)
    team = plan_team(roadmap, robots, tasks=tasks)
    conflicts = Conflicts(roadmap, 0.40)
    plain = schedule_team(roadmap, team, loops=2, clearance=0.40, improve=False)
    plan = schedule_team(roadmap, team, loops=2, clearance=0.40)
    assert plan.detours and cost(plan, conflicts) < cost(plain, conflicts)
    for robot, detour in plan.detours.items():
        assert (detour.prefix, detour.suffix) != (team.plans[robot].prefix, team.plans[robot].suffix)
        assert share_holds(roadmap, detour, parse(team.shares[robot]))
    assert sum(t.waited for t in execution(plain, conflicts).values()) == pytest.approx(7.828, abs=1e-3)
    assert sum(t.waited for t in execution(plan, conflicts).values()) == pytest.approx(2.828, abs=1e-3)
    run = simulate_team(roadmap, team, schedule_team(roadmap, team, loops=2))
    assert run.robot_contacts == 0 and run.finished and run.detours.keys() == plan.detours.keys()
    assert any("took a detour" in line for line in team_lines(team, run))
    for robot, result in run.runs.items():
        assert result.route == tuple(collapsed(plan.positions[robot]))
        assert result.verdict.satisfied and all(status.status != "violated" for status in result.progress)


def test_four_robots_on_the_office_wait_a_small_fraction_of_plain_prioritised_planning() -> None:
    """The office patrol with 4 robots: plain prioritised planning makes the robot from c3 wait
    for the others' rounds in the corridor; choosing the order leaves a few metres of waiting."""
    roadmap = Roadmap.load(OFFICE)
    rooms = ["office1", "office2", "meeting", "lab", "kitchen", "office3", "storage", "office4"]
    team = plan_team(roadmap, {"r0": "c1", "r1": "c5", "r2": "c9", "r3": "c3"},
                     formula=" & ".join(f"G F {r}" for r in rooms))
    conflicts = Conflicts(roadmap, 0.40)
    waits = {}
    for improve in (False, True):
        plan = schedule_team(roadmap, team, loops=5, clearance=0.40, improve=improve)
        assert_apart(roadmap, plan, 0.40)
        waits[improve] = sum(t.waited for t in execution(plan, conflicts).values())
    assert waits[True] <= 0.1 * waits[False]


def test_a_robot_that_cannot_finish_moves_ahead_of_the_robot_that_stops_it() -> None:
    """Six robots (past trying every order): a, longest route first, drives the line q0 → q3 while b
    must leave q3 for the siding s against it; b cannot in that order, so it is moved ahead of a
    and a waits instead. The four others stand far away."""
    line = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": i, "y": 0} for i in range(4)]
                                   + [{"id": "s", "x": 1, "y": 1}]
                                   + [{"id": f"far{i}", "x": 10 + 2 * i, "y": 0} for i in range(4)],
                                   "edges": [{"u": f"q{i}", "v": f"q{i + 1}"} for i in range(3)]
                                   + [{"u": "q1", "v": "s"}]})
    routes = {"a": ["q0", "q1", "q2", "q3"], "b": ["q3", "q2", "q1", "s"]}
    routes |= {f"o{i}": [f"far{i}"] for i in range(4)}
    plan = schedule(line, routes, clearance=0.5)
    assert plan.order.index("b") < plan.order.index("a")
    assert plan.positions["b"] == ("q3", "q2", "q1", "s")
    assert collapsed(plan.positions["a"]) == routes["a"] and len(plan.positions["a"]) > 4
    assert_apart(line, plan, 0.5)


def test_robots_that_start_too_close_are_refused() -> None:
    roadmap = grid(3)
    with pytest.raises(NoPlanError, match="start 1.00 m apart"):
        schedule(roadmap, {"a": ["g0_0"], "b": ["g1_0"]}, clearance=1.5)


# --- Simulation and command line -------------------------------------------------------------

def test_simulated_team_on_the_office_has_no_contacts() -> None:
    roadmap = Roadmap.load(OFFICE)
    from planner.maps import load_map

    occupancy = load_map(ROOT / "maps" / "office" / "office.yaml")
    team = plan_team(roadmap, {"r0": "c1", "r1": "c9"}, formula="G F office1 & G F kitchen & G F office4")
    run = simulate_team(roadmap, team, schedule_team(roadmap, team, loops=1), occupancy_map=occupancy)
    assert run.finished and not run.stalled
    assert run.robot_contacts == 0 and run.wall_contacts == 0
    for robot, result in run.runs.items():
        assert result.verdict.satisfied, robot
        assert result.reached == result.route


def eltlvis(*argv: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "eltlvis_web.cli", *argv], capture_output=True, text=True,
                          timeout=300, check=False)


def test_eltlvis_team_prints_the_allocation() -> None:
    out = eltlvis("team", str(OFFICE), "--robot", "r1=c1", "--robot", "r2=c9",
                  "--formula", "G F office1 & G F office4 & G !storage")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["allocation"] == {"G F office1": "r1", "G F office4": "r2"}
    assert data["rules"] == ["G !storage"]
    assert data["shares"]["r1"] == "G F office1 & G !storage"
    assert set(data["plans"]) == {"r1", "r2"} and data["cost"]["exact"]


@pytest.mark.slow
def test_eltlvis_team_simulates_and_refuses_bad_robots(tmp_path: Path) -> None:
    line = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": float(i), "y": 0.0} for i in range(4)]
                                   + [{"id": "s", "x": 1.0, "y": 1.0}],
                                   "edges": [{"u": f"q{i}", "v": f"q{i + 1}"} for i in range(3)] + [{"u": "q1", "v": "s"}]})
    line.save(tmp_path / "line.roadmap.json")
    out = eltlvis("team", str(tmp_path / "line.roadmap.json"), "--robot", "a=q0", "--robot", "b=q3",
                  "--task", "a=F q3", "--task", "b=F s", "--simulate")
    assert out.returncode == 0, out.stderr
    simulation = json.loads(out.stdout)["simulation"]
    assert simulation["robot_contacts"] == 0 and simulation["finished"]
    assert simulation["robots"]["a"]["reached"][-1] == "q3" and simulation["robots"]["b"]["reached"][-1] == "s"
    bad = eltlvis("team", str(OFFICE), "--robot", "r1", "--formula", "F office1")
    assert bad.returncode == 2 and bad.stderr.startswith("error: --robot: 'r1': write NAME=VALUE")


@settings(max_examples=examples(6), deadline=None, derandomize=True)
@given(st.integers(0, 10**6), st.integers(2, 3))
def test_simulated_random_teams_never_touch_and_all_finish(seed: int, count: int) -> None:
    """Random own patrols on a 4 × 4 grid (1 m apart, diagonals), robots on random nodes, two
    rounds driven in pymunk (detours among them): no robot touches another, every robot reaches
    its route's nodes, and no conjunct of its share is violated."""
    rng = random.Random(seed)
    roadmap = grid(4)
    robots, tasks = patrol_team(rng, roadmap, count)
    team = plan_team(roadmap, robots, tasks=tasks)
    try:
        run = simulate_team(roadmap, team, schedule_team(roadmap, team, loops=2), seed=seed)
    except NoPlanError:
        return
    assert run.robot_contacts == 0
    assert run.finished and not run.stalled
    for result in run.runs.values():
        assert result.reached == result.route and result.verdict.satisfied
        assert all(status.status != "violated" for status in result.progress)


def test_a_robots_sketch_is_followed_in_its_share(tmp_path: Path) -> None:
    """A sketch belongs to one robot: r1's task F c2 follows r1's sketch c1 → c9 → c2; r2 has none."""
    roadmap = Roadmap.load(OFFICE)
    where = {n.id: (n.x, n.y) for n in roadmap.nodes}
    stroke = [where[q] for q in ("c1", "c9", "c2")]
    plain = plan_team(roadmap, {"r1": "c1", "r2": "c5"}, tasks={"r1": "F c2"})
    sketched = plan_team(roadmap, {"r1": "c1", "r2": "c5"}, tasks={"r1": "F c2"}, sketches={"r1": [stroke]})
    assert sketched.plans["r1"].sketches and sketched.plans["r1"].sketches[0].status == "followed"
    assert not plain.plans["r1"].sketches and not sketched.plans["r2"].sketches
    (tmp_path / "s.json").write_text(json.dumps({"format": "eltlvis-sketch", "version": 1,
                                                 "points": [list(p) for p in stroke]}))
    out = eltlvis("team", str(OFFICE), "--robot", "r1=c1", "--robot", "r2=c5", "--task", "r1=F c2",
                  "--sketch", f"r1={tmp_path / 's.json'}")
    assert out.returncode == 0, out.stderr
    with pytest.raises(PlannerError, match="sketches of r9"):
        plan_team(roadmap, {"r1": "c1"}, tasks={"r1": "F c2"}, sketches={"r9": [stroke]})
