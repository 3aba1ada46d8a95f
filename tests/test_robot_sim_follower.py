"""The follower: the plan as stops, and pure pursuit's commands."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import examples
from planner.errors import RoadmapError
from planner.planning.plan import Cost, Plan
from planner.roadmap import Roadmap
from robot_sim.follower import Pursuit, Stop, arrival_speed, pursuit, stops, turn_at, wrap

ROADMAP = Roadmap.model_validate({
    "format": "eltlvis-roadmap", "version": 1,
    "nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 1, "y": 0}, {"id": "c", "x": 1, "y": 1}],
    "edges": [{"u": "a", "v": "b"}, {"u": "b", "v": "c"}]})


def plan(prefix: list[str], suffix: list[str], start: str = "a") -> Plan:
    return Plan(formula="", start=start, prefix=prefix, suffix=suffix, cost=Cost(prefix=0, suffix=0, total=0))


def test_stops_drive_prefix_then_closed_suffix_loops_with_waits() -> None:
    s = stops(ROADMAP, plan(["a", "b"], ["c", "c", "b"]), loops=2, wait=1.5)
    assert [x.node for x in s] == ["a", "b", "c", "c", "b", "c", "c", "b", "c"]
    assert [x.wait for x in s] == [0, 0, 0, 1.5, 0, 0, 1.5, 0, 0]
    assert (s[2].x, s[2].y) == (1, 1)


def test_a_one_node_suffix_is_waiting_there() -> None:
    s = stops(ROADMAP, plan(["a"], ["b"]), loops=2)  # a, b, b, then the loop closes back to b
    assert [(x.node, x.wait) for x in s] == [("a", 0), ("b", 0), ("b", 1.0), ("b", 1.0)]


@pytest.mark.parametrize("prefix, suffix, start, where", [
    (["a", "z"], ["b"], "a", "plan prefix[1]"),
    (["a"], ["b", "q9"], "a", "plan suffix[1]"),
    (["a"], ["b"], "nowhere", "plan start"),
])
def test_unknown_nodes_are_named_by_their_place_in_the_plan(prefix, suffix, start, where) -> None:
    with pytest.raises(RoadmapError) as info:
        stops(ROADMAP, plan(prefix, suffix, start))
    assert info.value.where == where and "not in the roadmap" in info.value.why


def test_loops_must_be_positive() -> None:
    with pytest.raises(RoadmapError, match="at least once"):
        stops(ROADMAP, plan(["a"], ["b"]), loops=0)


coords = st.floats(-5, 5, allow_nan=False)


@settings(max_examples=examples(300), deadline=None)
@given(coords, coords, st.floats(-10, 10), coords, coords, coords, coords, st.floats(0, math.pi))
def test_pursuit_commands_are_within_limits_and_turn_toward_the_path(x, y, th, sx, sy, gx, gy, turn) -> None:
    params = Pursuit()
    v, w = pursuit((x, y, th), (sx, sy), (gx, gy), turn, params)
    assert 0 <= v <= params.max_speed and abs(w) <= params.max_turn_rate + 1e-12
    if math.hypot(gx - x, gy - y) > 1e-6 and (v, w) != (0.0, 0.0) and abs(w) > 1e-9:
        # the turn has the sign of the heading error toward the look-ahead point, and the robot only
        # drives forward when that error is at most the turn-in-place threshold
        length = math.hypot(gx - sx, gy - sy)
        if length > 1e-9:
            ux, uy = (gx - sx) / length, (gy - sy) / length
            along = max(0.0, min(length, (x - sx) * ux + (y - sy) * uy))
            ahead = min(length, along + params.lookahead)
            lx, ly = sx + ux * ahead, sy + uy * ahead
        else:
            lx, ly = gx, gy
        alpha = wrap(math.atan2(ly - y, lx - x) - th)
        assert math.copysign(1, w) == math.copysign(1, alpha)
        assert v == 0 or abs(alpha) <= params.turn_in_place


def test_pursuit_slows_before_a_stop_but_not_before_a_straight_pass() -> None:
    params = Pursuit()
    near_stop = pursuit((0.9, 0.0, 0.0), (0.0, 0.0), (1.0, 0.0), math.pi, params)
    near_pass = pursuit((0.9, 0.0, 0.0), (0.0, 0.0), (1.0, 0.0), 0.0, params)
    assert near_stop[0] < 0.35 < near_pass[0] == params.max_speed
    # braking profile: never faster than what braking at `braking` m/s² can stop in time
    for d in (0.5, 0.2, 0.05):
        v, _ = pursuit((1.0 - d, 0.0, 0.0), (0.0, 0.0), (1.0, 0.0), math.pi, params)
        assert v <= max(params.min_speed, math.sqrt(2 * params.braking * d)) + 1e-12


def test_arrival_speed_and_turns() -> None:
    p = Pursuit()
    assert arrival_speed(0.0, p) == p.max_speed
    assert arrival_speed(p.turn_in_place, p) == 0 == arrival_speed(math.pi, p)
    s = [Stop("a", 0, 0), Stop("b", 1, 0), Stop("c", 2, 0), Stop("d", 2, 1), Stop("d", 2, 1, wait=1)]
    assert turn_at(s, 1) == 0.0
    assert math.isclose(turn_at(s, 2), math.pi / 2)
    assert turn_at(s, 3) == math.pi == turn_at(s, 4)


@settings(max_examples=examples(200), deadline=None)
@given(st.floats(-100, 100))
def test_wrap_is_in_range_and_equivalent(a: float) -> None:
    b = wrap(a)
    assert -math.pi < b <= math.pi + 1e-12
    assert math.isclose(math.cos(a), math.cos(b), abs_tol=1e-9) and math.isclose(math.sin(a), math.sin(b), abs_tol=1e-9)


def test_from_rest_the_robot_faces_the_leg_before_it_drives_but_steers_while_moving() -> None:
    params = Pursuit()
    slightly_off = (0.0, 0.0, 0.2)  # 11° off a leg along the x axis: below the turn-in-place angle
    assert params.align < 0.2 < params.turn_in_place
    v, w = pursuit(slightly_off, (0.0, 0.0), (2.0, 0.0), 0.0, params, speed=0.0)
    assert v == 0.0 and w < 0
    v, w = pursuit(slightly_off, (0.0, 0.0), (2.0, 0.0), 0.0, params, speed=0.4)
    assert v > 0 and w < 0


def test_the_robot_arrives_at_the_arrival_speed_where_the_node_counts_as_reached() -> None:
    params = Pursuit()
    at_tolerance = (1.0 - params.tolerance, 0.0, 0.0)
    v, _ = pursuit(at_tolerance, (0.0, 0.0), (1.0, 0.0), math.pi, params, speed=0.1)
    assert v == params.min_speed  # a stop: crawling, not sweeping through
    v, _ = pursuit(at_tolerance, (0.0, 0.0), (1.0, 0.0), 0.0, params, speed=0.5)
    assert math.isclose(v, arrival_speed(0.0, params))
