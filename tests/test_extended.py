"""The extended planner (docs/design/algorithms.md §6, docs/extended.md): scenarios on a ring roadmap with a
chord, the constrained BMP against enumeration, and random roadmaps, formulas and sketches."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, event, given, settings
from hypothesis import strategies as st
from conftest import examples
from ltl_strategies import formulas
from test_product import PROPS, roadmaps

from eltlvis_web.cli import main
from planner.errors import NoPlanError, PlannerError, SketchError
from planner.planning.extended import Segments, aligned_cwpd, closest_walk, constrained_bmp, loop_start, plan_with_sketches
from planner.planning.laps import Laps
from planner.ltl.parser import parse
from planner.ltl.semantics import holds
from planner.planning.plan import Plan, optimal_plan
from planner.roadmap import Roadmap
from planner.sketch import Match, Sketch, cwpd, match_sketch
from planner.planning.ts import TransitionSystem
from planner.planning.walk_reader import WalkReader

# --- the ring: q0..q7 on a circle of radius 2, and a chord q0 - q4 (4 m; the ring's half is 6.1 m)

RADIUS = 2.0
RING = Roadmap.model_validate({
    "nodes": [{"id": f"q{i}", "x": RADIUS * math.cos(i * math.pi / 4), "y": RADIUS * math.sin(i * math.pi / 4)}
              for i in range(8)],
    "edges": [{"u": f"q{i}", "v": f"q{(i + 1) % 8}"} for i in range(8)] + [{"u": "q0", "v": "q4"}],
    "start": "q0",
})
DISTANCE = 0.8


def arc(first: int, last: int, per_edge: int = 10) -> list[tuple[float, float]]:
    """A stroke along the ring from node ``first`` to node ``last`` (counter-clockwise), a little
    outside it, its ends a little short of the nodes (so no end sample lies on the chord)."""
    steps = (last - first) * per_edge
    return [((RADIUS + 0.05) * math.cos(a), (RADIUS + 0.05) * math.sin(a))
            for a in np.linspace(first * math.pi / 4 + 0.05, last * math.pi / 4 - 0.05, steps + 1)]


def collapse(walk: list[str]) -> list[str]:
    return [q for i, q in enumerate(walk) if i == 0 or q != walk[i - 1]]


def labels(roadmap: Roadmap, walk: list[str]) -> list[frozenset[str]]:
    return [frozenset(roadmap.node(q).props) for q in walk]


def check_run(roadmap: Roadmap, formula: str, plan: Plan) -> None:
    """The plan is a walk from the start that satisfies the formula, and its cost is its real cost."""
    ts = TransitionSystem.from_roadmap(roadmap, plan.start)
    run = plan.prefix + plan.suffix + plan.suffix[:1]
    assert run[0] == plan.start
    for a, b in zip(run, run[1:]):
        assert a == b or b in roadmap.graph()[a]
    assert holds(parse(formula), labels(roadmap, plan.prefix), labels(roadmap, plan.suffix))
    prefix_cost = ts.walk_cost(plan.prefix + plan.suffix[:1])
    suffix_cost = ts.walk_cost(plan.suffix + plan.suffix[:1])
    assert plan.cost.prefix == pytest.approx(prefix_cost)
    assert plan.cost.suffix == pytest.approx(suffix_cost)
    assert plan.cost.total == pytest.approx(prefix_cost + plan.cost.suffix_weight * suffix_cost)


def driven(plan: Plan, walk: list[str]) -> bool:
    """Whether the run passes the places of ``walk`` one after the other (waits aside)."""
    run = collapse(plan.prefix + plan.suffix * (len(walk) + 2))
    want = collapse(walk)
    return any(run[i : i + len(want)] == want for i in range(len(run)))


def test_a_sketch_the_long_way_round_is_followed_although_the_chord_is_shorter() -> None:
    plain = optimal_plan(RING, "F q4")
    assert plain.prefix == ["q0"] and plain.cost.total == pytest.approx(4.0)
    plan = plan_with_sketches(RING, "F q4", [arc(0, 4)], distance=DISTANCE)
    check_run(RING, "F q4", plan)
    (report,) = plan.sketches
    assert report.status == "followed" and report.reason == ""
    assert report.bmp == report.used == ["q0", "q1", "q2", "q3", "q4"]
    assert report.cwpd_used == report.cwpd_drawn
    assert plan.prefix == ["q0", "q1", "q2", "q3"] and plan.suffix == ["q4"]
    assert plan.cost.total == pytest.approx(4 * 2 * RADIUS * math.sin(math.pi / 8))


def least_cwpd_avoiding(ts: TransitionSystem, samples: np.ndarray, start: int, avoid: int) -> float:
    """Enumeration (branch and bound): the least CWPD of walks of len(samples) nodes from
    ``start`` that never enter ``avoid``, with the CWPD of Eq. 1 computed from scratch."""

    def dist(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
        d = b - a
        t = 0.0 if not d.any() else min(1.0, max(0.0, float((p - a) @ d / (d @ d))))
        return float(np.hypot(*(p - a - t * d)))

    best = math.inf

    def extend(node: int, left: int, total: float, i: int) -> None:
        nonlocal best
        if total >= best:
            return
        if i == len(samples):
            best = total
            return
        for nxt in [node] + ts.neighbors(node).tolist():
            if nxt != avoid:
                came = left if nxt == node else node
                extend(nxt, came, total + dist(samples[i], ts.pos[came], ts.pos[nxt]), i + 1)

    extend(start, start, 0.0, 1)
    return best


def test_a_sketch_through_a_forbidden_node_is_adjusted_to_the_closest_allowed_walk() -> None:
    formula = "F q4 & G !q2"
    plan = plan_with_sketches(RING, formula, [arc(0, 4)], distance=DISTANCE)
    check_run(RING, formula, plan)
    (report,) = plan.sketches
    assert report.status == "adjusted"
    assert report.reason == "q2 must be avoided: G !q2"
    assert "q2" in report.bmp and "q2" not in report.used
    assert driven(plan, report.used)
    ts = TransitionSystem.from_roadmap(RING)
    samples = np.array(report.samples)
    assert report.cwpd_used == pytest.approx(least_cwpd_avoiding(ts, samples, ts.index["q0"], ts.index["q2"]))
    assert report.cwpd_used > report.cwpd_drawn


def test_the_paper_method_falls_back_to_the_cheapest_allowed_walk() -> None:
    formula = "F q4 & G !q2"
    plan = plan_with_sketches(RING, formula, [arc(0, 4)], distance=DISTANCE, method="paper")
    check_run(RING, formula, plan)
    (report,) = plan.sketches
    assert report.status == "adjusted" and report.used == ["q0", "q4"]
    assert report.reason == "q2 must be avoided: G !q2"
    ts = TransitionSystem.from_roadmap(RING)
    assert report.cwpd_used == pytest.approx(aligned_cwpd(ts, np.array(report.samples), [0, 4]))


def test_no_sketches_gives_the_plain_optimal_plan() -> None:
    for formula in ("F q4", "G F q3 & G F q6", "F q4 & G !q2", "q0 & X q7 & F G q5"):
        plain = optimal_plan(RING, formula)
        plan = plan_with_sketches(RING, formula, [])
        assert plan.cost.total == pytest.approx(plain.cost.total)
        assert (plan.prefix, plan.suffix, plan.sketches) == (plain.prefix, plain.suffix, [])


def test_a_cyclic_sketch_is_the_loop_of_a_recurring_mission() -> None:
    # Without the sketch: drive the chord to q4 and stay. The loop drawn round the whole ring
    # visits q4 halfway, inside the macro transition: it must still count as visiting q4.
    formula = "G F q4"
    assert optimal_plan(RING, formula).suffix == ["q4"]
    loop = arc(0, 8)
    plan = plan_with_sketches(RING, formula, [loop], distance=DISTANCE)
    check_run(RING, formula, plan)
    (report,) = plan.sketches
    assert report.status == "followed" and report.bmp == [f"q{i}" for i in range(8)] + ["q0"]
    assert plan.prefix == [] and plan.suffix == [f"q{i}" for i in range(8)]


def test_a_loop_the_run_passes_is_driven_every_round() -> None:
    # `F q4` only needs the chord; the loop q4 → q5 → … → q0 → q4 (back along the chord) starts
    # where the run stays, so the run drives it for ever instead of waiting at q4.
    back = [(x, 0.1) for x in np.linspace(1.9, -1.7, 40)]
    plan = plan_with_sketches(RING, "F q4", [arc(4, 8) + back], distance=DISTANCE)
    check_run(RING, "F q4", plan)
    (report,) = plan.sketches
    assert report.status == "followed" and report.bmp == ["q4", "q5", "q6", "q7", "q0", "q4"]
    assert plan.prefix == [] and plan.suffix == ["q0", "q4", "q5", "q6", "q7"]


# --- "go there, then go round": the report's experiment 2 on the lab roadmap --------------------

ROOT = Path(__file__).resolve().parent.parent
LAB = Roadmap.load(ROOT / "maps" / "lab" / "lab.roadmap.json")
EXPERIMENT2 = "q0 && G F (q1 && F q2)"
BOX = ["q1", "q4", "q2", "q3", "q1"]


def experiment2_stroke() -> list[list[float]]:
    """The stroke of examples/lab-experiment2.json: q0 up to q1, then round the box back to q1."""
    session = json.loads((ROOT / "examples" / "lab-experiment2.json").read_text())
    (action,) = [a for a in session["actions"] if a["do"] == "sketch"]
    return action["points"]


def through(roadmap: Roadmap, nodes: list[str], step: float = 0.05) -> list[tuple[float, float]]:
    """A stroke through the places of ``nodes``, 3 cm beside the roadmap's edges."""
    pts = [np.array([roadmap.node(q).x + 0.03, roadmap.node(q).y + 0.03]) for q in nodes]
    out = [pts[0]]
    for a, b in zip(pts, pts[1:]):
        k = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        out.extend(a + (b - a) * t for t in np.linspace(0, 1, k + 1)[1:])
    return [tuple(p) for p in np.array(out).tolist()]


def every_round(plan: Plan, walk: list[str]) -> bool:
    """Whether the lasso's loop, repeated, drives the places of ``walk`` one after the other."""
    run = collapse(plan.suffix * (len(walk) + 2))
    want = collapse(walk)
    return any(run[i : i + len(want)] == want for i in range(len(run)))


def test_experiment2_drives_the_sketch_once_then_its_loop_every_round() -> None:
    ts = TransitionSystem.from_roadmap(LAB)
    match = match_sketch(ts, experiment2_stroke(), distance=0.2)
    assert list(match.nodes) == ["q0", *BOX]
    plan = plan_with_sketches(LAB, EXPERIMENT2, [match])
    check_run(LAB, EXPERIMENT2, plan)
    run = plan.prefix + plan.suffix * 3
    assert collapse(run)[: len(match.nodes)] == list(match.nodes)  # the sketch, once, from the start
    assert plan.prefix == ["q0"] and plan.suffix == BOX[:-1]  # then only its closed part
    assert plan.cost.suffix == pytest.approx(ts.walk_cost(BOX))  # the real cost, not the search's
    assert plan.cost.prefix == pytest.approx(ts.walk_cost(["q0", "q1"]))
    (report,) = plan.sketches
    assert report.status == "followed" and report.used == report.bmp == list(match.nodes)
    assert report.cwpd_used == report.cwpd_drawn
    assert report.reason == "driven once, then its loop q1 q4 q2 q3 q1 every round"
    # Without the closed loop the run went back to q0 every round (6.03 m); now it does not.
    assert plan.cost.total < ts.walk_cost(["q0", *BOX, "q0"])
    for weight in (0.25, 4.0):
        weighted = plan_with_sketches(LAB, EXPERIMENT2, [match], suffix_weight=weight)
        assert (weighted.prefix, weighted.suffix) == (plan.prefix, plan.suffix)


def test_the_closed_loop_alone_when_the_run_does_not_need_the_lead_in() -> None:
    # The robot starts at q1, on the loop: the lead-in from q0 is of no use, the loop is driven.
    formula = "G F (q1 && F q2)"
    lab = LAB.replace(start="q1")
    plan = plan_with_sketches(lab, formula, [experiment2_stroke()], distance=0.2)
    check_run(lab, formula, plan)
    assert plan.prefix == [] and every_round(plan, BOX) and len(plan.suffix) == len(BOX) - 1
    (report,) = plan.sketches
    assert report.status == "followed" and report.used == BOX
    assert report.reason == "only its loop q1 q4 q2 q3 q1 every round: the plan does not need the lead-in from q0 to q1"
    match = match_sketch(TransitionSystem.from_roadmap(lab), experiment2_stroke(), distance=0.2)
    k = loop_start(match.path)
    assert report.cwpd_used == pytest.approx(cwpd(lab, match.samples[k:], match.path[k:]))


def test_a_sketch_with_several_returns_loops_over_all_it_drew_after_reaching_its_end() -> None:
    # q1 round the box one way, back to q1, round it the other way, back to q1: the loop is the
    # figure of eight from the first arrival at q1, not only its last lap.
    drawn = ["q0", "q1", "q4", "q2", "q3", "q1", "q3", "q2", "q4", "q1"]
    plan = plan_with_sketches(LAB, EXPERIMENT2, [through(LAB, drawn)], distance=0.2)
    check_run(LAB, EXPERIMENT2, plan)
    (report,) = plan.sketches
    assert report.status == "followed" and report.bmp == drawn
    assert plan.prefix == ["q0"] and every_round(plan, drawn[1:]) and len(plan.suffix) == len(drawn) - 2
    assert report.reason == f"driven once, then its loop {' '.join(drawn[1:])} every round"


def test_a_closed_loop_that_conflicts_is_left_out() -> None:
    # G !q3: the loop through q3 is not allowed; the sketch is adjusted, no loop is claimed.
    formula = EXPERIMENT2 + " && G !q3"
    plan = plan_with_sketches(LAB, formula, [experiment2_stroke()], distance=0.2)
    check_run(LAB, formula, plan)
    (report,) = plan.sketches
    assert report.status == "adjusted" and report.reason == "q3 must be avoided: G !q3"
    assert "q3" not in plan.prefix + plan.suffix and driven(plan, report.used)


def test_the_drawn_walk_wins_over_an_adjusted_one_that_costs_as_little_outside() -> None:
    # `!a U b` with b at the start: the automaton may read b now (then π is allowed) or guess
    # that b comes later (then π, which passes a, is not, and the closest walk goes back to s1
    # for b). Both cost nothing outside the sketch; the adjusted walk is shorter than π, but an
    # adjusted walk counts as π plus itself, so π is driven.
    lollipop = Roadmap.model_validate({
        "nodes": [{"id": "s1", "x": 3, "y": 0, "props": ["b"]}, {"id": "r0", "x": 2, "y": 0},
                  {"id": "r1", "x": 0, "y": 2}, {"id": "r2", "x": -2, "y": 0, "props": ["a"]},
                  {"id": "r3", "x": 0, "y": -2, "props": ["a"]}],
        "edges": [{"u": u, "v": v} for u, v in [("s1", "r0"), ("r0", "r1"), ("r1", "r2"), ("r2", "r3"), ("r3", "r0")]],
        "start": "s1"})
    drawn = ["s1", "r0", "r1", "r2", "r3", "r0"]
    samples = tuple((lollipop.node(q).x, lollipop.node(q).y) for q in drawn)
    match = Match(tuple(drawn), tuple(drawn), 0.0, samples, "s1", "r0", "exact")
    formula = "G F a & (!a U b)"
    plan = plan_with_sketches(lollipop, formula, [match])
    check_run(lollipop, formula, plan)
    assert (plan.prefix, plan.suffix) == (["s1"], ["r0", "r1", "r2", "r3"])
    assert plan.sketches[0].status == "followed"


def test_loop_start() -> None:
    assert loop_start(["q0", "q0", "q1", "q1", "q4", "q2", "q1"]) == 3
    assert loop_start(["q0", "q1", "q4", "q2", "q4", "q1", "q3", "q2", "q1"]) == 1  # first arrival
    assert loop_start(["q0", "q1", "q4", "q2", "q3", "q1", "q3", "q2", "q4", "q1"]) == 1  # both ways round
    assert loop_start(["q0", "q1", "q0", "q1"]) is None  # there and back: no cycle
    assert loop_start(["q0", "q1", "q2", "q3", "q2", "q1"]) is None
    assert loop_start(["q0", "q1", "q0"]) is None  # a loop already: its own macro
    assert loop_start(["q0", "q1", "q2", "q1", "q3"]) is None  # the return is not at the end
    assert loop_start(["q0"]) is None


def test_several_sketches_chain_and_a_sketch_elsewhere_is_unused() -> None:
    sketches = [arc(0, 2), arc(2, 4), arc(5, 6)]
    plan = plan_with_sketches(RING, "F q4", sketches, distance=DISTANCE)
    check_run(RING, "F q4", plan)
    assert [r.status for r in plan.sketches] == ["followed", "followed", "unused"]
    assert plan.prefix == ["q0", "q1", "q2", "q3"]
    assert plan.sketches[2].reason == "the plan does not pass q5, where the sketch starts"
    assert plan.sketches[2].used == []


def test_overlapping_sketches_the_plan_takes_the_one_that_leaves_least_unsketched() -> None:
    plan = plan_with_sketches(RING, "F q4", [arc(0, 2), arc(0, 4)], distance=DISTANCE)
    assert [r.status for r in plan.sketches] == ["unused", "followed"]
    assert plan.sketches[0].reason == "the plan does not need the stretch from q0 to q2"


def test_an_unused_sketch_that_conflicts_says_so() -> None:
    plan = plan_with_sketches(RING, "F q4 & G !q6", [arc(5, 7)], distance=DISTANCE)
    (report,) = plan.sketches
    assert report.status == "unused"
    assert report.reason.endswith("q6 must be avoided: G !q6")


def test_the_reason_names_the_conjunct_and_uses_the_run_so_far() -> None:
    # q2 may be entered only after q6 was visited: from q0 the sketch q0..q4 breaks `!q2 U q6`.
    # (q6, two edges the other way, is far enough that visiting it first and then driving the
    # sketch as drawn costs more outside the sketch than the adjusted walk, however the stroke
    # is sampled; with q7, next to q0, that depends on the number of samples.)
    formula = "(!q2 U q6) & F q4"
    plan = plan_with_sketches(RING, formula, [arc(0, 4)], distance=DISTANCE)
    check_run(RING, formula, plan)
    (report,) = plan.sketches
    assert report.status == "adjusted" and report.reason == "q2 must be avoided: !q2 U q6"
    assert "q2" not in report.used and driven(plan, report.used)


def test_sketches_as_matches_and_bad_input() -> None:
    ts = TransitionSystem.from_roadmap(RING)
    match = match_sketch(ts, arc(0, 4), distance=DISTANCE)
    assert plan_with_sketches(RING, "F q4", [match]).sketches[0].status == "followed"
    with pytest.raises(PlannerError, match="method"):
        plan_with_sketches(RING, "F q4", [match], method="shortest")
    with pytest.raises(SketchError, match="sketch 1"):
        plan_with_sketches(RING, "F q4", [match, [(0.0, 0.0)]])
    wrong = Match(("q0", "x9"), ("q0", "x9"), 0.0, ((0, 0), (1, 1)), "q0", "x9", "exact")
    with pytest.raises(SketchError, match="x9"):
        plan_with_sketches(RING, "F q4", [wrong])
    with pytest.raises(NoPlanError):
        plan_with_sketches(RING, "F q4 & G !q4", [match])


def test_cli_plans_with_sketch_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    RING.save(tmp_path / "ring.roadmap.json")
    Sketch(points=tuple(arc(0, 4, per_edge=2))).save(tmp_path / "s0.json")
    Sketch(points=tuple(arc(5, 6, per_edge=2))).save(tmp_path / "s1.json")
    args = ["plan", str(tmp_path / "ring.roadmap.json"), "--formula", "F q4 & G !q2",
            "--sketch", str(tmp_path / "s0.json"), "--sketch", str(tmp_path / "s1.json")]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert [s["status"] for s in out["sketches"]] == ["adjusted", "unused"]
    assert main(args + ["--method", "paper"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["sketches"][0]["used"] == ["q0", "q4"]


# --- random roadmaps, formulas and sketches: strategies -----------------------------------------

TEMPLATES = ["G F a & G !b", "F a & G !b", "!b U a", "G F a & G F b & G !c", "F G a & G !c",
             "G (b -> X c) & G F a", "F a & F b & G !c", "G F a & (!a U b)"]


@st.composite
def connected_roadmaps(draw: st.DrawFn, max_nodes: int = 7) -> Roadmap:
    """Connected roadmaps on distinct grid points: a random tree plus random chords, lengths as
    weights, at most one proposition per node."""
    n = draw(st.integers(2, max_nodes))
    points = draw(st.lists(st.tuples(st.integers(0, 3), st.integers(0, 3)), min_size=n, max_size=n, unique=True))
    nodes = [{"id": f"q{i}", "x": float(x), "y": float(y), "props": draw(st.sampled_from([[], *([p] for p in PROPS)]))}
             for i, (x, y) in enumerate(points)]
    edges = {(draw(st.integers(0, i - 1)), i) for i in range(1, n)}
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    edges |= set(draw(st.lists(st.sampled_from(pairs), max_size=n)))
    return Roadmap.model_validate({"nodes": nodes, "edges": [{"u": f"q{i}", "v": f"q{j}"} for i, j in sorted(edges)],
                                   "start": f"q{draw(st.integers(0, n - 1))}"})


# --- the constrained BMP against enumeration ----------------------------------------------------


def readable_walks(ts: TransitionSystem, reader: WalkReader, start: int, state: int, n: int):
    """Every walk of n nodes from a live pair (``start``, ``state``) that the automaton reads
    ending live, by brute force over the walks and the automaton's runs (each move reads the label
    of the node it leaves), with the reader's live table (a walk from a live pair that ends live
    is live all along)."""
    if not reader.live[start, state]:
        return
    walks = [[start]]
    for _ in range(n - 1):
        walks = [w + [q] for w in walks for q in [w[-1]] + ts.neighbors(w[-1]).tolist()]
    for w in walks:
        runs = {state}
        for q in w[:-1]:
            runs = {t for b in runs for t in reader.laps.successors(reader.gen[q])[b]}
        if any(reader.live[w[-1], b] for b in runs):
            yield w


def eq1(ts: TransitionSystem, samples: np.ndarray, walk: list[int]) -> float:
    total, left = 0.0, walk[0]
    for i in range(1, len(walk)):
        if walk[i] != walk[i - 1]:
            left = walk[i - 1]
        a, b, p = ts.pos[left], ts.pos[walk[i]], samples[i]
        d = b - a
        t = 0.0 if not d.any() else min(1.0, max(0.0, float((p - a) @ d / (d @ d))))
        total += float(np.hypot(*(p - a - t * d)))
    return total


@settings(max_examples=examples(150), deadline=None)
@given(st.one_of(roadmaps(max_nodes=5), connected_roadmaps(max_nodes=5)), formulas(PROPS, max_ops=4), st.integers(2, 5), st.data())
def test_closest_walk_is_the_least_cwpd_readable_walk(roadmap, formula, n, data) -> None:
    ts = TransitionSystem.from_roadmap(roadmap)
    reader = WalkReader(ts, Laps(formula))
    segments = Segments(ts)
    coords = st.tuples(st.floats(-0.5, 3.5), st.floats(-0.5, 3.5))
    samples = np.array(data.draw(st.lists(coords, min_size=n, max_size=n)))
    start = data.draw(st.integers(0, ts.num_states - 1))
    samples[0] = ts.pos[start]
    states = list(range(reader.size))
    near = constrained_bmp(ts, reader, samples, start, start, states)
    bound = closest_walk(segments, reader, samples, start, start, 0, relaxed=True)
    for state in states:
        walks = list(readable_walks(ts, reader, start, state, n))
        values = [eq1(ts, samples, w) for w in walks]
        if values:
            assert bound is not None and bound[0] <= min(values) + 1e-9
        for found in (closest_walk(segments, reader, samples, start, start, state), near[state]):
            if not values:
                assert found is None
                continue
            value, walk = found
            assert value == pytest.approx(min(values), abs=1e-9)
            assert walk in walks
            assert eq1(ts, samples, walk) == pytest.approx(value, abs=1e-9)


# --- random roadmaps, formulas and sketches ------------------------------------------------------

@pytest.mark.slow
@settings(max_examples=examples(300), deadline=None)
@given(connected_roadmaps(), st.one_of(st.sampled_from(TEMPLATES).map(parse), formulas(PROPS, max_ops=4)),
       st.data(), st.sampled_from(["closest", "paper"]))
def test_with_any_sketches_the_plan_satisfies_the_formula(roadmap, formula, data, method) -> None:
    ts = TransitionSystem.from_roadmap(roadmap)
    coords = st.tuples(st.floats(-0.5, 3.5), st.floats(-0.5, 3.5))
    at_node = st.sampled_from([tuple(p) for p in ts.pos.tolist()])
    home = tuple(ts.pos[ts.init].tolist())
    stroke = st.tuples(st.one_of(st.just(home), at_node), st.lists(st.one_of(at_node, coords), min_size=1, max_size=5),
                       st.one_of(st.none(), st.integers(0, 4)))
    # some strokes come back at their end to a place they passed ("go there, then go round")
    strokes = [[first, *rest] + ([] if back is None else [rest[back % len(rest)]])
               for first, rest, back in data.draw(st.lists(stroke, max_size=3))]
    matches = []
    for stroke in strokes:
        try:
            matches.append(match_sketch(ts, stroke, distance=0.4))
        except SketchError:
            pass
    try:
        plain = optimal_plan(roadmap, formula)
    except NoPlanError:
        with pytest.raises(NoPlanError):
            plan_with_sketches(roadmap, formula, matches, method=method)
        return
    plan = plan_with_sketches(roadmap, formula, matches, method=method)
    check_run(roadmap, str(formula), plan)
    assert [r.index for r in plan.sketches] == list(range(len(matches)))
    for report, match in zip(plan.sketches, matches):
        assert report.bmp == list(match.nodes) and report.cwpd_drawn == match.cwpd
        k = loop_start(match.path)
        closed = None if k is None else collapse(list(match.path[k:]))
        if report.status == "followed" and report.reason.startswith("only its loop"):
            assert report.used == closed and driven(plan, closed)
        elif report.status == "followed":
            assert report.used == report.bmp and driven(plan, report.used)
        elif report.status == "adjusted":
            assert report.reason and driven(plan, report.used)
        else:
            assert report.used == [] and report.reason
        if "its loop" in report.reason:
            event(f"{report.status}, {report.reason.split(':')[0].split(', then')[0]}")
        if "every round" in report.reason:
            assert every_round(plan, closed)
    if all(r.status == "unused" for r in plan.sketches):
        assert plan.cost.total == pytest.approx(plain.cost.total)
    assume(matches)


# --- random "go there, then go round" sketches: an oracle for the run --------------------------

STUTTER_FREE = ["G F a", "G F a & G F b", "G F (a & F b)", "G F a & G !c", "G (a -> F b)", "F a",
                "F a & G !b", "!b U a", "F a & F b & G !c", "G F a & (!a U b)", "F G a"]


@st.composite
def lollipops(draw: st.DrawFn) -> tuple[Roadmap, list[str], list[str]]:
    """A roadmap with a stem from the start to v on a ring of m nodes (random chords, at most one
    proposition per node), the stem as the lead-in and a closed walk from v round part of the
    ring and back along a chord (or round it all): (roadmap, lead-in, loop)."""
    m, stem = draw(st.integers(3, 6)), draw(st.integers(1, 3))
    ring = [(f"r{i}", 2 * math.cos(2 * math.pi * i / m), 2 * math.sin(2 * math.pi * i / m)) for i in range(m)]
    line = [(f"s{j}", 2.0 + j, 0.0) for j in range(stem, 0, -1)]
    nodes = [{"id": q, "x": x, "y": y, "props": draw(st.sampled_from([[], *([p] for p in PROPS)]))} for q, x, y in line + ring]
    edges = {(line[j][0], line[j + 1][0]) for j in range(stem - 1)} | {(line[-1][0], "r0")}
    edges |= {(f"r{i}", f"r{(i + 1) % m}") for i in range(m)}
    chords = [(f"r{i}", f"r{j}") for i in range(m) for j in range(i + 2, m) if (i, j) != (0, m - 1)]
    edges |= set(draw(st.lists(st.sampled_from(chords), max_size=2))) if chords else set()
    turn = draw(st.sampled_from([1, -1]))
    k = draw(st.integers(2, m - 1))
    loop = ["r0"] + [f"r{(turn * i) % m}" for i in range(1, k + 1)] + ["r0"]
    if k < m - 1:
        edges.add(tuple(sorted((loop[-2], "r0"))))
    roadmap = Roadmap.model_validate({"nodes": nodes, "edges": [{"u": u, "v": v} for u, v in sorted(edges)],
                                      "start": line[0][0]})
    return roadmap, [q for q, _, _ in line] + ["r0"], loop


@pytest.mark.slow
@settings(max_examples=examples(300), deadline=None)
@given(lollipops(), st.sampled_from(STUTTER_FREE).map(parse), st.sampled_from(["closest", "paper"]))
def test_a_lead_in_then_loop_sketch_is_driven_once_then_looped_when_the_mission_needs_it(drawing, formula, method) -> None:
    """A sketch whose BMP π is the lead-in from the start to v, then the closed loop back to v
    (given as its match, one sample per node, so that the matcher's ties play no part). On
    formulas blind to waits, the runs that cost nothing outside the sketch are: stay at the
    start; π and stay at v; π, its loop k more times and stay; π and then its loop for ever.
    The plan must take the cheapest of those the formula allows."""
    roadmap, lead, loop = drawing
    drawn = lead + loop[1:]
    samples = tuple((roadmap.node(q).x, roadmap.node(q).y) for q in drawn)
    match = Match(tuple(drawn), tuple(drawn), 0.0, samples, drawn[0], drawn[-1], "exact")
    try:
        plan = plan_with_sketches(roadmap, formula, [match], method=method)
    except NoPlanError:
        return
    check_run(roadmap, str(formula), plan)

    def allows(prefix: list[str], suffix: list[str]) -> bool:
        return holds(formula, labels(roadmap, prefix), labels(roadmap, suffix))

    v = lead[-1]
    stay = allows([], [lead[0]])
    once = allows(drawn[:-1], [v])
    once_more = allows(drawn + loop[1:-1], [v])
    forever = allows(lead[:-1], loop[:-1])
    (report,) = plan.sketches
    run = collapse(plan.prefix + plan.suffix * (len(drawn) + 2))
    if once and not stay:
        event("the sketch once, then stay")
        assert collapse(plan.prefix + plan.suffix) == drawn and plan.suffix == [v]
        assert report.status == "followed" and report.reason == ""
    elif forever and not (stay or once or once_more):
        event("the sketch once, then its loop every round")
        assert run[: len(drawn)] == drawn and every_round(plan, loop) and len(plan.suffix) == len(loop) - 1
        assert report.status == "followed"
        assert report.reason == f"driven once, then its loop {' '.join(loop)} every round"


def test_a_fallback_that_does_not_move_adds_no_fake_cycle() -> None:
    """The report's fallback from q6 to q6 is the empty walk: as a macro transition it would be a
    cycle that reads nothing, and `G X a` would be "satisfied" by waiting at q6 (where a is false)."""
    nodes = [("q0", 0, 1, ["a"]), ("q1", 0, 2, []), ("q6", 0, 0, [])]
    roadmap = Roadmap.model_validate({
        "nodes": [{"id": i, "x": x, "y": y, "props": p} for i, x, y, p in nodes],
        "edges": [{"u": "q0", "v": "q1"}, {"u": "q0", "v": "q6"}], "start": "q6"})
    stroke = match_sketch(TransitionSystem.from_roadmap(roadmap), [(0.0, 0.0), (0.0, 0.0)], distance=0.4)
    closest = plan_with_sketches(roadmap, "G X a", [stroke], method="closest")
    paper = plan_with_sketches(roadmap, "G X a", [stroke], method="paper")
    for plan in (closest, paper):
        check_run(roadmap, "G X a", plan)
        assert (plan.prefix, plan.suffix) == (["q6"], ["q0"])
    assert (closest.sketches[0].status, closest.sketches[0].used) == ("adjusted", ["q6", "q0"])
    assert paper.sketches[0].status == "unused"


def test_a_sketched_patrol_is_the_cheapest_run_not_the_cheapest_lap_in_the_automatons_order() -> None:
    """Four regions round a square in the order a c b d, a sketch from the start s to a. The
    automaton of ``G F a & G F b & G F c & G F d`` waits for a, b, c, d in turn, so a product
    search finds a lap in that order (a c b c a d, 6 m); the exact core drives the square (4 m)."""
    pos = {"a": (0, 0), "c": (1, 0), "b": (1, 1), "d": (0, 1)}
    roadmap = Roadmap.model_validate({
        "nodes": [{"id": q, "x": x, "y": y, "props": [q]} for q, (x, y) in pos.items()] + [{"id": "s", "x": -1, "y": 0}],
        "edges": [{"u": "a", "v": "c"}, {"u": "c", "v": "b"}, {"u": "b", "v": "d"}, {"u": "d", "v": "a"},
                  {"u": "s", "v": "a"}], "start": "s"})
    formula = "G F a & G F b & G F c & G F d"
    match = Match(("s", "a"), ("s", "a"), 0.0, ((-1.0, 0.0), (0.0, 0.0)), "s", "a", "exact")
    plan = plan_with_sketches(roadmap, formula, [match])
    check_run(roadmap, formula, plan)
    assert plan.sketches[0].status == "followed"
    assert plan.prefix == ["s"] and collapse(plan.suffix) in (["a", "c", "b", "d"], ["a", "d", "b", "c"])  # either way round
    assert plan.cost.total == optimal_plan(roadmap, formula).cost.total == 5.0


def test_a_closed_sketch_is_never_inserted_inside_another_sketchs_walk() -> None:
    """The fallback walk of sketch 0 passes q1, where the closed sketch 1 starts: inserting it
    there would cut the fallback walk in two, so that neither is driven as reported."""
    roadmap = Roadmap.model_validate({
        "nodes": [{"id": "q0", "x": 0, "y": 0}, {"id": "q1", "x": 0, "y": 1, "props": ["b"]},
                  {"id": "q2", "x": 0, "y": 2}, {"id": "q3", "x": 1, "y": 0, "props": ["a"]}],
        "edges": [{"u": "q0", "v": "q1"}, {"u": "q0", "v": "q2"}, {"u": "q2", "v": "q3"}], "start": "q2"})
    ts = TransitionSystem.from_roadmap(roadmap)
    strokes = ([(0.0, 2.0), (1.0, 0.0)], [(0.0, 1.0), (0.0, 0.0), (0.0, 1.0)])
    plan = plan_with_sketches(roadmap, "G F a & (!a U b)", [match_sketch(ts, s, distance=0.4) for s in strokes],
                              method="paper")
    check_run(roadmap, "G F a & (!a U b)", plan)
    assert plan.sketches[0].status == "adjusted" and driven(plan, plan.sketches[0].used)
    assert plan.sketches[1].status == "unused"
