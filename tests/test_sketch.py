"""Sketch matching (planner/sketch.py): resampling, CWPD, the exact BMP and the report's table.

The oracle for the BMP is an exhaustive enumeration of every walk of length N on small random
roadmaps, with its own CWPD arithmetic (Eq. 1 with algorithms.md §5's errata).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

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
from planner.ts import TransitionSystem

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
    return math.sqrt((apx - t * abx) ** 2 + (apy - t * aby) ** 2)


def brute_force(rm: Roadmap, samples: np.ndarray, start: str, end: str) -> float:
    """The least CWPD over all walks of len(samples) nodes from start to end (inf if none)."""
    g = rm.graph()
    pos = {q: (g.nodes[q]["x"], g.nodes[q]["y"]) for q in g}
    n = len(samples)
    samples = samples.tolist()
    best = math.inf

    def walk(i: int, node: str, left: str, cost: float) -> None:
        nonlocal best
        if i == n:
            if node == end:
                best = min(best, cost)
            return
        for nxt in [node, *g.neighbors(node)]:
            new_left = left if nxt == node else node
            walk(i + 1, nxt, new_left, cost + seg_dist(samples[i], pos[new_left], pos[nxt]))

    walk(1, start, start, 0.0)
    return best


coord = st.floats(min_value=-5, max_value=5, allow_nan=False, width=32)


@st.composite
def small_instances(draw):
    """A random roadmap of 1–6 nodes, p^0 of 2–7 samples, and start/end nodes."""
    m = draw(st.integers(1, 6))
    positions = draw(st.lists(st.tuples(coord, coord), min_size=m, max_size=m, unique=True))
    pairs = [(u, v) for u in range(m) for v in range(u + 1, m)]
    edges = draw(st.lists(st.sampled_from(pairs), unique=True, max_size=len(pairs))) if pairs else []
    rm = make_roadmap(positions, edges)
    n = draw(st.integers(2, 7))
    start, end = draw(st.integers(0, m - 1)), draw(st.integers(0, m - 1))
    inner = draw(st.lists(st.tuples(coord, coord), min_size=n - 2, max_size=n - 2))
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


@settings(max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_instances())
def test_exact_equals_exhaustive_enumeration_and_paper_is_never_better(instance):
    rm, samples, start, end = instance
    oracle = brute_force(rm, samples, start, end)
    if math.isinf(oracle):
        for method in ("exact", "paper"):
            with pytest.raises(SketchError, match="draw a longer stroke|no roadmap path joins"):
                best_matching_path(rm, samples, start, end, method=method)
        return
    exact = best_matching_path(rm, samples, start, end)
    assert exact.cwpd == pytest.approx(oracle, rel=1e-9, abs=1e-9)
    assert cwpd(rm, samples, exact.path) == pytest.approx(exact.cwpd, rel=1e-9, abs=1e-12)
    assert (exact.path[0], exact.path[-1], len(exact.path)) == (start, end, len(samples))
    paper = best_matching_path(rm, samples, start, end, method="paper")
    assert cwpd(rm, samples, paper.path) == pytest.approx(paper.cwpd, rel=1e-9, abs=1e-12)
    assert (paper.path[0], paper.path[-1], len(paper.path)) == (start, end, len(samples))
    assert paper.cwpd >= exact.cwpd - 1e-9


@settings(max_examples=300, deadline=None)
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


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(8, 10), st.integers(2, 5))
def test_exact_with_a_high_degree_node(seed, leaves, n):
    """A hub of degree ≥ 8 (more than one byte of slots) on the numpy path, against the oracle."""
    rng = np.random.default_rng(seed)
    angles = np.sort(rng.uniform(0, 2 * np.pi, leaves))
    positions = [(0.0, 0.0)] + [(math.cos(a) * 3, math.sin(a) * 3) for a in angles]
    rm = make_roadmap(positions, [(0, i) for i in range(1, leaves + 1)] + [(1, 2)])
    start, end = (int(x) for x in rng.integers(0, leaves + 1, size=2))
    samples = np.vstack([positions[start], rng.uniform(-3, 3, size=(n - 2, 2)), positions[end]])
    oracle = brute_force(rm, samples, f"q{start}", f"q{end}")
    if math.isinf(oracle):
        return
    match = best_matching_path(rm, samples, f"q{start}", f"q{end}")
    assert match.cwpd == pytest.approx(oracle, rel=1e-9, abs=1e-9)
    assert cwpd(rm, samples, match.path) == pytest.approx(match.cwpd, rel=1e-9, abs=1e-12)


def test_paper_table_is_not_exact_on_a_known_case():
    """algorithms.md §5: walks that reach a node through different edges cannot be merged."""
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
    """A stroke that goes out and back matches a walk that turns around (algorithms.md §5)."""
    rm = make_roadmap([(0, 0), (1, 0), (2, 0)], [(0, 1), (1, 2)])
    stroke = [(0, 0.1), (0.7, 0.1), (1.4, 0.1), (1.9, 0.1), (1.4, -0.1), (0.7, -0.1), (0.1, -0.1)]
    match = match_sketch(rm, stroke, distance=0.5)
    assert match.nodes == ("q0", "q1", "q2", "q1", "q0")


def test_first_sample_costs_nothing_and_resting_is_a_point():
    rm = make_roadmap([(0, 0), (4, 0)], [(0, 1)])
    assert cwpd(rm, [(9, 9), (0, 1), (4, 0)], ["q0", "q0", "q1"]) == pytest.approx(1.0)
    assert cwpd(rm, [(0, 0), (2, 1), (4, 3), (4, 0)], ["q0", "q1", "q1", "q1"]) == pytest.approx(1 + 3)


# ---------------------------------------------------------------------------------------------
# Errors that tell the user what to do


def test_infeasible_stroke_says_draw_longer():
    rm = make_roadmap([(0, 0), (1, 0), (2, 0), (3, 0)], [(0, 1), (1, 2), (2, 3)])
    with pytest.raises(SketchError, match="takes 3 moves.*draw a longer stroke, or lower the sample spacing"):
        best_matching_path(rm, [(0, 0), (1.5, 0), (3, 0)], "q0", "q3")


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
    with pytest.raises(SketchError, match="no edges"):
        match_sketch(make_roadmap([(0, 0)], []), [(0, 0), (1, 1)])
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
# Resampling (algorithms.md §4)

strokes = st.lists(st.tuples(coord, coord), min_size=2, max_size=60, unique=True)


@settings(max_examples=400, deadline=None)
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


def test_match_sketch_frames_samples_with_the_nearest_nodes():
    rm = make_roadmap([(0, 0), (2, 0), (2, 2)], [(0, 1), (1, 2)])
    match = match_sketch(rm, [(0.2, 0.1), (1.0, 0.2), (1.9, 0.3), (2.1, 1.0), (2.1, 1.7)], distance=0.5)
    assert (match.start, match.end) == ("q0", "q2")
    assert match.samples[0] == (0.0, 0.0) and match.samples[-1] == (2.0, 2.0)
    assert match.samples[1] == (0.2, 0.1)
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


@settings(max_examples=60, deadline=None)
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
