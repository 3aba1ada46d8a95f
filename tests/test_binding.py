"""The viser binding driven through viser's own websocket protocol, without a browser.

A small Python client speaks the protocol the browser speaks (msgpack messages from
``viser._messages``, subprotocol ``viser-v<version>``; docs/design/viser-notes.md): it registers with a
camera message, then sends clicks, drags, GUI updates and uploads. The real server and binding
handle them; the test checks the session and the scene the browser would be sent.
It uses viser's private message module, so viser's version is pinned (pyproject.toml).
"""

from __future__ import annotations

import html
import io
from contextlib import contextmanager
import shutil
import threading
import uuid
from pathlib import Path
from typing import Any, Iterator

import msgspec
import numpy as np
import pytest
import viser
import viser._messages as m
import zstandard
from PIL import Image
from viser.infra._messages import is_binary_placeholder
from websockets.sync.client import connect

from conftest import wait_for
from eltlvis_web import scene as S
from eltlvis_web.app import App, ground
from eltlvis_web.guard import MAX_UPLOAD_BYTES
from eltlvis_web.labels import Placed, breach_text, overlap
from eltlvis_web.panel import EPSILON, PICK_EDGE
from eltlvis_web.scene import SELECTED, SUFFIX
from eltlvis_web.session import Session
from planner.ltlvis import SLOTS
from planner.maps import roadmap_path
from planner.roadmap import Roadmap

LAB = Path(__file__).resolve().parent.parent / "maps" / "lab"


class Browserless:
    """The browser's half of viser's websocket protocol, from Python."""

    def __init__(self, port: int) -> None:
        self.ws = connect(f"ws://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"], max_size=None)
        self.received = 0
        self.downloads: dict[str, dict[str, Any]] = {}
        """File downloads the server sent, by transfer id: ``filename`` and the ``parts`` so far."""
        self.notifications: list[tuple[str, str]] = []
        """(title, body) of every notification the server showed."""
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        try:
            for raw in self.ws:
                self.received += 1
                self._keep_download(raw)
        except Exception:  # the connection closes at the end of the test
            return

    def _keep_download(self, raw: bytes | str) -> None:
        """Keep the file transfers of one message window (viser's wire format: sizes, zstd'd
        msgpack, then 8-byte aligned binary buffers that placeholders in the msgpack point to)."""
        if isinstance(raw, str):
            return
        size, packed = int.from_bytes(raw[:8], "little"), int.from_bytes(raw[8:16], "little")
        try:
            window = msgspec.msgpack.decode(zstandard.ZstdDecompressor().decompress(raw[16:16 + packed], max_output_size=size))
        except (msgspec.DecodeError, zstandard.ZstdError):
            return  # not a message window
        buffers, offset = [], 16 + packed
        for length in window["binaryBufferLengths"]:
            offset += (8 - offset % 8) % 8
            buffers.append(raw[offset:offset + length])
            offset += length
        for message in window["messages"]:
            kind = message.get("type")
            if kind == "NotificationShowMessage":
                self.notifications.append((message["props"]["title"], message["props"]["body"]))
            elif kind == "FileTransferStartDownload":
                self.downloads[message["transfer_uuid"]] = {"filename": message["filename"], "parts": {}}
            elif kind == "FileTransferPart" and message["transfer_uuid"] in self.downloads:
                content = message["content"]
                if is_binary_placeholder(content):
                    content = buffers[content["__binary_index"]]
                self.downloads[message["transfer_uuid"]]["parts"][message["part_index"]] = bytes(content)

    def downloaded(self, suffix: str) -> bytes | None:
        """The content of the last complete download whose file name ends with ``suffix``."""
        for item in reversed(list(self.downloads.values())):
            if item["filename"].endswith(suffix) and item["parts"]:
                return b"".join(item["parts"][i] for i in sorted(item["parts"]))
        return None

    def send(self, message: m.Message) -> None:
        self.ws.send(msgspec.msgpack.encode(message.as_serializable_dict()))

    def camera(self, width: int = 1200, height: int = 800) -> None:
        self.send(m.ViewerCameraMessage(
            wxyz=(1.0, 0.0, 0.0, 0.0), position=(1.0, 2.0, 5.0), fov=1.3, near=0.01, far=100.0,
            image_height=height, image_width=width, look_at=(1.0, 2.0, 0.0), up_direction=(0.0, 0.0, 1.0),
        ))

    def click(self, x: float, y: float) -> None:
        self.send(m.ScenePointerMessage(event_type="click", ray_origin=(x, y, 5.0), ray_direction=(0.0, 0.0, -1.0),
                                        screen_pos=((0.5, 0.5),), modifier=None))

    def drag(self, name: str, points: list[tuple[float, float]], instance: int | None = None) -> None:
        start = (*points[0], 0.0)
        for phase, p in [("start", points[0])] + [("update", p) for p in points[1:]] + [("end", points[-1])]:
            self.send(m.SceneNodeDragMessage(
                phase=phase, name=name, instance_index=instance, start_position=start, start_screen_pos=(0.5, 0.5),
                end_position=(p[0], p[1], 0.0), end_screen_pos=(0.5, 0.5), button="left", modifier=None,
            ))

    def gui(self, handle: Any, value: Any) -> None:
        self.send(m.GuiUpdateMessage(handle._impl.uuid, {"value": value}))

    def upload(self, handle: Any, name: str, content: bytes, declared: int | None = None, parts: int | None = None) -> str:
        """Send a file as the browser does, in 512 KiB parts (``declared`` and ``parts`` let a
        hostile client lie about its size); returns the transfer id."""
        transfer, chunk = str(uuid.uuid4()), 512 * 1024
        pieces = [content[i:i + chunk] for i in range(0, len(content), chunk)]
        self.send(m.FileTransferStartUpload(source_component_uuid=handle._impl.uuid, transfer_uuid=transfer,
                                            filename=name, mime_type="application/octet-stream",
                                            part_count=len(pieces) if parts is None else parts,
                                            size_bytes=len(content) if declared is None else declared))
        for index, piece in enumerate(pieces):
            self.send(m.FileTransferPart(source_component_uuid=handle._impl.uuid, transfer_uuid=transfer,
                                         part_index=index, content=piece))
        return transfer

    def close(self) -> None:
        self.ws.close()


@pytest.fixture(scope="module")
def served(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[App, Browserless, Path]]:
    folder = tmp_path_factory.mktemp("binding")
    shutil.copytree(LAB, folder / "lab")
    lab = folder / "lab" / "lab.yaml"
    with serving(Session(lab, workdir=folder / "work"), {"lab": lab}) as (app, client):
        yield app, client, lab


@contextmanager
def serving(session: Session, maps: dict[str, Path]) -> Iterator[tuple[App, Browserless]]:
    """A real viser server showing ``session``, with one registered browserless client."""
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    app = App(session, server, maps=maps)
    client = Browserless(server.get_port())
    client.camera()
    wait_for(lambda: server.get_clients())
    try:
        yield app, client
    finally:
        client.close()
        app.close()
        server.stop()


def positions(app: App, name: str) -> np.ndarray:
    """Where the batched discs ``name`` are drawn (the LTLvis graph's nodes, the robot)."""
    inst = app.view.meshes[name]
    return np.asarray(inst.handle.batched_positions)[: inst.count, :2]


def roadmap_nodes(app: App) -> tuple[np.ndarray, np.ndarray]:
    """Where the roadmap nodes are drawn (the point cloud the browser is sent) and their colours."""
    cloud = app.view.points["/roadmap/nodes"]
    return np.asarray(cloud.points)[:, :2], np.asarray(cloud.colors)


def test_the_camera_looks_straight_down_on_the_whole_map(served: tuple[App, Browserless, Path]) -> None:
    app, _, _ = served
    client = next(iter(app.server.get_clients().values()))
    x0, y0, x1, y1 = app.session.bounds

    def fitted() -> bool:  # the whole pose: the server sets position, then look_at
        pos, look = np.asarray(client.camera.position), np.asarray(client.camera.look_at)
        return abs(look[0] - (x0 + x1) / 2) < 1e-6 and abs(look[1] - (y0 + y1) / 2) < 1e-6 and abs(pos[0] - look[0]) < 1e-9

    wait_for(fitted)
    pos, look = np.asarray(client.camera.position), np.asarray(client.camera.look_at)
    assert look[1] == pytest.approx((y0 + y1) / 2)
    assert abs(pos[0] - look[0]) < 1e-9 and 0 < look[1] - pos[1] < 1e-3  # north up, straight down
    fov, aspect = client.camera.fov, client.camera.aspect
    half_h = pos[2] * np.tan(fov / 2)
    assert half_h >= (y1 - y0) / 2 and half_h * aspect >= (x1 - x0) / 2  # the whole map is in view


def test_click_in_roadmap_mode_adds_a_node_where_clicked_and_draws_it(served: tuple[App, Browserless, Path]) -> None:
    app, client, _ = served
    s = app.session
    client.gui(app.panel.mode, "Roadmap")
    wait_for(lambda: s.state.mode == "roadmap")
    n = len(s.state.roadmap.nodes)
    client.click(1.2, 2.6)
    wait_for(lambda: len(s.state.roadmap.nodes) == n + 1)
    app.jobs.wait()
    new = s.state.roadmap.nodes[-1]
    assert (new.x, new.y) == pytest.approx((1.2, 2.6))
    wait_for(lambda: new.id in app.view.labels["nodes"])  # drawn just after the state changed
    assert roadmap_nodes(app)[0][-1] == pytest.approx((1.2, 2.6))
    assert app.view.labels["nodes"][new.id][1] == new.id
    client.click(1.2, 2.6)  # select it: green
    wait_for(lambda: s.state.selected == new.id)
    wait_for(lambda: tuple(roadmap_nodes(app)[1][n]) == SELECTED)
    q2 = s.state.roadmap.node("q2")
    client.click(q2.x, q2.y)  # another node: the edge appears
    wait_for(lambda: any({e.u, e.v} == {new.id, "q2"} for e in s.state.roadmap.edges))
    app.jobs.wait()
    band = app.view.bands["/roadmap/edges"]
    assert band.count == len(s.state.roadmap.edges) and len(band.handle.faces) == 2 * band.count


def test_dragging_a_node_moves_it_and_a_drag_on_empty_map_moves_nothing(served: tuple[App, Browserless, Path]) -> None:
    app, client, _ = served
    s = app.session
    index = s.state.roadmap.ids.index("q5")
    q5 = s.state.roadmap.node("q5")
    client.drag("/map/image", [(q5.x + 0.02, q5.y), (q5.x + 0.05, q5.y - 0.05), (q5.x + 0.1, q5.y - 0.1)])
    wait_for(lambda: s.state.roadmap.node("q5").x == pytest.approx(q5.x + 0.1))
    app.jobs.wait()
    assert roadmap_nodes(app)[0][index] == pytest.approx((q5.x + 0.1, q5.y - 0.1), abs=1e-5)
    before = s.state.roadmap
    client.drag("/map/image", [(1.1, 2.9), (1.15, 2.9), (1.2, 2.9)])  # open floor, no node there
    client.click(1.2, 2.9)  # handled after the drag: a new node
    wait_for(lambda: len(s.state.roadmap.nodes) == len(before.nodes) + 1)
    assert s.state.roadmap.nodes[:-1] == before.nodes
    s.undo()


def test_leaving_roadmap_mode_saves_and_a_sketch_drag_makes_a_stroke_and_bmp(served: tuple[App, Browserless, Path]) -> None:
    app, client, lab = served
    s = app.session
    client.gui(app.panel.mode, "Sketch")
    wait_for(lambda: s.state.mode == "sketch")
    assert len(Roadmap.load(roadmap_path(lab)).nodes) == len(s.state.roadmap.nodes)  # autosaved
    q0, q1, q3 = (s.state.roadmap.node(q) for q in ("q0", "q1", "q3"))
    stroke = [(q0.x + (q1.x - q0.x) * t, q0.y + (q1.y - q0.y) * t) for t in np.linspace(0, 1, 6)]
    stroke += [(q1.x + (q3.x - q1.x) * t, q1.y + (q3.y - q1.y) * t) for t in np.linspace(0.2, 1, 5)]
    client.drag("/map/image", stroke)
    wait_for(lambda: len(s.state.sketches) == 1)
    app.jobs.wait()  # the drawing follows the state change on the job thread
    assert s.state.sketches[0].match.nodes == ("q0", "q1", "q3")
    wait_for(lambda: "Sketches: 1" in app.panel.status.content)  # drawn after the state changed
    assert app.view.bands["/bmp/paths"].handle.visible and app.view.bands["/bmp/paths"].count == 2
    assert len(app.view.points["/sketch/samples"].points) == len(s.state.sketches[0].match.samples)
    assert "q0 & F (q1 & F q3)" in html.unescape(app.panel.status.content)


def test_a_bad_typed_formula_stays_marked_and_plan_refuses_it(served: tuple[App, Browserless, Path]) -> None:
    app, client, _ = served
    s = app.session
    before = s.formula
    client.gui(app.panel.typed, "G F q1 &")
    wait_for(lambda: app.panel.typed.value == "G F q1 &")
    client.gui(app.panel.formula_buttons, "Use typed formula")
    wait_for(lambda: app.panel.error("formula"))
    assert s.formula == before and s.state.formula_text == ""
    assert app.panel.typed.value == "G F q1 &"
    client.gui(app.panel.plan, True)  # Plan refuses the refused formula: no plan of the old one
    wait_for(lambda: "refused" in app.panel.error("plan"))
    assert s.state.plan is None and app.panel.error("formula")
    client.gui(app.panel.formula_buttons, "Use the graph")  # the cause is gone: both errors go
    wait_for(lambda: not app.panel.error("formula") and not app.panel.error("plan") and app.panel.typed.value == "")
    client.gui(app.panel.plan, True)
    wait_for(lambda: s.state.plan is not None)


def test_plan_and_run_robot_buttons(served: tuple[App, Browserless, Path]) -> None:
    app, client, _ = served
    s = app.session
    client.gui(app.panel.plan, True)
    wait_for(lambda: s.state.plan is not None)
    app.jobs.wait()
    assert wait_for(lambda: "Cost" in app.panel.plan_text.content and "/plan/wait" in app.view.meshes)
    assert app.view.bands["/plan/prefix"].handle.visible  # q0 → q1 → q3, then wait at q3 forever
    assert s.state.plan.suffix == ["q3"]
    q3 = s.state.roadmap.node("q3")
    assert positions(app, "/plan/wait") == pytest.approx(np.array([[q3.x, q3.y]]))  # the wait is a ring at q3
    assert tuple(np.asarray(app.view.meshes["/plan/wait"].handle.batched_colors)[0]) == SUFFIX
    client.gui(app.panel.loops, 1)
    wait_for(lambda: app.panel.loops.value == 1)
    client.gui(app.panel.run, True)
    wait_for(lambda: s.state.run is not None)
    wait_for(lambda: app.player.t > 0.2)  # the robot is moving
    body = app.view.meshes["/robot/body"]
    start = s.state.roadmap.node(s.state.plan.start)
    moved = np.asarray(body.handle.batched_positions)[0, :2]
    assert np.hypot(moved[0] - start.x, moved[1] - start.y) > 0.01
    wait_for(lambda: app.panel.time.visible and app.panel.time.max > 1.0)
    client.gui(app.panel.time, 1.0)  # the time cursor scrubs: the run pauses at 1 s
    wait_for(lambda: app.player.t == pytest.approx(1.0) and not app.player.playing)
    wait_for(lambda: "now, 1.0 s" in app.panel.plot.content)
    k = int(np.searchsorted(s.state.run.trajectory[:, 0], 1.0, side="right")) - 1
    wait_for(lambda: np.allclose(np.asarray(body.handle.batched_positions)[0, :2], s.state.run.trajectory[k, 1:3], atol=1e-4))
    assert app.panel.plot.visible


def test_undo_button_and_ltl_mode_click(served: tuple[App, Browserless, Path]) -> None:
    app, client, _ = served
    s = app.session
    client.gui(app.panel.mode, "LTL")
    wait_for(lambda: s.state.mode == "ltl")
    wait_for(lambda: "/spec/nodes" in app.view.points and len(app.view.points["/spec/nodes"].points) == len(s.state.spec.nodes))
    n = len(s.state.spec.nodes)
    q4 = s.state.roadmap.node("q4")
    client.click(q4.x, q4.y)
    wait_for(lambda: len(s.state.spec.nodes) == n + 1)
    assert s.state.spec.nodes[-1].label == "q4"
    client.gui(app.panel.history, "Undo")
    wait_for(lambda: len(s.state.spec.nodes) == n)


def test_the_edge_editor_shows_the_picked_edge_and_nothing_before(served: tuple[App, Browserless, Path]) -> None:
    """With no edge picked the editor must not pretend to show one; picking one shows its operators."""
    app, client, _ = served
    s = app.session
    if not s.state.sketches:
        a, b = s.state.roadmap.node("q0"), s.state.roadmap.node("q1")
        s.sketch([(a.x + (b.x - a.x) * t / 10, a.y + (b.y - a.y) * t / 10) for t in range(11)])
    client.gui(app.panel.mode, "LTL")
    wait_for(lambda: s.state.mode == "ltl" and s.state.spec is not None and s.state.spec.edges)
    s.select_spec_node(None)
    wait_for(lambda: app.panel.edge_pick.value == PICK_EDGE)
    assert not any(handle.visible for handle in app.panel.slots.values())
    edge = s.state.spec.edges[0]
    option = next(o for o, pair in app.panel.edge_options().items() if pair == (edge.u, edge.v))
    assert option == f"{s.state.spec.node(edge.u).label} → {s.state.spec.node(edge.v).label}"  # labels, not ids
    client.gui(app.panel.edge_pick, option)
    expected = tuple(EPSILON if op is None else op for op in edge.label)
    wait_for(lambda: tuple(app.panel.slots[slot].value for slot in SLOTS) == expected)  # the panel refreshes after the pick
    assert app.panel.slots["to2"].visible


def test_export_picture_downloads_the_session_picture(served: tuple[App, Browserless, Path]) -> None:
    app, client, _ = served
    client.gui(app.panel.export_picture, True)
    data = wait_for(lambda: client.downloaded(".png"))
    picture = Image.open(io.BytesIO(data))
    assert picture.format == "PNG" and picture.width >= 600


def test_the_patterns_control_adds_a_pattern_from_clicked_nodes_and_picked_labels(served: tuple[App, Browserless, Path]) -> None:
    app, client, _ = served
    s = app.session
    control = app.panel.patterns
    s.set_mode("ltl")
    before = len(s.state.spec.nodes) if s.state.spec is not None else 0
    client.gui(control.pattern, "delayed_reaction")
    wait_for(lambda: s.state.pattern_pick is not None and "condition" in control.about.content)
    q1 = s.state.roadmap.node("q1")
    client.click(q1.x, q1.y)
    wait_for(lambda: s.state.pattern_pick is not None and s.state.pattern_pick.locations == ("q1",))
    assert "reaction" in control.about.content
    assert "q3" in control.label.options
    client.gui(control.label, "q3")
    wait_for(lambda: s.state.pattern_pick is None)
    assert "G (q1 -> F q3)" in s.formula
    assert len(s.state.spec.nodes) > before
    wait_for(lambda: control.pattern.value == "(none)")


def test_the_robots_folder_places_a_team_plans_it_and_plays_it(served: tuple[App, Browserless, Path]) -> None:
    app, client, _ = served
    s, team = app.session, app.team
    client.gui(team.place, True)
    wait_for(lambda: s.state.robot_pick)
    for node in ("q0", "q5"):
        n = s.state.roadmap.node(node)
        client.click(n.x, n.y)
    wait_for(lambda: len(s.state.robots) == 2)
    app.jobs.wait()  # the drawing follows the state change on the job thread
    assert [at for _, at in s.state.robots] == ["q0", "q5"]
    assert "r2" in team.team.content and team.robot.options == ("r1", "r2")
    assert positions(app, "/team/starts") == pytest.approx(np.array([[s.state.roadmap.node(q).x, s.state.roadmap.node(q).y]
                                                                      for q in ("q0", "q5")]))
    client.gui(team.place, False)
    s.set_formula("G F q1 & G F q4")
    client.gui(team.plan, True)
    wait_for(lambda: s.state.team_plan is not None)
    app.jobs.wait()
    assert wait_for(lambda: "Team cost" in team.team.content)
    assert all(app.view.lines[f"/team/plan/{name}"].visible for name in ("r1", "r2"))  # both robots move
    client.gui(team.run, True)
    wait_for(lambda: s.state.team_run is not None)
    wait_for(lambda: team.t > 0.2)
    assert len(positions(app, "/team/robots")) == 2
    assert s.state.team_run.robot_contacts == 0


def test_upload_refuses_a_non_image_and_opens_a_good_one(served: tuple[App, Browserless, Path]) -> None:
    app, client, _ = served
    s = app.session
    before = s.state
    client.upload(app.panel.upload, "notes.png", b"this is not a picture")
    wait_for(lambda: "notes.png" in app.panel.error("files"))
    assert s.state is before
    client.upload(app.panel.upload, "huge.png", b"\x89PNG" + bytes(MAX_UPLOAD_BYTES))
    wait_for(lambda: "upload refused: huge.png" in app.panel.error("files"))  # in the panel, not a toast
    assert s.state is before
    client.upload(app.panel.upload, "hall.yaml", b"image: hall.png\nresolution: 0.01\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    wait_for(lambda: app.panel.pending.visible and "hall.png" in html.unescape(app.panel.pending.content))
    client.gui(app.panel.pending_cancel, True)  # the waiting YAML can be cancelled
    wait_for(lambda: not app.panel.pending.visible)
    pixels = np.full((60, 90), 254, dtype=np.uint8)
    buffer = io.BytesIO()
    Image.fromarray(pixels).save(buffer, format="PNG")
    client.upload(app.panel.upload, "hall.png", buffer.getvalue())
    wait_for(lambda: s.state.map_path is not None and s.state.map_path.endswith("hall.png"))
    assert s.state.mode == "roadmap" and s.state.roadmap.nodes == ()
    assert s.bounds == pytest.approx((0.0, 0.0, 0.9, 0.6))
    wait_for(lambda: app.panel.map_pick.value == "hall.png" and not app.panel.error("files"))
    assert "lab" in app.panel.map_pick.options  # both stay in the list
    client.gui(app.panel.map_pick, "lab")
    wait_for(lambda: s.state.map_path is not None and s.state.map_path.endswith("lab.yaml"))
    assert "hall.png" in app.panel.map_pick.options


def test_ground_intersection() -> None:
    assert ground((0.0, 0.0, 1.0), (0.0, 0.0, 1.0)) is None  # pointing away
    assert ground((0.0, 0.0, 1.0), (1.0, 0.0, 0.0)) is None  # parallel
    assert ground((1.0, 2.0, 4.0), (1.0, -1.0, -2.0)) == (3.0, 0.0)



def test_each_breach_is_drawn_with_its_reason_and_the_labels_are_placed_apart(served: tuple[App, Browserless, Path]) -> None:
    app, _, _ = served
    s = app.session
    s.set_mode("roadmap")
    s.set_clearance(0.4)  # the lab's roadmap was laid out for 0.25 m
    found = s.breaches
    shown = app.view.labels["breaches"]
    wait_for(lambda: len(shown) == len(found) > 0)
    assert sorted(text for _, text, _ in shown.values()) == sorted(breach_text(b.describe()) for b in found)
    mpp = app.label_view()[0]
    boxes = [Placed(xy, (S.measure(text)[0] * mpp / 2, S.measure(text)[1] * mpp / 2))
             for group in app.view.labels.values() for _, text, xy in group.values()]
    assert not any(overlap(a, b) for i, a in enumerate(boxes) for b in boxes[i + 1:])
    s.set_clearance(0.25)
    wait_for(lambda: not shown)
