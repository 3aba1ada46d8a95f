"""The live run's intents: drive the mission while the user closes doors, drops boxes and pushes
the robot (docs/live.md).

Mixed into :class:`~eltlvis_web.session.Session`. :meth:`LiveIntents.start_live` starts a
:class:`robot_sim.LiveRun` of the session's specification (with its matched sketches) on the
map; the binding steps it with :meth:`LiveIntents.live_step` at the speed factor and turns clicks
into :meth:`LiveIntents.toggle_door`, :meth:`LiveIntents.drop_box` and :meth:`LiveIntents.push_robot`.
The live run is stepped in fixed steps of :data:`STEP` seconds and each event is taken at a step,
so :meth:`LiveIntents.end_live` can record the whole run as one ``execute`` action (its events
with their times) that :meth:`LiveIntents.execute` performs again headless: ``eltlvis replay``
reproduces the live run. Listeners hear ``"live"`` when the live run starts, replans or ends.

>>> from eltlvis_web.session import Session
>>> s = Session()
>>> for x in range(3):
...     _ = s.add_node(float(x), 0.0)
>>> s.add_edge("q0", "q1"); s.add_edge("q1", "q2")
>>> s.set_formula("F q2")
>>> live = s.start_live()
>>> s.live_step(1.0); s.toggle_door("q1", "q2"); s.live_step(2.0)
>>> live.stopped
'q2 is not reachable from q0 since q1–q2 closed at 1.0 s'
>>> s.toggle_door("q1", "q2"); s.live_step(10.0); ex = s.end_live()
>>> ex.word, s.script().actions[-1]["events"]
(('q0', 'q1', 'q2'), [{'t': 1.0, 'block': ['q1', 'q2']}, {'t': 3.0, 'unblock': ['q1', 'q2']}])
>>> Session.replay(s.script()).state.execution.word
('q0', 'q1', 'q2')
"""

from __future__ import annotations

from typing import Any

from planner.errors import SpecError
from planner.geometry import point_segment_distance
from robot_sim.live import (BlockEdge, Event, Execution, LiveRun, Obstacle, Push, UnblockEdge, event_from_record,
                            event_record, execute)
from robot_sim.world import map_segments

from eltlvis_web.session.intents import IntentMachine, SessionError, action

STEP = 1 / 60
"""The live run's fixed step (s of robot time)."""
BOX_RADIUS = 0.15
"""The radius of a box dropped by a click (m)."""


class LiveIntents(IntentMachine):
    """The live-run intents of a :class:`~eltlvis_web.session.Session`."""

    live: LiveRun | None = None
    """The live run being driven, or ``None``."""
    _carry = 0.0

    def _live_inputs(self) -> tuple[str, list]:
        formula = self.formula
        if not formula:
            raise SpecError("live run", "", "there is no specification yet: sketch, build a graph or type a formula")
        sketches = [sk.match for sk in self._state.sketches if sk.match is not None]
        if self.map is not None and self._walls is None:
            self._walls = map_segments(self.map)
        return formula, sketches

    def start_live(self, seed: int = 0) -> LiveRun:
        """Start driving the specification live from the roadmap's start (replacing a live run)."""
        with self._lock:
            formula, sketches = self._live_inputs()
            run = LiveRun(self._state.roadmap, formula, sketches=sketches, seed=seed,
                          occupancy_map=self.map, segments=self._walls)
            if run.stopped is not None:
                raise SessionError("live run", "", run.stopped)
            self.live, self._carry, self._live_seed = run, 0.0, seed
            self._touch("live")
            return run

    def _require_live(self) -> LiveRun:
        if self.live is None:
            raise SessionError("live run", "", "no live run: press Run live first")
        return self.live

    def live_step(self, seconds: float) -> None:
        """Drive the live run ``seconds`` further (in whole steps; the rest is carried over)."""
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

    def edge_at(self, x: float, y: float) -> tuple[str, str] | None:
        """The roadmap edge under the point (within 1.5 node radii of its segment, off its end
        nodes), nearest first."""
        r = 1.5 * self.node_radius
        if self.node_at(x, y) is not None:
            return None
        best = None
        for e in self._state.roadmap.edges:
            a, b = self._state.roadmap.node(e.u), self._state.roadmap.node(e.v)
            d = point_segment_distance((x, y), (a.x, a.y), (b.x, b.y))
            if d <= r and (best is None or d < best[0]):
                best = (d, (e.u, e.v))
        return None if best is None else best[1]

    def robot_at(self, x: float, y: float) -> bool:
        """Whether the point is on the live robot (within 1.5 of its radius)."""
        run = self.live
        if run is None:
            return False
        rx, ry, _ = run.pose
        return (x - rx) ** 2 + (y - ry) ** 2 <= (1.5 * run.turtlebot.radius) ** 2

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
            return self.execute(run.time, [event_record(e) for e in run.events], self._live_seed)

    @action
    def execute(self, duration: float, events: list[dict[str, Any]] = (), seed: int = 0) -> Execution:
        """Drive the specification live for ``duration`` s with ``events`` (records of
        :func:`robot_sim.live.event_record`), headless: what a live run in the browser recorded."""
        parsed = [event_from_record(e, f"events[{i}]") for i, e in enumerate(events)]
        formula, sketches = self._live_inputs()
        result = execute(self._state.roadmap, formula, sketches=sketches, duration=float(duration),
                         events=parsed, seed=seed, dt=STEP, occupancy_map=self.map, segments=self._walls)
        self._set(execution=result)
        return result
