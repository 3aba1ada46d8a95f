"""The example sessions replay with one command each, their plans
satisfy their formulas, and the TurtleBot reaches the planned nodes in order without collision."""

from __future__ import annotations

import contextlib
import io
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from eltlvis_web.cli import main
from eltlvis_web.commands.replay import PROJECT_ROOT
from planner.ltl import holds, parse
from planner.ltl.formula import conjuncts
from planner.planning.plan import Plan
from planner.roadmap import Roadmap

EXAMPLES = PROJECT_ROOT / "examples"
FORMULAS = {
    "lab-experiment1": "(q0 -> X q1) && (q0 && F q2)",  # the report's experiment 1
    "lab-experiment2": "q0 && G F (q1 && F q2)",  # the report's experiment 2
    "office-delivery": "F (printer & F (office2_desk & F (meeting & F G kitchen)))",
    "office-patrol": "(c1 & G F (bench & F desk)) & (c1 & G !storage)",
    # one per group of mission patterns, entered with the Patterns control (docs/ltlvis.md)
    "office-ordered-patrol": "G F (office1 & F (lab & F kitchen)) & (!lab U office1) & (!kitchen U lab)"
                             " & G (lab -> X (!lab U office1)) & G (kitchen -> X (!kitchen U lab))"
                             " & G (office1 -> X (!office1 U kitchen)) & G !storage",
    "office-restricted-delivery": "F lab & F office4 & G ((printer & corridor) -> X G !(printer & corridor))"
                                  " & G (lab -> G !storage)",
    "office-triggers": "G F office1 & G F office3 & G ((printer & corridor) -> F kitchen)",
}
TEAM_EXAMPLES = {"office-team": "G F office1 & G F office2 & G F meeting & G F lab & G F kitchen & G F office3"
                                 " & G F office4 & G !storage"}
MAP_FILES = sorted((PROJECT_ROOT / "maps").rglob("*.*"))


@pytest.fixture(scope="module")
def replays(tmp_path_factory) -> dict[str, tuple[int, dict, Path]]:
    """Each example replayed once through ``eltlvis replay``: exit code, summary, output folder."""
    before = {p: p.read_bytes() for p in MAP_FILES}
    results = {}
    for name in FORMULAS:
        out = tmp_path_factory.mktemp(name)
        printed = io.StringIO()
        with contextlib.redirect_stdout(printed):
            code = main(["replay", str(EXAMPLES / f"{name}.json"), "--out", str(out)])
        results[name] = (code, json.loads(printed.getvalue()), out)
    assert {p: p.read_bytes() for p in MAP_FILES} == before  # replays never write beside the maps
    return results


def test_there_are_exactly_these_examples_each_with_its_picture() -> None:
    assert sorted(p.stem for p in EXAMPLES.glob("*.json")) == sorted({**FORMULAS, **TEAM_EXAMPLES})
    for name in {**FORMULAS, **TEAM_EXAMPLES}:
        with Image.open(EXAMPLES / f"{name}.png") as picture:
            assert picture.format == "PNG" and picture.width >= 700


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(FORMULAS))
def test_the_example_replays_and_its_plan_satisfies_its_formula(replays, name: str) -> None:
    code, summary, out = replays[name]
    assert code == 0
    assert {Path(p).name for p in summary["files"].values()} >= {
        "roadmap.json", "formula.txt", "plan.json", "trajectory.csv", "session.png"}
    formula = (out / "formula.txt").read_text().strip()
    assert [str(c) for c in conjuncts(parse(formula)) if str(c) != "true"] == [
        str(c) for c in conjuncts(parse(FORMULAS[name]))]
    roadmap = Roadmap.load(out / "roadmap.json")
    plan = Plan.load(out / "plan.json")
    graph = roadmap.graph()
    run = plan.prefix + plan.suffix + plan.suffix[:1]
    assert run[0] == roadmap.start == plan.start
    assert all(u == v or graph.has_edge(u, v) for u, v in zip(run, run[1:]))  # a walk on the roadmap
    word = [set(roadmap.node(n).props) for n in plan.prefix], [set(roadmap.node(n).props) for n in plan.suffix]
    assert holds(parse(FORMULAS[name]), *word)


@pytest.mark.parametrize("name", sorted(FORMULAS))
def test_the_turtlebot_reaches_the_planned_nodes_in_order_without_collision(replays, name: str) -> None:
    _, summary, out = replays[name]
    assert summary["reached"] == summary["planned"] and len(summary["planned"]) >= 4
    assert summary["collisions"] == 0 and summary["finished"]
    assert summary["monitor"] == "satisfied so far"
    roadmap = Roadmap.load(out / "roadmap.json")
    last = roadmap.node(summary["planned"][-1])
    rows = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    assert np.hypot(rows[-1, 1] - last.x, rows[-1, 2] - last.y) < 0.25


def test_the_experiments_plans_do_what_the_report_says(replays) -> None:
    """Experiment 1: q0, next q1, later q2. Experiment 2: from q0 to q1, then q2 and back forever."""
    one = Plan.load(replays["lab-experiment1"][2] / "plan.json")
    assert one.prefix[:2] == ["q0", "q1"] and "q2" in one.prefix + one.suffix
    two = Plan.load(replays["lab-experiment2"][2] / "plan.json")
    assert two.prefix[:1] == ["q0"] or two.suffix[0] == "q0"
    assert {"q1", "q2"} <= set(two.suffix)


def test_the_delivery_example_edits_and_saves_its_roadmap_into_the_output_only(replays) -> None:
    _, summary, out = replays["office-delivery"]
    assert summary["saved_during_replay"] == [str(out / "roadmap.json")]
    roadmap = Roadmap.load(out / "roadmap.json")
    desk = roadmap.node("office2_desk")
    assert (desk.x, desk.y) == (9.3, 15.7)  # added, then moved
    assert roadmap.graph().has_edge("office2", "office2_desk")
    assert not roadmap.graph().has_edge("c5", "storage")  # removed
    assert "office2_desk" not in Roadmap.load(PROJECT_ROOT / "maps/office/office.roadmap.json").ids


@pytest.mark.parametrize("name", sorted(FORMULAS))
def test_the_checked_in_picture_is_of_the_same_map_as_a_replay_makes(replays, name: str) -> None:
    """Same width (the map's); the caption's height follows the plan, which may improve."""
    with Image.open(replays[name][2] / "session.png") as fresh, Image.open(EXAMPLES / f"{name}.png") as kept:
        assert fresh.width == kept.width


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(TEAM_EXAMPLES))
def test_the_team_example_shares_its_mission_and_its_robots_never_meet(tmp_path: Path, name: str) -> None:
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        assert main(["replay", str(EXAMPLES / f"{name}.json"), "--out", str(tmp_path)]) == 0
    team = json.loads(printed.getvalue())["team"]
    mission = parse(TEAM_EXAMPLES[name])
    roadmap = Roadmap.load(tmp_path / "roadmap.json")
    rules = ["G !storage"]
    assert sorted(team["allocation"]) == sorted(str(c) for c in conjuncts(mission) if str(c) not in rules)
    for robot, plan in team["plans"].items():
        word = [set(roadmap.node(n).props) for n in plan["prefix"]], [set(roadmap.node(n).props) for n in plan["suffix"]]
        assert holds(parse(team["shares"][robot]), *word)
    assert team["run"]["robot_contacts"] == 0 and team["run"]["wall_contacts"] == 0 and team["run"]["finished"]
    assert set(team["run"]["monitor"].values()) == {"satisfied so far"}
    with Image.open(tmp_path / "session.png") as fresh, Image.open(EXAMPLES / f"{name}.png") as kept:
        assert fresh.width == kept.width


@pytest.mark.parametrize("name", sorted(FORMULAS))
def test_the_example_replays_the_same_whatever_roadmap_is_on_disk(replays, tmp_path: Path, name: str) -> None:
    """A script records the roadmap it started from: deleting (or editing) the roadmap file on disk
    changes neither the plan nor the picture."""
    shutil.copyfile(EXAMPLES / f"{name}.json", tmp_path / f"{name}.json")
    shutil.copytree(PROJECT_ROOT / "maps", tmp_path / "maps")  # found first: the script's folder
    for roadmap in (tmp_path / "maps").rglob("*.roadmap.json"):
        if sorted(FORMULAS).index(name) % 2:
            roadmap.write_text('{"format": "eltlvis-roadmap", "version": 1, "nodes": [{"id": "q0", "x": 1, "y": 1}]}')
        else:
            roadmap.unlink()
    out = tmp_path / "out"
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["replay", str(tmp_path / f"{name}.json"), "--out", str(out)]) == 0
    before = replays[name][2]
    same = {"start", "prefix", "suffix", "cost", "sketches"}  # all but the timings
    assert Plan.load(out / "plan.json").model_dump(include=same) == Plan.load(before / "plan.json").model_dump(include=same)
    assert (out / "session.png").read_bytes() == (before / "session.png").read_bytes()
