"""``eltlvis robot`` from the command line against the simulated rosbridge, and the mission's
holding and resuming when edges close and open."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

pytest.importorskip("roslibpy", reason="install the ros extra: pip install -e '.[ros]'")

from mcap.reader import make_reader  # noqa: E402
from mcap_ros2.decoder import DecoderFactory  # noqa: E402

from eltlvis_web.cli import main  # noqa: E402
from planner.ltl import holds  # noqa: E402
from planner.maps import load_map  # noqa: E402
from planner.roadmap import Roadmap  # noqa: E402
from robot_link.mission import Mission  # noqa: E402
from robot_link.sim_bridge import SimBridge  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
LAB = ROOT / "maps" / "lab"


@pytest.mark.slow
def test_robot_drives_a_session_scripts_mission_and_records_it(tmp_path: Path, capsys) -> None:
    for name in ("lab.yaml", "lab.pgm", "lab.roadmap.json"):
        shutil.copy(LAB / name, tmp_path / name)
    roadmap = Roadmap.load(tmp_path / "lab.roadmap.json")
    bridge = SimBridge(roadmap, load_map(tmp_path / "lab.yaml"), speed=20.0)
    bridge.start()
    try:
        code = main(["robot", bridge.url, str(tmp_path / "lab.roadmap.json"), "--session",
                     str(ROOT / "examples" / "lab-experiment1.json"), "--duration", "60",
                     "--mcap", str(tmp_path / "run.mcap")])
    finally:
        bridge.stop()
    captured = capsys.readouterr()
    assert code == 0, captured.err
    out = json.loads(captured.out)
    assert out["url"] == bridge.url and out["word"][0] == roadmap.start and len(out["word"]) > 2
    assert "connected to rosbridge" in captured.err and "Traceback" not in captured.err
    with open(tmp_path / "run.mcap", "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        topics = {channel.topic for _, channel, _, _ in reader.iter_decoded_messages()}
    assert {"/map", "/plan", "/robot/pose", "/replans"} <= topics


@pytest.mark.parametrize("args, message", [
    (["http://robot:9090"], "write the rosbridge URL as ws://HOST:PORT"),
    (["ws://127.0.0.1:9", "--stall", "0"], "--stall: 0.0: must be a positive number of seconds"),
])
def test_bad_robot_arguments_are_one_line(args, message, capsys) -> None:
    url, *rest = args
    assert main(["robot", url, str(LAB / "lab.roadmap.json"), "--formula", "F q2", *rest]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and message in err and "Traceback" not in err


def test_a_mission_cut_off_holds_says_why_and_resumes_when_an_edge_opens() -> None:
    roadmap = Roadmap.load(LAB / "lab.roadmap.json")
    mission = Mission(roadmap, "F q5")
    while mission.here != "q2":
        mission.reached(float(len(mission.word)))
    assert mission.target == "q5"
    stopped = mission.stuck(10.0, "nav2 aborted the goal")
    assert mission.target is None and "q2–q5" in stopped.stopped
    resumed = mission.unblock("q2", "q5", 12.0)
    assert resumed.stopped is None and mission.target == "q5"
    mission.reached(13.0)
    assert mission.done and holds(mission.formula, [set(mission.nodes[n].props) for n in mission.word],
                                  [set(mission.nodes["q5"].props)])
