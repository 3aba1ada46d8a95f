"""``eltlvis replay``: scripts run through the session model, files, messages, path confinement."""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image

from conftest import examples
from eltlvis_web.cli import main
from eltlvis_web.commands.replay import PROJECT_ROOT, perform, replay, resolve_path
from eltlvis_web.session import Session, SessionError, SessionScript
from planner.planning.plan import Plan
from planner.roadmap import Roadmap


def write_room(folder: Path, stem: str = "room") -> Path:
    """A free 2 m x 3 m room (one-pixel walls, 0.025 m/px) with its map_server YAML."""
    folder.mkdir(parents=True, exist_ok=True)
    pixels = np.full((120, 80), 254, dtype=np.uint8)
    pixels[0, :] = pixels[-1, :] = pixels[:, 0] = pixels[:, -1] = 0
    buffer = io.BytesIO()
    Image.fromarray(pixels).save(buffer, format="PNG")
    (folder / f"{stem}.png").write_bytes(buffer.getvalue())
    yaml = folder / f"{stem}.yaml"
    yaml.write_text(f"image: {stem}.png\nresolution: 0.025\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                    "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    return yaml


SQUARE = [
    {"do": "set_mode", "mode": "roadmap"},
    {"do": "add_node", "x": 0.5, "y": 0.5},
    {"do": "add_node", "x": 1.5, "y": 0.5},
    {"do": "add_node", "x": 1.5, "y": 2.0},
    {"do": "add_edge", "u": "q0", "v": "q1"},
    {"do": "add_edge", "u": "q1", "v": "q2"},
]
"""A small roadmap q0 - q1 - q2 in the room."""


def write_script(path: Path, actions: list[dict], map_name: str | None = "room.yaml") -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"format": "eltlvis-session", "version": 1, "map": map_name, "actions": actions}))
    return path


def snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


@pytest.fixture
def room(tmp_path: Path) -> Path:
    return write_room(tmp_path)


def test_a_whole_session_replays_and_writes_every_result(room: Path, tmp_path: Path, capsys) -> None:
    script = write_script(tmp_path / "s.json", SQUARE + [
        {"do": "set_mode", "mode": "sketch"},
        {"do": "sketch", "points": [[0.5, 0.6], [1.4, 0.6], [1.45, 1.9]]},
        {"do": "set_mode", "mode": "ltl"},
        {"do": "set_formula", "text": "q0 && F q2"},
        {"do": "plan"},
        {"do": "simulate", "loops": 1},
    ])
    out = tmp_path / "out"
    assert main(["replay", str(script), "--out", str(out)]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["formula"] == "q0 && F q2"
    assert printed["plan"]["prefix"][:2] == ["q0", "q1"] and printed["plan"]["suffix"] == ["q2"]
    assert printed["cost"]["total"] == pytest.approx(2.5)
    assert printed["reached"] == printed["planned"] and printed["collisions"] == 0 and printed["finished"]
    assert printed["sketches"] == [["q0", "q1", "q2"]]
    names = {"roadmap.json", "spec.json", "formula.txt", "plan.json", "trajectory.csv", "session.png", "manifest.json"}
    assert {Path(p).name for p in printed["files"].values()} == names == {p.name for p in out.iterdir()}
    roadmap = Roadmap.load(out / "roadmap.json")
    assert roadmap.ids == ("q0", "q1", "q2") and roadmap.map is not None and roadmap.map.image == "../room.png"  # relative to out/
    assert (out / "formula.txt").read_text() == "q0 && F q2\n"
    plan = Plan.load(out / "plan.json")
    assert plan.prefix == printed["plan"]["prefix"]
    rows = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    assert (out / "trajectory.csv").read_text().splitlines()[0] == "t,x,y,theta,v,omega"
    assert np.hypot(rows[-1, 1] - 1.5, rows[-1, 2] - 2.0) < 0.2  # the robot ended at q2
    with Image.open(out / "session.png") as picture:
        assert picture.format == "PNG" and picture.width >= 700


def test_the_replay_does_what_the_browser_session_did(room: Path, tmp_path: Path) -> None:
    """A script saved from a session replays, through the command, to the same document."""
    live = Session(room, autosave=False)
    for record in SQUARE:
        getattr(live, record["do"])(**{k: v for k, v in record.items() if k != "do"})
    live.move_node("q2", 1.2, 2.2)
    live.remove_edge("q1", "q2")
    live.add_edge("q0", "q2")
    live.set_mode("ltl")
    live.add_spec_node(0.5, 0.5)
    live.add_spec_node(1.2, 2.2)
    live.add_spec_edge("n0", "n1")
    live.plan()
    script = live.script()  # its map is the room's absolute path, inside the script's folder
    path = tmp_path / "browser.json"
    script.save(path)
    summary = replay(path, tmp_path / "out")
    assert summary["formula"] == live.formula == "q0 & F q2"
    assert summary["plan"] == {"start": "q0", "prefix": ["q0"], "suffix": ["q2"]}
    again = Session(room, autosave=False)
    perform(again, SessionScript.load(path), tmp_path, tmp_path / "out")
    assert again.document() == live.document()


@settings(max_examples=examples(15), deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.tuples(st.sampled_from(["add", "move", "edge", "unedge"]), st.integers(0, 5),
                          st.integers(0, 5), st.floats(0.1, 1.9), st.floats(0.1, 2.9)), max_size=12))
def test_any_script_of_roadmap_edits_replays_like_the_session_model(tmp_path: Path, steps) -> None:
    """Oracle: the session model's own ``replay`` (all or nothing) on the same script."""
    live = Session(None, autosave=False)
    for kind, a, b, x, y in steps:
        ids = live.state.roadmap.ids
        try:
            if kind == "add" or not ids:
                live.add_node(x, y)
            elif kind == "move":
                live.move_node(ids[a % len(ids)], x, y)
            elif kind == "edge":
                live.add_edge(ids[a % len(ids)], ids[b % len(ids)])
            else:
                live.remove_edge(ids[a % len(ids)], ids[b % len(ids)])
        except Exception:
            pass  # a refused intent is not recorded
    script = live.script()
    mine = Session(None, autosave=False)
    perform(mine, script, tmp_path, tmp_path)
    assert mine.document() == Session.replay(script).document() == live.document()


# ---------------------------------------------------------------------- failures

def test_a_broken_action_stops_with_its_number_and_keeps_earlier_files(room: Path, tmp_path: Path, capsys) -> None:
    out = tmp_path / "out"
    good = write_script(tmp_path / "good.json", SQUARE + [{"do": "set_formula", "text": "F q2"}, {"do": "plan"}])
    assert main(["replay", str(good), "--out", str(out)]) == 0
    before = snapshot(out)
    capsys.readouterr()
    broken = write_script(tmp_path / "broken.json", [
        {"do": "add_node", "x": 0.5, "y": 0.5},
        {"do": "add_node", "x": 1.5, "y": 2.5},
        {"do": "add_edge", "u": "q0", "v": "q1"},
        {"do": "save_roadmap"},
        {"do": "set_formula", "text": "F (q0 U"},
        {"do": "plan"},
    ])
    assert main(["replay", str(broken), "--out", str(out)]) == 2
    captured = capsys.readouterr()
    assert captured.err.strip() == "error: action 5 (set_formula): column 7: expected a formula after 'U'"
    assert "Traceback" not in captured.err and captured.out == ""
    after = snapshot(out)
    saved = Roadmap.loads(after.pop("roadmap.json").decode())
    assert [(n.x, n.y) for n in saved.nodes] == [(0.5, 0.5), (1.5, 2.5)]  # what action 4 saved
    before.pop("roadmap.json")
    assert after == before  # everything else from the good replay is untouched
    assert not list(out.glob(".*"))  # no temporary files left behind


@pytest.mark.parametrize(("action", "message"), [
    ({"do": "fly"}, "error: action 1: do: unknown action 'fly'"),
    ({"do": "add_node", "x": 1}, "error: action 1 (add_node): missing a required argument: 'y'"),
    ({"do": "add_node", "x": 1, "y": 1, "z": 2}, "error: action 1 (add_node): got an unexpected keyword argument 'z'"),
    ({"do": "add_node", "x": 9.0, "y": 1.0}, "error: action 1 (add_node): (9.00, 1.00): outside the map"),
    ({"do": "add_edge", "u": "q0", "v": "q7"}, "error: action 1 (add_edge): "),
    ({"do": "simulate"}, "error: action 1 (simulate): there is no plan yet: press Plan first"),
    ({"do": "set_mode", "mode": "draw"}, "error: action 1 (set_mode): 'draw': choose one of roadmap, sketch, ltl"),
])
def test_each_bad_action_gets_a_message_that_says_which(room: Path, tmp_path: Path, capsys, action, message) -> None:
    script = write_script(tmp_path / "s.json", [action])
    assert main(["replay", str(script), "--out", str(tmp_path / "out")]) == 2
    assert capsys.readouterr().err.startswith(message)
    assert not (tmp_path / "out" / "session.png").exists()


def test_a_specification_no_run_satisfies_exits_3_with_the_reason(room: Path, tmp_path: Path, capsys) -> None:
    script = write_script(tmp_path / "s.json", SQUARE + [{"do": "set_formula", "text": "G !q0"}, {"do": "plan"}])
    assert main(["replay", str(script), "--out", str(tmp_path / "out")]) == 3
    captured = capsys.readouterr()
    assert json.loads(captured.out)["plan"] is None
    assert captured.err.startswith("error: no plan: action 8 (plan): ")


def test_a_malformed_script_names_the_field(tmp_path: Path, capsys) -> None:
    path = tmp_path / "s.json"
    path.write_text(json.dumps({"format": "eltlvis-session", "version": 1, "actions": {"do": "plan"}}))
    assert main(["replay", str(path), "--out", str(tmp_path / "out")]) == 2
    assert capsys.readouterr().err.startswith("error: session")


# ---------------------------------------------------------------------- where files come from and go

def test_replay_never_writes_beside_the_map(room: Path, tmp_path: Path) -> None:
    """``save_roadmap`` and leaving Roadmap mode (the browser's autosave) write only into DIR."""
    script = write_script(tmp_path / "s.json", SQUARE + [{"do": "save_roadmap"}, {"do": "set_mode", "mode": "sketch"}])
    before = snapshot(tmp_path)
    summary = replay(script, tmp_path / "out")
    assert not (tmp_path / "room.roadmap.json").exists()
    assert snapshot(tmp_path) == before
    assert summary["saved_during_replay"] == [str(tmp_path / "out" / "roadmap.json")]


def test_maps_are_found_beside_the_script_then_in_the_project(tmp_path: Path) -> None:
    write_room(tmp_path / "scripts" / "maps" / "lab", stem="lab")  # shadows the project's lab
    here = write_script(tmp_path / "scripts" / "a.json", [], map_name="maps/lab/lab.yaml")
    assert replay(here, tmp_path / "o1")["map"] == str((tmp_path / "scripts/maps/lab/lab.yaml").resolve())
    there = write_script(tmp_path / "other" / "b.json", [{"do": "load_map", "path": "maps/lab/lab.yaml"}],
                         map_name=None)
    assert replay(there, tmp_path / "o2")["map"] == str(PROJECT_ROOT / "maps/lab/lab.yaml")


@pytest.mark.parametrize("name", ["../outside/room.yaml", "{outside}/room.yaml", "scripts/../../outside/room.yaml"])
def test_a_map_outside_the_scripts_folder_and_the_project_is_refused(tmp_path: Path, capsys, name: str) -> None:
    outside = write_room(tmp_path / "outside").parent
    name = name.format(outside=outside)
    for i, script in enumerate([
        write_script(tmp_path / "scripts" / "s.json", [], map_name=name),
        write_script(tmp_path / "scripts" / "t.json", [{"do": "load_map", "path": name}], map_name=None),
    ]):
        assert main(["replay", str(script), "--out", str(tmp_path / "out")]) == 2
        err = capsys.readouterr().err
        assert "lies outside the script's folder and the project's folder" in err
        assert err.startswith("error: session: map: " if i == 0 else "error: action 1 (load_map): path: ")
    assert not (tmp_path / "out" / "session.png").exists()


def test_a_map_yaml_naming_an_image_outside_is_refused(tmp_path: Path) -> None:
    write_room(tmp_path / "outside")
    (tmp_path / "scripts").mkdir()
    (tmp_path / "scripts" / "sly.yaml").write_text(
        "image: ../outside/room.png\nresolution: 0.025\norigin: [0, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    with pytest.raises(SessionError, match="names the image '../outside/room.png', which lies outside"):
        resolve_path("sly.yaml", tmp_path / "scripts", "map")


def test_a_missing_map_says_where_it_was_looked_for(tmp_path: Path) -> None:
    with pytest.raises(SessionError, match="no file 'nowhere.yaml' in"):
        resolve_path("nowhere.yaml", tmp_path, "map")


def test_the_default_folder_is_the_scripts_stem_dot_out_in_the_current_folder(
        room: Path, tmp_path: Path, monkeypatch) -> None:
    script = write_script(tmp_path / "scripts" / "mine.json", [], map_name="../room.yaml")
    with pytest.raises(SessionError):
        replay(script)  # the map is outside the script's folder (and the project)
    script = write_script(tmp_path / "mine.json", SQUARE)
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    summary = replay(script)
    assert Path(summary["files"]["picture"]) == work / "mine.out" / "session.png"
