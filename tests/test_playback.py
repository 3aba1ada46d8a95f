"""Runs played back (eltlvis_web.playback) against a recording view and panel, without a server:
the clock's steps (taken by hand, so no test waits on the wall clock), the end of a run,
scrubbing and resuming, the panel's cursor and automaton."""

from __future__ import annotations

import contextlib
import threading
from types import SimpleNamespace
from typing import Any

from conftest import wait_for
from eltlvis_web.jobs import Jobs
from eltlvis_web.playback import AutomatonShown, Player, TeamPlayer
from eltlvis_web.session import Session


class Drawn:
    """Stands in for the scene: keeps every layer it is shown, and an ``atomic()`` that does nothing."""

    def __init__(self) -> None:
        self.shown: list[dict[str, Any]] = []
        self.server = SimpleNamespace(atomic=contextlib.nullcontext)

    def show(self, layer: dict[str, Any], replace: str | None = None) -> None:
        self.shown.append(layer)


def widgets() -> SimpleNamespace:
    return SimpleNamespace(**{name: SimpleNamespace(value=0.0, content="")
                              for name in ("progress", "time", "plot", "automaton", "spec_progress")})


def line_session() -> Session:
    s = Session()
    for x in range(3):
        s.add_node(float(x), 0.0)
    s.add_edge("q0", "q1")
    s.add_edge("q1", "q2")
    s.set_formula("F q2")
    s.plan()
    s.simulate(1)
    return s


def test_the_robot_run_plays_to_its_end_and_stops_and_resume_then_starts_again() -> None:
    s, view, panel = line_session(), Drawn(), widgets()
    jobs = Jobs()
    player = Player(s, view, panel, lambda r: r, AutomatonShown(s, panel, jobs, threading.RLock()))
    end = float(s.state.run.trajectory[-1, 0])
    player.playing = True
    player.speed = 2.0
    player._tick(0.5)
    assert player.t == 1.0 and player.playing
    assert panel.time.value == 1.0 and "now, 1.0 s" in panel.plot.content
    player._tick(10 * end)
    assert player.t == end and not player.playing and panel.progress.value == 100.0
    assert "met" in panel.spec_progress.content
    wait_for(lambda: 'class="state"' in panel.automaton.content)  # translated aside
    jobs.close()
    player.resume()  # at the end: from the start again
    assert player.t == 0.0 and player.playing
    player.scrub(0.5)
    assert player.t == 0.5 and not player.playing
    x = float(view.shown[-1]["/robot/body"].xy[0, 0])
    assert 0.0 <= x <= 1.0  # the robot at 0.5 s is on its way to q1
    player.close()


def test_without_a_run_the_player_stops_and_shows_no_robot() -> None:
    s, view, panel = Session(), Drawn(), widgets()
    jobs = Jobs()
    player = Player(s, view, panel, lambda r: r, AutomatonShown(s, panel, jobs, threading.RLock()))
    player.playing = True
    player._tick(0.1)
    assert not player.playing
    player.reset(play=False)
    assert view.shown[-1]["/robot/body"].empty and panel.progress.value == 0.0
    player.close()
    jobs.close()


def test_the_team_run_plays_every_robot_until_the_longest_is_done() -> None:
    s = line_session()
    s.add_robot("q0")
    s.add_robot("q2")
    s.set_formula("G F q1 & G F q2 & G F q0")
    s.plan_team()
    s.simulate_team(1)
    view = Drawn()
    player = TeamPlayer(s, view, lambda r: r, lambda: 1.0)
    player.playing = True
    player._tick(0.25)
    assert player.t == 0.25 and len(view.shown[-1]["/team/robots"].xy) == 2
    player._tick(10 * s.state.team_run.duration)
    assert player.t == s.state.team_run.duration and not player.playing
    player.close()
