"""What the server and the command line bound (docs/security.md, "Counts, names and links").

A raw byte in the handshake is refused cleanly and leaves no client state behind; every count
and duration a user gives has an upper bound and a clear error; ``serve`` fails at once on a bad
port or host; unfinished uploads are bounded over all clients; an upload name is shortened, a
linked upload folder refused; a stale manifest cannot point outside the replay's folder; a
sketch point is two numbers and a node id at most 100 characters.
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import socket
from pathlib import Path
from typing import Iterator

import pytest
import viser
from hypothesis import given, settings
from hypothesis import strategies as st
from test_binding import LAB, Browserless, wait_for
from test_guard_websocket import serve

from conftest import examples
from eltlvis_web import guard
from eltlvis_web.app import App
from eltlvis_web.cli import main
from eltlvis_web.commands.serve import check_address
from eltlvis_web.guard import MAX_STREAMING, MAX_STREAMING_BYTES, MAX_UPLOAD_BYTES, refusal, token_in
from eltlvis_web.session import Session, SessionError
from planner.errors import PlannerError
from planner.roadmap import MAX_IDENTIFIER, Roadmap

TOKEN = "s3cret-token"


@pytest.fixture(scope="module")
def tokened(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[App, int]]:
    """A loopback server that still asks for a token (as one bound beyond loopback does)."""
    app, port = serve(tmp_path_factory.mktemp("token"), token=TOKEN)
    yield app, port
    app.close()
    app.server.stop()


def handshake(port: int, path: bytes) -> int | None:
    """Open a websocket with this raw request path (bytes no client library sends) and return
    the close code the server answered with (None if it sent anything else first)."""
    with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
        key = base64.b64encode(os.urandom(16))
        sock.sendall(b"GET " + path + b" HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nUpgrade: websocket\r\n"
                     b"Connection: Upgrade\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Key: %s\r\n"
                     b"Sec-WebSocket-Protocol: viser-v%s\r\n\r\n" % (port, key, viser.__version__.encode()))
        data = b""
        while b"\r\n\r\n" not in data or len(data.split(b"\r\n\r\n", 1)[1]) < 4:
            chunk = sock.recv(4096)
            if not chunk:
                break
            data += chunk
    head, _, frame = data.partition(b"\r\n\r\n")
    assert head.startswith(b"HTTP/1.1 101"), head[:80]
    return int.from_bytes(frame[2:4], "big") if frame[:1] == b"\x88" else None


def tracked(app: App) -> tuple[int, int, int]:
    """The client state viser and the guard keep: per-connection states, live connections, refused ids."""
    ws = app.server._websock_server
    return len(ws._client_state_from_id), len(ws._live_connections), len(app.guard.refused)


@pytest.mark.slow
def test_a_raw_byte_in_the_token_is_refused_with_1008_and_a_thousand_tries_leave_nothing(tokened: tuple[App, int]) -> None:
    app, port = tokened
    baseline = tracked(app)
    paths = (b"/?token=\xff", b"/\xff?token=x", b"/?token=%ff\xfe")
    codes = {handshake(port, paths[i % len(paths)]) for i in range(1000)}
    assert codes == {1008}  # refused as a wrong token (1011 was the guard raising)
    wait_for(lambda: tracked(app) == baseline)
    assert app.guard.rejected[-1] == "missing or wrong token"


def test_a_handshake_the_guard_cannot_read_is_refused_and_leaves_nothing(
        tokened: tuple[App, int], monkeypatch: pytest.MonkeyPatch) -> None:
    app, port = tokened
    baseline = tracked(app)

    def unreadable(*args: object) -> str:
        raise UnicodeError("a header no check foresaw")

    monkeypatch.setattr(guard, "refusal", unreadable)
    assert handshake(port, f"/?token={TOKEN}".encode()) == 1008
    wait_for(lambda: tracked(app) == baseline)
    assert app.guard.rejected[-1] == "unreadable handshake (UnicodeError)"


class Headers:
    def __init__(self, origin: list[str], host: list[str]) -> None:
        self.values = {"Origin": origin, "Host": host}

    def get_all(self, name: str) -> list[str]:
        return self.values[name]


TEXT = st.text(st.characters(min_codepoint=0, max_codepoint=0x10FFFF, blacklist_categories=()), max_size=40)
"""Any text, lone surrogates included (websockets keeps a raw byte of a request as one)."""


@settings(max_examples=examples(300))
@given(path=TEXT, origin=st.lists(TEXT, max_size=2), host=st.lists(TEXT, max_size=2), loopback=st.booleans())
def test_the_handshake_check_answers_for_every_text(path: str, origin: list[str], host: list[str], loopback: bool) -> None:
    why = refusal(Headers(origin, host), "/?token=" + path, loopback, TOKEN)
    assert isinstance(why, str)
    assert why or token_in("/?token=" + path) == TOKEN  # only the token itself is let in


# ---------------------------------------------------------------- counts and durations


def error_line(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    """Run ``eltlvis argv``; it must fail with one ``error:`` line (exit 2); returns the line."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err, err
    return err


def test_pattern_times_has_an_upper_bound(capsys: pytest.CaptureFixture[str]) -> None:
    line = error_line(capsys, ["spec", "--pattern", "exact_restricted_avoidance", "--at", "a", "--times", "100000000"])
    assert "times: must be a whole number from 1 to 50" in line
    assert main(["spec", "--pattern", "exact_restricted_avoidance", "--at", "a", "--times", "50"]) == 0
    assert json.loads(capsys.readouterr().out)["formula"].count("a & X") == 50


def test_a_replayed_pattern_with_a_billion_times_is_a_clear_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    script = tmp_path / "times.json"
    script.write_text(json.dumps({"format": "eltlvis-session", "version": 1, "map": "maps/lab/lab.yaml", "actions": [
        {"do": "add_pattern", "name": "lower_restricted_avoidance", "locations": ["q1"], "times": 10**9}]}))
    line = error_line(capsys, ["replay", str(script), "--out", str(tmp_path / "out")])
    assert line == "error: action 1 (add_pattern): times: must be a whole number from 1 to 50, got 1000000000\n"


@pytest.mark.parametrize("argv, where", [
    (["execute", "ROADMAP", "--formula", "F q1", "--duration", "1e9"], "duration: 1000000000.0: a live run lasts"),
    (["execute", "ROADMAP", "--formula", "F q1", "--duration", "0"], "duration: 0.0: a live run lasts"),
    (["execute", "ROADMAP", "--formula", "F q1", "--duration", "1", "--seed", "-1"], "seed: -1: a seed is a whole number"),
    (["execute", "ROADMAP", "--formula", "F q1", "--duration", "1", "--push", "1e308,0@0"], "event: at (1e+308, 0): a place"),
    (["plan", "ROADMAP", "--formula", "G F q1 & G F q3", "--suffix-weight", "1e308"],
     "suffix weight: 1e+308: must be a positive number of at most 1e+06"),
    (["simulate", "ROADMAP", "PLAN", "--loops", "101"], "loops: 101: a plan's loop is driven 1 to 100 times"),
    (["team", "ROADMAP", "--robot", "r1=q0", "--formula", "F q1", "--simulate", "--loops", "0"], "loops: 0:"),
])
def test_durations_loops_and_seeds_are_bounded(argv: list[str], where: str, tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps({"formula": "F q1", "start": "q0", "prefix": ["q0", "q1"], "suffix": ["q1"],
                                "cost": {"prefix": 1, "suffix": 0, "total": 1}}))
    argv = [{"ROADMAP": str(LAB / "lab.roadmap.json"), "PLAN": str(plan)}.get(a, a) for a in argv]
    assert where in error_line(capsys, argv)


def test_a_session_run_keeps_to_the_same_bounds() -> None:
    s = Session(LAB / "lab.yaml")
    s.set_formula("F q1")
    s.plan()
    with pytest.raises(PlannerError, match="loop is driven 1 to 100 times"):
        s.simulate(loops=101)
    with pytest.raises(PlannerError, match="at most 3600 s"):
        s.execute(duration=1e9)


@pytest.mark.parametrize("argv, line", [
    (["serve", "--port", "70000"], "error: --port: 70000: a port is a whole number from 0 (any free one) to 65535\n"),
    (["serve", "--port", "-5"], "error: --port: -5: a port is a whole number from 0 (any free one) to 65535\n"),
    (["serve", "--foxglove", "70000"], "error: --foxglove: 70000: a port is a whole number from 0 to 65535\n"),
    (["serve", "--host", "no-such-host.invalid"], "error: --host: 'no-such-host.invalid' port 8080: cannot listen there: "),
])
def test_serve_fails_at_once_on_a_bad_port_or_host(argv: list[str], line: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert error_line(capsys, argv).startswith(line)  # returned: viser's server thread never started


def test_a_port_another_program_holds_is_no_error() -> None:
    with socket.create_server(("127.0.0.1", 0)) as taken:
        check_address("127.0.0.1", taken.getsockname()[1])  # viser takes the next free one


# ---------------------------------------------------------------- uploads, names, links


def start_upload(client: Browserless, app: App, name: str, declared: int) -> str:
    """Announce an upload of ``declared`` bytes and send none of them (it stays unfinished)."""
    return client.upload(app.panel.upload, name, b"", declared=declared, parts=max(1, declared // (512 * 1024)))


def test_unfinished_uploads_are_bounded_over_all_clients(tmp_path: Path) -> None:
    app, port = serve(tmp_path)
    clients = [Browserless(port) for _ in range(4)]
    try:
        size = MAX_UPLOAD_BYTES - 1
        assert MAX_STREAMING_BYTES // size == 3
        for i, client in enumerate(clients[:3]):
            start_upload(client, app, f"slow{i}.png", size)
        wait_for(lambda: len(app.guard._uploads) == 3)
        start_upload(clients[3], app, "fourth.png", size)  # each client is under its own limit
        wait_for(lambda: "fourth.png: the server is receiving other uploads" in app.panel.error("files"))
        assert len(app.guard._uploads) == 3 and len(app.server.gui._current_file_upload_states) == 3
        clients[0].close()  # a closed tab's unfinished upload is dropped
        wait_for(lambda: len(app.guard._uploads) == 2)
        assert len(app.server.gui._current_file_upload_states) == 2  # its parts freed (viser frees a tab's only after its camera)
        start_upload(clients[3], app, "fourth.png", size)
        wait_for(lambda: len(app.guard._uploads) == 3)
        for client in clients[1:]:
            client.close()
        wait_for(lambda: not app.guard._uploads)
        client = Browserless(port)
        for i in range(MAX_STREAMING + 1):
            start_upload(client, app, f"tiny{i}.png", 10)
        wait_for(lambda: f"tiny{MAX_STREAMING}.png: the server is receiving" in app.panel.error("files"))
        assert len(app.guard._uploads) == MAX_STREAMING
        client.close()
        wait_for(lambda: not app.guard._uploads and not app.server.gui._current_file_upload_states)
    finally:
        for client in clients:
            client.close()
        app.close()
        app.server.stop()


def png() -> bytes:
    import io

    import numpy as np
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.full((40, 60), 254, dtype=np.uint8)).save(buffer, format="PNG")
    return buffer.getvalue()


YAML = "image: {image}\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"


def test_a_long_upload_name_is_shortened_and_opens(tmp_path: Path) -> None:
    s = Session(workdir=tmp_path / "work")
    name = "a" * 240 + ".png"  # a YAML's image names at most 255 characters
    stored = Path(s.upload_map(name, png(), "b" * 240 + ".yaml", YAML.format(image=name).encode()))
    assert stored.name == "b" * 95 + ".yaml" and stored.is_file()
    assert (stored.parent / ("a" * 96 + ".png")).is_file()
    s.add_node(0.5, 0.5)
    s.save_roadmap()  # its roadmap's name is longer still
    assert s.roadmap_file().is_file()


def test_an_upload_is_never_written_through_a_linked_folder(tmp_path: Path) -> None:
    work, outside = tmp_path / "work", tmp_path / "outside"
    outside.mkdir()
    s = Session(workdir=work)
    stored = Path(s.upload_map("room.png", png()))
    folder = stored.parent
    shutil.rmtree(folder)
    folder.symlink_to(outside, target_is_directory=True)
    with pytest.raises(SessionError, match="is a link; files are stored only inside the data folder"):
        s.upload_map("room.png", png())
    assert not list(outside.iterdir())
    shutil.rmtree(work / "uploads")
    (work / "uploads").symlink_to(outside, target_is_directory=True)
    with pytest.raises(SessionError, match="is a link"):
        s.upload_map("room.png", png())
    assert not list(outside.iterdir())


def test_a_bundled_maps_roadmap_is_never_saved_through_a_linked_folder(tmp_path: Path) -> None:
    work, outside = tmp_path / "work", tmp_path / "outside"
    outside.mkdir()
    work.mkdir()
    (work / "roadmaps").symlink_to(outside, target_is_directory=True)
    s = Session(Path(__file__).resolve().parents[1] / "maps" / "lab" / "lab.yaml", workdir=work)
    s.add_node(1.0, 1.0)
    with pytest.raises(SessionError, match=r"save roadmap: .*roadmaps.*: is a link"):
        s.save_roadmap()
    assert not list(outside.iterdir())


def test_a_manifest_that_lists_dot_dot_or_a_folder_removes_nothing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    (out / "keep").mkdir(parents=True)
    (out / "manifest.json").write_text(json.dumps({"format": "eltlvis-replay-manifest", "version": 1,
                                                   "files": ["..", ".", "keep", "plan.json"]}))
    (out / "plan.json").write_text("stale")
    script = tmp_path / "s.json"
    script.write_text(json.dumps({"format": "eltlvis-session", "version": 1, "map": "maps/lab/lab.yaml", "actions": []}))
    assert main(["replay", str(script), "--out", str(out)]) == 0
    capsys.readouterr()
    assert (out / "keep").is_dir() and not (out / "plan.json").exists()
    assert json.loads((out / "manifest.json").read_text())["files"] == ["roadmap.json", "session.png"]


# ---------------------------------------------------------------- the last tracebacks


@pytest.mark.parametrize("points", [[[0.5], [1.0]], [[], []], [[0.0, 0.0], [1.0, 2.0, 3.0]]])
def test_a_sketch_point_is_two_numbers(points: list[list[float]]) -> None:
    with pytest.raises(SessionError, match=r"action 1 \(sketch\): points\[\d\]: a point is two numbers"):
        Session.replay({"map": str(LAB / "lab.yaml"), "actions": [{"do": "sketch", "points": points}]})


def test_a_node_id_of_a_million_letters_is_refused_where_the_file_is_read(tmp_path: Path,
                                                                          capsys: pytest.CaptureFixture[str]) -> None:
    roadmap = json.loads((LAB / "lab.roadmap.json").read_text())
    old, long = roadmap["nodes"][0]["id"], "q" * 1_000_000
    roadmap["nodes"][0]["id"] = long
    roadmap["edges"] = [{**e, **{k: long for k in ("u", "v") if e[k] == old}} for e in roadmap["edges"]]
    roadmap["start"] = long if roadmap.get("start") == old else roadmap.get("start")
    script = tmp_path / "long.json"
    script.write_text(json.dumps({"format": "eltlvis-session", "version": 2, "map": "maps/lab/lab.yaml",
                                  "roadmap": roadmap, "actions": []}))
    line = error_line(capsys, ["replay", str(script), "--out", str(tmp_path / "out")])
    assert f"(1000000 characters): at most {MAX_IDENTIFIER} characters" in line and len(line) < 200
    assert not (tmp_path / "out" / "session.png").exists()
    Roadmap.model_validate({**roadmap, "nodes": roadmap["nodes"][1:], "edges": [], "start": None})


@pytest.mark.parametrize("spacing", [50.0, 1e308])
def test_a_large_grid_spacing_takes_little_memory(spacing: float) -> None:
    import tracemalloc

    from planner.maps import auto_roadmap, load_map

    lab = load_map(LAB / "lab.yaml")
    lab.distance_to_obstacle  # noqa: B018 (the map's own field, computed once for any roadmap)
    tracemalloc.start()
    try:
        made = auto_roadmap(lab, spacing=spacing)  # 50 m is the panel's largest; its grid was 3.2 GB
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 200 * 2**20, f"{peak / 2**20:.0f} MB"
    assert made.roadmap.nodes  # one node a room, as the largest spacing that fits makes
