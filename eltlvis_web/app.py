"""The viser binding: browser events become session intents, session events become drawing.

No application logic lives here (docs/design/architecture.md). A click is intersected with the ground
plane and handed to :meth:`Session.click`; the three phases of a drag on the map become
:meth:`Session.press`, :meth:`Session.drag_to` and :meth:`Session.release`, which read it as the
mode does (a stroke, a node's move, an LTLvis edge, a push of the live robot); every panel
widget calls one intent. An error stays in the panel under the control that caused it and
leaves the work on screen; notifications are only for success. When the session reports a
change, only the layers that changed are drawn again (:mod:`eltlvis_web.layers`, each one
batched update); runs are played back by :mod:`eltlvis_web.playback`.
The view's geometry (rays onto the map, the top-down camera) is :mod:`eltlvis_web.camera`'s.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np
import viser

from eltlvis_web import layers as L
from eltlvis_web.camera import ASPECT, FOV, fit_pose, ground, pixel_metres, straightened
from eltlvis_web.geometry import node_spacing
from eltlvis_web.guard import ServerGuard
from eltlvis_web.jobs import Jobs
from eltlvis_web.panel import LAYERS, SECTION, Panel
from eltlvis_web.picture import png_bytes, session_picture
from eltlvis_web.playback import AutomatonShown, LivePlayer, Player
from eltlvis_web.scene import SceneView
from eltlvis_web.session import PLAN_INPUTS, Session
from planner.errors import PlannerError
from planner.maps import is_map_yaml, parse_map_yaml
from robot_sim import TurtleBot

LABELS_REPLACED = 0.1
"""Labels are placed again when a zoom changes the metres per pixel by more than this fraction."""
LONG_INTENTS = {"plan": "Planning", "simulate": "Simulating the robot", "auto_roadmap": "Building the roadmap",
                "load_map": "Opening the map", "upload_map": "Opening the uploaded map",
                "plan_team": "Planning the team", "simulate_team": "Driving the team"}
"""Session intents that can take seconds, with what the panel says meanwhile: they run as long
jobs (:mod:`eltlvis_web.jobs`: a deadline, the seconds so far, Cancel)."""
GESTURES = frozenset({"click", "drag", "press", "drag_to", "release"})
"""Intents whose error shows in the current mode's part of the panel."""
EVERYTHING = frozenset({"map", "roadmap", "mode", "selected", "sketches", "stroke", "spec", "spec_selected",
                        "formula_text", "plan", "run", "distance", "angle_deg", "history", "notices",
                        "robots", "robot_pick", "team_mode", "team_tasks", "team_plan", "team_run"})
BUSY_AFTER = 0.3
"""Work that takes longer than this (s) shows a progress line in the panel."""
MIN_ROBOT_PX = 7.0
"""The robot is drawn at least this many screen pixels in radius."""
MIN_NODE_PX = 2.5
"""A roadmap node's disc is at least this many screen pixels in radius at the current zoom."""


class App:
    """One session shown by one viser server (every connected browser sees the same session);
    ``maps`` are the maps the Files tab offers by name (``eltlvis serve``: the bundled ones)."""

    def __init__(self, session: Session, server: viser.ViserServer, maps: dict[str, Path], token: str | None = None) -> None:
        self.session = session
        self.server = server
        self.guard = ServerGuard(server, server.get_host(), token,
                           tell=lambda client_id, title, body: self.panel.show_error("files", f"{title.lower()}: {body}"))
        self.jobs = Jobs()
        self._fitted: dict[int, tuple[float, tuple[float, ...]]] = {}
        self._pending_yaml: tuple[str, bytes] | None = None
        self._spacing: tuple[Any, float] | None = None
        self._node_px: float | None = None
        self._labels_mpp: float | None = None
        self._drawing = threading.RLock()
        """Held while drawing, so that a redraw on zoom never interleaves with one on an edit."""
        self.view = SceneView(server, self._bind_mesh)
        self.panel = Panel(server, session, self.act, maps, {
            "plan": self._plan, "run": self._run, "pause": lambda client: self.player.pause(),
            "resume": lambda client: self.player.resume(), "reset": lambda client: self.player.reset(play=False),
            "speed": self._speed, "scrub": self._scrub, "layers": self._layers,
            "auto_roadmap": self._auto_roadmap, "upload": self._upload, "cancel_yaml": self._cancel_yaml,
            "download_session": self._download_session, "download_roadmap": self._download_roadmap,
            "export_picture": self._export_picture, "cancel": self._cancel, "do": self.do, "live": self._live,
        }, self.view, self.robot_drawn)
        self.automaton = AutomatonShown(session, self.panel, self.jobs, self._drawing)
        self.team = self.panel.team
        self.jobs.subscribe(self._on_job)
        self.player = Player(session, self.view, self.panel, self.robot_drawn, self.automaton)
        self.live_player = LivePlayer(session, self.view, lambda: self.player.speed, self.panel.refresh_live)
        server.scene.on_click()(self._on_click)
        server.scene.on_rect_select()(self._on_rect_select)
        server.on_client_connect(self._on_connect)
        self._unsubscribe = session.subscribe(self._on_change)
        self._on_change(EVERYTHING)

    def close(self) -> None:
        """Stop the job runner and the animation threads, and stop listening to the session."""
        self.jobs.close()
        self.player.close()
        self.live_player.close()
        self.team.close()
        self._unsubscribe()

    # ------------------------------------------------------------------ intents and errors

    def act(self, client: Any, intent: Callable[..., Any], *args: Any) -> None:
        """Queue a session intent (:mod:`eltlvis_web.jobs`: in order, off the event loop; the
        intents of :data:`LONG_INTENTS` as long jobs, with a deadline and Cancel); see :meth:`do`."""
        name = getattr(intent, "__name__", "")
        if name in LONG_INTENTS:
            self.jobs.submit(name, lambda: self.working(LONG_INTENTS[name], lambda: self.do(client, intent, *args)),
                             long=True, failed=lambda exc: self.failed(exc))
        else:
            self.jobs.submit(name, lambda: self.do(client, intent, *args), failed=lambda exc: self.failed(exc))

    def do(self, client: Any, intent: Callable[..., Any], *args: Any) -> Any:
        """Call a session intent now (on the job thread). A ``PlannerError`` is shown in the panel,
        in the part the intent belongs to, and ``False`` is returned; success clears that part's error."""
        name = getattr(intent, "__name__", "")
        section = self.session.state.mode if name in GESTURES else SECTION.get(name, "top")
        try:
            result = intent(*args)
        except PlannerError as exc:
            self.panel.show_error(section, str(exc))
            return False
        self.panel.show_error(section, "")
        return result

    def failed(self, exc: Exception) -> None:
        """A queued job failed outside :meth:`do`: say so in the panel (no traceback)."""
        self.panel.show_error("top", str(exc) if isinstance(exc, PlannerError) else f"internal error: {type(exc).__name__}: {exc}")

    def _on_job(self, job: Any) -> None:
        """A long job or a job aside starts or ends: the Cancel button is shown while one runs."""
        self.panel.cancel.visible = self.jobs.busy

    def notify(self, client: Any, title: str, body: str) -> None:
        """Show a short success notification to ``client`` (or to every browser when ``None``)."""
        clients = [client] if client is not None else list(self.server.get_clients().values())
        for c in clients:
            c.add_notification(title, body, color="blue", auto_close_seconds=4)

    def working(self, what: str, job: Callable[[], Any]) -> Any:
        """Run ``job`` here; if it takes over :data:`BUSY_AFTER` s, the panel says ``what`` is
        under way (with the seconds so far) until it ends."""
        done = threading.Event()

        def show() -> None:
            start = time.monotonic()
            if done.wait(BUSY_AFTER):
                return
            while not done.wait(0.25):
                self.panel.show_busy(f"{what}… {time.monotonic() - start:.1f} s")
        threading.Thread(target=show, name="eltlvis-busy", daemon=True).start()
        try:
            return job()
        finally:
            done.set()
            self.panel.show_busy("")

    # ------------------------------------------------------------------ sizes

    @property
    def radius(self) -> float:
        return self.session.node_radius

    def robot_drawn(self, radius: float | None = None) -> float:
        """A robot's drawn radius: its own (default: the robot of the current run, else the
        default TurtleBot's), but at least :data:`MIN_ROBOT_PX` on screen, so it stands out on a
        dense roadmap (it is drawn above everything but the labels)."""
        if radius is None:
            run = self.session.state.run
            radius = (run.robot if run is not None else TurtleBot()).radius
        mpp = self.metres_per_pixel()
        return max(radius, MIN_ROBOT_PX * mpp) if mpp is not None else radius

    def metres_per_pixel(self) -> float | None:
        """Map metres per screen pixel at the first browser's current zoom."""
        for client in self.server.get_clients().values():
            cam = client.camera
            if cam.image_height:
                return pixel_metres(cam.position, cam.look_at, cam.fov, cam.image_height)
        return None

    def node_disc(self) -> float:
        """A roadmap node's drawn radius: the usual size, but at most a third of the nodes'
        spacing (so dense roadmaps stay distinguishable) and at least :data:`MIN_NODE_PX`."""
        rm = self.session.state.roadmap
        if self._spacing is None or self._spacing[0] is not rm:
            xy = np.array([(n.x, n.y) for n in rm.nodes], dtype=float).reshape(-1, 2)
            self._spacing = (rm, node_spacing(xy))
        radius = min(self.radius, self._spacing[1] / 3)
        mpp = self.metres_per_pixel()
        return max(radius, MIN_NODE_PX * mpp) if mpp is not None else radius

    def label_view(self) -> tuple[float, tuple[float, float, float, float]]:
        """Map metres per screen pixel for placing labels and the extent they keep to: the
        current zoom and the canvas round the map's centre at it, or before a browser has
        connected, the map fitted into 800 pixels."""
        x0, y0, x1, y1 = self.session.bounds
        mpp = self.metres_per_pixel()
        for client in self.server.get_clients().values():
            cam = client.camera
            if mpp is not None and cam.image_height:
                cx, cy, w, h = (x0 + x1) / 2, (y0 + y1) / 2, cam.image_width * mpp / 2, cam.image_height * mpp / 2
                return mpp, (cx - w, cy - h, cx + w, cy + h)
        return max(x1 - x0, y1 - y0) / 800, (x0, y0, x1, y1)

    # ------------------------------------------------------------------ session → screen

    def _on_change(self, changed: frozenset[str]) -> None:
        with self._drawing:
            self._show_change(changed)

    def _show_change(self, changed: frozenset[str]) -> None:
        s, r = self.session, self.radius
        st = s.state
        show = self.view.show
        with self.server.atomic():
            if "map" in changed:
                if s.map is not None:
                    self.view.draw_map(s.map.image, s.bounds)
                self._set_initial_camera()
                for client in self.server.get_clients().values():
                    self.fit(client)
            if changed & {"map", "roadmap", "selected", "mode", "moving"}:
                self.draw_roadmap()
            if changed & {"map", "roadmap", "selected", "mode", "spec", "spec_selected", "moving"}:
                self.draw_labels()
            if changed & {"map", "roadmap", "sketches", "robots"}:
                show(L.sketch_layer(st, radius=r), replace="/sketch/robot/")
            if changed & {"map", "stroke"}:
                show(L.stroke_layer(s.stroke, s.stroke_match, st.roadmap, radius=r))
            if changed & {"map", "spec", "spec_selected", "mode"}:
                show(L.spec_layer(st, radius=r))
            if changed & {"map", "drags"}:
                show(L.drag_layer(s.drags.values(), radius=r))
            if changed & {"map", "roadmap", "plan", "live"}:
                live = s.live
                show(L.plan_layer(st.roadmap, st.plan if live is None else live.plan, radius=r,
                                  way=live.way if live is not None else ()))
            if changed & {"map", "roadmap", "live"}:
                show(L.live_layer(s.live, radius=r))
            if changed & {"robots", "team_plan", "team_run", "roadmap", "map"}:
                show(L.team_layer(st, radius=r), replace="/team/plan/")
            self.panel.refresh(changed)
            if changed & PLAN_INPUTS:
                self.panel.show_error("plan", "")
            if changed & {"plan", "map"}:
                self.panel.show_error("run", "")
            if changed & {"spec", "formula_text", "map", "run"}:
                self.draw_automaton()
        if "run" in changed:
            self.player.reset(play=st.run is not None)
        if "team_run" in changed:
            self.team.reset(play=st.team_run is not None)
        if "notices" in changed:
            notes = s.take_notices()
            if notes:
                self.panel.show_notice(" · ".join(notes))

    def draw_automaton(self) -> None:
        """The Büchi automaton of the current formula in the panel (translated aside the first
        time, :class:`eltlvis_web.playback.AutomatonShown`)."""
        self.automaton.show()

    def draw_roadmap(self) -> None:
        """The roadmap at the current zoom, a node being dragged where the pointer has it
        (:func:`eltlvis_web.layers.roadmap_layer`)."""
        s = self.session
        self._node_px = self.node_disc()
        self.view.show(L.roadmap_layer(s.state, s.breaches, disc=self._node_px, radius=self.radius, moving=s.moving))

    def draw_labels(self) -> None:
        """Every label on the map, placed apart at the current zoom (:func:`eltlvis_web.layers.label_layer`);
        where the LTLvis edges' operators went is told to the session, so that a click on them
        selects the edge."""
        s = self.session
        mpp, within = self.label_view()
        self._labels_mpp = mpp
        layer, ops = L.label_layer(s.state, s.breaches, disc=self.node_disc(), radius=self.radius, mpp=mpp,
                                   within=within, moving=s.moving)
        self.view.show(layer)
        s.place_edge_labels(ops)

    # ------------------------------------------------------------------ camera

    def _set_initial_camera(self) -> None:
        position, look_at = fit_pose(self.session.bounds, ASPECT, FOV)
        cam = self.server.initial_camera
        cam.position = position
        cam.look_at = look_at
        cam.up = (0.0, 0.0, 1.0)

    def fit(self, client: Any) -> None:
        """Look straight down on the whole map, north up (refitted when the canvas changes shape)."""
        cam = client.camera
        aspect = cam.aspect if cam.image_height else ASPECT
        position, look_at = fit_pose(self.session.bounds, aspect, cam.fov or FOV)
        with client.atomic():
            cam.up_direction = (0.0, 0.0, 1.0)
            cam.position = position
            cam.look_at = look_at
        self._fitted[client.client_id] = (aspect, self.session.bounds)

    def _on_connect(self, client: Any) -> None:
        self.fit(client)
        count = len(self.server.get_clients())
        if count >= 2:
            self.notify(None, "Shared session", f"{count} people are editing this session: each sees the others' edits, "
                        "and Undo takes back the last edit, whoever made it")

        @client.camera.on_update
        def _(cam: Any) -> None:
            aspect = cam.aspect if cam.image_height else ASPECT
            fitted = self._fitted.get(client.client_id)
            if fitted is None or abs(fitted[0] - aspect) > 0.01 * fitted[0] or fitted[1] != self.session.bounds:
                self.fit(client)
                return
            straight = straightened(cam.position, cam.look_at, self.session.bounds)
            if straight is not None:  # tilted: back to straight down
                with client.atomic():
                    cam.position, cam.look_at = straight
                return
            with self._drawing:
                if self._node_px is not None and abs(self.node_disc() - self._node_px) > 0.2 * self._node_px:
                    self.draw_roadmap()  # zoomed: the discs keep their least size on screen
                mpp = self.metres_per_pixel()
                if mpp is not None and (self._labels_mpp is None or abs(mpp - self._labels_mpp) > LABELS_REPLACED * self._labels_mpp):
                    self.draw_labels()  # zoomed: labels keep their pixel size, so they are placed again

    # ------------------------------------------------------------------ pointer events

    def _bind_mesh(self, name: str, handle: Any) -> None:
        if name == "/map/image":
            handle.on_drag(self._on_map_drag)

    async def _on_click(self, event: Any) -> None:
        point = ground(event.ray_origin, event.ray_direction)
        if point is None:
            return
        if self.session.live is not None:
            self.act(event.client, self.session.live_click, *point)
        else:
            self.act(event.client, self.session.click, *point)

    async def _on_rect_select(self, event: Any) -> None:
        """Registered only so that left-drags on empty space do not orbit the camera."""

    async def _on_map_drag(self, event: Any) -> None:
        """A drag on the map, handed to the session phase by phase: the press where it started,
        then the pointer re-projected from the camera onto the map (``end_position`` lies on a
        camera-parallel plane, docs/design/viser-notes.md). Nodes are not clickable meshes (see
        ``scene``): the session hit-tests them."""
        s, client = self.session, event.client
        if event.phase == "start":
            self.act(client, s.press, event.client_id, float(event.start_position[0]), float(event.start_position[1]))
            return
        camera = np.asarray(client.camera.position, dtype=float)
        point = ground(camera, np.asarray(event.end_position, dtype=float) - camera)
        if event.phase == "update" and point is not None:
            self.act(client, s.drag_to, event.client_id, *point)
        elif event.phase == "end":
            self.act(client, s.release, event.client_id, *(point if point is not None else ()))

    # ------------------------------------------------------------------ buttons

    def _plan(self, client: Any) -> None:
        def plan() -> None:
            refused = self.panel.refused_formula  # read in turn: the typed formula's job came first
            if refused:
                self.panel.show_error("plan", f"the typed formula {refused!r} was refused (see the LTL editor): "
                                      "fix it and press Use typed formula, or press Use the graph")
                return
            made = self.working("Planning", lambda: self.do(client, self.session.plan))
            if made is not False:
                self.notify(client, "Plan found", f"cost {made.cost.total:.2f}: {' → '.join(made.run(1))} → …")

        self.jobs.submit("plan", plan, long=True, failed=self.failed)

    def _cancel(self, client: Any) -> None:
        if self.jobs.cancel():
            self.notify(client, "Cancelled", "the work stops at its next check")

    def _run(self, client: Any) -> None:
        self.act(client, self.session.simulate, int(self.panel.loops.value))

    def _auto_roadmap(self, client: Any) -> None:
        spacing = float(self.panel.spacing.value)

        def build() -> None:
            made = self.working("Building the roadmap", lambda: self.do(client, self.session.auto_roadmap, spacing))
            if made is not False:
                rm = self.session.state.roadmap
                self.notify(client, "Roadmap built", f"{len(rm.nodes)} nodes, {len(rm.edges)} edges")

        self.jobs.submit("auto_roadmap", build, long=True, failed=self.failed)

    def _live(self, client: Any, button: str) -> None:
        """Run live (or resume a held live run; the recorded run stops playing), Hold live, or
        End live (the live run is recorded), in turn on the job thread."""
        if button == "Hold live":
            self.live_player.playing = False
            return

        def go() -> None:
            if button == "End live":
                self.live_player.playing = False
                self.do(client, self.session.end_live)
            elif self.session.live is not None:
                self.live_player.playing = True
            else:
                self.player.playing = False
                if self.do(client, self.session.start_live) is not False:
                    self.live_player.start()

        self.jobs.submit("live", go, failed=self.failed)

    def _speed(self, client: Any) -> None:
        self.player.speed = float(self.panel.speed.value)

    def _scrub(self, client: Any) -> None:
        if self.session.state.run is not None:
            self.player.scrub(float(self.panel.time.value))

    def _layers(self, client: Any) -> None:
        for key in LAYERS:
            self.view.show_layer(key, bool(self.panel.layers[key].value))

    def _upload(self, client: Any) -> None:
        """An image, or a map_server YAML first and then the image it names (read as a long job).
        A YAML waits (shown in the panel, with a cancel) for its image; another image does not drop it."""
        upload = self.panel.upload.value
        self.jobs.submit("upload_map", lambda: self.working("Opening the uploaded map", lambda: self._open_upload(
            client, upload.name, upload.content)), long=True, failed=self.failed)

    def _open_upload(self, client: Any, name: str, data: bytes) -> None:
        if is_map_yaml(name):
            try:
                meta = parse_map_yaml(data, what=f"map yaml {name}")
            except PlannerError as exc:
                self.panel.show_error("files", f"upload refused: {exc}")
                return
            self._pending_yaml = (name, data)
            self.panel.show_error("files", "")
            self.panel.show_pending(name, Path(meta.image).name)
            return
        pending = self._pending_yaml
        if pending is not None and Path(parse_map_yaml(pending[1]).image).name == Path(name).name:
            stored = self.do(client, self.session.upload_map, name, data, pending[0], pending[1])
            if stored is not False:
                self._cancel_yaml(client)
        else:
            stored = self.do(client, self.session.upload_map, name, data)
        if stored is not False:
            self.notify(client, "Map opened", Path(stored).name)

    def _cancel_yaml(self, client: Any) -> None:
        self._pending_yaml = None
        self.panel.show_pending("", "")

    def _download_session(self, client: Any) -> None:
        client.send_file_download("session.eltlvis.json", self.session.script().dumps().encode(), save_immediately=True)

    def _download_roadmap(self, client: Any) -> None:
        stem = Path(self.session.state.map_path).stem if self.session.state.map_path else "roadmap"
        client.send_file_download(f"{stem}.roadmap.json", self.session.state.roadmap.dumps().encode(), save_immediately=True)

    def _export_picture(self, client: Any) -> None:
        def export() -> None:
            stem = Path(self.session.state.map_path).stem if self.session.state.map_path else "session"
            picture = png_bytes(session_picture(self.session))
            client.send_file_download(f"{stem}-session.png", picture, save_immediately=True)

        self.jobs.submit("export_picture", export, failed=self.failed)
