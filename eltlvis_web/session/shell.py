"""The session's shell: what is not state, and how the update functions' effects are performed.

A :class:`Shell` keeps the frozen :class:`~eltlvis_web.session.state.State` and what lies beside
it: the open map, the roadmap as last saved, notices, the stroke being drawn with its incremental
matcher, the live run being driven, the save timer and the caches (the matching graph per
roadmap, the walls per map, the clearance breaches). :meth:`Shell._dispatch` gives an intent
record to :func:`~eltlvis_web.session.update.update` with the :class:`~eltlvis_web.session.step.World`
it reads, performs the step's effects and installs its state; the intents themselves, locked,
recorded and undoable, are :class:`~eltlvis_web.session.Session`'s methods. The live run in the
browser is driven here (docs/live.md): stepped in fixed steps of
:data:`~eltlvis_web.session.live_mode.STEP` seconds, each event taken at a step, and listeners
hear ``"live"`` when it starts, replans or ends.

>>> shell = Shell()
>>> shell._dispatch({"do": "add_node", "x": 0.0, "y": 0.0}), shell.state.roadmap.ids
('q0', ('q0',))
"""

from __future__ import annotations

import threading
from collections import deque
from pathlib import Path
from typing import Any

from planner.errors import PlannerError
from planner.maps import OccupancyMap
from planner.maps import load_map as read_map
from planner.maps import save_roadmap as write_roadmap
from planner.maps.clearance import Breach, breaches
from planner.roadmap import Roadmap
from planner.sketch import Match, SketchMatcher
from robot_sim.live import BlockEdge, Event, LiveRun, Obstacle, Push, UnblockEdge
from robot_sim.world import map_segments

from eltlvis_web.session import live_mode, map_files
from eltlvis_web.session.gestures import Drag
from eltlvis_web.session.derive import Graph, matching_graph, spec_formula
from eltlvis_web.session.intents import IntentMachine, SessionError
from eltlvis_web.session.live_mode import BOX_RADIUS, STEP
from eltlvis_web.session.state import Point
from eltlvis_web.session.step import Autosave, CancelStroke, Effect, Fail, Notice, OpenMap, SaveRoadmap, Segment, World
from eltlvis_web.session.update import Intent, update


class Shell(IntentMachine):
    """The state's surroundings and the effects' performer (the base of :class:`~eltlvis_web.session.Session`,
    which documents the arguments)."""

    def __init__(
        self, map_path: str | Path | None = None, *, autosave: bool = True, workdir: str | Path | None = None,
        save_delay: float | None = None, roadmap: dict[str, Any] | None = None, sha256: str | None = None,
    ) -> None:
        super().__init__()
        self.save_delay = save_delay
        self._save_timer: threading.Timer | None = None
        self.subscribe(self._save_soon)
        self._formula_cache: tuple[Any, str, str] | None = None
        self.autosave = autosave
        self.workdir = Path(workdir) if workdir is not None else None
        self.map: OccupancyMap | None = None
        """The :class:`planner.maps.OccupancyMap` shown, or ``None`` for a bare roadmap."""
        self._walls: tuple[OccupancyMap, list[Segment]] | None = None
        self.saved_roadmap: Roadmap | None = None
        """The roadmap as last loaded or saved beside the map (to know whether it changed)."""
        self.notices: deque[str] = deque(maxlen=20)
        """Messages for the user that are not errors (load warnings, autosave problems)."""
        self.stroke: tuple[Point, ...] = ()
        """The stroke being drawn (between ``begin_stroke`` and ``end_stroke``)."""
        self.stroke_match: Match | None = None
        """The live best matching path of ``stroke`` so far, or ``None``."""
        self._matcher: SketchMatcher | None = None
        self._ts: tuple[Roadmap, Graph] | None = None
        self._breaches: tuple[Roadmap, tuple[Breach, ...]] | None = None
        self.edge_labels: dict[tuple[str, str], Point] = {}
        """Where the browser drew each LTLvis edge's operators (map metres), as the binding tells
        ``place_edge_labels`` once it placed the labels apart; an edge not in it has its label at
        its anchor (:func:`~eltlvis_web.geometry.edge_anchor`)."""
        self.drags: dict[int, Drag] = {}
        """The drags in progress, by pointer (a browser)."""
        self.live: LiveRun | None = None
        """The live run being driven, or ``None``."""
        self._carry = 0.0
        self._live_seed = 0
        self.start_map = str(map_path) if map_path is not None else None
        if map_path is not None:
            with self._lock:
                self._open_map(str(map_path), roadmap, sha256)
                self._emit(frozenset({"map", "roadmap", "mode"}))

    # ------------------------------------------------------------------ dispatching, effects, caches
    @property
    def formula(self) -> str:
        """The specification as LTL text: the typed formula, else the graph's, else ``""``."""
        st = self._state
        key = (st.spec, st.formula_text)
        if self._formula_cache is None or self._formula_cache[0] != key:
            self._formula_cache = (key, *spec_formula(st))
        return self._formula_cache[1]

    @property
    def formula_error(self) -> str:
        """Why the graph has no formula (a rule of the graphical language it breaks), or ``""``."""
        self.formula  # noqa: B018 (fills the cache)
        assert self._formula_cache is not None
        return self._formula_cache[2]


    def world(self) -> World:
        """What the update functions read besides the state (the map, the workdir, the labels' places)."""
        return World(map=self.map, workdir=self.workdir, edge_labels=self.edge_labels, graph=self._graph,
                     walls=self._traced)

    def _dispatch(self, intent: Intent) -> Any:
        """Perform the effects of ``intent``'s step (:func:`~eltlvis_web.session.update.update`) in
        order, then make its state the session's, and return its result (the intent methods lock,
        record and roll back). The effects come first, so whoever sees the new state (a new mode)
        sees them done (the roadmap saved); opening a map makes the state itself."""
        before = self._state
        step = update(before, intent, self.world())
        for effect in step.effects:
            self._perform(effect)
        if self._state is before:
            self._state = step.state
        return step.result

    def _perform(self, effect: Effect) -> None:
        if isinstance(effect, Notice):
            self._notice(effect.text)
        elif isinstance(effect, CancelStroke):
            self.cancel_stroke()
        elif isinstance(effect, Autosave):
            self._autosave()
        elif isinstance(effect, SaveRoadmap):
            self._write(effect.roadmap, effect.target)
        elif isinstance(effect, Fail):
            raise effect.error
        elif isinstance(effect, OpenMap):
            read_map(effect.path)
            self._autosave()
            self._open_map(effect.path, effect.roadmap, effect.sha256)
            self._touch("map", "history", "notices", "no-undo")

    def _notice(self, text: str) -> None:
        self.notices.append(text)
        self._touch("notices")

    def take_notices(self) -> list[str]:
        """The notices not yet shown, oldest first; they are then gone (the binding shows each once)."""
        with self._lock:
            taken = list(self.notices)
            self.notices.clear()
            return taken

    def _graph(self, roadmap: Roadmap) -> Graph:
        """:func:`~eltlvis_web.session.derive.matching_graph`, built once per roadmap."""
        if self._ts is None or self._ts[0] is not roadmap:
            self._ts = (roadmap, matching_graph(roadmap))
        return self._ts[1]

    def _traced(self, occupancy: OccupancyMap) -> list[Segment]:
        """The map's wall segments for the robot simulation, traced on the first run on the map."""
        if self._walls is None or self._walls[0] is not occupancy:
            self._walls = (occupancy, map_segments(occupancy))
        return self._walls[1]

    @property
    def dirty(self) -> bool:
        """The roadmap differs from the file beside the map."""
        return self._state.roadmap != self.saved_roadmap

    @property
    def breaches(self) -> tuple[Breach, ...]:
        """The roadmap's nodes and edges that break its clearance on the map (drawn red, left out
        of planning); computed once per roadmap."""
        roadmap = self._state.roadmap
        if self.map is None:
            return ()
        if self._breaches is None or self._breaches[0] is not roadmap:
            self._breaches = (roadmap, breaches(roadmap, self.map))
        return self._breaches[1]

    def walls(self) -> list[Segment] | None:
        """The map's wall segments for the robot simulation (traced on first use per map)."""
        return self.world().segments()

    # ------------------------------------------------------------------ maps and roadmap files

    def roadmap_file(self, occupancy: OccupancyMap | None = None) -> Path | None:
        """The file the roadmap of ``occupancy`` (default: the open map) is saved to and opened from
        (:func:`~eltlvis_web.session.map_files.roadmap_file`)."""
        return map_files.roadmap_file(occupancy if occupancy is not None else self.map, self.workdir)

    def _open_map(self, path: str, roadmap: dict[str, Any] | None = None, sha256: str | None = None) -> None:
        """Open the map at ``path`` (:func:`~eltlvis_web.session.map_files.opening`): a new state, no history."""
        occupancy, started, warnings = map_files.opening(path, self.workdir, roadmap, sha256)
        self.opened.append((started.model_dump(mode="json", exclude_none=True), occupancy.sha256))
        self.map = occupancy
        self.saved_roadmap = started
        self._state = map_files.opened(path, started)
        self._undo.clear()
        self._redo.clear()
        self.stroke, self.stroke_match, self._matcher = (), None, None
        self.notices.extend(warnings)
        for breach in self.breaches:
            self.notices.append(f"{breach.describe()}: drawn red and left out of planning")

    def _save_soon(self, changed: frozenset[str]) -> None:
        """Listener: save the roadmap ``save_delay`` s after the last edit of it (one timer, restarted)."""
        if "roadmap" not in changed or self.save_delay is None:
            return
        if self._save_timer is not None:
            self._save_timer.cancel()
        self._save_timer = threading.Timer(self.save_delay, self.flush)
        self._save_timer.daemon = True
        self._save_timer.start()

    def flush(self) -> None:
        """Save a roadmap edit that is waiting for its timer now (``eltlvis serve`` calls it on Ctrl-C)."""
        with self._lock:
            if self._save_timer is not None:
                self._save_timer.cancel()
                self._save_timer = None
            self._autosave()

    def _autosave(self) -> None:
        if not (self.autosave and self.map is not None and self.dirty):
            return
        try:
            self._write(self._state.roadmap, map_files.save_target(self.world()))
        except PlannerError as exc:
            self._notice(f"the roadmap was not saved: {exc}")

    def _write(self, roadmap: Roadmap, target: Path) -> None:
        assert self.map is not None
        map_files.roadmap_folder(self.workdir, target)
        write_roadmap(roadmap, self.map, target)
        self.saved_roadmap = roadmap

    # ------------------------------------------------------------------ the stroke being drawn

    def begin_stroke(self, x: float, y: float) -> None:
        """Start drawing a stroke at (x, y): the live best matching path follows each point."""
        with self._lock:
            st = self._state
            self.stroke = ((float(x), float(y)),)
            self.stroke_match = None
            self._matcher = None
            if st.roadmap.nodes:
                self._matcher = SketchMatcher(self._graph(st.roadmap), distance=st.distance, angle_deg=st.angle_deg)
                self._matcher.extend(self.stroke[0])
            self._touch("stroke")

    def extend_stroke(self, x: float, y: float) -> None:
        """Add a point to the stroke and update its live best matching path."""
        with self._lock:
            if not self.stroke:
                self.begin_stroke(x, y)
                return
            self.stroke = self.stroke + ((float(x), float(y)),)
            if self._matcher is not None:
                self._matcher.extend(self.stroke[-1])
                self.stroke_match = self._matcher.current
            self._touch("stroke")

    def cancel_stroke(self) -> None:
        """Drop the stroke being drawn."""
        with self._lock:
            if self.stroke or self.stroke_match is not None:
                self.stroke, self.stroke_match, self._matcher = (), None, None
                self._touch("stroke")

    # ------------------------------------------------------------------ the live run (docs/live.md)

    def start_live(self, seed: int = 0) -> LiveRun:
        """Start driving the specification live from the roadmap's start (replacing a live run);
        listeners hear ``"live"`` when it starts, replans or ends."""
        with self._lock:
            run = live_mode.live_run(self._state, self.world(), seed)
            self.live, self._carry, self._live_seed = run, 0.0, seed
            self._touch("live")
            return run

    def _require_live(self) -> LiveRun:
        if self.live is None:
            raise SessionError("live run", "", "no live run: press Run live first")
        return self.live

    def live_step(self, seconds: float) -> None:
        """Drive the live run ``seconds`` further (in whole steps of ``STEP``; the rest is carried over)."""
        with self._lock:
            run = self._require_live()
            replans = len(run.replans)
            self._carry += seconds
            while self._carry >= STEP - 1e-12:
                run.step(STEP)
                self._carry -= STEP
            if len(run.replans) != replans:
                self._touch("live")

    def _now(self) -> float:
        """The live run's time, rounded so a recorded event reads well (``execute`` takes each
        event at the step nearest its time, so the rounding changes nothing)."""
        return round(self._require_live().time, 4)

    def _event(self, event: Event) -> None:
        with self._lock:
            self._require_live().apply(event)
            self._touch("live")

    def toggle_door(self, u: str, v: str) -> None:
        """Close the door on edge u–v now, or open it if it is closed; the robot replans."""
        run = self._require_live()
        closed = tuple(sorted((u, v))) in run.closed
        self._event((UnblockEdge if closed else BlockEdge)(self._now(), u, v))

    def drop_box(self, x: float, y: float, radius: float = BOX_RADIUS) -> None:
        """A box of ``radius`` metres appears at (x, y) now; the robot replans."""
        self._event(Obstacle(self._now(), x, y, radius))

    def push_robot(self, x: float, y: float) -> None:
        """Carry the robot to (x, y) now; it drives back to the roadmap round the obstacles and replans."""
        self._event(Push(self._now(), x, y))

    def robot_at(self, x: float, y: float) -> bool:
        """Whether the point is on the live robot (within 1.5 of its radius)."""
        run = self.live
        if run is None:
            return False
        rx, ry, _ = run.pose
        return (x - rx) ** 2 + (y - ry) ** 2 <= (1.5 * run.turtlebot.radius) ** 2
