"""Where the interface saves roadmaps: bundled files stay as shipped, the user's edits are saved in
the data folder after every edit (so Ctrl-C loses nothing), opened from there, and can be reset."""

from __future__ import annotations

import shutil
from pathlib import Path

import viser

from conftest import wait_for
from eltlvis_web.app import App
from eltlvis_web.commands.serve import DEFAULT_MAP
from eltlvis_web.session import Session
from planner.roadmap import Roadmap
from test_binding import Browserless

ROOT = Path(__file__).resolve().parent.parent


def project_files() -> dict[str, bytes]:
    """Every file of the bundled maps and the examples, by path."""
    return {str(p.relative_to(ROOT)): p.read_bytes()
            for folder in ("maps", "examples") for p in sorted((ROOT / folder).rglob("*")) if p.is_file()}


def test_serving_the_bundled_lab_saves_edits_in_the_data_folder_and_writes_nothing_in_the_project(tmp_path: Path) -> None:
    before = project_files()
    bundled = Roadmap.load(ROOT / "maps" / "lab" / "lab.roadmap.json")
    data = tmp_path / "data"
    session = Session(DEFAULT_MAP, workdir=data, save_delay=0.05)  # as eltlvis serve makes it
    mine = data / "roadmaps" / "maps" / "lab" / "lab.roadmap.json"
    assert session.roadmap_file() == mine
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = App(session, server, maps={"lab": DEFAULT_MAP})
    client = Browserless(server.get_port())
    try:
        client.camera()
        wait_for(lambda: server.get_clients())
        client.gui(app.panel.mode, "Roadmap")
        wait_for(lambda: session.state.mode == "roadmap")
        client.click(1.2, 2.6)
        wait_for(lambda: len(session.state.roadmap.nodes) == len(bundled.nodes) + 1)
        wait_for(lambda: mine.is_file())  # saved after the edit, before leaving the mode
        assert len(Roadmap.load(mine).nodes) == len(bundled.nodes) + 1
        session.move_node("q6", 1.25, 2.65)  # an edit just before Ctrl-C …
        session.flush()  # … is saved by serve's shutdown
        assert Roadmap.load(mine).node("q6").x == 1.25
        client.gui(app.panel.mode, "Sketch")
        wait_for(lambda: session.state.mode == "sketch")
        app.jobs.wait()
    finally:
        client.close()
        app.close()
        server.stop()
    assert project_files() == before
    assert sorted(p.name for p in data.rglob("*") if p.is_file()) == ["lab.roadmap.json"]

    again = Session(DEFAULT_MAP, workdir=data)  # opened from the data folder next time
    assert again.state.roadmap.ids == bundled.ids + ("q6",)
    again.set_mode("roadmap")
    again.reset_roadmap()  # "Reset to the bundled roadmap"
    assert again.state.roadmap.ids == bundled.ids
    again.set_mode("sketch")
    assert Roadmap.load(mine).ids == bundled.ids and project_files() == before


def test_a_map_outside_the_project_keeps_its_roadmap_beside_it(tmp_path: Path) -> None:
    for name in ("lab.yaml", "lab.pgm", "lab.roadmap.json"):
        shutil.copyfile(ROOT / "maps" / "lab" / name, tmp_path / name)
    s = Session(tmp_path / "lab.yaml", workdir=tmp_path / "data")
    assert s.roadmap_file() == (tmp_path / "lab.roadmap.json").resolve()
    s.set_mode("roadmap")
    s.add_node(1.2, 2.6)
    s.set_mode("sketch")
    assert len(Roadmap.load(tmp_path / "lab.roadmap.json").nodes) == 7 and not (tmp_path / "data").exists()
