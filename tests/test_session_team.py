"""The session's Robots tab (eltlvis_web.session.team_mode): robots placed by clicks, a team
mission from the session's specification or a task per robot, and replay of it all."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from eltlvis_web.commands.replay import replay
from eltlvis_web.palette import STROKE, TEAM
from eltlvis_web.picture import picture_frame, session_picture, team_lines
from eltlvis_web.session import Session, SessionError
from planner.errors import PlannerError
from planner.ltl import parse
from planner.ltlvis import to_formula
from planner.planning.mission import plan_mission

OFFICE = Path(__file__).resolve().parent.parent / "maps" / "office" / "office.yaml"


def place(session: Session, node: str) -> None:
    n = session.state.roadmap.node(node)
    session.click(n.x, n.y)


def test_clicks_place_and_take_away_robots_in_any_mode() -> None:
    s = Session(OFFICE, autosave=False)
    s.set_mode("ltl")
    s.arm_robots(True)
    place(s, "c1")
    place(s, "c9")
    assert s.state.robots == (("r1", "c1"), ("r2", "c9"))
    assert s.state.spec is None or not s.state.spec.nodes
    place(s, "c1")
    assert s.state.robots == (("r2", "c9"),)
    s.undo()
    assert s.state.robots == (("r1", "c1"), ("r2", "c9"))
    s.arm_robots(False)
    place(s, "c5")
    assert len(s.state.robots) == 2 and s.state.spec is not None


def test_the_mission_is_the_sessions_specification_and_edits_drop_the_team_plan() -> None:
    s = Session(OFFICE, autosave=False)
    s.add_robot("c1")
    s.add_robot("c9")
    s.set_formula("G F office1 & G F office4 & G !storage")
    team = s.plan_team()
    assert team.allocation == {"G F office1": "r1", "G F office4": "r2"}
    assert s.document()["team"]["allocation"] == team.allocation
    s.set_formula("G F office1 & G F kitchen")
    assert s.state.team_plan is None
    s.set_team_mode("tasks")
    s.set_robot_task("r2", "F kitchen")
    team = s.plan_team()
    assert team.mode == "tasks" and team.plans["r2"].run(1)[-1] == "kitchen"
    assert team.plans["r1"].cost.total == 0.0


def test_deleting_a_robots_node_takes_the_robot_away() -> None:
    s = Session(OFFICE, autosave=False)
    s.add_robot("office2")
    s.set_team_mode("tasks")
    s.set_robot_task("r1", "F kitchen")
    s.remove_node("office2")
    assert s.state.robots == () and s.state.team_tasks == ()


def test_bad_team_intents_say_why_and_change_nothing() -> None:
    s = Session(OFFICE, autosave=False)
    before = s.state
    with pytest.raises(SessionError, match="place robots first"):
        s.plan_team()
    with pytest.raises(PlannerError, match="no such node"):
        s.add_robot("nowhere")
    s.add_robot("c1")
    with pytest.raises(SessionError, match="already stands there"):
        s.add_robot("c1")
    with pytest.raises(SessionError, match="no team plan yet"):
        s.simulate_team()
    with pytest.raises(PlannerError, match="formula"):
        s.set_robot_task("r1", "F (")
    s.remove_robot("r1")
    assert s.state.robots == before.robots


def test_a_team_session_replays_to_the_same_plan_and_run() -> None:
    s = Session(OFFICE, autosave=False)
    s.add_robot("c1")
    s.add_robot("c9")
    s.set_formula("G F office1 & G F kitchen")
    s.plan_team()
    run = s.simulate_team(loops=1)
    assert run.robot_contacts == 0 and run.finished
    again = Session.replay(s.script(), autosave=False)
    assert again.document() == s.document()
    assert again.state.team_run.runs["r1"].reached == run.runs["r1"].reached


def along(session: Session, *nodes: str) -> list[list[float]]:
    """A stroke drawn 10 cm beside the roadmap walk through ``nodes``."""
    rm = session.state.roadmap
    points = []
    for a, b in zip(nodes, nodes[1:]):
        u, v = rm.node(a), rm.node(b)
        points += [[u.x + (v.x - u.x) * t / 6, u.y + (v.y - u.y) * t / 6 + 0.1] for t in range(6)]
    end = rm.node(nodes[-1])
    return points + [[end.x, end.y + 0.1]]


def sketched_team() -> Session:
    """The office with r1 at c1 (task F office3) and r2 at c7 (G F office4), three sketches:
    c1 → c2 and c4 → meeting given to r1 and r2, c6 → lab to no robot."""
    s = Session(OFFICE, autosave=False)
    s.add_robot("c1")
    s.add_robot("c7")
    s.set_team_mode("tasks")
    s.set_robot_task("r1", "F office3")
    s.set_robot_task("r2", "G F office4")
    for walk in (("c1", "c9", "c2"), ("c4", "meeting"), ("c6", "lab")):
        s.sketch(along(s, *walk))
    s.assign_sketch(0, "r1")
    s.assign_sketch(1, "r2")
    return s


def test_each_robot_follows_its_own_sketches_as_the_single_robot_planner_would() -> None:
    s = sketched_team()
    team = s.plan_team()
    reports = {r: [(k.index, k.status) for k in p.sketches] for r, p in team.plans.items()}
    assert reports == {"r1": [(0, "followed")], "r2": [(1, "unused")]}  # sketch 3 is nobody's
    assert "does not pass c4" in team.plans["r2"].sketches[0].reason
    st = s.state
    for robot, start in st.robots:  # the oracle: the single-robot planner with that robot's sketches alone
        mine = [k for k, sk in enumerate(st.sketches) if sk.robot == robot]
        alone = plan_mission(st.roadmap, team.shares[robot], [st.sketches[k].match for k in mine], start=start)
        got = team.plans[robot]
        assert (got.prefix, got.suffix, got.cost) == (alone.prefix, alone.suffix, alone.cost)
        assert [(r.index, r.status, r.reason) for r in got.sketches] == \
               [(mine[r.index], r.status, r.reason) for r in alone.sketches]
    assert s.document()["team"]["plans"]["r1"]["sketches"][0]["status"] == "followed"


def test_giving_a_sketch_to_another_robot_replans_with_it_there() -> None:
    s = sketched_team()
    s.plan_team()
    s.assign_sketch(0, "r2")
    assert s.state.team_plan is None  # a team input changed
    team = s.plan_team()
    assert team.plans["r1"].sketches == [] and [k.index for k in team.plans["r2"].sketches] == [0, 1]
    assert team.plans["r2"].prefix == ["c7"]  # r2 does not drive to c1 for a sketch
    s.assign_sketch(0, "")
    assert [sk.robot for sk in s.state.sketches] == ["", "r2", ""]
    s.undo()
    assert s.state.sketches[0].robot == "r2"


def test_a_robot_taken_away_leaves_its_sketches_to_no_robot_and_edits_keep_owners() -> None:
    s = sketched_team()
    s.set_sketch_settings(angle_deg=45.0)  # every sketch matched again
    assert [sk.robot for sk in s.state.sketches] == ["r1", "r2", ""]
    s.remove_robot("r1")
    assert [sk.robot for sk in s.state.sketches] == ["", "r2", ""]
    s.remove_node("c7")  # r2's node: r2 leaves the team
    assert [sk.robot for sk in s.state.sketches] == ["", "", ""]
    s.undo()
    s.undo()
    assert [sk.robot for sk in s.state.sketches] == ["r1", "r2", ""]


def test_bad_sketch_assignments_say_why_and_change_nothing() -> None:
    s = sketched_team()
    before, actions = s.state, len(s.script().actions)
    with pytest.raises(PlannerError, match="no such sketch"):
        s.assign_sketch(3, "r1")
    with pytest.raises(SessionError, match="no such robot"):
        s.assign_sketch(0, "r9")
    assert s.state is before and len(s.script().actions) == actions
    bare = Session(OFFICE, autosave=False)
    bare.add_robot("c1")
    with pytest.raises(PlannerError, match="no LTLvis graph"):
        bare.use_graph_for_robot("r1")
    with pytest.raises(SessionError, match="no such robot"):
        bare.use_graph_for_robot("r2")


def test_the_ltlvis_graph_can_be_a_robots_task() -> None:
    s = sketched_team()
    s.clear_sketches()
    s.set_mode("ltl")
    start = s.add_spec_node(26.6, 7.0, "c7")  # the first node is where the run starts: r2's start
    a = s.add_spec_node(3.0, 3.0, "kitchen")
    b = s.add_spec_node(6.0, 3.0, "office2")
    s.add_spec_edge(start, a)
    s.add_spec_edge(a, b)
    graph = to_formula(s.state.spec)
    assert s.use_graph_for_robot("r2") == graph
    assert dict(s.state.team_tasks)["r2"] == graph
    team = s.plan_team()
    assert team.shares["r2"] == str(parse(graph))
    run = team.plans["r2"].run(1)
    assert "kitchen" in run and "office2" in run[run.index("kitchen"):]
    s.set_spec_node(a, label="office1")  # the task is the graph as it read then
    assert dict(s.state.team_tasks)["r2"] == graph


def test_a_sketched_team_session_replays_to_the_same_reports(tmp_path: Path) -> None:
    s = sketched_team()
    s.use_graph_for_robot("r1")  # the default graph of the sketches
    s.plan_team()
    again = Session.replay(s.script(), autosave=False)
    assert again.document() == s.document()
    assert [a["do"] for a in s.script().actions].count("assign_sketch") == 2
    script = tmp_path / "team.json"
    s.script().save(script)
    printed = replay(script, tmp_path / "out")
    assert printed["team"]["sketches"] == {
        r: [[k.index, k.status, k.reason] for k in p.sketches] for r, p in s.state.team_plan.plans.items()}
    assert printed["sketch_robots"] == ["r1", "r2", ""]


def test_the_picture_draws_a_robots_sketches_in_its_colour_and_says_their_reports() -> None:
    s = sketched_team()
    s.set_formula("F office1")  # a typed formula: the picture does not draw the sketches' default graph
    s.plan_team()
    lines = team_lines(s.state.team_plan, None)
    assert "r1 sketch 1: followed by its plan" in lines
    assert any(line.startswith("r2 sketch 2: unused by its plan: the plan does not pass c4") for line in lines)
    image = np.asarray(session_picture(s)).astype(int)
    frame = picture_frame(occupancy_map=s.map, roadmap=s.state.roadmap,
                          sketches=[(sk.points, sk.match) for sk in s.state.sketches])

    def colour_near(point: list[float], rgb: tuple[int, int, int]) -> bool:
        u, v = (round(c) for c in frame(*point))
        return bool((np.abs(image[v - 2: v + 3, u - 2: u + 3] - np.asarray(rgb)).max(axis=2) < 30).any())

    first, second, third = (np.mean(sk.points[1:3], axis=0) for sk in s.state.sketches)  # between two samples
    assert colour_near(first, TEAM[0]) and colour_near(second, TEAM[1])  # r2 drives nowhere near its sketch
    assert colour_near(third, STROKE) and not colour_near(third, TEAM[0])  # nobody's sketch stays purple
