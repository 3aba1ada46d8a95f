"""Runs played back in the browser: the recorded robot run, the live run and the team's run.

Each player owns a frame clock (:class:`eltlvis_web.ticker.Ticker`) and draws, at its time, the
layers :mod:`eltlvis_web.layers` makes of the run (:func:`~eltlvis_web.layers.run_layer`,
:func:`~eltlvis_web.layers.live_robot_layer`, :func:`~eltlvis_web.layers.team_run_layer`).
:class:`Player` plays the session's run in real time times the panel's speed factor, with the
panel's time cursor, speed plot and progress bar, and (through :class:`AutomatonShown`) the
automaton states the run is in and each conjunct's progress. :class:`LivePlayer` steps the live
run at wall time times the speed factor; :class:`TeamPlayer` plays every team robot at once.
The players hold only their time and whether they play (:class:`Playback`, which the recorded
and the team's players share); what they show is the session's.

>>> from eltlvis_web.layers import run_layer
>>> import numpy as np
>>> sorted(run_layer(np.array([[0.0, 0.0, 0.0, 0.0]]), 0.0, robot=0.2, radius=0.1))
['/robot/body', '/robot/heading', '/trail/line']
"""

from __future__ import annotations

import contextlib
import threading
import time
from abc import ABC, abstractmethod
from typing import Any, Callable

from planner.buchi import BuchiAutomaton, translate
from planner.errors import PlannerError
from robot_sim.follower import Pursuit
from planner.ltl.monitor import conjunct_progress

from eltlvis_web.automaton_view import automaton_svg, states_after
from eltlvis_web.jobs import Jobs
from eltlvis_web.layers import live_robot_layer, run_layer, team_run_layer
from eltlvis_web.markup import as_text
from eltlvis_web.run_view import entry_times, progress_html, speed_svg
from eltlvis_web.scene import SceneView
from eltlvis_web.session import Session
from eltlvis_web.ticker import FRAME, Ticker

PANEL_EVERY = 0.2
"""During playback the panel (time cursor, speed plot, progress bar) is redrawn this often (s):
each redraw re-renders the panel, which costs more than a frame of the scene."""


class AutomatonShown:
    """The Büchi automaton of the session's formula in the panel's ``automaton`` widget, and a
    run's progress through it. A formula not translated yet is translated aside
    (:meth:`eltlvis_web.jobs.Jobs.aside`: a deadline, Cancel, and no click waits for it), once:
    a redraw meanwhile does not start it again, and the panel says it is under way. ``drawing``
    is the binding's drawing lock, taken when the translation comes back."""

    def __init__(self, session: Session, panel: Any, jobs: Jobs, drawing: threading.RLock) -> None:
        self.session, self.panel, self.jobs, self.drawing = session, panel, jobs, drawing
        self._automaton: tuple[str, BuchiAutomaton | None] | None = None
        self._translating: str | None = None
        """The formula whose automaton is being translated aside, if any."""

    def show(self, word: list[Any] | None = None) -> None:
        """The automaton of the current formula (nothing without one), the states a run is in
        after reading ``word`` (label sets) filled."""
        formula = self.session.formula
        if not formula:
            self.panel.automaton.content = ""
            return
        if self._automaton is not None and self._automaton[0] == formula:
            ba = self._automaton[1]
            if ba is not None:
                self.panel.automaton.content = automaton_svg(ba, states_after(ba, word) if word is not None else ())
            return
        if self._translating == formula:  # under way: a redraw does not start it again
            return
        self._translating = formula
        self.panel.automaton.content = "<small>Translating the formula into its automaton…</small>"
        self.jobs.aside("automaton", lambda: self._translated(formula), failed=lambda exc: self._refused(formula, exc))

    def _translated(self, formula: str) -> None:
        ba = translate(formula)
        with self.drawing:
            if formula == self.session.formula:
                self._automaton, self._translating = (formula, ba), None
                self.panel.automaton.content = automaton_svg(ba)

    def _refused(self, formula: str, exc: Exception) -> None:
        with self.drawing:
            if formula != self.session.formula:
                return
            self._automaton, self._translating = (formula, None), None
            why = str(exc) if isinstance(exc, PlannerError) else f"internal error: {type(exc).__name__}: {exc}"
            self.panel.automaton.content = f"<small>No automaton: {as_text(why)}</small>"

    @staticmethod
    def progress(formula: str, word: list[Any], times: list[float]) -> str:
        """Each top-level conjunct's progress after ``word`` (entered at ``times``), as HTML."""
        try:
            return progress_html(conjunct_progress(formula, word, times[: len(word)]))
        except PlannerError as exc:
            return f"<small>No progress: {as_text(exc)}</small>"


class Playback(ABC):
    """A run played from time :attr:`t` = 0 at ``rate()`` times real time by a frame clock named
    ``name``, until its :meth:`end`; :meth:`draw` shows it at :attr:`t`."""

    def __init__(self, name: str, rate: Callable[[], float]) -> None:
        self.rate = rate
        self.t = 0.0
        self.playing = False
        self._clock = Ticker(name, self._tick)

    @abstractmethod
    def end(self) -> float | None:
        """The run's last time (s), or ``None`` when there is no run."""

    @abstractmethod
    def draw(self) -> None:
        """Show the run at :attr:`t`."""

    def reset(self, play: bool) -> None:
        """Back to the start of the run (and play it when ``play``)."""
        self.t = 0.0
        self.playing = play
        self.draw()
        if play:
            self._clock.start()

    def close(self) -> None:
        """Stop the playback thread."""
        self._clock.close()

    def _tick(self, dt: float) -> None:
        if not self.playing:
            return
        end = self.end()
        if end is None:
            self.playing = False
            return
        self.t = min(self.t + dt * self.rate(), end)
        self.draw()
        self.playing = self.t < end


class Player(Playback):
    """Plays the session's robot run in real time (times :attr:`speed`) in a thread.

    ``drawn(radius)`` is a robot's drawn radius at the current zoom; the panel's ``progress``,
    ``time``, ``plot``, ``automaton`` and ``spec_progress`` widgets show where the run is."""

    def __init__(self, session: Session, view: SceneView, panel: Any, drawn: Callable[[float], float],
                 automaton: AutomatonShown) -> None:
        super().__init__("eltlvis-robot", lambda: self.speed)
        self.session, self.view, self.panel, self.drawn, self.automaton = session, view, panel, drawn, automaton
        self.speed = 1.0
        self._times: tuple[Any, list[float]] | None = None
        self._shown: tuple[Any, int] | None = None
        self._panel_at = 0.0

    def end(self) -> float | None:
        run = self.session.state.run
        return float(run.trajectory[-1, 0]) if run is not None else None

    def pause(self) -> None:
        self.playing = False

    def scrub(self, t: float) -> None:
        """Jump to time ``t`` of the run (paused)."""
        self.playing = False
        self.t = max(0.0, t)
        self.draw()

    def resume(self) -> None:
        """Play on from where the run is, or from its start when it is over."""
        run = self.session.state.run
        if run is None:
            return
        if self.t >= run.trajectory[-1, 0]:
            self.reset(play=True)
        else:
            self.playing = True

    def entered(self) -> list[float]:
        """When the run entered each node it reached (s), computed once per run."""
        run = self.session.state.run
        if self._times is None or self._times[0] is not run:
            where = {n.id: (n.x, n.y) for n in self.session.state.roadmap.nodes}
            points = [where[q] for q in run.reached if q in where]
            self._times = (run, entry_times(run.trajectory, points, Pursuit().tolerance * 1.5))
        return self._times[1]

    def draw(self) -> None:
        """The robot and its trail at time ``t``; the panel's time cursor, automaton state and
        specification progress (these only when the number of nodes entered changes)."""
        session, panel = self.session, self.panel
        run = session.state.run
        radius = session.node_radius
        if run is None:
            self.view.show(run_layer(None, 0.0, robot=self.drawn(0.0), radius=radius))
            panel.progress.value = 0.0
            self._shown = None
            return
        traj = run.trajectory
        entered = sum(1 for t in self.entered() if t <= self.t)
        with self.view.server.atomic():
            self.view.show(run_layer(traj, self.t, robot=self.drawn(run.robot.radius), radius=radius))
            total = float(traj[-1, 0]) or 1.0
            now = time.monotonic()
            if not self.playing or now - self._panel_at >= PANEL_EVERY or self.t >= total:
                self._panel_at = now
                panel.progress.value = round(100.0 * self.t / total, 1)
                panel.time.value = round(min(self.t, total), 2)
                panel.plot.content = speed_svg(traj, self.t)
            if self._shown != (run, entered):
                self._shown = (run, entered)
                self._show_state(entered)

    def _show_state(self, entered: int) -> None:
        """The automaton states the run is in after the nodes it entered, and the specification's
        progress per top-level conjunct."""
        session, panel = self.session, self.panel
        if session.formula:
            run, rm = session.state.run, session.state.roadmap
            word = [rm.node(q).props for q in run.reached[:entered] if q in rm.ids]
            self.automaton.show(word)
            panel.spec_progress.content = self.automaton.progress(session.formula, word, self.entered()[:entered])


class LivePlayer:
    """Steps the session's live run as it is shown: robot time runs at wall time × ``speed()``;
    the panel's live text is refreshed (``refresh()``) when the robot entered a node or replanned."""

    def __init__(self, session: Session, view: SceneView, speed: Callable[[], float], refresh: Callable[[], None]) -> None:
        self.session, self.view, self.speed, self.refresh = session, view, speed, refresh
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
        if self.playing and self.session.live is not None:
            with contextlib.suppress(PlannerError):
                self.session.live_step(min(dt, 4 * FRAME) * self.speed())
            self.draw()

    def draw(self) -> None:
        """The robot and its trail; the panel's live text when the robot entered a node or replanned."""
        run = self.session.live
        if run is None:
            return
        with self.view.server.atomic():
            self.view.show(live_robot_layer(run, radius=self.session.node_radius))
            shown = (len(run.word), len(run.replans))
            if shown != self._shown:
                self._shown = shown
                self.refresh()


class TeamPlayer(Playback):
    """Plays the team's run: every robot's disc and trail, at ``speed()`` times real time."""

    def __init__(self, session: Session, view: SceneView, drawn: Callable[[float], float], speed: Callable[[], float]) -> None:
        super().__init__("eltlvis-team", speed)
        self.session, self.view, self.drawn = session, view, drawn

    def end(self) -> float | None:
        run = self.session.state.team_run
        return float(run.duration) if run is not None else None

    def draw(self) -> None:
        """Each robot's disc at the playback time, and its trail so far."""
        st = self.session.state
        robot = self.drawn(st.team_run.robot.radius) if st.team_run is not None else 0.1
        self.view.show(team_run_layer(st, self.t, robot=robot))
