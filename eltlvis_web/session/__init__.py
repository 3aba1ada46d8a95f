"""The interface's session model: all its state and every user intent (docs/design/architecture.md).

A :class:`Session` holds what the browser shows (map, roadmap, mode, selection, sketches with
their best matching paths, the LTLvis graph, a typed formula, the plan, the robot run and the
sketch settings d_m / θ_m) in one immutable :class:`State`. Every user intent is a public method
in map metres. A method either succeeds, or raises a :class:`~planner.errors.PlannerError` and
leaves the state exactly as it was. Observers (the viser binding) get one event per intent (or
per :meth:`Session.batch`) naming the parts of the state that changed, so they redraw only those.
Edits can be undone and redone (at least :data:`UNDO_LIMIT` steps). Every successful intent is
recorded, so the session can be saved as an ``eltlvis-session`` script (docs/design/contracts.md) and
replayed headless with :meth:`Session.replay`.

No viser here: the binding (``eltlvis_web.app``) converts clicks, drags and GUI events into
these calls, and ``eltlvis replay`` drives the same model.

>>> s = Session()
>>> s.add_node(0.0, 0.0); s.add_node(1.0, 0.0)
'q0'
'q1'
>>> s.click(0.0, 0.0); s.click(1.0, 0.0)   # select q0, then toggle the edge q0-q1
>>> [(e.u, e.v) for e in s.state.roadmap.edges]
[('q0', 'q1')]
>>> s.undo(); len(s.state.roadmap.edges)
0
>>> Session.replay(s.script()).document() == s.document()
True
"""


from __future__ import annotations

import threading
from collections import deque
from pathlib import Path
from typing import Any

from planner.errors import SpecError
from planner.maps import OccupancyMap
from planner.maps.clearance import Breach, breaches, for_planning, keeps_to
from planner.mission import plan_mission
from planner.plan import Plan
from planner.roadmap import Roadmap
from planner.ts import TransitionSystem
from robot_sim import simulate as simulate_run
from robot_sim.world import map_segments

from eltlvis_web.geometry import edge_anchor, nearest, node_radius, padded_bounds
from eltlvis_web.session.derive import PLAN_INPUTS, derive, spec_formula
from eltlvis_web.session.gestures import GestureIntents
from eltlvis_web.session.intents import (
    ACTIONS,
    NOT_UNDO_STEPS,
    UNDO_LIMIT,
    IntentMachine,
    Listener,
    SessionError,
    SessionScript,
    action,
    portable,
)
from eltlvis_web.session.ltl_mode import LtlIntents
from eltlvis_web.session.map_files import MapIntents
from eltlvis_web.session.pattern_picks import PatternIntents
from eltlvis_web.session.roadmap_mode import RoadmapIntents
from eltlvis_web.session.sketch_mode import SketchIntents
from eltlvis_web.session.team_mode import TeamIntents
from eltlvis_web.session.live_mode import LiveIntents
from eltlvis_web.session.state import MODES, Mode, Point, Sketch, State

__all__ = [
    "ACTIONS", "MODES", "NOT_UNDO_STEPS", "PLAN_INPUTS", "UNDO_LIMIT", "Listener", "Mode", "Point", "Session",
    "SessionError", "SessionScript", "Sketch", "State", "action", "edge_anchor",
]


class Session(MapIntents, RoadmapIntents, GestureIntents, SketchIntents, LtlIntents, PatternIntents, TeamIntents,
              LiveIntents, IntentMachine):
    """The interface state and its intents. ``map_path`` opens a map (and its roadmap) first.

    ``autosave``: write the roadmap to its file (:meth:`roadmap_file`) when leaving Roadmap mode (the
    report's behaviour) and, with ``save_delay``, that many seconds after each roadmap edit (the
    last of a burst; ``flush`` saves a waiting one now). ``workdir``: where uploaded map files and
    the edits of bundled maps' roadmaps are stored. ``roadmap`` (and ``sha256``, the map image's
    hash then): start from this roadmap instead of the one on disk (a session script's).

    The intents come from one module per job: :mod:`~eltlvis_web.session.map_files`,
    :mod:`~eltlvis_web.session.roadmap_mode`, :mod:`~eltlvis_web.session.gestures`,
    :mod:`~eltlvis_web.session.sketch_mode`, :mod:`~eltlvis_web.session.ltl_mode`,
    :mod:`~eltlvis_web.session.pattern_picks`, :mod:`~eltlvis_web.session.team_mode`,
    :mod:`~eltlvis_web.session.live_mode`, undo/redo and
    replay from :mod:`~eltlvis_web.session.intents`; planning and the robot are here.
    """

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
        self._walls: list[tuple[float, float, float, float]] | None = None
        """The map's wall segments for the robot simulation, traced on the first run on the map."""
        self.saved_roadmap: Roadmap | None = None
        """The roadmap as last loaded or saved beside the map (to know whether it changed)."""
        self.notices: deque[str] = deque(maxlen=20)
        """Messages for the user that are not errors (load warnings, autosave problems)."""
        self.stroke: tuple[Point, ...] = ()
        """The stroke being drawn (between ``begin_stroke`` and ``end_stroke``)."""
        self.stroke_match: Any = None
        """The live best matching path of ``stroke`` so far, or ``None``."""
        self._matcher: Any = None
        self._ts: tuple[Roadmap, TransitionSystem] | None = None
        self._breaches: tuple[Roadmap, tuple[Breach, ...]] | None = None
        self.edge_labels: dict[tuple[str, str], Point] = {}
        """Where the browser drew each LTLvis edge's operators (map metres), as the binding tells
        :meth:`place_edge_labels` once it placed the labels apart; an edge not in it has its
        label at :func:`edge_anchor`."""
        self.start_map = str(map_path) if map_path is not None else None
        if map_path is not None:
            with self._lock:
                self._open_map(str(map_path), roadmap, sha256)
                self._emit(frozenset({"map", "roadmap", "mode"}))

    # ------------------------------------------------------------------ reading the state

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

    @property
    def dirty(self) -> bool:
        """The roadmap differs from the file beside the map."""
        return self._state.roadmap != self.saved_roadmap

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of the map in metres, or of the roadmap when bare."""
        if self.map is not None:
            return self.map.bounds
        return padded_bounds((n.x, n.y) for n in self._state.roadmap.nodes)

    @property
    def node_radius(self) -> float:
        """Drawn radius of a node in metres; clicks within 1.5 of it hit the node."""
        return node_radius(self.bounds)

    def node_at(self, x: float, y: float) -> str | None:
        """The roadmap node under the point (within 1.5 node radii), nearest first."""
        return nearest([(n.id, n.x, n.y) for n in self._state.roadmap.nodes], x, y, 1.5 * self.node_radius)

    def spec_node_at(self, x: float, y: float) -> str | None:
        """The LTLvis graph node under the point (its discs are twice a roadmap node)."""
        spec = self._state.spec
        if spec is None:
            return None
        return nearest([(n.id, n.x, n.y) for n in spec.nodes], x, y, 2.5 * self.node_radius)

    def spec_edge_at(self, x: float, y: float) -> tuple[str, str] | None:
        """The LTLvis edge whose operator label (where it is drawn, :attr:`edge_labels`, else at
        :func:`edge_anchor`) is under the point."""
        spec = self._state.spec
        if spec is None:
            return None
        r = self.node_radius
        anchors = [(f"{e.u}\t{e.v}", *self.edge_labels.get((e.u, e.v), edge_anchor(spec, e.u, e.v, r))) for e in spec.edges]
        hit = nearest(anchors, x, y, 2.5 * r)
        return tuple(hit.split("\t")) if hit is not None else None  # type: ignore[return-value]

    def nearest_node(self, x: float, y: float) -> str | None:
        """The roadmap node nearest to the point, at any distance (``None`` if there are none)."""
        return nearest([(n.id, n.x, n.y) for n in self._state.roadmap.nodes], x, y, float("inf"))

    def document(self) -> dict[str, Any]:
        """The user's work as plain data (what replay must reproduce; no timings; the map's path as a
        script records it, :func:`~eltlvis_web.session.intents.portable`)."""
        st = self._state
        return {
            "map": portable(st.map_path) if st.map_path is not None else None,
            "mode": st.mode,
            "roadmap": st.roadmap.model_dump(mode="json", exclude_none=True),
            "sketches": [
                {
                    "points": [list(p) for p in s.points],
                    "nodes": list(s.match.nodes) if s.match is not None else None,
                    "error": s.error,
                    "robot": s.robot,
                }
                for s in st.sketches
            ],
            "settings": {"distance": st.distance, "angle_deg": st.angle_deg},
            "spec": st.spec.model_dump(mode="json") if st.spec is not None else None,
            "formula": self.formula,
            "plan": (
                st.plan.model_dump(mode="json", include={"start", "prefix", "suffix", "cost"})
                if st.plan is not None
                else None
            ),
            "run": _run_summary(st.run),
            "robots": [list(r) for r in st.robots],
            "team": (
                st.team_plan.model_dump(mode="json", include={"allocation": True, "shares": True, "cost": True, "plans": {
                    r: {"sketches"} for r in st.team_plan.plans}})
                if st.team_plan is not None
                else None
            ),
        }

    # ------------------------------------------------------------------ derivations

    def _notice(self, text: str) -> None:
        self.notices.append(text)
        self._touch("notices")

    def take_notices(self) -> list[str]:
        """The notices not yet shown, oldest first; they are then gone (the binding shows each once)."""
        with self._lock:
            taken = list(self.notices)
            self.notices.clear()
            return taken

    def _set(self, **changes: Any) -> None:
        """Replace state fields and derive what follows (:func:`~eltlvis_web.session.derive.derive`)."""
        self._state = derive(self._state, changes, self._graph)

    def _graph(self, roadmap: Roadmap) -> Roadmap | TransitionSystem:
        """What sketches are matched on: the roadmap's transition system, built once per roadmap
        (every sketch is matched again after each roadmap edit). An empty roadmap is passed as
        it is, so the matcher says why it cannot be matched."""
        if not roadmap.nodes:
            return roadmap
        if self._ts is None or self._ts[0] is not roadmap:
            self._ts = (roadmap, TransitionSystem.from_roadmap(roadmap))
        return self._ts[1]
    # ------------------------------------------------------------------ plan and robot

    @action
    def plan(self) -> Plan:
        """Compute the cheapest run that satisfies the specification, following the sketches.

        Only the sketches that match the roadmap take part; the plan's sketch reports are
        numbered as the session's sketches (``Plan.sketches[k].index`` is the position in
        ``state.sketches``, so the panel's "Sketch k" is the k-th sketch in the list)."""
        formula = self.formula
        if not formula:
            raise SpecError(
                "specification", "", self.formula_error or "there is none yet: sketch a path, build a graph in LTL mode or type a formula"
            )
        st = self._state
        roadmap, notes = for_planning(st.roadmap, self.map)
        for note in notes:
            self._notice(note)
        # a sketch whose match drives a node or edge left out of planning is left out too
        matches = [sk.match if sk.match is not None and keeps_to(sk.match.nodes, roadmap) else None
                   for sk in st.sketches]
        made = plan_mission(roadmap, formula, matches, distance=st.distance, angle_deg=st.angle_deg)
        self._set(plan=made, run=None)
        return made

    @action
    def simulate(self, loops: int = 1, seed: int = 0) -> Any:
        """Drive the plan with the simulated TurtleBot (prefix, then the suffix ``loops`` times).
        The map's walls are traced on the first run on a map and kept for the next runs."""
        if self._state.plan is None:
            raise SessionError("run robot", "", "there is no plan yet: press Plan first")
        run = simulate_run(self._state.roadmap, self._state.plan, loops=loops, seed=seed, segments=self.walls())
        self._set(run=run)
        return run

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

    def walls(self) -> list[tuple[float, float, float, float]] | None:
        """The map's wall segments for the robot simulation (traced on first use per map)."""
        if self.map is not None and self._walls is None:
            self._walls = map_segments(self.map)
        return self._walls


def _run_summary(run: Any) -> Any:
    if run is None:
        return None
    return {"reached": list(run.reached), "collisions": run.collisions, "finished": run.finished}
