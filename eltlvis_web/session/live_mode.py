"""The live run's update function and its pieces: drive the mission while the user closes doors,
drops boxes and pushes the robot (docs/live.md).

The live run in the browser is a :class:`robot_sim.LiveRun` the session keeps beside its state
(``Session.start_live`` makes it with :func:`live_run`, ``Session.live_step`` steps it at the
speed factor, clicks become door, box and push events). It is stepped in fixed steps of
:data:`STEP` seconds and each event is taken at a step, so ending it records the whole run as
one :func:`execute` intent (its events with their times), the update that drives it again
headless: ``eltlvis replay`` reproduces the live run.

>>> from eltlvis_web.session.ltl_mode import set_formula
>>> from eltlvis_web.session.roadmap_mode import add_edge, add_node
>>> world, st = World(), State()
>>> for x in range(3):
...     st = add_node(st, world, float(x), 0.0).state
>>> st = add_edge(add_edge(st, world, "q0", "q1").state, world, "q1", "q2").state
>>> st = set_formula(st, world, "F q2").state
>>> events = [{"t": 1.0, "block": ["q1", "q2"]}, {"t": 3.0, "unblock": ["q1", "q2"]}]
>>> execute(st, world, 13.0, events).state.execution.word
('q0', 'q1', 'q2')
"""

from __future__ import annotations

from typing import Any

from planner.errors import SpecError
from planner.planning.events import event_from_record
from planner.sketch import Match
from robot_sim.live import Execution, LiveRun
from robot_sim.live import execute as drive_live

from eltlvis_web.session.derive import spec_formula
from eltlvis_web.session.intents import SessionError
from eltlvis_web.session.state import State
from eltlvis_web.session.step import Step, World, edit

STEP = 1 / 60
"""The live run's fixed step (s of robot time)."""
BOX_RADIUS = 0.15
"""The radius of a box dropped by a click (m)."""


def _inputs(st: State) -> tuple[str, list[Match]]:
    """The specification's formula and the matched sketches a live run follows."""
    formula, _ = spec_formula(st)
    if not formula:
        raise SpecError("live run", "", "there is no specification yet: sketch, build a graph or type a formula")
    return formula, [sk.match for sk in st.sketches if sk.match is not None]


def live_run(st: State, world: World, seed: int = 0) -> LiveRun:
    """A live run of the specification from the roadmap's start on ``world.map``; ``SessionError``
    when the robot cannot start it."""
    formula, sketches = _inputs(st)
    run = LiveRun(st.roadmap, formula, sketches=sketches, seed=seed, occupancy_map=world.map,
                  segments=world.segments())
    if run.stopped is not None:
        raise SessionError("live run", "", run.stopped)
    return run


def execute(st: State, world: World, duration: float, events: list[dict[str, Any]] = (),
            seed: int = 0) -> Step[Execution]:
    """Drive the specification live for ``duration`` s with ``events`` (records of
    :meth:`planner.planning.events.BlockEdge.record`), headless: what a live run in the browser recorded."""
    parsed = [event_from_record(e, f"events[{i}]") for i, e in enumerate(events)]
    formula, sketches = _inputs(st)
    result = drive_live(st.roadmap, formula, sketches=sketches, duration=float(duration), events=parsed, seed=seed,
                        dt=STEP, occupancy_map=world.map, segments=world.segments())
    return Step(edit(st, world, execution=result), result=result)


UPDATES = (execute,)
"""The live run's intent."""
