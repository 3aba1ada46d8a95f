"""The viser binding: browser events become session intents, session events become drawing.

No application logic lives here (docs/design/architecture.md). A click is intersected with the ground
plane and handed to :meth:`Session.click`; a drag on the map, a roadmap node or a graph node
becomes a stroke, a move or an edge; every panel widget calls one intent. An error stays in the
panel under the control that caused it and leaves the work on screen; notifications are only
for success. When the session reports a change, only the parts that changed are redrawn, each
as one batched update.

>>> ground((0.0, 0.0, 2.0), (0.5, 0.25, -1.0))
(1.0, 0.5)
"""

from __future__ import annotations

import contextlib
import math
import os
import socket
import sys
import threading
import time
import webbrowser
from pathlib import Path
from typing import Any, Callable

import numpy as np
import viser

from eltlvis_web import scene as S
from eltlvis_web.automaton_view import automaton_svg, states_after
from eltlvis_web.jobs import Jobs
from eltlvis_web.guard import Guard, page_url
from eltlvis_web.markup import as_text
from eltlvis_web.panel import LAYERS, SECTION, Panel
from eltlvis_web.labels import LABELS_UP_TO, leaders
from eltlvis_web.picture import png_bytes, session_picture
from eltlvis_web.run_view import entry_times, progress_html, speed_svg
from eltlvis_web.scene import SceneView, lane, plan_walks, polyline, segments
from eltlvis_web.session import PLAN_INPUTS, Session
from eltlvis_web.team_panel import TeamControl, colour as team_colour
from eltlvis_web.ticker import FRAME, Ticker
from planner.buchi import translate
from planner.errors import PlannerError
from planner.maps import is_map_yaml, parse_map_yaml
from robot_sim import TurtleBot
from robot_sim.follower import Pursuit
from planner.ltl.monitor import conjunct_progress

ROOT = Path(__file__).resolve().parent.parent
BUNDLED_MAPS = ROOT / "maps"
DEFAULT_MAP = BUNDLED_MAPS / "lab" / "lab.yaml"
SAVE_DELAY = 0.5
"""Seconds after the last roadmap edit at which ``eltlvis serve`` saves the roadmap (so Ctrl-C loses nothing)."""
LABELS_REPLACED = 0.1
"""Labels are placed again when a zoom changes the metres per pixel by more than this fraction."""
PANEL_EVERY = 0.2
"""During playback the panel (time cursor, speed plot, progress bar) is redrawn this often (s):
each redraw re-renders the panel, which costs more than a frame of the scene."""
LONG_INTENTS = {"plan": "Planning", "simulate": "Simulating the robot", "auto_roadmap": "Building the roadmap",
                "load_map": "Opening the map", "upload_map": "Opening the uploaded map",
                "plan_team": "Planning the team", "simulate_team": "Driving the team"}
"""Session intents that can take seconds, with what the panel says meanwhile: they run as long
jobs (:mod:`eltlvis_web.jobs`: a deadline, the seconds so far, Cancel)."""
EVERYTHING = frozenset({"map", "roadmap", "mode", "selected", "sketches", "stroke", "spec", "spec_selected",
                        "formula_text", "plan", "run", "distance", "angle_deg", "history", "notices",
                        "robots", "robot_pick", "team_mode", "team_tasks", "team_plan", "team_run"})


def bundled_maps() -> dict[str, Path]:
    """The maps shipped in ``maps/<name>/<name>.yaml``, by name."""
    return {p.parent.name: p for p in sorted(BUNDLED_MAPS.glob("*/*.yaml"))}


def ground(origin: Any, direction: Any) -> tuple[float, float] | None:
    """Where the ray ``origin + t·direction`` (t ≥ 0) meets the map plane z = 0, if it does."""
    o, d = np.asarray(origin, dtype=float), np.asarray(direction, dtype=float)
    if abs(d[2]) < 1e-12:
        return None
    t = -o[2] / d[2]
    if t < 0:
        return None
    return (float(o[0] + t * d[0]), float(o[1] + t * d[1]))


def data_dir() -> Path:
    """Where uploaded maps (and their roadmaps) and the edits of bundled roadmaps are kept:
    ``$XDG_DATA_HOME/eltlvis``."""
    base = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(base) / "eltlvis"


BUSY_AFTER = 0.3
"""Work that takes longer than this (s) shows a progress line in the panel."""
PLAN_LANE = 0.5
"""The plan is drawn this many node radii to the left of each move (the picture's lanes)."""
MIN_ROBOT_PX = 7.0
"""The robot is drawn at least this many screen pixels in radius."""
MIN_NODE_PX = 2.5
"""A roadmap node's disc is at least this many screen pixels in radius at the current zoom."""


def node_spacing(xy: np.ndarray) -> float:
    """The median distance from a node to its nearest neighbour (``inf`` for fewer than 2 nodes).

    >>> node_spacing(np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]]))
    1.0
    """
    if len(xy) < 2:
        return math.inf
    from scipy.spatial import cKDTree

    distances, _ = cKDTree(xy).query(xy, k=2)
    return float(np.median(distances[:, 1]))


class Player:
    """Plays the session's robot run in real time (times a speed factor) in a thread."""

    def __init__(self, app: "App") -> None:
        self.app = app
        self.t = 0.0
        self.speed = 1.0
        self.playing = False
        self._clock = Ticker("eltlvis-robot", self._tick)
        self._times: tuple[Any, list[float]] | None = None
        self._shown: tuple[Any, int] | None = None
        self._panel_at = 0.0

    def reset(self, play: bool) -> None:
        self.t = 0.0
        self.playing = play
        self.draw()
        if play:
            self._clock.start()

    def scrub(self, t: float) -> None:
        """Jump to time ``t`` of the run (paused)."""
        self.playing = False
        self.t = max(0.0, t)
        self.draw()

    def close(self) -> None:
        self._clock.close()

    def _tick(self, dt: float) -> None:
        if not self.playing:
            return
        run = self.app.session.state.run
        if run is None:
            self.playing = False
            return
        self.t = min(self.t + dt * self.speed, float(run.trajectory[-1, 0]))
        self.draw()
        if self.t >= run.trajectory[-1, 0]:
            self.playing = False

    def entered(self) -> list[float]:
        """When the run entered each node it reached (s), computed once per run."""
        run = self.app.session.state.run
        if self._times is None or self._times[0] is not run:
            rm = self.app.session.state.roadmap
            where = {n.id: (n.x, n.y) for n in rm.nodes}
            points = [where[q] for q in run.reached if q in where]
            self._times = (run, entry_times(run.trajectory, points, Pursuit().tolerance * 1.5))
        return self._times[1]

    def draw(self) -> None:
        """The robot and its trail at time ``t``; the panel's time cursor, automaton state and
        specification progress (these only when the number of nodes entered changes)."""
        app = self.app
        run, panel = app.session.state.run, app.panel
        view, r = app.view, app.robot_drawn()
        if run is None:
            view.robot(None, r)
            view.clear("/trail/line")
            panel.progress.value = 0.0
            self._shown = None
            return
        traj = run.trajectory
        k = int(np.searchsorted(traj[:, 0], self.t, side="right")) - 1
        k = max(0, min(k, len(traj) - 1))
        entered = sum(1 for t in self.entered() if t <= self.t)
        with app.server.atomic():
            view.robot((float(traj[k, 1]), float(traj[k, 2]), float(traj[k, 3])), r)
            step = max(1, k // 400)
            trail = traj[: k + 1 : step, 1:3]
            if len(trail) >= 2:
                view.band("/trail/line", polyline(trail, S.LEVEL["robot"] - 0.005), S.TRAIL, app.radius * 0.3)
            else:
                view.clear("/trail/line")
            total = float(traj[-1, 0]) or 1.0
            now = time.monotonic()
            if not self.playing or now - self._panel_at >= PANEL_EVERY or self.t >= total:
                self._panel_at = now
                panel.progress.value = round(100.0 * self.t / total, 1)
                panel.time.value = round(min(self.t, total), 2)
                panel.plot.content = speed_svg(traj, self.t)
            if self._shown != (run, entered):
                self._shown = (run, entered)
                app.draw_run_state(run.reached[:entered], self.entered()[:entered])


class LivePlayer:
    """Steps the session's live run as it is shown: robot time runs at wall time × the speed factor."""

    def __init__(self, app: "App") -> None:
        self.app = app
        self.playing = False
        self._clock = Ticker("eltlvis-live", self._tick)
        self._shown: tuple[int, int] = (0, 0)

    def start(self) -> None:
        self.playing = True
        self._shown = (0, 0)
        self._clock.start()

    def close(self) -> None:
        self._clock.close()

    def _tick(self, dt: float) -> None:
        session = self.app.session
        if self.playing and session.live is not None:
            with contextlib.suppress(PlannerError):
                session.live_step(min(dt, 4 * FRAME) * self.app.player.speed)
            self.draw()

    def draw(self) -> None:
        """The robot and its trail; the panel's live text when the robot entered a node or replanned."""
        run = self.app.session.live
        if run is None:
            return
        view, r = self.app.view, run.turtlebot.radius
        x, y, theta = run.pose
        with self.app.server.atomic():
            view.robot((x, y, theta), r)
            view.band("/trail/line", polyline(run.trail(), S.LEVEL["robot"] - 0.005), S.TRAIL, self.app.radius * 0.3)
            shown = (len(run.word), len(run.replans))
            if shown != self._shown:
                self._shown = shown
                self.app.panel.refresh_live()


class App:
    """One session shown by one viser server (every connected browser sees the same session)."""

    def __init__(self, session: Session, server: viser.ViserServer, maps: dict[str, Path] | None = None,
                 token: str | None = None) -> None:
        self.session = session
        self.server = server
        self.guard = Guard(server, server.get_host(), token,
                           tell=lambda client_id, title, body: self.panel.show_error("files", f"{title.lower()}: {body}"))
        self.jobs = Jobs()
        self._drags: dict[int, tuple[Any, ...]] = {}
        self._fitted: dict[int, tuple[float, tuple[float, ...]]] = {}
        self._pending_yaml: tuple[str, bytes] | None = None
        self._automaton: tuple[str, Any] | None = None
        self._translating: str | None = None
        """The formula whose automaton is being translated aside, if any."""
        self._spacing: tuple[Any, float] | None = None
        self._node_px: float | None = None
        self._labels_mpp: float | None = None
        self._drawing = threading.RLock()
        """Held while drawing, so that a redraw on zoom never interleaves with one on an edit."""
        self.view = SceneView(server, self._bind_mesh)
        self.panel = Panel(server, session, self.act, maps if maps is not None else bundled_maps(), {
            "plan": self._plan, "run": self._run, "pause": self._pause, "resume": self._resume,
            "reset": self._reset, "speed": self._speed, "scrub": self._scrub, "layers": self._layers,
            "auto_roadmap": self._auto_roadmap, "upload": self._upload, "cancel_yaml": self._cancel_yaml,
            "download_session": self._download_session, "download_roadmap": self._download_roadmap,
            "export_picture": self._export_picture, "cancel": self._cancel, "do": self.do, "live": self._live,
        })
        self.jobs.subscribe(self._on_job)
        self.player = Player(self)
        self.live_player = LivePlayer(self)
        with self.panel.tabs.add_tab("Robots"):
            self.team = TeamControl(server, session, self.view, self.robot_drawn)
        self.team.bind(self.act, lambda: float(self.panel.speed.value))
        server.scene.on_click()(self._on_click)
        server.scene.on_rect_select()(self._on_rect_select)
        server.on_client_connect(self._on_connect)
        self._unsubscribe = session.subscribe(self._on_change)
        self._on_change(EVERYTHING)

    def close(self) -> None:
        """Stop the job runner and the animation thread, and stop listening to the session."""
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
        section = self.session.state.mode if name in ("click", "drag") else SECTION.get(name, "top")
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

    @property
    def robot_radius(self) -> float:
        """The radius of the robot that drove the current run (the default TurtleBot's before one)."""
        run = self.session.state.run
        return (run.robot if run is not None else TurtleBot()).radius

    def robot_drawn(self, radius: float | None = None) -> float:
        """A robot's drawn radius: its own (default: the current run's robot), but at least
        :data:`MIN_ROBOT_PX` on screen, so it stands out on a dense roadmap (it is drawn above
        everything but the labels)."""
        radius = self.robot_radius if radius is None else radius
        mpp = self.metres_per_pixel()
        return max(radius, MIN_ROBOT_PX * mpp) if mpp is not None else radius

    def metres_per_pixel(self) -> float | None:
        """Map metres per screen pixel at the first browser's current zoom."""
        for client in self.server.get_clients().values():
            cam = client.camera
            if cam.image_height:
                height = float(cam.position[2] - cam.look_at[2])
                return 2 * abs(height) * math.tan(cam.fov / 2) / cam.image_height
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

    # ------------------------------------------------------------------ session → screen

    def _on_change(self, changed: frozenset[str]) -> None:
        with self._drawing:
            self._show_change(changed)

    def _show_change(self, changed: frozenset[str]) -> None:
        s = self.session
        with self.server.atomic():
            if "map" in changed:
                if s.map is not None:
                    self.view.draw_map(s.map.image, s.bounds)
                self._set_initial_camera()
                for client in self.server.get_clients().values():
                    self.fit(client)
            if changed & {"map", "roadmap", "selected", "mode"}:
                self.draw_roadmap()
            if changed & {"map", "roadmap", "sketches", "robots"}:
                self.draw_sketches()
            if changed & {"map", "stroke"}:
                self.draw_stroke()
            if changed & {"map", "spec", "spec_selected", "mode"}:
                self.draw_spec()
            if changed & {"map", "roadmap", "selected", "mode", "spec", "spec_selected"}:
                self.draw_labels()
            if changed & {"map", "roadmap", "plan", "live"}:
                self.draw_plan()
            if changed & {"map", "roadmap", "live"}:
                self.draw_live()
            self.panel.refresh(changed)
            self.team.refresh(changed)
            if changed & PLAN_INPUTS:
                self.panel.show_error("plan", "")
            if changed & {"plan", "map"}:
                self.panel.show_error("run", "")
            if changed & {"spec", "formula_text", "map", "run"}:
                self.draw_automaton()
        if "run" in changed:
            self.player.reset(play=s.state.run is not None)
        if "notices" in changed:
            notes = []
            while s.notices:
                notes.append(s.notices.popleft())
            if notes:
                self.panel.show_notice(" · ".join(notes))

    def draw_automaton(self, current: frozenset[int] = frozenset()) -> None:
        """The Büchi automaton of the current formula in the panel, ``current`` states filled.

        A formula not translated yet is translated aside (:meth:`Jobs.aside`: a deadline, Cancel,
        and no click waits for it); meanwhile the panel says so."""
        formula = self.session.formula
        if not formula:
            self.panel.automaton.content = ""
            return
        if self._automaton is not None and self._automaton[0] == formula:
            if self._automaton[1] is not None:
                self.panel.automaton.content = automaton_svg(self._automaton[1], current)
            return
        if self._translating == formula:  # under way: a redraw does not start it again
            return
        self._translating = formula
        self.panel.automaton.content = "<small>Translating the formula into its automaton…</small>"
        self.jobs.aside("automaton", lambda: self._translated(formula),
                        failed=lambda exc: self._no_automaton(formula, exc))

    def _translated(self, formula: str) -> None:
        ba = translate(formula)
        with self._drawing:
            if formula == self.session.formula:
                self._automaton, self._translating = (formula, ba), None
                self.panel.automaton.content = automaton_svg(ba)

    def _no_automaton(self, formula: str, exc: Exception) -> None:
        with self._drawing:
            if formula != self.session.formula:
                return
            self._automaton, self._translating = (formula, None), None
            why = str(exc) if isinstance(exc, PlannerError) else f"internal error: {type(exc).__name__}: {exc}"
            self.panel.automaton.content = f"<small>No automaton: {as_text(why)}</small>"

    def draw_run_state(self, reached: tuple[str, ...], times: list[float]) -> None:
        """During a run: the automaton states the run is in after the nodes it entered, and the
        specification's progress per top-level conjunct."""
        st = self.session.state
        rm = st.roadmap
        word = [rm.node(q).props for q in reached if q in rm.ids]
        formula = self.session.formula
        if not formula:
            return
        self.draw_automaton()
        if self._automaton is not None and self._automaton[0] == formula and self._automaton[1] is not None:
            self.panel.automaton.content = automaton_svg(self._automaton[1], states_after(self._automaton[1], word))
        try:
            statuses = conjunct_progress(formula, word, times[: len(word)])
        except PlannerError as exc:
            self.panel.spec_progress.content = f"<small>No progress: {as_text(exc)}</small>"
            return
        self.panel.spec_progress.content = progress_html(statuses)

    def draw_roadmap(self, moving: tuple[str, float, float] | None = None) -> None:
        """Nodes (selected green, its neighbours red; red where they break the clearance), edges
        (red where they break it, with a red line to the obstacle); ``moving`` previews a drag
        (its labels too, :meth:`draw_labels`)."""
        st = self.session.state
        rm, r = st.roadmap, self.node_disc()
        self._node_px = r
        ids = rm.ids
        index = {q: i for i, q in enumerate(ids)}
        xy = np.array([(n.x, n.y) for n in rm.nodes], dtype=np.float32).reshape(-1, 2)
        if moving is not None and moving[0] in index:
            xy[index[moving[0]]] = moving[1:]
        colors = np.tile(np.array(S.NODE, dtype=np.uint8), (len(ids), 1))
        if st.mode == "roadmap" and st.selected in index:
            for q in {e.v if e.u == st.selected else e.u for e in rm.edges if st.selected in (e.u, e.v)}:
                colors[index[q]] = S.NEIGHBOUR
            colors[index[st.selected]] = S.SELECTED
        breaches = self.session.breaches
        for breach in breaches:
            if breach.kind == "node" and breach.ids[0] in index:
                colors[index[breach.ids[0]]] = S.RED
        self.view.dots("/roadmap/nodes", xy, colors, r, S.LEVEL["nodes"])
        pairs = [(index[e.u], index[e.v]) for e in rm.edges]
        width = min(r * 0.5, self.radius * 0.3)
        self.view.band("/roadmap/edges", segments(xy, pairs, S.LEVEL["edges"]), S.EDGE, width)
        bad = [(index[b.ids[0]], index[b.ids[1]]) for b in breaches if b.kind == "edge" and set(b.ids) <= index.keys()]
        self.view.band("/roadmap/breaches", segments(xy, bad, S.LEVEL["plan"] + 0.0005), S.RED, width)  # over paths
        leaders = np.array([[[*b.at, S.LEVEL["nodes"] + 0.0005], [*b.obstacle, S.LEVEL["nodes"] + 0.0005]] for b in breaches],
                           dtype=np.float32).reshape(-1, 2, 3)
        self.view.band("/roadmap/breach_leaders", leaders, S.RED, width * 0.6)
        self.view.dots("/roadmap/obstacles", np.array([b.obstacle for b in breaches], dtype=np.float32).reshape(-1, 2),
                       S.RED, r * 0.6, S.LEVEL["nodes"] + 0.0005)
        if moving is not None:
            self.draw_labels(moving)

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

    def draw_labels(self, moving: tuple[str, float, float] | None = None) -> None:
        """Every label on the map, placed so that none overlaps another or covers a node disc at
        the current zoom (:func:`eltlvis_web.labels.place`, as the exported picture places its
        own): roadmap ids (all up to :data:`LABELS_UP_TO` nodes, beyond only the start, the
        selected node and its neighbours), the LTLvis graph in LTL mode, and beside each red
        item the reason it breaks the clearance; a label placed far from its item gets a one-pixel
        grey line to it (red for a breach). Where an edge's operators went is told to the session, so
        that a click on them selects the edge. ``moving`` previews a drag."""
        st = self.session.state
        rm = st.roadmap
        if moving is not None and moving[0] in rm.ids:
            rm = rm.model_copy(update={"nodes": [n.model_copy(update={"x": moving[1], "y": moving[2]}) if n.id == moving[0]
                                                 else n for n in rm.nodes]})
        focus: set[str] = {rm.start} if rm.start is not None else set()
        if st.mode == "roadmap" and st.selected in rm.ids:
            focus |= {e.v if e.u == st.selected else e.u for e in rm.edges if st.selected in (e.u, e.v)} | {st.selected}
        ids = rm.ids if len(rm.ids) <= LABELS_UP_TO else [q for q in rm.ids if q in focus]
        spec = st.spec if st.mode == "ltl" else None
        selected = st.spec_selected[1] if st.spec_selected is not None and st.spec_selected[0] == "edge" else None
        breaches = [b for b in self.session.breaches if set(b.ids) <= set(rm.ids)] if moving is None else []
        mpp, within = self.label_view()
        self._labels_mpp = mpp
        labels = S.scene_labels(rm, spec, breaches, node_r=self.node_disc(), spec_r=2 * self.radius, ids=ids,
                                selected_edge=selected, within=within)
        placed = labels.place(1 / mpp)
        groups: dict[str, dict[str, tuple[str, tuple[float, float]]]] = {group: {} for group in S.LABEL_ROOTS}
        for key, text in labels.texts.items():
            groups[labels.groups[key]][key.split(":", 1)[1].replace(" ", "_")] = (text, placed[key].centre)
        for group, items in groups.items():
            self.view.texts(group, items, S.LEVEL["spec"] + 0.001 if group in ("spec", "ops") else S.LEVEL["nodes"])
        lines = leaders(labels, placed, 1 / mpp)
        for name, colour, red in (("/roadmap/label_leaders", S.EDGE, False), ("/roadmap/breach_label_leaders", S.RED, True)):
            segs = [[[*a, S.LEVEL["nodes"] + 0.0005], [*b, S.LEVEL["nodes"] + 0.0005]] for group, a, b in lines
                    if (group == "breaches") == red]
            self.view.band(name, np.array(segs, dtype=np.float32).reshape(-1, 2, 3), colour, mpp)
        self.session.edge_labels = {(e.u, e.v): placed[f"op:{e.u}-{e.v}"].centre for e in (spec.edges if spec else ())}

    def _walk_points(self, path: Any) -> list[tuple[float, float]]:
        rm = self.session.state.roadmap
        where = {n.id: (n.x, n.y) for n in rm.nodes}
        out: list[tuple[float, float]] = []
        for q in path:
            if q in where and (not out or out[-1] != where[q]):
                out.append(where[q])
        return out

    def draw_sketches(self) -> None:
        """Each stroke (purple, or its team robot's colour), its samples p^0 (blue dots) and its
        best matching path (gold band)."""
        r = self.radius
        st = self.session.state
        strokes, bmps, samples = [], [], []
        owned: dict[str, list[np.ndarray]] = {name: [] for name, _ in st.robots}
        for sk in st.sketches:
            (owned[sk.robot] if sk.robot in owned else strokes).append(polyline(sk.points, S.LEVEL["stroke"]))
            if sk.match is not None:
                walk = self._walk_points(sk.match.nodes)
                if len(walk) >= 2:
                    bmps.append(polyline(walk, S.LEVEL["bmp"]))
                samples.extend(sk.match.samples)
        self.view.band("/sketch/strokes", np.concatenate(strokes) if strokes else np.zeros((0, 2, 3)), S.STROKE, r * 0.25, True)
        for i, (name, mine) in enumerate(owned.items()):
            self.view.band(f"/sketch/robot/{name}", np.concatenate(mine) if mine else np.zeros((0, 2, 3)),
                           team_colour(i), r * 0.35, True)
        self.view.clear(*(name for name in self.view.bands
                          if name.startswith("/sketch/robot/") and name.split("/")[-1] not in owned))
        self.view.band("/bmp/paths", np.concatenate(bmps) if bmps else np.zeros((0, 2, 3)), S.BMP, r * 1.6, True)
        self.view.dots("/sketch/samples", np.array(samples, dtype=np.float32).reshape(-1, 2), S.SAMPLE, r * 0.45, S.LEVEL["samples"])

    def draw_stroke(self) -> None:
        """The stroke being drawn and its live best matching path."""
        s, r = self.session, self.radius
        if len(s.stroke) >= 2:
            self.view.band("/sketch/live", polyline(s.stroke, S.LEVEL["stroke"] + 0.001), S.STROKE, r * 0.3, True)
        else:
            self.view.clear("/sketch/live")
        walk = self._walk_points(s.stroke_match.nodes) if s.stroke_match is not None else []
        if len(walk) >= 2:
            self.view.band("/bmp/live", polyline(walk, S.LEVEL["bmp"] + 0.001), S.LIVE, r * 1.6, True)
        else:
            self.view.clear("/bmp/live")

    def draw_spec(self) -> None:
        """The LTLvis graph: green/red discs (the start ringed black, the selected one green),
        arrows and each edge's operators."""
        st = self.session.state
        spec, r = st.spec, self.radius
        visible = spec is not None and st.mode == "ltl"
        nodes = spec.nodes if visible else ()
        xy = np.array([(n.x, n.y) for n in nodes], dtype=np.float32).reshape(-1, 2)
        colors = np.array([S.GREEN if n.color == "green" else S.RED for n in nodes], dtype=np.uint8).reshape(-1, 3)
        self.view.dots("/spec/nodes", xy, colors, 2 * r, S.LEVEL["spec"])
        rings: list[tuple[tuple[float, float], tuple[int, int, int], float]] = []
        if visible and spec.start is not None:
            n = spec.node(spec.start)
            rings.append(((n.x, n.y), S.START, 2.6 * r))
        if visible and st.spec_selected is not None and st.spec_selected[0] == "node":
            n = spec.node(st.spec_selected[1])
            rings.append(((n.x, n.y), S.SELECTED, 3.2 * r))
        self.view.discs("/spec/rings", np.array([p for p, _, _ in rings], dtype=np.float32).reshape(-1, 2),
                        np.array([c for _, c, _ in rings], dtype=np.uint8).reshape(-1, 3),
                        np.array([d for _, _, d in rings], dtype=np.float32), S.LEVEL["spec"] - 0.0005, shape="ring")
        arrows, loops = [], []
        for e in spec.edges if visible else ():
            a, b = spec.node(e.u), spec.node(e.v)
            if e.u == e.v:
                angles = np.linspace(-0.3 * np.pi, 1.3 * np.pi, 13)
                cx, cy = a.x, a.y + 2.6 * r
                loop = np.stack([cx + 1.2 * r * np.cos(angles), cy + 1.2 * r * np.sin(angles)], axis=1)
                loops.append(polyline(loop, S.LEVEL["spec_edges"]))
            else:
                d = np.array([b.x - a.x, b.y - a.y])
                length = float(np.hypot(*d)) or 1.0
                unit = d / length
                normal = np.array([-unit[1], unit[0]]) * 0.5 * r
                p0 = np.array([a.x, a.y]) + unit * 2 * r + normal
                p1 = np.array([b.x, b.y]) - unit * 2.2 * r + normal
                arrows.append([[*p0, S.LEVEL["spec_edges"]], [*p1, S.LEVEL["spec_edges"]]])
        self.view.arrows("/spec/arrows", np.array(arrows, dtype=np.float32).reshape(-1, 2, 3), S.SPEC_EDGE, r * 0.5)
        self.view.band("/spec/loops", np.concatenate(loops) if loops else np.zeros((0, 2, 3)), S.SPEC_EDGE, r * 0.2)

    def draw_plan(self) -> None:
        """The plan: prefix (orange) then suffix loop (magenta), with arrows showing direction; a
        suffix that stays at one node (the robot waits there forever) is a magenta ring round it.
        A live robot pushed off the roadmap drives its way back through free space first: it is
        drawn as the start of the prefix."""
        st = self.session.state
        live = self.session.live
        plan, r = (st.plan if live is None else live.plan), self.radius
        prefix, suffix = plan_walks(st.roadmap, plan.prefix, plan.suffix) if plan is not None else ([], [])
        if live is not None and live.way:
            prefix = list(live.way) + prefix[1:]
        wait = np.array(suffix if len(suffix) == 1 else [], dtype=np.float32).reshape(-1, 2)
        self.view.discs("/plan/wait", wait, np.array([S.SUFFIX] * len(wait), dtype=np.uint8).reshape(-1, 3),
                        3.6 * r, S.LEVEL["plan"], shape="ring")  # outside the LTLvis discs and start ring
        if plan is None:
            self.view.clear("/plan/prefix", "/plan/suffix")
            for name in ("/plan/prefix_arrows", "/plan/suffix_arrows"):
                self.view.arrows(name, np.zeros((0, 2, 3)), S.SUFFIX, r)
            return
        z = S.LEVEL["plan"]
        for walk, name, color in ((prefix, "/plan/prefix", S.PREFIX), (suffix, "/plan/suffix", S.SUFFIX)):
            heads = []
            if len(walk) >= 2:
                moves = lane(polyline(walk, z), PLAN_LANE * r)
                self.view.band(name, moves, color, r * 0.45, True)
                for (p, q) in moves[:, :, :2]:
                    mid = (p + q) / 2
                    d = (q - p) / (np.hypot(*(q - p)) or 1.0) * 1.2 * r
                    heads.append([[mid[0] - d[0], mid[1] - d[1], z + 0.001], [mid[0] + d[0], mid[1] + d[1], z + 0.001]])
            else:
                self.view.clear(name)
            self.view.arrows(name + "_arrows", np.array(heads, dtype=np.float32).reshape(-1, 2, 3), color, r * 0.45)

    def draw_live(self) -> None:
        """The live run's closed doors (a red bar across the edge) and boxes (brown discs)."""
        live, r = self.session.live, self.radius
        z = S.LEVEL["robot"] + 0.003  # a door is drawn over the plan, the trail and the robot
        doors, boxes = [], []
        if live is not None:
            for u, v in sorted(live.closed):
                a, b = live.nodes[u], live.nodes[v]
                mx, my = (a.x + b.x) / 2, (a.y + b.y) / 2
                length = math.hypot(b.x - a.x, b.y - a.y) or 1.0
                nx, ny = -(b.y - a.y) / length * 2 * r, (b.x - a.x) / length * 2 * r
                doors.append([[mx - nx, my - ny, z], [mx + nx, my + ny, z]])
            boxes = [(box.x, box.y, box.radius) for box in live.boxes]
        self.view.band("/live/doors", np.array(doors, dtype=np.float32).reshape(-1, 2, 3), S.DOOR, 0.8 * r)
        xy = np.array([b[:2] for b in boxes], dtype=np.float32).reshape(-1, 2)
        self.view.discs("/live/boxes", xy, np.array([S.BOX] * len(boxes), dtype=np.uint8).reshape(-1, 3),
                        np.array([b[2] for b in boxes], dtype=np.float32), S.LEVEL["robot"] - 0.002)

    # ------------------------------------------------------------------ camera

    def _fit_pose(self, aspect: float, fov: float) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        x0, y0, x1, y1 = self.session.bounds
        w, h = x1 - x0, y1 - y0
        t = math.tan(fov / 2)
        distance = 1.03 * max(h / 2 / t, w / 2 / (t * max(aspect, 1e-3)))
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        return (cx, cy - 1e-4 * h, distance), (cx, cy, 0.0)

    def _set_initial_camera(self) -> None:
        position, look_at = self._fit_pose(16 / 9, math.radians(75))
        cam = self.server.initial_camera
        cam.position = position
        cam.look_at = look_at
        cam.up = (0.0, 0.0, 1.0)

    def fit(self, client: Any) -> None:
        """Look straight down on the whole map, north up (refitted when the canvas changes shape)."""
        cam = client.camera
        aspect = cam.aspect if cam.image_height else 16 / 9
        position, look_at = self._fit_pose(aspect, cam.fov or math.radians(75))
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
            aspect = cam.aspect if cam.image_height else 16 / 9
            fitted = self._fitted.get(client.client_id)
            if fitted is None or abs(fitted[0] - aspect) > 0.01 * fitted[0] or fitted[1] != self.session.bounds:
                self.fit(client)
                return
            pos, look = np.asarray(cam.position), np.asarray(cam.look_at)
            height = float(pos[2] - look[2])
            if height <= 0 or math.hypot(*(pos[:2] - look[:2])) > 0.01 * abs(height) + 1e-3:
                distance = float(np.linalg.norm(pos - look))
                x0, y0, x1, y1 = self.session.bounds
                with client.atomic():
                    cam.position = (float(look[0]), float(look[1]) - 1e-4 * (y1 - y0), distance)
                    cam.look_at = (float(look[0]), float(look[1]), 0.0)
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

    def _pointer(self, event: Any) -> tuple[float, float] | None:
        camera = np.asarray(event.client.camera.position, dtype=float)
        return ground(camera, np.asarray(event.end_position, dtype=float) - camera)

    def _stroke(self, event: Any, start: tuple[float, float] | None) -> None:
        s = self.session
        if event.phase == "start":
            self._drags[event.client_id] = ("stroke",)
            if start is not None:
                self.act(event.client, s.begin_stroke, *start)
        point = self._pointer(event)
        if event.phase == "update" and point is not None:
            self.act(event.client, s.extend_stroke, *point)
        if event.phase == "end":
            self._drags.pop(event.client_id, None)

            def end() -> None:
                if point is not None and s.stroke:
                    s.extend_stroke(*point)
                s.end_stroke()

            self.act(event.client, end)

    async def _on_map_drag(self, event: Any) -> None:
        """A drag on the map: in Sketch mode a stroke (from the node it starts on, if any); in
        Roadmap mode, when it starts on a node, that node follows the pointer and moves on release;
        in LTL mode, from a graph node, an edge to the node it ends on (or a move). Nodes are not
        clickable meshes (see ``scene``): the session hit-tests them."""
        s = self.session
        mode = s.state.mode
        if event.phase == "start":
            x, y = float(event.start_position[0]), float(event.start_position[1])
            if s.live is not None:
                if s.robot_at(x, y):
                    self._drags[event.client_id] = ("push",)
                return
            if mode == "ltl":
                hit = s.spec_node_at(x, y)
                if hit is not None:
                    n = s.state.spec.node(hit)
                    self._drags[event.client_id] = ("spec", n.x, n.y)
                return
            hit = s.node_at(x, y)
            if mode == "sketch":
                if hit is not None:
                    node = s.state.roadmap.node(hit)
                    x, y = node.x, node.y
                self._stroke(event, (x, y))
            elif mode == "roadmap" and hit is not None:
                self._drags[event.client_id] = ("node", hit)
            return
        drag = self._drags.get(event.client_id)
        if drag is None:
            return
        if drag[0] == "stroke":
            self._stroke(event, None)
            return
        point = self._pointer(event)
        if drag[0] == "push":
            if event.phase == "end":
                self._drags.pop(event.client_id, None)
                if point is not None:
                    self.act(event.client, s.push_robot, *point)
            return
        if drag[0] == "spec":
            if event.phase == "update" and point is not None:
                z = S.LEVEL["spec_edges"]
                self.view.band("/spec/rubber", np.array([[[drag[1], drag[2], z], [point[0], point[1], z]]], dtype=np.float32),
                               S.SPEC_EDGE, self.radius * 0.3)
            elif event.phase == "end":
                self._drags.pop(event.client_id, None)
                self.view.clear("/spec/rubber")
                if point is not None:
                    self.act(event.client, s.drag, drag[1], drag[2], *point)
            return
        if event.phase == "update" and point is not None:
            with self._drawing, self.server.atomic():
                self.draw_roadmap(moving=(drag[1], *point))
        elif event.phase == "end":
            self._drags.pop(event.client_id, None)

            def move() -> None:
                if point is not None and drag[1] in s.state.roadmap.ids:
                    s.move_node(drag[1], *point)
                with self._drawing, self.server.atomic():
                    self.draw_roadmap()

            self.act(event.client, move)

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
        spacing = self.panel.spacing_value()

        def build() -> None:
            made = self.working("Building the roadmap", lambda: self.do(client, self.session.auto_roadmap, spacing))
            if made is not False:
                rm = self.session.state.roadmap
                self.notify(client, "Roadmap built", f"{len(rm.nodes)} nodes, {len(rm.edges)} edges")

        self.jobs.submit("auto_roadmap", build, long=True, failed=self.failed)

    def _pause(self, client: Any) -> None:
        self.player.playing = False

    def _resume(self, client: Any) -> None:
        run = self.session.state.run
        if run is None:
            return
        if self.player.t >= run.trajectory[-1, 0]:
            self.player.reset(play=True)
        else:
            self.player.playing = True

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

    def _reset(self, client: Any) -> None:
        self.player.reset(play=False)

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


def can_open_browser() -> bool:
    """Whether a graphical browser can be opened here (not over a bare SSH session or in a
    container, where Python's ``webbrowser`` would start a text browser in the terminal)."""
    return sys.platform in ("darwin", "win32") or bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def serve(map_path: str | Path | None, host: str = "127.0.0.1", port: int = 8080, open_browser: bool = False,
          foxglove: Callable[[Session], Callable[[], None]] | None = None) -> int:
    """Run the interface until Ctrl-C; prints the URL. Returns the exit code (0).

    Bound beyond loopback, the URL carries a secret token that every websocket must present.
    ``foxglove`` starts a stream of the session (:func:`robot_link.foxglove.stream_session`) and
    returns what stops it."""
    session = Session(map_path if map_path is not None else DEFAULT_MAP, workdir=data_dir(), save_delay=SAVE_DELAY)
    stop_foxglove = foxglove(session) if foxglove is not None else None
    with contextlib.redirect_stdout(sys.stderr):  # viser's banner: stdout carries only the URL
        server = viser.ViserServer(host=host, port=port, verbose=False)
    token = Guard.new_token(host)
    app = App(session, server, token=token)
    url = page_url(socket.gethostname() if host in ("0.0.0.0", "", "::") else host, server.get_port(), token)
    print(url, flush=True)
    if open_browser:
        if can_open_browser():
            webbrowser.open(url)
        else:
            print(f"no graphical display here: open {url} in a browser", file=sys.stderr, flush=True)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        pass
    finally:
        session.flush()
        if stop_foxglove is not None:
            stop_foxglove()
        app.close()
        with contextlib.redirect_stdout(sys.stderr):
            server.stop()
    return 0
