"""Every input path: uploads, files, scripts and the command line (docs/security.md).

Each case is one that broke: an uploaded YAML whose ``image`` names a file of the server, an
upload whose name shadows another's roadmap, reads of ``/dev/zero``, links out of a script's
folder, deep nesting and 5,000-digit numbers, map_server's ``5e-2``, outputs that cannot be
written, a closed pipe, stale replay outputs and orphan temporary files.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from eltlvis_web.cli import main
from eltlvis_web.session import Session, SessionError
from planner.io.atomic import ORPHAN_AGE, write_text_atomic
from planner.errors import MapError, RoadmapError
from planner.maps import load_map_bytes, parse_map_yaml, roadmap_path
from planner.roadmap import Roadmap

ROOT = Path(__file__).resolve().parent.parent
LAB = ROOT / "maps" / "lab"
YAML = "image: {image}\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"


def png(value: int = 254, size: tuple[int, int] = (200, 300)) -> bytes:
    buffer = io.BytesIO()
    Image.fromarray(np.full(size, value, dtype=np.uint8)).save(buffer, format="PNG")
    return buffer.getvalue()


def test_an_uploaded_yaml_never_makes_the_server_read_the_file_it_names(tmp_path: Path) -> None:
    secret = tmp_path / "secret_floorplan.png"
    secret.write_bytes(png(0))
    s = Session(workdir=tmp_path / "work")
    with pytest.raises(SessionError, match="names the image"):
        s.upload_map("mine.png", png(), "mine.yaml", YAML.format(image=secret).encode())
    with pytest.raises(SessionError, match="names the image"):
        s.upload_map("mine.png", png(), "mine.yaml", YAML.format(image="/dev/zero").encode())
    assert s.map is None
    stored = Path(s.upload_map("secret_floorplan.png", png(254), "x.yaml", YAML.format(image=secret).encode()))
    assert stored.is_relative_to(tmp_path / "work" / "uploads")  # only the uploaded bytes, stored
    assert parse_map_yaml(stored.read_bytes()).image == "secret_floorplan.png"  # the file beside it
    assert s.map.sha256 != __import__("hashlib").sha256(secret.read_bytes()).hexdigest()
    assert bool(s.map.free.all())  # the uploaded all-free image, not the secret all-dark one


def test_no_upload_name_shadows_another_uploads_image_or_roadmap(tmp_path: Path) -> None:
    s = Session(workdir=tmp_path / "work")
    first = Path(s.upload_map("mine.png", png(254)))
    s.add_node(1.0, 1.0)
    s.save_roadmap()
    saved = roadmap_path(first).read_bytes()
    with pytest.raises(SessionError, match="map image is a"):
        s.upload_map("mine.roadmap.json", png(200))
    second = Path(s.upload_map("mine.png", png(200)))  # same name, other picture
    assert second != first and first.read_bytes() == png(254) and roadmap_path(first).read_bytes() == saved
    s.load_map(str(first))
    assert [n.id for n in s.state.roadmap.nodes] == ["q0"]  # the first upload's work is still there


@pytest.mark.parametrize("text", ["[" * 100_000 + "]" * 100_000, "x: " + "1" * 5000])
def test_deep_or_huge_yaml_is_a_clear_error(text: str) -> None:
    with pytest.raises(MapError, match="map yaml"):
        parse_map_yaml(text)


def test_map_server_numbers_are_read_as_map_server_reads_them() -> None:
    assert parse_map_yaml(YAML.format(image="a.pgm").replace("0.05", "5e-2")).resolution == 0.05
    for bad in ("nan", "'inf'", "abc"):
        with pytest.raises(MapError, match="resolution"):
            parse_map_yaml(YAML.format(image="a.pgm").replace("0.05", bad))


@pytest.mark.parametrize("text", ['{"nodes": ' + "[" * 100_000 + "]" * 100_000 + "}",
                                  '{"nodes": [{"id": "q0", "x": ' + "1" * 5000 + ', "y": 0}]}'])
def test_deep_or_huge_json_is_a_clear_error(text: str) -> None:
    with pytest.raises(RoadmapError, match="roadmap"):
        Roadmap.loads(text)


def test_reads_are_bounded_whatever_stat_says(tmp_path: Path) -> None:
    with pytest.raises(RoadmapError, match="not a regular file"):
        Roadmap.load("/dev/zero")
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    with pytest.raises(RoadmapError, match="not a regular file"):
        Roadmap.load(fifo)  # would block forever on a plain open()


def test_outputs_that_cannot_be_written_are_error_lines(tmp_path: Path, capsys) -> None:
    assert main(["roadmap", str(LAB / "lab.yaml"), "--out", str(tmp_path / "no" / "such" / "r.json")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: output: ") and "r.json: No such file or directory" in err and ".tmp" not in err
    plan = tmp_path / "plan.json"
    assert main(["plan", str(LAB / "lab.roadmap.json"), "--formula", "G F q1"]) == 0
    plan.write_text(capsys.readouterr().out)
    assert main(["simulate", str(LAB / "lab.roadmap.json"), str(plan), "--trajectory", str(tmp_path)]) == 2
    assert "Is a directory" in capsys.readouterr().err
    assert main(["simulate", str(LAB / "lab.roadmap.json"), str(plan), "--loops", "1000000"]) == 2
    assert "1 to 100" in capsys.readouterr().err


def test_a_closed_pipe_is_one_error_line_not_a_traceback() -> None:
    reader = subprocess.Popen([sys.executable, "-m", "eltlvis_web.cli", "roadmap", str(LAB / "lab.yaml")],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, env={**os.environ, "PYTHONPATH": str(ROOT)})
    reader.stdout.close()  # the reader is gone before the result is printed, as `| head` can be
    err = reader.stderr.read().decode()
    assert reader.wait(timeout=120) == 2
    assert "Traceback" not in err and "error: output: stdout" in err


def test_simulate_does_not_follow_an_absolute_map_image(tmp_path: Path, capsys) -> None:
    shutil.copytree(LAB, tmp_path / "lab")
    rm = Roadmap.load(tmp_path / "lab" / "lab.roadmap.json")
    outside = tmp_path / "elsewhere.png"
    outside.write_bytes(png())
    moved = rm.model_copy(update={"map": rm.map.model_copy(update={"image": str(outside)})})
    (tmp_path / "lab" / "lab.yaml").unlink()
    (tmp_path / "lab" / "lab.roadmap.json").write_text(moved.dumps())
    assert main(["plan", str(tmp_path / "lab" / "lab.roadmap.json"), "--formula", "G F q1"]) == 0
    (tmp_path / "plan.json").write_text(capsys.readouterr().out)
    assert main(["simulate", str(tmp_path / "lab" / "lab.roadmap.json"), str(tmp_path / "plan.json")]) == 2
    assert "is an absolute path, which is not followed" in capsys.readouterr().err


def test_replay_refuses_a_roadmap_link_out_of_the_script_folder_and_replaces_its_own_outputs(tmp_path: Path, capsys) -> None:
    folder = tmp_path / "shared"
    shutil.copytree(LAB, folder)
    outside = tmp_path / "private.roadmap.json"
    outside.write_text((LAB / "lab.roadmap.json").read_text())
    (folder / "lab.roadmap.json").unlink()
    (folder / "lab.roadmap.json").symlink_to(outside)
    script = folder / "s.json"
    script.write_text(json.dumps({"format": "eltlvis-session", "version": 1, "map": "lab.yaml", "actions": []}))
    assert main(["replay", str(script), "--out", str(tmp_path / "out")]) == 2
    assert "is a link to" in capsys.readouterr().err
    (folder / "lab.roadmap.json").unlink()
    shutil.copy(LAB / "lab.roadmap.json", folder / "lab.roadmap.json")
    planned = {"format": "eltlvis-session", "version": 1, "map": "lab.yaml",
               "actions": [{"do": "set_formula", "text": "G F q1"}, {"do": "plan"}]}
    script.write_text(json.dumps(planned))
    out = tmp_path / "out"
    (out / "notes.txt").parent.mkdir(exist_ok=True)
    (out / "notes.txt").write_text("mine")
    assert main(["replay", str(script), "--out", str(out)]) == 0
    assert (out / "plan.json").exists()
    script.write_text(json.dumps({**planned, "actions": planned["actions"][:1]}))
    assert main(["replay", str(script), "--out", str(out)]) == 0
    manifest = json.loads((out / "manifest.json").read_text())
    assert not (out / "plan.json").exists() and "plan.json" not in manifest["files"]  # the stale plan went
    assert (out / "notes.txt").read_text() == "mine"  # what the replay did not write stays
    capsys.readouterr()


def test_orphan_temporary_files_of_killed_writes_are_removed(tmp_path: Path) -> None:
    target = tmp_path / "lab.roadmap.json"
    old, young = tmp_path / ".lab.roadmap.json.abc123.tmp", tmp_path / ".lab.roadmap.json.def456.tmp"
    for orphan in (old, young):
        orphan.write_bytes(b"x" * 1000)
    past = time.time() - ORPHAN_AGE - 5
    os.utime(old, (past, past))
    other = tmp_path / ".other.json.abc.tmp"
    other.write_text("")
    os.utime(other, (past, past))
    write_text_atomic(target, "{}")
    assert not old.exists() and young.exists() and other.exists()  # a write under way stays; other files too


def test_an_image_too_large_to_build_is_refused_before_decoding_with_what_it_would_cost() -> None:
    buffer = io.BytesIO()
    Image.new("1", (5000, 5000), 1).save(buffer, format="PNG")  # 25 MP in a few KB
    with pytest.raises(MapError, match=r"5000 x 5000 pixels would take about 0\.6 GB to build; maps up to 20 megapixels"):
        load_map_bytes(buffer.getvalue(), name="bomb.png")
    assert len(buffer.getvalue()) < 100_000
