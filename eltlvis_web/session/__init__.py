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

Each intent is an update function of its mode (:mod:`~eltlvis_web.session.update` dispatches
them); the session is the shell around them: it locks, records, rolls back and undoes, and
performs the effects the updates return (notices, saves, opening a map), and keeps what is not
state (the stroke being drawn, the live run, caches). No viser here: the binding
(``eltlvis_web.app``) converts clicks, drags and GUI events into these calls, and ``eltlvis
replay`` drives the same model.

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

import dataclasses
from typing import Any

from robot_sim.live import Execution

from eltlvis_web.geometry import edge_anchor
from eltlvis_web.session import (gestures, hits, live_mode, ltl_mode, map_files, pattern_picks, planning, roadmap_mode,
                                 sketch_mode, team_mode)
from eltlvis_web.session.derive import PLAN_INPUTS
from eltlvis_web.session.intents import (
    ACTIONS,
    NOT_UNDO_STEPS,
    UNDO_LIMIT,
    Listener,
    SessionError,
    SessionScript,
    action,
    intent,
    portable,
)
from eltlvis_web.session.gestures import Drag
from eltlvis_web.session.shell import Shell
from eltlvis_web.session.state import MODES, DrawnSketch, Mode, Point, State

__all__ = [
    "ACTIONS", "MODES", "NOT_UNDO_STEPS", "PLAN_INPUTS", "UNDO_LIMIT", "Listener", "Mode", "Point", "Session",
    "SessionError", "SessionScript", "DrawnSketch", "State", "action", "edge_anchor",
]


class Session(Shell):
    """The interface state and its intents. ``map_path`` opens a map (and its roadmap) first.

    ``autosave``: write the roadmap to its file (:meth:`roadmap_file`) when leaving Roadmap mode (the
    report's behaviour) and, with ``save_delay``, that many seconds after each roadmap edit (the
    last of a burst; ``flush`` saves a waiting one now). ``workdir``: where uploaded map files and
    the edits of bundled maps' roadmaps are stored. ``roadmap`` (and ``sha256``, the map image's
    hash then): start from this roadmap instead of the one on disk (a session script's).

    Each intent method is :func:`~eltlvis_web.session.intents.intent` of an update function (its
    mode module documents it); undo and redo come from :mod:`~eltlvis_web.session.intents`; the
    files, the effects, the stroke and the live run's controls from
    :class:`~eltlvis_web.session.shell.Shell`.
    """

    # ------------------------------------------------------------------ the intents

    load_map = intent(map_files.load_map)
    set_mode = intent(map_files.set_mode)
    reset_roadmap = intent(map_files.reset_roadmap)
    save_roadmap = intent(map_files.save_roadmap)

    add_node = intent(roadmap_mode.add_node)
    move_node = intent(roadmap_mode.move_node)
    remove_node = intent(roadmap_mode.remove_node)
    rename_node = intent(roadmap_mode.rename_node)
    set_node_props = intent(roadmap_mode.set_node_props)
    set_start = intent(roadmap_mode.set_start)
    add_edge = intent(roadmap_mode.add_edge)
    remove_edge = intent(roadmap_mode.remove_edge)
    toggle_edge = intent(roadmap_mode.toggle_edge)
    set_clearance = intent(roadmap_mode.set_clearance)
    auto_roadmap = intent(roadmap_mode.auto_roadmap)
    select = intent(roadmap_mode.select)

    click = intent(gestures.click)
    drag = intent(gestures.drag)

    sketch = intent(sketch_mode.sketch)
    remove_sketch = intent(sketch_mode.remove_sketch)
    clear_sketches = intent(sketch_mode.clear_sketches)
    set_sketch_settings = intent(sketch_mode.set_sketch_settings)

    add_spec_node = intent(ltl_mode.add_spec_node)
    move_spec_node = intent(ltl_mode.move_spec_node)
    set_spec_node = intent(ltl_mode.set_spec_node)
    remove_spec_node = intent(ltl_mode.remove_spec_node)
    add_spec_edge = intent(ltl_mode.add_spec_edge)
    remove_spec_edge = intent(ltl_mode.remove_spec_edge)
    set_edge_ops = intent(ltl_mode.set_edge_ops)
    select_spec_node = intent(ltl_mode.select_spec_node)
    select_spec_edge = intent(ltl_mode.select_spec_edge)
    default_spec = intent(ltl_mode.default_spec)
    set_formula = intent(ltl_mode.set_formula)

    add_pattern = intent(pattern_picks.add_pattern)
    arm_pattern = intent(pattern_picks.arm_pattern)
    pick_location = intent(pattern_picks.pick_location)
    finish_pattern = intent(pattern_picks.finish_pattern)

    arm_robots = intent(team_mode.arm_robots)
    add_robot = intent(team_mode.add_robot)
    remove_robot = intent(team_mode.remove_robot)
    set_team_mode = intent(team_mode.set_team_mode)
    set_robot_task = intent(team_mode.set_robot_task)
    use_graph_for_robot = intent(team_mode.use_graph_for_robot)
    assign_sketch = intent(team_mode.assign_sketch)
    plan_team = intent(team_mode.plan_team)
    simulate_team = intent(team_mode.simulate_team)

    plan = intent(planning.plan)
    simulate = intent(planning.simulate)
    execute = intent(live_mode.execute)

    # ------------------------------------------------------------------ reading the state

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` of the map in metres, or of the roadmap when bare."""
        return hits.bounds(self._state, self.world())

    @property
    def node_radius(self) -> float:
        """Drawn radius of a node in metres; clicks within 1.5 of it hit the node."""
        return hits.radius(self._state, self.world())

    def node_at(self, x: float, y: float) -> str | None:
        """The roadmap node under the point (within 1.5 node radii), nearest first."""
        return hits.node_at(self._state, self.world(), x, y)

    def spec_node_at(self, x: float, y: float) -> str | None:
        """The LTLvis graph node under the point (its discs are twice a roadmap node)."""
        return hits.spec_node_at(self._state, self.world(), x, y)

    def spec_edge_at(self, x: float, y: float) -> tuple[str, str] | None:
        """The LTLvis edge whose operator label (where it is drawn, :attr:`edge_labels`, else at
        :func:`edge_anchor`) is under the point."""
        return hits.spec_edge_at(self._state, self.world(), x, y)

    def nearest_node(self, x: float, y: float) -> str | None:
        """The roadmap node nearest to the point, at any distance (``None`` if there are none)."""
        return hits.nearest_node(self._state, x, y)

    def edge_at(self, x: float, y: float) -> tuple[str, str] | None:
        """The roadmap edge under the point (within 1.5 node radii of its segment, off its end nodes)."""
        return hits.edge_at(self._state, self.world(), x, y)

    def location_label(self, node_id: str) -> str:
        """The label a pattern gets for a roadmap node: its propositions, joined by ``&``."""
        return pattern_picks.location_label(self._state, node_id)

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
            "run": (
                {"reached": list(st.run.reached), "collisions": st.run.collisions, "finished": st.run.finished}
                if st.run is not None
                else None
            ),
            "robots": [list(r) for r in st.robots],
            "team": (
                st.team_plan.model_dump(mode="json", include={"allocation": True, "shares": True, "cost": True, "plans": {
                    r: {"sketches"} for r in st.team_plan.plans}})
                if st.team_plan is not None
                else None
            ),
        }

    def upload_map(self, name: str, data: bytes, yaml_name: str | None = None, yaml_text: bytes | None = None) -> str:
        """Store an uploaded image (and its map_server YAML) in ``workdir``
        (:func:`~eltlvis_web.session.map_files.store_upload`) and open it; the script records
        ``load_map`` of the stored file, which is returned."""
        with self._lock:
            target = map_files.store_upload(self.workdir, name, data, yaml_name, yaml_text)
            self.load_map(str(target))
            return str(target)

    # ------------------------------------------------------------------ the stroke being drawn

    def end_stroke(self) -> DrawnSketch | None:
        """Finish the stroke: it becomes a sketch (recorded as ``sketch(points)``)."""
        with self._lock:
            points = self.stroke
            self.cancel_stroke()
            if len(points) < 2:
                return None
            return self.sketch([list(p) for p in points])

    # ------------------------------------------------------------------ drags, by pointer

    @property
    def moving(self) -> tuple[str, float, float] | None:
        """The roadmap node being dragged and where the pointer has it now (:attr:`Drag.moving`), or ``None``."""
        return next((d.moving for d in list(self.drags.values()) if d.moving is not None), None)

    def press(self, pointer: int, x: float, y: float) -> Drag | None:
        """``pointer`` presses at (x, y) and starts to drag: what that starts
        (:func:`~eltlvis_web.session.gestures.read_press`; a stroke begins at once). Not recorded:
        :meth:`release` does the recorded intent."""
        with self._lock:
            st = self._state
            hit = self.node_at(x, y) if st.mode != "ltl" else None
            spec_hit = self.spec_node_at(x, y) if st.mode == "ltl" else None
            node = (hit, (st.roadmap.node(hit).x, st.roadmap.node(hit).y)) if hit is not None else None
            spec_node = (spec_hit, (st.spec.node(spec_hit).x, st.spec.node(spec_hit).y)) if spec_hit is not None else None
            drag = gestures.read_press(st.mode, (float(x), float(y)),
                                       on_robot=self.robot_at(x, y) if self.live is not None else None,
                                       node=node, spec_node=spec_node)
            self.drags.pop(pointer, None)
            if drag is not None:
                self.drags[pointer] = drag
                if drag.kind == "stroke":
                    self.begin_stroke(*drag.start)
            return drag

    def drag_to(self, pointer: int, x: float, y: float) -> None:
        """``pointer``'s drag is at (x, y) now: a stroke grows (its best matching path follows), a
        dragged node or LTLvis edge follows the pointer (listeners hear
        :data:`~eltlvis_web.session.gestures.TOLD`)."""
        with self._lock:
            drag = self.drags.get(pointer)
            if drag is None:
                return
            self.drags[pointer] = dataclasses.replace(drag, at=(float(x), float(y)))
            if drag.kind == "stroke":
                self.extend_stroke(x, y)
            elif drag.kind in gestures.TOLD:
                self._touch(gestures.TOLD[drag.kind])

    def release(self, pointer: int, x: float | None = None, y: float | None = None) -> None:
        """``pointer`` lets go at (x, y) (``None``: off the map): the drag ends as its intent. A
        stroke becomes a sketch; a node moves (:meth:`move_node`); an LTLvis drag is a
        :meth:`drag` from its node (an edge, or a move); a pushed live robot is put down
        (:meth:`push_robot`). Released off the map, a stroke ends where it got to and nothing
        else happens."""
        with self._lock, self.batch():
            drag = self.drags.pop(pointer, None)
            if drag is None:
                return
            point = (x, y) if x is not None and y is not None else None
            try:
                if drag.kind == "stroke":
                    if point is not None and self.stroke:
                        self.extend_stroke(*point)
                    self.end_stroke()
                elif point is None:
                    return
                elif drag.kind == "push":
                    self.push_robot(*point)
                elif drag.kind == "spec":
                    self.drag(*drag.start, *point)
                elif drag.node in self._state.roadmap.ids:
                    self.move_node(drag.node, *point)
            finally:
                if drag.kind in gestures.TOLD:
                    self._touch(gestures.TOLD[drag.kind])

    def place_edge_labels(self, placed: dict[tuple[str, str], Point]) -> None:
        """Where the browser drew each LTLvis edge's operators (map metres), once it placed the
        labels apart: a click there selects the edge (:meth:`spec_edge_at`). Not recorded: it
        follows the view. It takes no lock (one assignment): the binding tells it while it draws,
        which may be while an intent runs."""
        self.edge_labels = dict(placed)

    # ------------------------------------------------------------------ the live run's records (docs/live.md)

    def live_click(self, x: float, y: float) -> None:
        """A click during the live run: on an edge it closes (or opens) its door, elsewhere it drops a box."""
        edge = self.edge_at(x, y)
        if edge is not None:
            self.toggle_door(*edge)
        else:
            self.drop_box(x, y)

    def end_live(self) -> Execution | None:
        """Stop the live run and record it as one ``execute`` action (None if there was none)."""
        with self._lock:
            run = self.live
            if run is None:
                return None
            self.live = None
            self._touch("live")
            if run.time <= 0:
                return None
            return self.execute(run.time, [e.record() for e in run.events], self._live_seed)
