"""robot_link's frame, exports and recordings, each read back by a reader that is not ours: the
ROS formulas for a map_server map, PyYAML and json for nav2's files, mcap-ros2-support and
rosbags for MCAP (docs/ros.md)."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("rosbags", reason="install the ros extra: pip install -e '.[ros]'")
pytest.importorskip("mcap_ros2", reason="install the ros extra: pip install -e '.[ros]'")

from mcap.reader import make_reader  # noqa: E402
from mcap_ros2.decoder import DecoderFactory  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402

from eltlvis_web.cli import main  # noqa: E402
from planner.maps import load_map  # noqa: E402
from planner.maps.occupancy import map_from_array  # noqa: E402
from planner.planning.mission import plan_mission  # noqa: E402
from planner.roadmap import Roadmap  # noqa: E402
from robot_link.export import route_geojson, waypoints_yaml  # noqa: E402
from robot_link.frame import MapFrame, yaw_of  # noqa: E402
from robot_link.mcap_file import mcap_bytes  # noqa: E402
from robot_link.recording import execution_recording, run_recording  # noqa: E402
from robot_sim import simulate  # noqa: E402
from robot_sim.live import BlockEdge, execute  # noqa: E402
from conftest import examples  # noqa: E402

LAB = Path(__file__).resolve().parent.parent / "maps" / "lab"
YAW = 0.7


def ros_cell_centre(origin: tuple[float, float], yaw: float, resolution: float, i: int, j: int) -> tuple[float, float]:
    """The centre of OccupancyGrid cell (column i, row j from the bottom) in the map frame, as
    REP 103 / nav_msgs define it: the origin pose applied to ((i + ½)·res, (j + ½)·res)."""
    dx, dy = (i + 0.5) * resolution, (j + 0.5) * resolution
    return (origin[0] + math.cos(yaw) * dx - math.sin(yaw) * dy, origin[1] + math.sin(yaw) * dx + math.cos(yaw) * dy)


def ros_point(occupancy, x: float, y: float) -> tuple[float, float]:
    """A planner point in the map frame through the ROS cell formula (continuous cell indices)."""
    u, v = occupancy.world_to_pixel(x, y)
    return ros_cell_centre(occupancy.origin, occupancy.yaw, occupancy.resolution, u, occupancy.height - 1 - v)


@pytest.fixture()
def turned_lab(tmp_path: Path) -> Path:
    """The lab with its map_server origin turned by YAW radians."""
    for name in ("lab.pgm", "lab.roadmap.json"):
        shutil.copy(LAB / name, tmp_path / name)
    meta = yaml.safe_load((LAB / "lab.yaml").read_text())
    meta["origin"] = [meta["origin"][0], meta["origin"][1], YAW]
    (tmp_path / "lab.yaml").write_text(yaml.safe_dump(meta))
    return tmp_path


@given(resolution=st.floats(0.005, 2.0), ox=st.floats(-100, 100), oy=st.floats(-100, 100),
       yaw=st.floats(-math.pi, math.pi), height=st.integers(1, 5000),
       u=st.floats(-10, 5000), v=st.floats(-10, 5000))
@settings(max_examples=examples(300))
def test_pixel_to_map_and_back_is_the_identity_and_agrees_with_ros(resolution, ox, oy, yaw, height, u, v) -> None:
    frame = MapFrame(resolution, (ox, oy), yaw, height)
    x, y = frame.pixel_to_map(u, v)
    assert frame.map_to_pixel(x, y) == pytest.approx((u, v), abs=1e-6)
    assert (x, y) == pytest.approx(ros_cell_centre((ox, oy), yaw, resolution, u, height - 1 - v), abs=1e-6)


def test_with_yaw_zero_the_map_frame_is_the_planners_frame() -> None:
    occupancy = map_from_array(np.full((7, 11), 254, dtype=np.uint8), resolution=0.3, origin=(-2.0, 5.0))
    frame = MapFrame.of(occupancy)
    for u, v in [(0, 0), (10, 6), (3, 2)]:
        assert frame.pixel_to_map(u, v) == pytest.approx(occupancy.pixel_to_world(u, v))


def test_a_turned_map_yaml_is_read_with_its_yaw(turned_lab: Path) -> None:
    occupancy = load_map(turned_lab / "lab.yaml")
    assert occupancy.yaw == pytest.approx(YAW) and load_map(LAB / "lab.yaml").yaw == 0.0


def test_waypoints_and_route_are_the_plans_nodes_in_the_turned_map_frame(turned_lab: Path, capsys) -> None:
    roadmap = Roadmap.load(turned_lab / "lab.roadmap.json")
    occupancy = load_map(turned_lab / "lab.yaml")
    plan = plan_mission(roadmap, "G F q2 & G F q4")
    plan.save(turned_lab / "plan.json")
    out = turned_lab / "wp.yaml"
    assert main(["export", str(turned_lab / "lab.roadmap.json"), str(turned_lab / "plan.json"),
                 "--to", "nav2-waypoints", "--loops", "2", "--out", str(out)]) == 0
    waypoints = yaml.safe_load(out.read_text())["waypoints"]
    nodes = {n.id: n for n in roadmap.nodes}
    driven = plan.run(2) + [plan.suffix[0]]
    driven = [n for i, n in enumerate(driven) if i == 0 or driven[i - 1] != n]
    assert list(waypoints) == [f"waypoint{i}" for i in range(len(driven))]
    for i, name in enumerate(driven):
        point = waypoints[f"waypoint{i}"]
        assert point["pose"][:2] == pytest.approx(ros_point(occupancy, nodes[name].x, nodes[name].y), abs=1e-9)
        w, qx, qy, qz = point["orientation"]
        if i + 1 < len(driven):
            ahead = np.subtract(waypoints[f"waypoint{i + 1}"]["pose"][:2], point["pose"][:2])
            assert yaw_of({"x": qx, "y": qy, "z": qz, "w": w}) == pytest.approx(math.atan2(ahead[1], ahead[0]))

    graph = route_geojson(roadmap, plan, MapFrame.of(occupancy), closed=[("q1", "q3")])
    points = {f["properties"]["id"]: f for f in graph["features"] if f["geometry"]["type"] == "Point"}
    lines = {f["properties"]["id"]: f for f in graph["features"] if f["geometry"]["type"] == "MultiLineString"}
    by_name = {f["properties"]["metadata"]["name"]: f for f in points.values()}
    for name, node in nodes.items():
        feature = by_name[name]
        assert feature["properties"]["frame"] == "map"
        assert feature["geometry"]["coordinates"] == pytest.approx(ros_point(occupancy, node.x, node.y), abs=1e-9)
    assert not set(points) & set(lines)
    pairs = {(points[f["properties"]["startid"]]["properties"]["metadata"]["name"],
              points[f["properties"]["endid"]]["properties"]["metadata"]["name"]) for f in lines.values()}
    assert pairs == {p for e in roadmap.edges for p in ((e.u, e.v), (e.v, e.u))}
    closed = {(points[lines[i]["properties"]["startid"]]["properties"]["metadata"]["name"],
               points[lines[i]["properties"]["endid"]]["properties"]["metadata"]["name"]) for i in graph["closed_edges"]}
    assert closed == {("q1", "q3"), ("q3", "q1")}
    assert all(f["properties"]["cost"] == pytest.approx(roadmap.weight(*p))
               for f, p in zip(lines.values(), [(f["properties"]["metadata"]["name"].split("-")) for f in lines.values()]))


def test_export_errors_are_one_line(turned_lab: Path, capsys) -> None:
    roadmap = Roadmap.load(turned_lab / "lab.roadmap.json")
    plan_mission(roadmap, "F q2").save(turned_lab / "plan.json")
    args = ["export", str(turned_lab / "lab.roadmap.json"), str(turned_lab / "plan.json"), "--to", "nav2-route"]
    assert main([*args, "--closed", "q1,q99", "--out", str(turned_lab / "g.json")]) == 2
    assert capsys.readouterr().err.startswith("error: export: closed edge q1–q99: no node 'q99'")
    assert main([*args, "--out", str(turned_lab / "no" / "g.json")]) == 2
    assert "error: output:" in capsys.readouterr().err


def heading(q) -> float:
    return yaw_of({"x": q.x, "y": q.y, "z": q.z, "w": q.w})


def decoded(data: bytes) -> dict[str, list]:
    """Every message of an MCAP file, decoded by mcap-ros2-support, by topic."""
    import io

    reader = make_reader(io.BytesIO(data), decoder_factories=[DecoderFactory()])
    out: dict[str, list] = {}
    for _, channel, message, ros in reader.iter_decoded_messages():
        out.setdefault(channel.topic, []).append((message.log_time, ros))
    return out


def test_a_simulated_run_on_a_turned_map_records_as_ros2_mcap(turned_lab: Path) -> None:
    roadmap = Roadmap.load(turned_lab / "lab.roadmap.json")
    occupancy = load_map(turned_lab / "lab.yaml")
    plan = plan_mission(roadmap, "F q2")
    run = simulate(roadmap, plan, occupancy_map=occupancy)
    data = mcap_bytes(run_recording(roadmap, run, occupancy))
    topics = decoded(data)
    assert set(topics) == {"/map", "/roadmap", "/ltlvis", "/plan", "/robot/pose", "/tf", "/monitor"}
    (_, grid), = topics["/map"]
    assert (grid.info.width, grid.info.height) == (occupancy.width, occupancy.height)
    assert heading(grid.info.origin.orientation) == pytest.approx(YAW)
    cells = np.asarray(grid.data).reshape(grid.info.height, grid.info.width)
    assert np.array_equal(cells[::-1] == 100, occupancy.occupied) and np.array_equal(cells[::-1] == -1, occupancy.unknown)
    nodes = {n.id: n for n in roadmap.nodes}
    (_, path), = topics["/plan"]
    assert np.allclose([(p.pose.position.x, p.pose.position.y) for p in path.poses],
                       [ros_point(occupancy, nodes[n].x, nodes[n].y) for n in run.planned])
    t_end, last = topics["/robot/pose"][-1]
    x, y, theta = run.trajectory[-1, 1:4]
    assert (last.pose.position.x, last.pose.position.y) == pytest.approx(ros_point(occupancy, x, y))
    assert heading(last.pose.orientation) == pytest.approx(math.remainder(theta + YAW, math.tau))
    assert t_end == pytest.approx(run.trajectory[-1, 0] * 1e9, abs=1)
    assert topics["/tf"][-1][1].transforms[0].child_frame_id == "robot/base_link"
    assert json.loads(topics["/monitor"][-1][1].data)["satisfied"] is True

    import io
    reader = make_reader(io.BytesIO(data))
    qos = {c.topic: c.metadata["offered_qos_profiles"] for c in reader.get_summary().channels.values()}
    assert yaml.safe_load(qos["/map"])[0]["durability"] == 1 and yaml.safe_load(qos["/robot/pose"])[0]["durability"] == 2

    bag = turned_lab / "run.mcap"
    bag.write_bytes(data)
    with AnyReader([bag]) as rosbag:
        read = [(c.topic, rosbag.deserialize(raw, c.msgtype)) for c, _, raw in rosbag.messages()]
    assert len(read) == sum(len(v) for v in topics.values())


def test_a_live_run_records_its_closures_and_replans(tmp_path: Path) -> None:
    roadmap = Roadmap.load(LAB / "lab.roadmap.json")
    occupancy = load_map(LAB / "lab.yaml")
    execution = execute(roadmap, "G F q2 & G F q4", occupancy_map=occupancy, duration=15.0,
                        events=[BlockEdge(2.0, "q1", "q3")])
    topics = decoded(mcap_bytes(execution_recording(roadmap, execution, occupancy)))
    replans = [json.loads(m.data) for _, m in topics["/replans"]]
    assert [r["reason"] for r in replans] == [r.reason for r in execution.replans] and len(replans) >= 2
    assert len(topics["/plan"]) == len(replans) and len(topics["/roadmap"]) == 2
    closed_marker = next(m for m in topics["/roadmap"][-1][1].markers if m.ns == "blocked")
    assert len(closed_marker.points) == 2
    assert [json.loads(m.data).get("entered") for _, m in topics["/monitor"]][:-1] == list(execution.word)


@pytest.mark.slow
def test_mcap_flags_write_files_the_readers_decode(tmp_path: Path, capsys) -> None:
    for name in ("lab.yaml", "lab.pgm", "lab.roadmap.json"):
        shutil.copy(LAB / name, tmp_path / name)
    rm = str(tmp_path / "lab.roadmap.json")
    plan_mission(Roadmap.load(rm), "F q2").save(tmp_path / "plan.json")
    runs = {
        "sim": ["simulate", rm, str(tmp_path / "plan.json")],
        "live": ["execute", rm, "--formula", "F q2", "--duration", "5"],
        "team": ["team", rm, "--robot", "a=q0", "--robot", "b=q4", "--formula", "F q2", "--simulate"],
        "replay": ["replay", str(LAB.parent.parent / "examples" / "lab-experiment1.json"), "--out", str(tmp_path / "r")],
    }
    for name, args in runs.items():
        assert main([*args, "--mcap", str(tmp_path / f"{name}.mcap")]) == 0, capsys.readouterr().err
        assert "/map" in decoded((tmp_path / f"{name}.mcap").read_bytes())
    assert {"/a/pose", "/b/pose", "/a/plan"} <= set(decoded((tmp_path / "team.mcap").read_bytes()))
    assert {"/plan", "/robot/pose"} <= set(decoded((tmp_path / "replay.mcap").read_bytes()))
    assert "replay.mcap" not in json.loads((tmp_path / "r" / "manifest.json").read_text())["files"]


@given(resolution=st.floats(0.01, 0.5), ox=st.floats(-50, 50), oy=st.floats(-50, 50), yaw=st.floats(-math.pi, math.pi))
@settings(max_examples=examples(50))
def test_waypoints_and_route_follow_any_map_frame(resolution, ox, oy, yaw) -> None:
    import dataclasses

    occupancy = dataclasses.replace(map_from_array(np.full((40, 30), 254, dtype=np.uint8), resolution=resolution,
                                                   origin=(ox, oy)), yaw=yaw)
    x0, y0, x1, y1 = occupancy.bounds
    corners = {"a": (x0, y0), "b": (x1, y0), "c": (x1, y1), "d": (x0, y1)}
    roadmap = Roadmap.model_validate({"nodes": [{"id": k, "x": x, "y": y} for k, (x, y) in corners.items()],
                                      "edges": [{"u": u, "v": v} for u, v in ("ab", "bc", "cd", "da")]})
    plan = plan_mission(roadmap, "G F c", start="a")
    frame = MapFrame.of(occupancy)
    waypoints = yaml.safe_load(waypoints_yaml(roadmap, plan, frame))["waypoints"]
    driven = plan.run() + [plan.suffix[0]]
    driven = [n for i, n in enumerate(driven) if i == 0 or driven[i - 1] != n]
    for i, name in enumerate(driven):
        assert waypoints[f"waypoint{i}"]["pose"][:2] == pytest.approx(ros_point(occupancy, *corners[name]), abs=1e-6)
    graph = json.loads(json.dumps(route_geojson(roadmap, plan, frame)))
    for feature in graph["features"][:4]:
        name = feature["properties"]["metadata"]["name"]
        assert feature["geometry"]["coordinates"] == pytest.approx(ros_point(occupancy, *corners[name]), abs=1e-6)
