"""The robot link end to end without ROS: roslibpy against a rosbridge server written from
rosbridge's protocol (robot_link.sim_bridge) that drives this project's pymunk TurtleBot; a
closed door makes nav2-style aborts, the run replans and still satisfies the formula, checked
on the word with the lasso semantics. With ``ELTLVIS_ROSBRIDGE=ws://HOST:9090`` (and
``ELTLVIS_ROBOT_ROADMAP``) the same mission runs against a real robot."""

from __future__ import annotations

import math
import os
import shutil
import time
from pathlib import Path

import pytest
import yaml

pytest.importorskip("roslibpy", reason="install the ros extra: pip install -e '.[ros]'")

from planner.ltl import holds, parse  # noqa: E402
from planner.maps import load_map, roadmap_map  # noqa: E402
from planner.roadmap import Roadmap  # noqa: E402
from robot_link.frame import MapFrame  # noqa: E402
from robot_link.link import RobotLink  # noqa: E402
from robot_link.mission import Mission  # noqa: E402
from robot_link.sim_bridge import ABORTED, SUCCEEDED, SimBridge  # noqa: E402

LAB = Path(__file__).resolve().parent.parent / "maps" / "lab"
FORMULA = "G F q2 & G F q4"
WALL_LIMIT = 60.0
"""Wall seconds after which a run is given up (a failure, not a timing: the runs take a few)."""


@pytest.fixture()
def lab(tmp_path: Path) -> tuple[Roadmap, object]:
    """The lab with its map_server origin turned by 0.7 rad: the goals and poses cross the frame."""
    for name in ("lab.pgm", "lab.roadmap.json"):
        shutil.copy(LAB / name, tmp_path / name)
    meta = yaml.safe_load((LAB / "lab.yaml").read_text())
    meta["origin"] = [meta["origin"][0], meta["origin"][1], 0.7]
    (tmp_path / "lab.yaml").write_text(yaml.safe_dump(meta))
    return Roadmap.load(tmp_path / "lab.roadmap.json"), load_map(tmp_path / "lab.yaml")


def lasso_holds(mission: Mission) -> bool:
    """The formula on the word driven, followed by the plan's loop forever."""
    labels = [set(mission.nodes[n].props) for n in mission.word]
    loop = [set(mission.nodes[n].props) for n in mission.plan.suffix]
    return holds(mission.formula, labels, loop)


def laps(times: int):
    """Stop once q2 and q4 were each entered ``times`` times (or after :data:`WALL_LIMIT`)."""
    began = time.monotonic()
    return lambda m: min(m.word.count("q2"), m.word.count("q4")) >= times or time.monotonic() - began > WALL_LIMIT


def drive(lab, *, door: tuple[str, str] | None = None, times: int = 1, server: dict | None = None,
          **link_options) -> tuple[RobotLink, list[str], SimBridge]:
    """Run the mission on a simulated rosbridge (``server``: its options) with ``door`` closed,
    until q2 and q4 were each entered ``times`` times; the link, its log lines and the server."""
    roadmap, occupancy = lab
    bridge = SimBridge(roadmap, occupancy, speed=20.0, **(server or {}))
    bridge.start()
    if door is not None:
        bridge.close_door(*door)
    lines: list[str] = []
    link = RobotLink(bridge.url, Mission(roadmap, FORMULA), MapFrame.of(occupancy), log=lines.append, **link_options)
    try:
        link.run(until=laps(times))
    finally:
        bridge.stop()
    return link, lines, bridge


@pytest.mark.slow
def test_a_closed_door_aborts_nav2_and_the_run_replans_and_still_satisfies_the_formula(lab) -> None:
    link, lines, bridge = drive(lab, door=("q1", "q4"), stall=30.0)
    mission = link.mission
    assert min(mission.word.count("q2"), mission.word.count("q4")) >= 1, lines
    assert mission.closed.keys() == {("q1", "q4")}
    assert any("nav2 aborted the goal" in r.reason for r in mission.replans)
    assert all(not {a, b} == {"q1", "q4"} for a, b in zip(mission.word, mission.word[1:]))
    assert lasso_holds(mission)
    roadmap, occupancy = lab
    frame = MapFrame.of(occupancy)
    at = {n.id: frame.to_map(n.x, n.y) for n in roadmap.nodes}
    assert {g["via"] for g in bridge.goals} == {"navigate_through_poses"}
    goal_nodes = [next(name for name, p in at.items() if math.dist(p, g["poses"][0]) < 1e-6) for g in bridge.goals]
    assert goal_nodes[:3] == ["q1", "q4", "q3"]  # q1–q4 aborted at the door, then round by q3
    assert [g["end"] for g in bridge.goals[:3]] == [SUCCEEDED, ABORTED, SUCCEEDED]
    sent = iter(goal_nodes)
    assert all(node in sent for node in mission.word[1:])  # each node entered was a goal, in order


@pytest.mark.slow
def test_without_actions_goals_go_to_goal_pose_and_a_stall_closes_the_leg(lab) -> None:
    link, lines, bridge = drive(lab, door=("q1", "q4"), server={"actions": False}, stall=6.0, pose="tf")
    assert any("offers no actions" in line for line in lines), lines
    assert {g["via"] for g in bridge.goals} == {"goal_pose"}
    assert any("no progress towards q4" in r.reason for r in link.mission.replans)
    assert lasso_holds(link.mission)


@pytest.mark.slow
def test_a_goal_of_another_distros_shape_is_refused_and_goals_go_to_goal_pose(lab) -> None:
    link, lines, bridge = drive(lab, server={"distro": "kilted"}, distro="humble")
    assert any("does not fit nav2_msgs/action/NavigateThroughPoses of ROS 2 kilted" in line for line in lines)
    assert any("nav2 refused the goal" in line and "--ros-distro humble" in line for line in lines)
    assert {g["via"] for g in bridge.goals} == {"goal_pose"} and lasso_holds(link.mission)


@pytest.mark.slow
def test_the_kilted_goal_shape_is_accepted_by_a_kilted_nav2(lab) -> None:
    link, lines, bridge = drive(lab, times=1, server={"distro": "kilted"}, distro="kilted")
    assert {g["via"] for g in bridge.goals} == {"navigate_through_poses"} and lasso_holds(link.mission)


@pytest.mark.slow
def test_a_lost_connection_is_one_line_and_the_run_goes_on(lab) -> None:
    roadmap, occupancy = lab
    bridge = SimBridge(roadmap, occupancy, speed=20.0)
    bridge.start()
    lines: list[str] = []
    link = RobotLink(bridge.url, Mission(roadmap, FORMULA), MapFrame.of(occupancy), log=lines.append)
    dropped: list[bool] = []

    def until(mission: Mission) -> bool:
        if len(mission.word) >= 3 and not dropped:
            dropped.append(True)
            bridge.drop_clients()
        return laps_done(mission)

    laps_done = laps(2)
    try:
        link.run(until=until)
    finally:
        bridge.stop()
    assert any(line.startswith("lost the connection") for line in lines), lines
    assert any(line.endswith("again") for line in lines), "\n".join(lines)
    assert lasso_holds(link.mission) and min(link.mission.word.count("q2"), link.mission.word.count("q4")) >= 2


def test_no_rosbridge_is_a_line_that_says_so_and_no_traceback(lab, capfd) -> None:
    roadmap, occupancy = lab
    lines: list[str] = []
    link = RobotLink("ws://127.0.0.1:9", Mission(roadmap, "F q2"), MapFrame.of(occupancy), log=lines.append)
    began = time.monotonic()
    link.run(until=lambda m: any(line.startswith("no rosbridge") for line in lines) or time.monotonic() - began > 10)
    assert any(line.startswith("no rosbridge at ws://127.0.0.1:9") for line in lines)
    assert "Traceback" not in capfd.readouterr().err


@pytest.mark.real_robot
def test_the_mission_on_a_real_robot() -> None:
    url = os.environ.get("ELTLVIS_ROSBRIDGE", "")
    roadmap_file = os.environ.get("ELTLVIS_ROBOT_ROADMAP", "")
    if not url or not roadmap_file:
        pytest.skip("needs a real robot: set ELTLVIS_ROSBRIDGE=ws://HOST:9090 (rosbridge 2 with nav2) and "
                    "ELTLVIS_ROBOT_ROADMAP to a roadmap drawn on the robot's map, the robot at its start "
                    "(docs/ros.md, 'What was tested where'); ran against the simulated TurtleBot only")
    roadmap = Roadmap.load(roadmap_file)
    occupancy = roadmap_map(roadmap, Path(roadmap_file))
    far = max(roadmap.nodes, key=lambda n: math.dist((n.x, n.y), (roadmap.node(roadmap.start).x,
                                                                   roadmap.node(roadmap.start).y)))
    formula = f"F {far.id}"
    link = RobotLink(url, Mission(roadmap, formula), MapFrame.of(occupancy), log=print,
                     distro=os.environ.get("ELTLVIS_ROS_DISTRO", "humble"))
    began = time.monotonic()
    link.run(until=lambda m: m.done or time.monotonic() - began > 300)
    assert link.mission.done and holds(parse(formula), [set(link.mission.nodes[n].props) for n in link.mission.word],
                                       [set(far.props)])


def test_a_pose_topic_of_another_type_is_rosbridges_one_line(lab, monkeypatch) -> None:
    from robot_link import sim_bridge

    monkeypatch.setitem(sim_bridge.POSE_TOPICS, "/amcl_pose", "geometry_msgs/msg/PoseStamped")
    roadmap, occupancy = lab
    bridge = SimBridge(roadmap, occupancy)
    bridge.start()
    lines: list[str] = []
    link = RobotLink(bridge.url, Mission(roadmap, "F q2"), MapFrame.of(occupancy), log=lines.append)
    began = time.monotonic()
    try:
        link.run(until=lambda m: any("rosbridge error" in line for line in lines) or time.monotonic() - began > 10)
    finally:
        bridge.stop()
    assert any(line == "rosbridge error: subscribe: /amcl_pose has type geometry_msgs/msg/PoseStamped, "
               "not geometry_msgs/msg/PoseWithCovarianceStamped" for line in lines), lines
    assert link.rows == []


def test_stop_cancels_the_goal_and_the_robot_stops(lab) -> None:
    import threading

    from robot_link import sim_bridge

    roadmap, occupancy = lab
    bridge = SimBridge(roadmap, occupancy, speed=4.0)
    bridge.start()
    link = RobotLink(bridge.url, Mission(roadmap, FORMULA), MapFrame.of(occupancy), log=lambda line: None)
    runner = threading.Thread(target=link.run)
    runner.start()
    try:
        began = time.monotonic()
        while not bridge.moved_at and time.monotonic() - began < 20:
            time.sleep(0.05)
        time.sleep(0.5)
        link.stop()
        runner.join(10)
        time.sleep(0.5)
        assert not runner.is_alive() and bridge.drive.stops == []
        assert abs(bridge.drive.robot.v) < 0.05 and bridge.goals[-1]["end"] == sim_bridge.CANCELED
    finally:
        bridge.stop()
