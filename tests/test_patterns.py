"""Mission patterns: each formula is the paper's template, and each graph means the same formula.

The oracle is an independent transcription of the templates of Menghi et al. (IEEE TSE 2019)
as text (:func:`paper`), compared on random lasso words with ``holds``; the paper's own example
traces pin the readings where the templates are subtle.
"""

from __future__ import annotations

import json
import random
import zlib

import pytest

from conftest import ROOT
from eltlvis_web.cli import main
from planner.errors import NoPlanError, PlannerError
from planner.ltl import And, Finally, Prop, holds, parse
from planner.ltlvis import SpecGraph, add_edge, add_node, conjoin, to_formula
from planner.patterns import PATTERNS, formula, graph
from planner.planning.mission import plan_mission
from planner.roadmap import Roadmap

LOCATIONS = ("l1", "l2", "l3", "l4", "l5")


def paper(name: str, ls: list[str], times: int = 2) -> str:
    """The paper's template for ``name`` over ``ls``, written out as text (l(n+1) is l1)."""
    n = len(ls)
    nxt = [ls[(i + 1) % n] for i in range(n)]
    seq = ls[-1]
    for loc in reversed(ls[:-1]):
        seq = f"{loc} & F ({seq})"
    seq = f"F ({seq})"
    order = [f"(!{ls[i + 1]} U {ls[i]})" for i in range(n - 1)]
    back = [f"G ({nxt[i]} -> X (!{nxt[i]} U {ls[i]}))" for i in range(n)]
    fair = [f"G ({ls[i]} -> X (!{ls[i]} W {nxt[i]}))" for i in range(n)]
    visit = [f"F {loc}" for loc in ls]
    patrol = [f"G F {loc}" for loc in ls]
    l1 = ls[0]
    p = ls[-1]

    def copies(k: int) -> str:
        text = f"F {l1}"
        for _ in range(k - 1):
            text = f"F ({l1} & X ({text}))"
        return text

    exact = f"{l1} & X G !{l1}"
    for _ in range(times - 1):
        exact = f"{l1} & X (!{l1} U ({exact}))"
    texts = {
        "visit": visit,
        "sequenced_visit": [seq],
        "ordered_visit": [seq, *order],
        "strict_ordered_visit": [seq, *order,
                                 *(f"(!{ls[i]} U ({ls[i]} & X (!{ls[i]} U {ls[i + 1]})))" for i in range(n - 1))],
        "fair_visit": visit + fair,
        "patrolling": patrol,
        "sequenced_patrolling": [f"G {seq}"],
        "ordered_patrolling": [f"G {seq}", *order, *back],
        "strict_ordered_patrolling": [f"G {seq}", *order, *back,
                                      *(f"G ({ls[i]} -> X (!{ls[i]} U {ls[i + 1]}))" for i in range(n - 1))],
        "fair_patrolling": patrol + fair,
        "past_avoidance": [f"!{l1} U {p}"],
        "global_avoidance": [f"G !{loc}" for loc in ls],
        "future_avoidance": [f"G ({l1} -> G !{p})"],
        "lower_restricted_avoidance": [copies(times)],
        "upper_restricted_avoidance": [f"!({copies(times + 1)})"],
        "exact_restricted_avoidance": [f"!{l1} U ({exact})"],
        "wait": [f"{l1} U {p}"],
        "instantaneous_reaction": [f"G ({l1} -> {p})"],
        "delayed_reaction": [f"G ({l1} -> F {p})"],
        "prompt_reaction": [f"G ({l1} -> X {p})"],
        "bound_reaction": [f"G ({l1} <-> {p})"],
        "bound_delay": [f"G ({l1} <-> X {p})"],
    }
    return " & ".join(f"({part})" for part in texts[name])


def lassos(props: tuple[str, ...], count: int, seed: int) -> list[tuple[list[frozenset[str]], list[frozenset[str]]]]:
    """Random words over ``props`` (the last one a place no pattern names).

    Half are noise (most letters one place, some empty or several); half walk the places in
    order with stutters, detours and now and then a wrong step, so that long ordered patterns
    are met too.
    """
    rng = random.Random(seed)
    places, other = props[:-1], props[-1]

    def noise(length: int) -> list[frozenset[str]]:
        out = []
        for _ in range(length):
            roll = rng.random()
            if roll < 0.15:
                out.append(frozenset())
            elif roll < 0.25:
                out.append(frozenset(rng.sample(props, rng.randint(1, len(props)))))
            else:
                out.append(frozenset({rng.choice(props)}))
        return out

    def walk(start: int, steps: int) -> list[frozenset[str]]:
        out, k = [], start
        for _ in range(steps):
            roll = rng.random()
            if roll < 0.1:
                out.append(frozenset({other}))
                continue
            if roll < 0.2:
                out.append(frozenset({places[k]}))
            elif roll < 0.25:
                out.append(frozenset({rng.choice(places)}))
            out.append(frozenset({places[k]}))
            k = (k + 1) % len(places)
        return out

    words = []
    for _ in range(count):
        if rng.random() < 0.5:
            words.append((noise(rng.randint(0, 7)), noise(rng.randint(1, 6))))
        else:
            laps = rng.randint(0, 2)
            words.append((walk(0, laps * len(places) + rng.randint(0, 1)), walk(0, len(places)) or [frozenset()]))
    return words


def cases() -> list[tuple[str, int, int]]:
    out = []
    for name, entry in PATTERNS.items():
        fewest, most = entry.arity
        for n in range(fewest, (most or 5) + 1):
            for times in ((1, 2, 3) if entry.parameters else (2,)):
                out.append((name, n, times))
    return out


@pytest.mark.parametrize(("name", "n", "times"), cases())
def test_formula_and_graph_mean_the_papers_template(name: str, n: int, times: int) -> None:
    ls = list(LOCATIONS[:n])
    args = {"times": times} if PATTERNS[name].parameters else {}
    ours = formula(name, ls, **args)
    oracle = parse(paper(name, ls, times))
    drawn = parse(to_formula(graph(name, ls, **args)))
    outcomes = set()
    for prefix, loop in lassos(tuple(ls) + ("other",), 300, seed=zlib.crc32(f"{name}/{n}/{times}".encode())):
        expected = holds(oracle, prefix, loop)
        assert holds(ours, prefix, loop) == expected, (prefix, loop)
        assert holds(drawn, prefix, loop) == expected, (prefix, loop)
        outcomes.add(expected)
    assert outcomes == {True, False}, "the random words never told the formula apart from a constant"


S = frozenset
L1, L2, L3, L4 = S({"l1"}), S({"l2"}), S({"l3"}), S({"l4"})
ABC = ["l1", "l2", "l3"]


@pytest.mark.parametrize(("name", "prefix", "loop", "expected"), [
    ("sequenced_visit", [L1, L4, L3, L1, L4, L2], [L4], False),
    ("sequenced_visit", [L1, L3, L1, L2, L4, L3], [L4], True),
    ("ordered_visit", [L1, L3, L1, L2, L3], [L4], False),
    ("ordered_visit", [L1, L4, L1, L2, L4, L3], [L4], True),
    ("strict_ordered_visit", [L1, L4, L1, L2, L4, L3], [L4], False),
    ("strict_ordered_visit", [L1, L4, L2, L4, L3], [L4], True),
    ("fair_visit", [L1, L4, L1, L3, L1, L4, L2], [L4], False),
    ("patrolling", [L1, L2, L3], [L1, L3], False),
    ("patrolling", [L1, L4, L3, L1, L4, L2], [L2, L3, L1], True),
    ("sequenced_patrolling", [L1, L4, L3, L1, L4, L2], [L1, L2, L3], True),
    ("sequenced_patrolling", [L1, L4, L3, L1, L4, L2], [L1, L3], False),
    ("ordered_patrolling", [L1, L4, L3, L1, L4, L2], [L1, L2, L3], False),
    ("ordered_patrolling", [L1, L4, L2, L4, L4, L3], [L1, L2, L3], True),
    ("strict_ordered_patrolling", [L1, L4, L1, L2, L4, L3], [L1, L2, L3], False),
    ("strict_ordered_patrolling", [L1, L4, L2, L4, L3], [L1, L2, L3], True),
    ("fair_patrolling", [L1, L4, L3, L1, L4, L2], [L1, L2, L1, L3], False),
])
def test_the_papers_example_traces(name: str, prefix: list, loop: list, expected: bool) -> None:
    assert holds(formula(name, ABC), prefix, loop) is expected
    assert holds(parse(to_formula(graph(name, ABC))), prefix, loop) is expected


@pytest.mark.parametrize(("name", "prefix", "expected"), [
    ("lower_restricted_avoidance", [L4, L3, L2, L2, L4], False),
    ("lower_restricted_avoidance", [L1, L4, L3, L1, L4, L1], True),
    ("upper_restricted_avoidance", [L1, L4, L1, L3, L1, L4, L1], False),
    ("upper_restricted_avoidance", [L4, L3, L1, L2, L4], True),
    ("exact_restricted_avoidance", [L4, L3, L2, L2, L4], False),
    ("exact_restricted_avoidance", [L1, L4, L3, L1, L4, L1], True),
])
def test_restricted_avoidance_counts_like_the_papers_examples(name: str, prefix: list, expected: bool) -> None:
    """The paper's examples use 3 ("at least / at most / exactly 3 times"), then stay in l3."""
    assert holds(formula(name, ["l1"], times=3), prefix, [L3]) is expected
    assert holds(parse(to_formula(graph(name, ["l1"], times=3))), prefix, [L3]) is expected


def test_conjoin_means_the_conjunction() -> None:
    words = lassos(("a", "b", "c", "other"), 300, seed=7)
    plain = add_edge(add_node(add_node(SpecGraph(), "a", 0, 0), "b", 1, 0), "n0", "n1")
    either = add_node(add_node(add_node(SpecGraph(), "true", 0, 0), "a", 1, 0), "c", 2, 0, "red")
    either = add_edge(add_edge(either, "n0", "n1"), "n0", "n2", ("OR", "AND", "ALWAYS", None))
    others = [graph("ordered_patrolling", ["a", "b", "c"]), graph("wait", ["b", "c"]), graph("bound_delay", ["b", "c"]),
              either]
    for first in (SpecGraph(), plain, graph("visit", ["c"]), either):
        for other in others:
            parts = [to_formula(g) for g in (first, other) if g.nodes]
            both = parse(" & ".join(f"({p})" for p in parts))
            result = parse(to_formula(conjoin(first, other)))
            assert all(holds(result, *w) == holds(both, *w) for w in words)


def test_nodes_sit_near_the_places_they_name() -> None:
    places = {"office1": (1.4, 13.5), "lab": (20.4, 11.6), "kitchen": (5.6, 5.0)}
    g = graph("strict_ordered_patrolling", list(places), places=places, spacing=0.6)
    for node in g.nodes:
        if node.label != "true":
            x, y = places[node.label]
            assert 0.5 <= ((node.x - x) ** 2 + (node.y - y) ** 2) ** 0.5 <= 1.3
    positions = [(n.x, n.y) for n in g.nodes]
    assert len(set(positions)) == len(positions), "two nodes on top of each other"


@pytest.mark.parametrize(("name", "locations", "args", "where"), [
    ("patroling", ["a"], {}, "'patroling'"),
    ("wait", ["a"], {}, "locations"),
    ("visit", [], {}, "locations"),
    ("visit", ["a"], {"times": 2}, "times"),
    ("lower_restricted_avoidance", ["a"], {"times": 0}, "times"),
])
def test_bad_arguments_say_what_and_where(name: str, locations: list, args: dict, where: str) -> None:
    with pytest.raises(PlannerError) as error:
        formula(name, locations, **args)
    assert error.value.where == where
    with pytest.raises(PlannerError):
        graph(name, locations, **args)


OFFICE_ROLES = {"locations": ["office1", "lab", "kitchen"], "location": ["storage"],
                "condition": ["printer"], "reaction": ["meeting"]}


def office_locations(name: str) -> list[str]:
    """Three rooms, the storage to avoid, the printer as condition; wait starts where the robot is."""
    if name == "wait":
        return ["corridor", "printer"]
    return [loc for role in PATTERNS[name].roles for loc in OFFICE_ROLES[role]]


@pytest.mark.parametrize("name", PATTERNS)
def test_every_pattern_plans_on_the_office(office_roadmap, name: str) -> None:
    plan = plan_mission(office_roadmap, formula(name, office_locations(name)))
    assert holds(formula(name, office_locations(name)), plan_word(office_roadmap, plan.prefix),
                 plan_word(office_roadmap, plan.suffix))


@pytest.mark.parametrize(("name", "locations", "why"), [
    ("delayed_reaction", ["printer", "meeting"], None),
    ("prompt_reaction", ["c4", "meeting"], None),
    ("prompt_reaction", ["printer", "meeting"], "always stay in `printer -> X meeting` while reaching printer"),
    ("bound_reaction", ["printer", "corridor"], "always stay in `printer <-> corridor`"),
    ("wait", ["office1", "printer"], "stay in office1 until reaching printer"),
])
def test_a_trigger_that_fires_plans_or_says_why(office_roadmap, name: str, locations: list, why: str | None) -> None:
    """With ``F condition`` added the trigger must act; where the office cannot, the planner says why."""
    mission = And(formula(name, locations), Finally(Prop(locations[0])))
    if why is None:
        plan = plan_mission(office_roadmap, mission)
        assert holds(mission, plan_word(office_roadmap, plan.prefix), plan_word(office_roadmap, plan.suffix))
    else:
        with pytest.raises(NoPlanError) as error:
            plan_mission(office_roadmap, mission)
        assert why in error.value.why


def plan_word(roadmap: Roadmap, nodes: list[str]) -> list[frozenset[str]]:
    return [frozenset(roadmap.node(node).props) for node in nodes]


@pytest.fixture(scope="module")
def office_roadmap() -> Roadmap:
    return Roadmap.load(ROOT / "maps" / "office" / "office.roadmap.json")


def test_eltlvis_spec_prints_a_patterns_formula_and_graph(capsys) -> None:
    assert main(["spec", "--pattern", "exact_restricted_avoidance", "--at", "kitchen", "--times", "3"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["formula"] == str(formula("exact_restricted_avoidance", ["kitchen"], times=3))
    drawn = SpecGraph.model_validate(out["graph"])
    assert out["graph_formula"] == to_formula(drawn) == to_formula(graph("exact_restricted_avoidance", ["kitchen"], times=3))
    assert out["intent"] == PATTERNS["exact_restricted_avoidance"].intent


@pytest.mark.parametrize("argv", [
    ["spec", "--pattern", "wait", "--at", "dock"],
    ["spec", "--pattern", "no_such_pattern", "--at", "a"],
    ["spec"],
])
def test_eltlvis_spec_refuses_bad_pattern_arguments_with_one_line(capsys, argv: list[str]) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1
