"""Sketch matching (planner/sketch/): resampling, CWPD, the exact BMP and the report's table.

The oracle for the BMP is an exhaustive enumeration of every walk of length N on small random
roadmaps: it minimises (CWPD, moves) lexicographically, as the exact method does. Its per-segment
distance is written out independently but with the module's floating-point formula and the
roadmap's edge orientation, and rounded to the module's 2**-30 m (so sums are exact): exact ties
(a sample on a node costs 0 on every edge at it) are then the same ties, and the optimum can be
compared exactly.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import examples
import planner.sketch as sketch
from eltlvis_web.cli import main
from planner.errors import SketchError
from planner.roadmap import Roadmap
from planner.sketch import (
    Sketch,
    SketchMatcher,
    best_matching_path,
    cwpd,
    default_distance,
    match_sketch,
    resample,
)
from planner.planning.ts import TransitionSystem

# ---------------------------------------------------------------------------------------------
# Helpers and strategies


def make_roadmap(positions: list[tuple[float, float]], edges: list[tuple[int, int]]) -> Roadmap:
    return Roadmap.model_validate(
        {
            "nodes": [{"id": f"q{i}", "x": x, "y": y} for i, (x, y) in enumerate(positions)],
            "edges": [{"u": f"q{u}", "v": f"q{v}"} for u, v in edges],
        }
    )


def seg_dist(p, a, b) -> float:
    """Distance from p to the segment a-b, written independently of the module."""
    abx, aby, apx, apy = b[0] - a[0], b[1] - a[1], p[0] - a[0], p[1] - a[1]
    denom = abx * abx + aby * aby
    t = 0.0 if denom == 0 else max(0.0, min(1.0, (apx * abx + apy * aby) / denom))
    ex, ey = apx - t * abx, apy - t * aby
    return math.sqrt(ex * ex + ey * ey)


def brute_force(rm: Roadmap, samples: np.ndarray, start: str, end: str) -> tuple[float, int]:
    """The least (CWPD, moves) over all walks of len(samples) nodes from start to end
    ((inf, 0) if there is none). A segment is measured in the direction the roadmap stores it."""
    g = rm.graph()
    pos = {q: (g.nodes[q]["x"], g.nodes[q]["y"]) for q in g}
    stored = {(e.u, e.v) for e in rm.edges}
    n = len(samples)
    samples = samples.tolist()
    best = (math.inf, 0)

    def segment(left: str, node: str) -> tuple[tuple[float, float], tuple[float, float]]:
        return (pos[left], pos[node]) if (left, node) in stored or left == node else (pos[node], pos[left])

    def walk(i: int, node: str, left: str, cost: float, moves: int) -> None:
        nonlocal best
        if i == n:
            if node == end:
                best = min(best, (cost, moves))
            return
        for nxt in [node, *g.neighbors(node)]:
            new_left = left if nxt == node else node
            a, b = segment(new_left, nxt)
            step = round(seg_dist(samples[i], a, b) * 2**30) / 2**30
            walk(i + 1, nxt, new_left, cost + step, moves + (nxt != node))

    walk(1, start, start, 0.0, 0)
    return best


def moves(match) -> int:
    return sum(a != b for a, b in zip(match.path, match.path[1:]))


coord = st.floats(min_value=-5, max_value=5, allow_nan=False, width=32)


@st.composite
def small_instances(draw):
    """A random roadmap of 1–6 nodes (edges in either direction), p^0 of 2–7 samples, and
    start/end nodes. Some samples sit on nodes, where waiting and going out and back tie."""
    m = draw(st.integers(1, 6))
    positions = draw(st.lists(st.tuples(coord, coord), min_size=m, max_size=m, unique=True))
    pairs = [(u, v) for u in range(m) for v in range(m) if u != v]
    edges = draw(st.lists(st.sampled_from(pairs), unique_by=frozenset, max_size=len(pairs))) if pairs else []
    rm = make_roadmap(positions, edges)
    n = draw(st.integers(2, 7))
    start, end = draw(st.integers(0, m - 1)), draw(st.integers(0, m - 1))
    inner = draw(st.lists(st.one_of(st.tuples(coord, coord), st.sampled_from(positions)), min_size=n - 2, max_size=n - 2))
    samples = np.array([positions[start], *inner, positions[end]], dtype=float)
    return rm, samples, f"q{start}", f"q{end}"


def random_roadmap(rng: np.random.Generator, m: int, extra: int) -> Roadmap:
    """A connected random roadmap: a random spanning tree plus ``extra`` random edges."""
    pos = rng.uniform(0, 10, size=(m, 2))
    edges = {(int(rng.integers(0, v)), v) for v in range(1, m)}
    while len(edges) < m - 1 + extra:
        u, v = sorted(rng.choice(m, 2, replace=False).tolist())
        edges.add((u, v))
    return make_roadmap([tuple(p) for p in pos.tolist()], sorted(edges))


# ---------------------------------------------------------------------------------------------
# The exact BMP against the exhaustive oracle; the report's table never better


@pytest.mark.slow
@settings(max_examples=examples(2000), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_instances())
def test_exact_equals_exhaustive_enumeration_and_paper_is_never_better(instance):
    rm, samples, start, end = instance
    oracle = brute_force(rm, samples, start, end)
    if math.isinf(oracle[0]):
        for method in ("exact", "paper"):
            with pytest.raises(SketchError, match="draw a longer stroke|no roadmap path joins"):
                best_matching_path(rm, samples, start, end, method=method)
        return
    exact = best_matching_path(rm, samples, start, end)
    assert (exact.cwpd, moves(exact)) == oracle
    assert cwpd(rm, samples, exact.path) == pytest.approx(exact.cwpd, rel=1e-9, abs=1e-8)
    assert (exact.path[0], exact.path[-1], len(exact.path)) == (start, end, len(samples))
    paper = best_matching_path(rm, samples, start, end, method="paper")
    assert cwpd(rm, samples, paper.path) == pytest.approx(paper.cwpd, rel=1e-9, abs=1e-8)
    assert (paper.path[0], paper.path[-1], len(paper.path)) == (start, end, len(samples))
    assert paper.cwpd >= exact.cwpd - 1e-9


@settings(max_examples=examples(300), deadline=None)
@given(small_instances())
def test_numpy_and_plain_python_dynamic_programs_agree_exactly(instance):
    """The plain-Python DP, the numpy DP on cost blocks and on one buffered row at a time."""
    rm, samples, start, end = instance
    try:
        small = {m: best_matching_path(rm, samples, start, end, method=m) for m in ("exact", "paper")}
    except SketchError:
        return
    saved = sketch.SMALL_STATES, sketch.CHUNK_CELLS
    try:
        sketch.SMALL_STATES = -1
        blocks = {m: best_matching_path(rm, samples, start, end, method=m) for m in ("exact", "paper")}
        sketch.CHUNK_CELLS = 1
        rows = {m: best_matching_path(rm, samples, start, end, method=m) for m in ("exact", "paper")}
    finally:
        sketch.SMALL_STATES, sketch.CHUNK_CELLS = saved
    assert small == blocks == rows


@settings(max_examples=examples(150), deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(8, 10), st.integers(2, 5))
def test_exact_with_a_high_degree_node(seed, leaves, n):
    """A hub of degree ≥ 8 (more than one byte of slots) on the numpy path, against the oracle;
    samples on the hub tie on all its edges."""
    rng = np.random.default_rng(seed)
    angles = np.sort(rng.uniform(0, 2 * np.pi, leaves))
    positions = [(0.0, 0.0)] + [(math.cos(a) * 3, math.sin(a) * 3) for a in angles]
    rm = make_roadmap(positions, [(0, i) for i in range(1, leaves + 1)] + [(1, 2)])
    start, end = (int(x) for x in rng.integers(0, leaves + 1, size=2))
    inner = rng.uniform(-3, 3, size=(n - 2, 2))
    on_node = rng.random(n - 2) < 0.3
    inner[on_node] = np.array(positions)[rng.integers(0, leaves + 1, size=int(on_node.sum()))]
    samples = np.vstack([positions[start], inner, positions[end]])
    oracle = brute_force(rm, samples, f"q{start}", f"q{end}")
    if math.isinf(oracle[0]):
        return
    match = best_matching_path(rm, samples, f"q{start}", f"q{end}")
    assert (match.cwpd, moves(match)) == oracle
    assert cwpd(rm, samples, match.path) == pytest.approx(match.cwpd, rel=1e-9, abs=1e-8)


def test_paper_table_is_not_exact_on_a_known_case():
    """docs/design/algorithms.md §5: walks that reach a node through different edges cannot be merged."""
    rng = np.random.default_rng(5)
    worse = 0
    for _ in range(400):
        rm = random_roadmap(rng, 6, int(rng.integers(0, 6)))
        ts = TransitionSystem.from_roadmap(rm)
        start, end = rng.integers(0, 6, size=2)
        samples = np.vstack([ts.pos[start], rng.uniform(0, 10, size=(8, 2)), ts.pos[end]])
        exact = best_matching_path(ts, samples, ts.ids[start], ts.ids[end])
        paper = best_matching_path(ts, samples, ts.ids[start], ts.ids[end], method="paper")
        assert paper.cwpd >= exact.cwpd - 1e-9
        worse += paper.cwpd > exact.cwpd + 1e-9
    assert worse > 0


def test_report_table_one_situation():
    """Table I: of p^1, p^2, p^3 the third has the least CWPD, and it is the BMP."""
    pos = {"A": (0, 0), "B": (0, 3), "C": (3, 0), "D": (3, 1.5), "E": (3, 3)}
    rm = Roadmap.model_validate(
        {
            "nodes": [{"id": q, "x": x, "y": y} for q, (x, y) in pos.items()],
            "edges": [{"u": u, "v": v} for u, v in ("AB", "BE", "AC", "CD", "DE")],
        }
    )
    n = [(0.2, 0.6), (-0.1, 1.2), (0.2, 1.9), (-0.2, 2.5), (0.15, 2.8), (1.5, 3.1)]
    samples = [pos["A"], *n, pos["E"]]
    p1, p2, p3 = ("ABBBBEEE", "ACCDDEEE", "ABBBBBEE")
    costs = [cwpd(rm, samples, list(p)) for p in (p1, p2, p3)]
    assert costs[2] < costs[0] < costs[1]
    match = best_matching_path(rm, samples, "A", "E")
    assert "".join(match.path) == p3
    assert match.nodes == ("A", "B", "E")
    assert match.cwpd == pytest.approx(costs[2])
    # the table finds a walk of the same CWPD (A B A A A B E E: U-turns on A-B cost the same)
    assert best_matching_path(rm, samples, "A", "E", method="paper").cwpd == pytest.approx(costs[2])


def test_u_turns_are_allowed():
    """A stroke that goes out and back matches a walk that turns around (docs/design/algorithms.md §5)."""
    rm = make_roadmap([(0, 0), (1, 0), (2, 0)], [(0, 1), (1, 2)])
    stroke = [(0, 0.1), (0.7, 0.1), (1.4, 0.1), (1.9, 0.1), (1.4, -0.1), (0.7, -0.1), (0.1, -0.1)]
    match = match_sketch(rm, stroke, distance=0.5)
    assert match.nodes == ("q0", "q1", "q2", "q1", "q0")


def test_first_sample_costs_nothing_and_resting_is_a_point():
    rm = make_roadmap([(0, 0), (4, 0)], [(0, 1)])
    assert cwpd(rm, [(9, 9), (0, 1), (4, 0)], ["q0", "q0", "q1"]) == pytest.approx(1.0)
    assert cwpd(rm, [(0, 0), (2, 1), (4, 3), (4, 0)], ["q0", "q1", "q1", "q1"]) == pytest.approx(1 + 3)


# ---------------------------------------------------------------------------------------------
# No artefacts at the ends: ties go to fewer moves, and p^0 has no samples past its end nodes

LAB = Roadmap.load(Path(__file__).resolve().parent.parent / "maps" / "lab" / "lab.roadmap.json")


def along_walk(pos: dict[str, tuple[float, float]], walk: list[str], per: int = 15) -> list[tuple[float, float]]:
    """Raw points exactly along the walk's polyline, ``per`` of them on each edge."""
    points = [np.array(pos[a]) + (np.array(pos[b]) - np.array(pos[a])) * t
              for a, b in zip(walk, walk[1:]) for t in np.linspace(0, 1, per, endpoint=False)]
    return [tuple(p) for p in [*points, np.array(pos[walk[-1]])]]


@pytest.mark.parametrize("walk", [["q1", "q3", "q2", "q4", "q1"], ["q0", "q1", "q4", "q2", "q3", "q1"]])
def test_lab_strokes_along_walks_match_those_walks(walk):
    """The users' report: these strokes got an out-and-back q1 q0 q1 at their end."""
    pos = {n.id: (n.x, n.y) for n in LAB.nodes}
    assert match_sketch(LAB, along_walk(pos, walk)).nodes == tuple(walk)


def test_waiting_on_a_node_beats_an_out_and_back_of_equal_cwpd():
    """Samples on q1 cost 0 on every edge at q1: the walk that waits there has fewer moves."""
    rm = make_roadmap([(0, 0), (1, 0), (2, 0)], [(0, 1), (1, 2)])
    samples = [(0, 0), (0.5, 0), (1, 0), (1, 0), (1, 0), (1, 0)]
    match = best_matching_path(rm, samples, "q0", "q1")
    assert match.cwpd == 0 and match.nodes == ("q0", "q1")
    assert cwpd(rm, samples, ["q0", "q1", "q2", "q1", "q1", "q1"]) == 0  # the tie it breaks


def test_frame_drops_kept_points_near_the_end_nodes():
    ts = TransitionSystem.from_roadmap(make_roadmap([(0, 0), (4, 0)], [(0, 1)]))
    kept = np.array([(0.1, 0.1), (0.3, 0.2), (0.4, 0.4), (1, 0), (0.2, 0.1), (2, 0), (3.6, 0), (4.2, -0.2), (3.9, 0.45)])
    # only the leading and trailing runs go: (0.2, 0.1) is near q0 but in the middle of the stroke
    assert sketch.frame(ts, kept, 0, 1, 1.0).tolist() == [[0, 0], [0.4, 0.4], [1, 0], [0.2, 0.1], [2, 0], [4, 0]]
    # a stroke that never leaves q0's disc has no inner samples at all, even ending elsewhere
    assert sketch.frame(ts, kept[:2], 0, 1, 1.0).tolist() == [[0, 0], [4, 0]]
    assert sketch.frame(ts, kept[:2], 0, 0, 1.0).tolist() == [[0, 0], [0, 0]]


@st.composite
def walks_on_roadmaps(draw):
    """A roadmap of well-separated nodes (a jittered grid, some of its edges and diagonals) and a
    random walk of 1–7 moves on it; d_m a quarter of the shortest edge. U-turns are allowed, but
    not two in a row on one edge: every sample of a b a b lies on the segment a-b, so CWPD cannot
    tell it from a b, which has fewer moves and is the right match."""
    side = draw(st.integers(2, 4))
    jitter = st.floats(-0.15, 0.15)
    positions = [(c + draw(jitter), r + draw(jitter)) for r in range(side) for c in range(side)]
    grid = [(i, i + 1) for i in range(side * side) if (i + 1) % side] + [(i, i + side) for i in range(side * (side - 1))]
    diagonals = [(i, i + side + 1) for i in range(side * (side - 1)) if (i + 1) % side]
    tree = [e for e in grid if e[1] == e[0] + side or e[0] < side - 1]  # a comb: row 0 and every column
    extra = draw(st.lists(st.sampled_from(sorted(set(grid + diagonals) - set(tree))), unique=True))
    rm = make_roadmap(positions, tree + extra)
    ts = TransitionSystem.from_roadmap(rm)
    walk = [draw(st.integers(0, len(positions) - 1))]
    for _ in range(draw(st.integers(1, 7))):
        choices = ts.neighbors(walk[-1]).tolist()
        if len(walk) >= 3 and walk[-3] == walk[-1]:
            choices.remove(walk[-2])
        if not choices:
            break
        walk.append(draw(st.sampled_from(choices)))
    shortest = float(ts.edge_w.min())
    return rm, [f"q{i}" for i in walk], shortest / 4


@settings(max_examples=examples(200), deadline=None)
@given(walks_on_roadmaps())
def test_strokes_exactly_along_walks_match_those_walks(instance):
    rm, walk, distance = instance
    pos = {n.id: (n.x, n.y) for n in rm.nodes}
    assert match_sketch(rm, along_walk(pos, walk), distance=distance).nodes == tuple(walk)


@pytest.mark.slow
@settings(max_examples=examples(200), deadline=None)
@given(walks_on_roadmaps(), st.floats(0, 2 * math.pi), st.floats(0, 0.999), st.floats(0, 2 * math.pi), st.floats(0, 0.999))
def test_strokes_past_their_end_nodes_get_no_out_and_back(instance, before, b, after, a):
    """The stroke starts up to d_m/2 before its start node and ends up to d_m/2 past its end
    node, in any direction: its match is still exactly the walk (batch and incremental). (Just
    under d_m/2: at exactly d_m/2 rounding decides which side of the rule a point falls.)"""
    rm, walk, distance = instance
    pos = {n.id: (n.x, n.y) for n in rm.nodes}
    points = along_walk(pos, walk)
    (x0, y0), (x1, y1) = points[0], points[-1]
    lead = [(x0 + t * b * distance / 2 * math.cos(before), y0 + t * b * distance / 2 * math.sin(before))
            for t in np.linspace(1, 0, 4, endpoint=False)]
    tail = [(x1 + t * a * distance / 2 * math.cos(after), y1 + t * a * distance / 2 * math.sin(after))
            for t in np.linspace(0, 1, 5)[1:]]
    stroke = lead + points + tail
    assert match_sketch(rm, stroke, distance=distance).nodes == tuple(walk)
    matcher = SketchMatcher(rm, distance=distance)
    for point in stroke:
        matcher.extend(point)
    assert matcher.best().nodes == tuple(walk)


# ---------------------------------------------------------------------------------------------
# Errors that tell the user what to do


def test_infeasible_stroke_says_draw_longer():
    rm = make_roadmap([(0, 0), (1, 0), (2, 0), (3, 0)], [(0, 1), (1, 2), (2, 3)])
    with pytest.raises(SketchError, match="takes 3 moves.*draw a longer stroke, or lower the sample spacing"):
        best_matching_path(rm, [(0, 0), (1.5, 0), (3, 0)], "q0", "q3")


@pytest.mark.parametrize("small", [48, -1])
def test_limits_of_the_integer_keys(small, monkeypatch):
    """CWPDs of 2**15 m and more, or more than 2**16 samples, are refused with a message."""
    monkeypatch.setattr(sketch, "SMALL_STATES", small)
    rm = make_roadmap([(0, 0), (1, 0)], [(0, 1)])
    far = [(0, 0), (5e4, 0), (0, 0)]
    with pytest.raises(SketchError, match="every walk from q0 to q0 has a CWPD over 32,768 m"):
        best_matching_path(rm, far, "q0", "q0")
    assert best_matching_path(rm, [(0, 0), (3e4, 0), (0, 0)], "q0", "q0").cwpd == pytest.approx(3e4 - 1)
    with pytest.raises(SketchError, match="at most 65,536 samples"):
        best_matching_path(rm, np.zeros((sketch.MAX_SAMPLES + 1, 2)), "q0", "q0")


def test_disconnected_end_says_so():
    rm = make_roadmap([(0, 0), (1, 0), (5, 5)], [(0, 1)])
    with pytest.raises(SketchError, match="no roadmap path joins q0 to q2"):
        match_sketch(rm, [(0, 0), (2, 2), (5, 5)], distance=1.0)


@pytest.mark.parametrize(
    "points, message",
    [
        ([(0, 0)], "at least 2 points"),
        ([], "at least 2 points"),
        ([(0, 0), (float("nan"), 1)], r"points\[1\].*finite"),
        ([(0, 0, 1), (1, 1, 1)], "expected a list of"),
    ],
)
def test_bad_points(points, message):
    rm = make_roadmap([(0, 0), (1, 0)], [(0, 1)])
    with pytest.raises(SketchError, match=message):
        match_sketch(rm, points)


def test_empty_roadmap_and_bad_settings():
    with pytest.raises(SketchError, match="no nodes"):
        match_sketch(Roadmap.model_validate({}), [(0, 0), (1, 1)])
    assert match_sketch(make_roadmap([(0, 0)], []), [(0, 0), (1, 1)]).nodes == ("q0",)
    rm = make_roadmap([(0, 0), (1, 0)], [(0, 1)])
    with pytest.raises(SketchError, match="sample spacing must be a positive"):
        match_sketch(rm, [(0, 0), (1, 1)], distance=0)
    with pytest.raises(SketchError, match="unknown method"):
        match_sketch(rm, [(0, 0), (1, 1)], method="fast")
    with pytest.raises(SketchError, match="no such node 'zz'"):
        best_matching_path(rm, [(0, 0), (1, 1)], "zz", "q0")
    with pytest.raises(SketchError, match="not joined by an edge"):
        cwpd(make_roadmap([(0, 0), (1, 0), (2, 0)], [(0, 1)]), [(0, 0), (1, 0)], ["q0", "q2"])


def test_sketch_file_round_trip_and_errors(tmp_path):
    path = tmp_path / "s.json"
    Sketch(points=((0.0, 1.0), (2.0, 3.5))).save(path)
    assert Sketch.load(path).points == ((0.0, 1.0), (2.0, 3.5))
    with pytest.raises(SketchError, match=r"points\[1\]\[0\]"):
        Sketch.loads('{"format": "eltlvis-sketch", "version": 1, "points": [[0, 0], ["x", 1]]}')
    with pytest.raises(SketchError, match="wrong format"):
        Sketch.loads('{"format": "eltlvis-roadmap", "version": 1, "points": []}')


# ---------------------------------------------------------------------------------------------
# Resampling (docs/design/algorithms.md §4)

strokes = st.lists(st.tuples(coord, coord), min_size=2, max_size=60, unique=True)


@settings(max_examples=examples(400), deadline=None)
@given(strokes, st.floats(0.05, 3.0), st.floats(5.0, 90.0))
def test_resampling_properties(points, distance, angle):
    raw = np.array(points, dtype=float)
    kept = resample(raw, distance, angle)
    assert np.array_equal(kept[0], raw[0]) and np.array_equal(kept[-1], raw[-1])
    # the kept points are a subsequence of the raw ones (the last one is always kept)
    where, j = [], 0
    for p in kept[:-1]:
        while not np.array_equal(raw[j], p):
            j += 1
        where.append(j)
        j += 1
    where.append(len(raw) - 1)
    inner = kept[:-1]
    for a, b, c in zip(inner, inner[1:], range(1, len(inner))):
        step = math.dist(a, b)
        if step < distance:  # kept for its turn: never jitter
            assert step >= distance / 4
            h = inner[c - 1] - inner[c - 2] if c >= 2 else None
            assert h is not None
            turn = math.degrees(math.atan2(abs(h[0] * (b - a)[1] - h[1] * (b - a)[0]), h @ (b - a)))
            assert turn >= angle - 1e-9
    # every dropped inner point was nearer than d_m to the last kept point before it
    for k in range(len(where) - 1):
        for j in range(where[k] + 1, where[k + 1]):
            if j < len(raw) - 1:
                assert math.dist(raw[j], raw[where[k]]) < distance


def test_resampling_keeps_corners_and_drops_jitter():
    corner = [(0, 0), (1, 0), (2, 0), (2.3, 0), (2.3, 0.3), (2.3, 1.3), (2.3, 2.3)]
    assert resample(corner, 1.0, 30).tolist() == [[0, 0], [1, 0], [2, 0], [2.3, 0.3], [2.3, 1.3], [2.3, 2.3]]
    jitter = [(0, 0), (1, 0), (1.05, 0.05), (1.0, 0.1), (1.1, 0.0), (2, 0)]
    assert resample(jitter, 1.0, 30).tolist() == [[0, 0], [1, 0], [2, 0]]


def test_default_distance_is_half_the_median_edge():
    rm = make_roadmap([(0, 0), (1, 0), (1, 3), (5, 3)], [(0, 1), (1, 2), (2, 3)])
    assert default_distance(rm) == pytest.approx(1.5)


def test_default_distance_without_edges():
    """Nodes placed, no edges yet: half the median distance to the nearest other node."""
    assert default_distance(make_roadmap([(0, 0), (1, 0), (1, 3), (5, 3)], [])) == pytest.approx(1.0)
    assert default_distance(make_roadmap([(2, 2)], [])) == sketch.SINGLE_NODE_DISTANCE


def test_matcher_on_a_roadmap_without_edges_says_no_path_joins():
    """The interface starts a matcher with the first point of a stroke; with nodes but no edges
    yet, the stroke can be drawn and matching says what is missing."""
    rm = make_roadmap([(0, 0), (3, 0)], [])
    matcher = SketchMatcher(rm)
    for x in np.linspace(0, 3, 20):
        matcher.extend((x, 0.1))
    assert matcher.current is None
    with pytest.raises(SketchError, match="no roadmap path joins q0 to q1"):
        matcher.best()
    with pytest.raises(SketchError, match="no roadmap path joins q0 to q1"):
        match_sketch(rm, [(x, 0.1) for x in np.linspace(0, 3, 20)])


def test_match_sketch_frames_samples_with_the_nearest_nodes():
    rm = make_roadmap([(0, 0), (2, 0), (2, 2)], [(0, 1), (1, 2)])
    match = match_sketch(rm, [(0.2, 0.1), (1.0, 0.2), (1.9, 0.3), (2.1, 1.0), (2.1, 1.7)], distance=0.5)
    assert (match.start, match.end) == ("q0", "q2")
    # (0.2, 0.1) lies within d_m/2 of q0: the node's position stands for it
    assert match.samples == ((0.0, 0.0), (1.0, 0.2), (1.9, 0.3), (2.1, 1.0), (2.1, 1.7), (2.0, 2.0))
    assert match.nodes == ("q0", "q1", "q2")
    data = match.to_json()
    assert set(data) == {"start", "end", "samples", "path", "nodes", "cwpd", "method"}


# ---------------------------------------------------------------------------------------------
# Incremental matching equals batch matching after every point


def outcome(call):
    try:
        return call()
    except SketchError as exc:
        return str(exc)


@settings(max_examples=examples(60), deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([5, 40]), st.integers(2, 40))
def test_incremental_matcher_equals_batch_after_every_point(seed, m, length):
    rng = np.random.default_rng(seed)
    rm = random_roadmap(rng, m, m // 2)
    steps = rng.normal(0, 0.6, size=(length, 2))
    stroke = np.cumsum(steps, axis=0) + rng.uniform(0, 10, 2)
    distance = float(rng.uniform(0.2, 1.5))
    matcher = SketchMatcher(rm, distance=distance, angle_deg=30)
    assert matcher.current is None
    for i, point in enumerate(stroke):
        matcher.extend(point)
        batch = outcome(lambda: match_sketch(rm, stroke[: i + 1], distance=distance, angle_deg=30))
        assert outcome(matcher.best) == batch
        assert matcher.current == (batch if not isinstance(batch, str) else None)


def test_matcher_rejects_bad_points():
    matcher = SketchMatcher(make_roadmap([(0, 0), (1, 0)], [(0, 1)]))
    with pytest.raises(SketchError, match=r"points\[0\]"):
        matcher.extend((math.inf, 0))
    with pytest.raises(SketchError, match="at least 2 points"):
        matcher.best()


# ---------------------------------------------------------------------------------------------
# Command line


def test_cli_match_prints_the_contract(tmp_path, capsys):
    rm = make_roadmap([(0, 0), (2, 0), (2, 2)], [(0, 1), (1, 2)])
    rm.save(tmp_path / "r.json")
    Sketch(points=((0.1, 0.1), (1.0, 0.2), (1.9, 0.3), (2.1, 1.0), (2.1, 1.9))).save(tmp_path / "s.json")
    assert main(["match", str(tmp_path / "r.json"), str(tmp_path / "s.json"), "--distance", "0.5"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"start", "end", "samples", "path", "nodes", "cwpd", "method", "time_ms"}
    assert len(out["path"]) == len(out["samples"])
    assert out["nodes"] == ["q0", "q1", "q2"] and out["method"] == "exact"
    assert out["time_ms"] >= 0 and out["cwpd"] >= 0
    assert main(["match", str(tmp_path / "r.json"), str(tmp_path / "s.json"), "--method", "paper"]) == 0
    assert json.loads(capsys.readouterr().out)["method"] == "paper"


def test_cli_match_errors(tmp_path, capsys):
    make_roadmap([(0, 0), (1, 0), (2, 0), (3, 0), (4, 0)], [(0, 1), (1, 2), (2, 3), (3, 4)]).save(tmp_path / "r.json")
    Sketch(points=((0.0, 0.0), (4.0, 0.0))).save(tmp_path / "s.json")
    code = main(["match", str(tmp_path / "r.json"), str(tmp_path / "s.json"), "--distance", "10"])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("error: sketch: ") and "draw a longer stroke" in err
    assert main(["match", str(tmp_path / "r.json"), str(tmp_path / "missing.json")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_docstring_examples():
    import doctest

    assert doctest.testmod(sketch).failed == 0
