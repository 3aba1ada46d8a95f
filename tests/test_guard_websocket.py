"""What a hostile web page or client can do over the websocket (docs/security.md).

A raw websocket client plays the hostile page: it sends the ``Origin`` a browser would send
from another site, a Host that DNS rebinding would produce, no token on a server bound beyond
loopback, uploads that lie about their size, and panel values the panel cannot send.
"""

from __future__ import annotations

import shutil
import socket
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pytest
import viser
import viser._messages as m
from test_binding import LAB, Browserless, wait_for
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

from eltlvis_web.app import App
from eltlvis_web.guard import MAX_UPLOAD_BYTES, ServerGuard, page_url
from eltlvis_web.session import Session

PROTOCOL = [f"viser-v{viser.__version__}"]


def serve(folder: Path, host: str = "127.0.0.1", token: str | None = None) -> tuple[App, int]:
    shutil.copytree(LAB, folder / "lab")
    session = Session(folder / "lab" / "lab.yaml", workdir=folder / "work")
    server = viser.ViserServer(host=host, port=0, verbose=False)
    return App(session, server, maps={}, token=token), server.get_port()


@pytest.fixture(scope="module")
def served(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[App, int]]:
    app, port = serve(tmp_path_factory.mktemp("guard"))
    yield app, port
    app.close()
    app.server.stop()


def refused(port: int, path: str = "/", host: str = "127.0.0.1", origin: str | None = None) -> int | None:
    """Open a websocket to ``ws://host:port/path`` (the socket goes to 127.0.0.1 whatever the
    name) with this ``Origin``, send a camera message and a click, and return the close code the
    server answered with (None if it kept the connection and sent the scene)."""
    sock = socket.create_connection(("127.0.0.1", port), timeout=5)
    headers = {"Origin": origin} if origin is not None else {}
    with connect(f"ws://{host}:{port}{path}", sock=sock, subprotocols=PROTOCOL, additional_headers=headers,
                 open_timeout=5) as ws:
        probe = Browserless.__new__(Browserless)
        probe.ws = ws
        try:
            probe.camera()
            probe.click(1.0, 2.0)
            ws.recv(timeout=5)
        except ConnectionClosed as closed:
            return closed.rcvd.code if closed.rcvd is not None else -1
        return None


def test_a_page_from_another_site_is_refused_before_it_is_sent_anything(served: tuple[App, int]) -> None:
    app, port = served
    nodes = app.session.state.roadmap.nodes
    assert refused(port, origin="http://evil.example") == 1008
    assert refused(port, origin=f"http://127.0.0.1:{port + 1}") == 1008
    assert refused(port, origin="null") == 1008
    assert app.session.state.roadmap.nodes == nodes  # its click did nothing
    assert not app.server.get_clients()  # it never became a client


def test_dns_rebinding_is_refused_on_a_loopback_bind(served: tuple[App, int]) -> None:
    _, port = served
    assert refused(port, host="evil.example", origin=f"http://evil.example:{port}") == 1008


def test_the_own_page_and_a_local_script_are_admitted(served: tuple[App, int]) -> None:
    app, port = served
    assert refused(port, origin=f"http://127.0.0.1:{port}") is None
    assert refused(port, host="localhost", origin=f"http://localhost:{port}") is None
    assert refused(port) is None  # no Origin: not a web page


def test_beyond_loopback_the_websocket_needs_the_printed_token(tmp_path: Path) -> None:
    token = ServerGuard.new_token("0.0.0.0")
    assert token is not None and len(token) >= 24 and ServerGuard.new_token("127.0.0.1") is None
    app, port = serve(tmp_path, host="0.0.0.0", token=token)
    try:
        assert refused(port) == 1008
        assert refused(port, "/?token=wrong") == 1008
        assert refused(port, f"/?token={token}", host="lab-pc", origin=f"http://lab-pc:{port}") is None
        url = page_url("lab-pc", port, token)
        assert token in url and url.startswith(f"http://lab-pc:{port}/?websocket=")
    finally:
        app.close()
        app.server.stop()


@pytest.fixture()
def client(served: tuple[App, int]) -> Iterator[Browserless]:
    app, port = served
    browser = Browserless(port)
    browser.camera()
    wait_for(lambda: app.server.get_clients())
    yield browser
    browser.close()
    wait_for(lambda: not app.server.get_clients())


def test_an_upload_declared_over_the_limit_is_refused_before_any_part_is_kept(served: tuple[App, int], client: Browserless) -> None:
    app, _ = served
    before = app.session.state
    transfer = client.upload(app.panel.upload, "huge.png", b"\x89PNG" + bytes(2 * 512 * 1024), declared=1000 * 2**20)
    wait_for(lambda: "upload refused: huge.png" in app.panel.error("files"))  # in the panel, beside Upload map
    assert transfer not in app.server.gui._current_file_upload_states
    assert app.session.state is before


def test_an_upload_that_sends_more_than_it_declared_is_refused_and_its_parts_freed(served: tuple[App, int], client: Browserless) -> None:
    app, _ = served
    before = app.session.state
    transfer = client.upload(app.panel.upload, "liar.png", bytes(3 * 512 * 1024), declared=512 * 1024, parts=8)
    wait_for(lambda: "upload refused: liar.png" in app.panel.error("files"))  # in the panel, beside Upload map
    assert transfer not in app.server.gui._current_file_upload_states  # the buffered parts are gone
    assert not app.guard._uploads and app.session.state is before


def test_a_streamed_upload_past_the_limit_stops_at_the_limit(served: tuple[App, int], client: Browserless) -> None:
    app, _ = served
    transfer = client.upload(app.panel.upload, "endless.png", bytes(MAX_UPLOAD_BYTES + 512 * 1024),
                             declared=MAX_UPLOAD_BYTES, parts=10**6)
    wait_for(lambda: "upload refused: endless.png" in app.panel.error("files"))  # in the panel, beside Upload map
    assert transfer not in app.server.gui._current_file_upload_states


def test_a_message_larger_than_any_browser_sends_closes_only_that_connection(served: tuple[App, int], client: Browserless) -> None:
    app, port = served
    with connect(f"ws://127.0.0.1:{port}", subprotocols=PROTOCOL, max_size=None) as ws:
        ws.send(bytes(8 * 2**20))
        with pytest.raises(ConnectionClosed) as closed:
            while True:
                ws.recv(timeout=5)
        assert closed.value.rcvd.code == 1009  # message too big
    client.gui(app.panel.speed, 1.5)  # the other client is still served
    wait_for(lambda: app.panel.speed.value == 1.5)


@pytest.mark.parametrize("value", ["abc", float("nan"), float("inf"), 0, 1e6, True, 10**5000 // 10**4990, [1.0]])
def test_a_panel_value_the_panel_cannot_send_is_refused(served: tuple[App, int], client: Browserless, value: Any,
                                                         capfd: pytest.CaptureFixture[str]) -> None:
    app, _ = served
    client.gui(app.panel.loops, 3)
    wait_for(lambda: app.panel.loops.value == 3)
    client.gui(app.panel.loops, value)  # Loops: a number from 1 to 100
    client.gui(app.panel.speed, 2.0)  # messages are handled in order: once this is seen, the value was handled
    wait_for(lambda: app.panel.speed.value == 2.0)
    assert app.panel.loops.value == 3
    assert "Traceback" not in capfd.readouterr().err
    client.gui(app.panel.speed, 1.0)
    wait_for(lambda: app.panel.speed.value == 1.0)


def test_only_a_widgets_value_can_be_changed_and_a_disabled_widget_not_at_all(served: tuple[App, int], client: Browserless) -> None:
    app, _ = served
    client.send(m.GuiUpdateMessage(app.panel.loops._impl.uuid, {"min": 0.0, "value": 0}))
    client.send(m.GuiUpdateMessage(app.panel.mode._impl.uuid, {"value": "Nowhere"}))
    app.panel.plan.disabled = True
    client.gui(app.panel.plan, True)  # a click on a disabled button
    client.gui(app.panel.speed, 3.0)
    wait_for(lambda: app.panel.speed.value == 3.0)
    app.jobs.wait()
    app.panel.plan.disabled = False
    assert app.panel.loops.min == 1 and app.panel.loops.value >= 1 and app.panel.mode.value in app.panel.mode.options
    assert app.session.state.plan is None and any("disabled" in why for why in app.guard.rejected[-3:])
    client.gui(app.panel.speed, 1.0)


def test_a_click_with_huge_or_nan_coordinates_changes_nothing(served: tuple[App, int], client: Browserless) -> None:
    app, _ = served
    client.gui(app.panel.mode, "Roadmap")
    wait_for(lambda: app.session.state.mode == "roadmap")
    nodes = app.session.state.roadmap.nodes
    for origin in ((1e308, 1.0, 5.0), (float("nan"), 1.0, 5.0), (1.0, 2.0, float("inf"))):
        client.send(m.ScenePointerMessage(event_type="click", ray_origin=origin, ray_direction=(0.0, 0.0, -1.0),
                                          screen_pos=((0.5, 0.5),), modifier=None))
    client.click(1.25, 1.4)  # open floor, clear of the walls by more than the robot needs
    wait_for(lambda: len(app.session.state.roadmap.nodes) == len(nodes) + 1)
    assert np.isfinite([(n.x, n.y) for n in app.session.state.roadmap.nodes]).all()
    app.session.undo()
