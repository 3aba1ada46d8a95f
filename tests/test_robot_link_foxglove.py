"""``eltlvis serve --foxglove``'s channels, read by a plain WebSocket client (the ``websockets``
package, not foxglove-sdk's): it subscribes to every channel advertised and decodes the map, the
plan and the robot's pose with mcap-ros2-support while a simulated run plays."""

from __future__ import annotations

import asyncio
import json
import re
import signal
import struct
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("foxglove", reason="install the ros extra: pip install -e '.[ros]'")

import websockets  # noqa: E402
from mcap.records import Schema  # noqa: E402
from mcap_ros2.decoder import DecoderFactory  # noqa: E402

from eltlvis_web.session import Session  # noqa: E402
from planner.maps import load_map  # noqa: E402
from robot_link.foxglove import LiveChannels, SessionStream  # noqa: E402
from conftest import start_eltlvis  # noqa: E402

LAB = Path(__file__).resolve().parent.parent / "maps" / "lab" / "lab.yaml"
SUBPROTOCOL = "foxglove.sdk.v1"
LATCHED = {"/map", "/roadmap", "/ltlvis", "/plan"}
MESSAGE_DATA = 1
"""The Foxglove WebSocket protocol's binary opcode of a message: then u32 subscription, u64 time, payload."""


async def watch(port: int, session: Session | None, enough: set[str], seconds: float = 20.0) -> dict[str, list]:
    """Subscribe to every channel, start a simulated run once subscribed (given a session),
    decode until each topic of ``enough`` has 10 messages (latched ones: 1) or ``seconds`` passed."""
    factory = DecoderFactory()
    channels: dict[int, dict] = {}
    decoders = {}
    out: dict[str, list] = {}
    async with websockets.connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL]) as ws:
        started = None
        end = time.monotonic() + seconds
        while time.monotonic() < end and not all(len(out.get(t, ())) >= (1 if t in LATCHED else 10) for t in enough):
            try:
                frame = await asyncio.wait_for(ws.recv(), 0.2)
            except asyncio.TimeoutError:
                frame = None
            if isinstance(frame, str):
                message = json.loads(frame)
                if message["op"] == "advertise":
                    subscriptions = []
                    for channel in message["channels"]:
                        sid = len(channels) + 1
                        channels[sid] = channel
                        schema = Schema(id=sid, name=channel["schemaName"], encoding=channel["schemaEncoding"],
                                        data=channel["schema"].encode())
                        decoders[sid] = factory.decoder_for(channel["encoding"], schema)
                        subscriptions.append({"id": sid, "channelId": channel["id"]})
                    await ws.send(json.dumps({"op": "subscribe", "subscriptions": subscriptions}))
            elif frame is not None and frame[0] == MESSAGE_DATA:
                sid, _ = struct.unpack_from("<IQ", frame, 1)
                out.setdefault(channels[sid]["topic"], []).append(decoders[sid](frame[13:]))
            if started is None and channels and session is not None:
                session.set_formula("G F q2 & G F q4")
                session.plan()
                session.simulate()
                started = time.monotonic()
    return out


@pytest.mark.slow
def test_a_plain_websocket_client_decodes_map_plan_and_pose_during_a_simulated_run() -> None:
    session = Session(LAB, autosave=False)
    live = LiveChannels(port=0)
    stream = SessionStream(session, live)
    stream.start()
    try:
        got = asyncio.run(watch(live.port, session, {"/map", "/roadmap", "/ltlvis", "/plan", "/robot/pose", "/tf"}))
    finally:
        stream.close()
        live.close()
    assert {"/map", "/roadmap", "/ltlvis", "/plan", "/robot/pose", "/tf"} <= set(got)
    grid = got["/map"][-1]
    assert (grid.info.width, grid.info.height) == (session.map.width, session.map.height)
    assert np.array_equal(np.asarray(grid.data).reshape(grid.info.height, -1)[::-1] == 100, session.map.occupied)
    nodes = {n.id: n for n in session.state.roadmap.nodes}
    path = got["/plan"][-1]
    assert np.allclose([(p.pose.position.x, p.pose.position.y) for p in path.poses],
                       [(nodes[n].x, nodes[n].y) for n in session.state.run.planned])
    poses = got["/robot/pose"]
    trajectory = session.state.run.trajectory
    assert len(poses) >= 10
    for pose in poses:
        t = pose.header.stamp.sec + pose.header.stamp.nanosec * 1e-9
        row = trajectory[np.argmin(abs(trajectory[:, 0] - t))]
        assert (pose.pose.position.x, pose.pose.position.y) == pytest.approx(tuple(row[1:3]), abs=1e-6)


@pytest.mark.slow
def test_serve_foxglove_streams_the_map_it_opened_and_stops_cleanly(tmp_path: Path) -> None:
    server = start_eltlvis(["serve", str(LAB), "--port", "0", "--foxglove", "0"], tmp_path)
    try:
        found = None
        while found is None:
            line = server.stderr.readline()
            assert line, "serve ended before it printed the Foxglove URL"
            found = re.search(r"foxglove: ws://127\.0\.0\.1:(\d+)", line)
        got = asyncio.run(watch(int(found.group(1)), None, {"/map", "/roadmap", "/ltlvis"}))
        url = server.stdout.readline().strip()
        with urllib.request.urlopen(url, timeout=10) as page:  # the page is up too, the server waiting
            assert page.status == 200
        server.send_signal(signal.SIGINT)
        assert server.wait(timeout=15) == 0
    finally:
        if server.poll() is None:
            server.kill()
    assert "Traceback" not in server.stderr.read()
    assert {"/map", "/roadmap", "/ltlvis"} <= set(got)
    lab = load_map(LAB)
    assert (got["/map"][-1].info.width, got["/map"][-1].info.height) == (lab.width, lab.height)
