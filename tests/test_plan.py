"""The cheapest lasso (docs/design/algorithms.md §3): against the objective's definition on random graphs,
and end to end against an exhaustive search over short lassos of the roadmap."""

from __future__ import annotations

import itertools
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from conftest import examples
from ltl_strategies import formulas
from scipy.sparse import csr_matrix
from test_product import roadmaps

from planner.buchi.automaton import BuchiAutomaton
from planner.errors import NoPlanError, PlannerError
from planner.ltl.parser import parse
from planner.ltl.semantics import holds
from planner.planning.plan import cheapest_lasso, optimal_plan, plan_from_lasso
from planner.planning.product import build_product
from planner.roadmap import Roadmap
from planner.planning.ts import TransitionSystem
from eltlvis_web.cli import main

ROOT = Path(__file__).resolve().parent.parent
LAB = ROOT / "maps" / "lab" / "lab.roadmap.json"


# --- cheapest_lasso on plain graphs ------------------------------------------------------------

@st.composite
def graphs(draw: st.DrawFn) -> tuple[dict[tuple[int, int], float], int, list[int], list[bool]]:
    n = draw(st.integers(1, 7))
    pairs = [(i, j) for i in range(n) for j in range(n)]
    chosen = draw(st.lists(st.sampled_from(pairs), unique=True, max_size=3 * n))
    edges = {e: float(draw(st.integers(0, 4))) for e in chosen}
    init = sorted(draw(st.sets(st.integers(0, n - 1), min_size=1, max_size=2)))
    accepting = [draw(st.booleans()) for _ in range(n)]
    return edges, n, init, accepting


def as_matrix(edges: dict[tuple[int, int], float], n: int) -> csr_matrix:
    src = np.array([u for u, _ in edges], dtype=np.int64)
    dst = np.array([v for _, v in edges], dtype=np.int64)
    w = np.array(list(edges.values()), dtype=float)
    order = np.lexsort((dst, src))
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(src, minlength=n), out=indptr[1:])
    return csr_matrix((w[order], dst[order], indptr), shape=(n, n))


def objective_by_definition(edges, n, init, accepting, lam, objective) -> float:
    """min over knots x of dist(init, x) + λ·(cheapest cycle through x and an accepting state)."""
    d = [[0.0 if i == j else math.inf for j in range(n)] for i in range(n)]
    for (u, v), w in edges.items():
        if u != v:
            d[u][v] = min(d[u][v], w)
    for k, i, j in itertools.product(range(n), repeat=3):
        d[i][j] = min(d[i][j], d[i][k] + d[k][j])
    d0 = [min(d[i][x] for i in init) for x in range(n)]
    best = math.inf
    for f in range(n):
        if not accepting[f]:
            continue
        cycle_f = min((d[f][p] + w for (p, t), w in edges.items() if t == f), default=math.inf)
        best = min(best, d0[f] + lam * cycle_f)
        if objective == "run":
            for x in range(n):
                if x != f:
                    best = min(best, d0[x] + lam * (d[x][f] + d[f][x]))
    return best


@settings(max_examples=examples(300), deadline=None)
@given(graphs(), st.sampled_from([0.5, 1.0, 2.5]), st.sampled_from(["run", "classic"]))
def test_cheapest_lasso_meets_the_definition(graph, lam: float, objective: str) -> None:
    edges, n, init, accepting = graph
    want = objective_by_definition(edges, n, init, accepting, lam, objective)
    got = cheapest_lasso(as_matrix(edges, n), np.array(init), np.array(accepting),
                         suffix_weight=lam, objective=objective)
    if math.isinf(want):
        assert got is None
        return
    assert got is not None and got.cost == pytest.approx(want)
    assert got.path[0] in init and got.path[-1] == got.loop[0]
    steps = list(zip(got.path, got.path[1:]))
    around = list(zip(got.loop, got.loop[1:] + got.loop[:1]))
    assert all(step in edges for step in steps + around)
    assert any(accepting[x] for x in got.loop)
    if objective == "classic":
        assert accepting[got.loop[0]]
    cost = sum(edges[s] for s in steps) + lam * sum(edges[s] for s in around)
    assert cost == pytest.approx(got.cost)


def test_run_objective_puts_the_knot_anywhere_on_the_loop() -> None:
    # Line q0 - q1 - q2, start q1 (on the loop), G F q0 & G F q2 by a hand-built automaton whose
    # accepting state is entered at q2 after q0: the classic objective pays the way there first.
    rm = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": float(i), "y": 0.0} for i in range(3)],
                                 "edges": [{"u": "q0", "v": "q1"}, {"u": "q1", "v": "q2"}], "start": "q1"})
    # states: 0 waiting for q0, 1 waiting for q2, 2 accepting (just saw q2 after q0)
    a, b = 1, 2  # bits of q0, q2
    ba = BuchiAutomaton(aps=("q0", "q2"), num_states=3, initial=(0,), accepting=frozenset({2}), edges=(
        (0, ((0, a),), 0), (0, ((a, 0),), 1), (1, ((0, b),), 1), (1, ((b, 0),), 2),
        (2, ((0, a),), 0), (2, ((a, 0),), 1)))
    ts = TransitionSystem.from_roadmap(rm)
    product = build_product(ts, ba)
    formula = parse("G F q0 & G F q2")
    plans = {}
    for objective in ("run", "classic"):
        lasso = cheapest_lasso(product.graph(), product.init, product.accepting, objective=objective)
        plans[objective] = plan_from_lasso(product, lasso, formula=formula, objective=objective)
    assert plans["run"].prefix == [] and plans["run"].suffix == ["q1", "q0", "q1", "q2"]
    assert plans["run"].cost.total == 4.0
    assert plans["classic"].prefix == ["q1", "q0", "q1"] and plans["classic"].suffix == ["q2", "q1", "q0", "q1"]
    assert plans["classic"].cost.total == 7.0


# --- optimal_plan end to end ---------------------------------------------------------------

def short_lassos(ts: TransitionSystem, max_nodes: int):
    """Every lasso (prefix, suffix) from the start with at most ``max_nodes`` nodes in all."""
    def steps(q: int) -> list[int]:
        return [q, *map(int, ts.neighbors(q))]

    walks = [[ts.init]]
    for walk in walks:
        for k in range(len(walk)):
            if walk[k] in steps(walk[-1]):
                yield walk[:k], walk[k:]
        if len(walk) < max_nodes:
            walks.extend(walk + [q] for q in steps(walk[-1]))


def lasso_cost(ts: TransitionSystem, prefix: list[int], suffix: list[int], lam: float) -> float:
    ids = [ts.ids[q] for q in prefix + suffix + suffix[:1]]
    k = len(prefix)
    return ts.walk_cost(ids[: k + 1]) + lam * ts.walk_cost(ids[k:])


def check_plan(roadmap: Roadmap, formula, plan, lam: float) -> None:
    """A valid walk from the start, satisfying the formula, with its cost as reported."""
    ts = TransitionSystem.from_roadmap(roadmap)
    run = plan.prefix + plan.suffix + plan.suffix[:1]
    assert run[0] == plan.start == roadmap.start
    for u, v in zip(run, run[1:]):
        ts.weight(ts.index[u], ts.index[v])  # raises on a step that is no edge
    labels = {q: ts.labels[ts.index[q]] for q in ts.ids}
    assert holds(formula, [labels[q] for q in plan.prefix], [labels[q] for q in plan.suffix])
    prefix_cost = ts.walk_cost(plan.prefix + plan.suffix[:1])
    suffix_cost = ts.walk_cost(plan.suffix + plan.suffix[:1])
    assert plan.cost.prefix == pytest.approx(prefix_cost)
    assert plan.cost.suffix == pytest.approx(suffix_cost)
    assert plan.cost.total == pytest.approx(prefix_cost + lam * suffix_cost)


@pytest.mark.slow
@settings(max_examples=examples(120), deadline=None, derandomize=True)
@given(roadmaps(max_nodes=4), formulas(max_ops=4), st.sampled_from([1.0, 0.5, 2.0]))
def test_plans_are_valid_and_no_short_lasso_is_cheaper(roadmap: Roadmap, formula, lam: float) -> None:
    ts = TransitionSystem.from_roadmap(roadmap)
    candidates = sorted(short_lassos(ts, 5), key=lambda pq: (lasso_cost(ts, *pq, lam), len(pq[0]) + len(pq[1])))
    cheapest = next((lasso_cost(ts, p, q, lam) for p, q in candidates
                     if holds(formula, [ts.labels[i] for i in p], [ts.labels[i] for i in q])), None)
    try:
        plan = optimal_plan(roadmap, formula, suffix_weight=lam)
    except NoPlanError:
        assert cheapest is None, "a short lasso satisfies the formula, but no plan was found"
        return
    check_plan(roadmap, formula, plan, lam)
    if cheapest is not None:
        assert plan.cost.total <= cheapest + 1e-9
    classic = optimal_plan(roadmap, formula, suffix_weight=lam, objective="classic")
    check_plan(roadmap, formula, classic, lam)
    assert plan.cost.total <= classic.cost.total + 1e-9


def test_same_input_same_plan() -> None:
    rm = Roadmap.model_validate({
        "nodes": [{"id": f"q{i}", "x": float(i % 2), "y": float(i // 2)} for i in range(4)],
        "edges": [{"u": "q0", "v": "q1"}, {"u": "q1", "v": "q3"}, {"u": "q0", "v": "q2"}, {"u": "q2", "v": "q3"}]})
    plans = {optimal_plan(rm, "F q3").model_dump_json(exclude={"timing_ms"}) for _ in range(3)}
    assert len(plans) == 1
    assert optimal_plan(rm, "F q3").prefix == ["q0", "q1"]  # two equal ways: the lower node first


SEEDED = """
import json
from planner.planning.mission import plan_mission
from planner.roadmap import Roadmap
from planner.sketch import Match
square = Roadmap.model_validate({"nodes": [{"id": q, "x": x, "y": y, "props": [q]} for q, x, y in
    [("a", 0, 0), ("c", 1, 0), ("b", 1, 1), ("d", 0, 1)]] + [{"id": "s", "x": -1, "y": 0}],
    "edges": [{"u": u, "v": v} for u, v in ["ac", "cb", "bd", "da", "sa"]], "start": "s"})
grid = Roadmap.model_validate({"nodes": [{"id": f"n{i}", "x": i % 5, "y": i // 5,
    "props": {0: ["a"], 12: ["c"], 24: ["a"]}.get(i, [])} for i in range(25)],
    "edges": [{"u": f"n{i}", "v": f"n{i + 1}"} for i in range(25) if i % 5 < 4]
           + [{"u": f"n{i}", "v": f"n{i + 5}"} for i in range(20)], "start": "n6"})
sketch = Match(("s", "a"), ("s", "a"), 0.0, ((-1.0, 0.0), (0.0, 0.0)), "s", "a", "exact")
plans = [plan_mission(square, "G F a & G F b & G F c & G F d"),
         plan_mission(square, "G F a & G F b & G F c & G F d", [sketch]),
         plan_mission(grid, "F c & G (a -> X !a) & G F a")]
print(json.dumps([json.loads(p.model_dump_json(exclude={"timing_ms"})) for p in plans]))
"""


def test_the_same_input_gives_the_same_plan_in_every_process() -> None:
    """Ties are broken by node order, never by the order Python happens to hash labels in: the
    same plans under different hash seeds (a relation numbered in set order once chose another
    corridor, and so the other way round a square)."""
    root = Path(__file__).resolve().parent.parent
    outputs = set()
    for seed in ("0", "1", "4"):
        env = {**os.environ, "PYTHONHASHSEED": seed, "PYTHONPATH": str(root)}
        done = subprocess.run([sys.executable, "-c", SEEDED], capture_output=True, text=True, env=env, check=True)
        outputs.add(done.stdout)
    assert len(outputs) == 1


# --- no plan: reasons --------------------------------------------------------------------------

LINE = Roadmap.model_validate({
    "nodes": [{"id": "q0", "x": 0, "y": 0}, {"id": "q1", "x": 1, "y": 0}, {"id": "q2", "x": 2, "y": 0},
              {"id": "q3", "x": 5, "y": 5}, {"id": "q4", "x": 3, "y": 0}],
    "edges": [{"u": "q0", "v": "q1"}, {"u": "q1", "v": "q2"}, {"u": "q2", "v": "q4"}]})


@pytest.mark.parametrize("formula, reason", [
    ("F q3", "q3 is not reachable from q0"),
    ("G F q2 & F q9", "q9 is not on the roadmap"),
    ("X q2", "`X q2`: q2 is not next to q0"),
    ("q0 -> X X q4", "`X X q4`: q4 is not within 2 steps of q0"),
    ("q1 & F q2", "the run starts at q0, where q1 does not hold"),
    ("G F q2 & G !q1", "no run from q0 can visit q2 infinitely often while always avoiding q1"),
    ("F q2 & G !q1", "no run from q0 can reach q2 while always avoiding q1"),
    ("a & F !a & G a", "the formula is unsatisfiable"),
])
def test_no_plan_says_why(formula: str, reason: str) -> None:
    with pytest.raises(NoPlanError) as caught:
        optimal_plan(LINE, formula)
    assert reason in caught.value.why


def test_bad_options_are_refused() -> None:
    with pytest.raises(PlannerError, match="suffix weight"):
        optimal_plan(LINE, "F q1", suffix_weight=0)
    with pytest.raises(PlannerError, match="objective"):
        optimal_plan(LINE, "F q1", objective="fastest")
    with pytest.raises(PlannerError, match="start"):
        optimal_plan(LINE, "F q1", start="q7")


# --- the command line ---------------------------------------------------------------------------

def test_cli_prints_the_plan(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "line.roadmap.json"
    LINE.save(path)
    assert main(["plan", str(path), "--formula", "G F q0 & G F q2", "--start", "q1", "--suffix-weight", "2"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["start"] == "q1" and out["cost"]["suffix_weight"] == 2.0
    assert out["cost"]["total"] == pytest.approx(8.0) and sorted(set(out["suffix"])) == ["q0", "q1", "q2"]
    assert set(out["timing_ms"]) == {"translate", "product", "search"}


def test_cli_no_plan_exits_3(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "line.roadmap.json"
    LINE.save(path)
    assert main(["plan", str(path), "--formula", "F q3"]) == 3
    captured = capsys.readouterr()
    assert json.loads(captured.out) == {"plan": None, "reason": "q3 is not reachable from q0"}
    assert captured.err.strip() == "error: no plan: q3 is not reachable from q0"


def test_cli_names_a_missing_sketch_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "line.roadmap.json"
    LINE.save(path)
    assert main(["plan", str(path), "--formula", "F q2", "--sketch", "s.json"]) == 2
    assert "s.json" in capsys.readouterr().err


# --- the report's two experiments on its lab roadmap ----------------------------------------------

def test_experiment_1_goes_to_q1_first_then_q2() -> None:
    lab = Roadmap.load(LAB)
    plan = optimal_plan(lab, "(q0 -> X q1) & (q0 & F q2)")
    # q0 -> q1, then round the box by its shorter side (q3), then q2 and stay.
    assert (plan.prefix, plan.suffix) == (["q0", "q1", "q3"], ["q2"])
    check_plan(lab, parse("(q0 -> X q1) & (q0 & F q2)"), plan, 1.0)


def test_experiment_2_loops_between_q1_and_q2() -> None:
    lab = Roadmap.load(LAB)
    plan = optimal_plan(lab, "q0 & G F (q1 & F q2)")
    assert (plan.prefix, plan.suffix) == (["q0"], ["q1", "q3", "q2", "q3"])
    check_plan(lab, parse("q0 & G F (q1 & F q2)"), plan, 1.0)
