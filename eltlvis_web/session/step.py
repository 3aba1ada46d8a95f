"""What an update function reads besides the state, and what it gives back (docs/design/architecture.md).

Every intent of the session is an update function of one of the mode modules::

    update(st: State, world: World, **arguments) -> Step

It reads the :class:`~eltlvis_web.session.state.State` and the :class:`World` (the open map,
where files go, where the browser drew the labels) and returns a :class:`Step`: the new state,
the :data:`Effect` s for the session to perform (a notice to show, a roadmap to save, a map to
open, the stroke to drop) and the intent's result. An intent that makes no sense raises a
:class:`~planner.errors.PlannerError`; one that fails after something to tell ends its effects
with :class:`Fail`. It never changes ``st`` (a frozen value) and
performs nothing; :func:`eltlvis_web.session.update.update` dispatches an intent record to its
update function, and :class:`~eltlvis_web.session.Session` performs the effects.

>>> st = edit(State(), World(), formula_text="F a")
>>> step = Step(st, (Notice("typed"),), result=st.formula_text)
>>> step.result, step.effects
('F a', (Notice(text='typed'),))
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Generic, Mapping, TypeVar

from planner.errors import PlannerError
from planner.maps import OccupancyMap
from planner.roadmap import Roadmap
from robot_sim.world import map_segments

from eltlvis_web.session.derive import Graph, derive, matching_graph
from eltlvis_web.session.state import Point, State

Segment = tuple[float, float, float, float]
"""A wall segment of the map (x0, y0, x1, y1), metres, for the robot simulation."""

R = TypeVar("R")


@dataclass(frozen=True)
class World:
    """What an update reads besides the state: the open ``map`` (``None`` for a bare roadmap),
    the session's ``workdir``, where the browser drew each LTLvis edge's operators
    (``edge_labels``, map metres), and how sketches are matched (``graph``) and walls traced
    (``walls``); the session passes caches of these two."""

    map: OccupancyMap | None = None
    workdir: Path | None = None
    edge_labels: Mapping[tuple[str, str], Point] = field(default_factory=dict)
    graph: Callable[[Roadmap], Graph] = matching_graph
    walls: Callable[[OccupancyMap], list[Segment]] = map_segments

    def segments(self) -> list[Segment] | None:
        """The map's wall segments, or ``None`` for a bare roadmap."""
        return self.walls(self.map) if self.map is not None else None


@dataclass(frozen=True)
class Notice:
    """Show the user ``text`` (not an error: a load warning, a saved file)."""

    text: str


@dataclass(frozen=True)
class CancelStroke:
    """Drop the stroke being drawn."""


@dataclass(frozen=True)
class Autosave:
    """Save the roadmap beside its map if it changed and autosave is on (a failure is a notice)."""


@dataclass(frozen=True)
class SaveRoadmap:
    """Write ``roadmap`` to ``target`` beside the open map, atomically."""

    roadmap: Roadmap
    target: Path


@dataclass(frozen=True)
class OpenMap:
    """Open the map at ``path`` (``roadmap``, ``sha256``: what a session script recorded), after
    saving the previous map's roadmap (:class:`Autosave`)."""

    path: str
    roadmap: dict[str, Any] | None = None
    sha256: str | None = None


@dataclass(frozen=True)
class Fail:
    """Refuse the intent with ``error`` once the effects before it are done (a plan that cannot
    be made still says which parts of the roadmap it left out); the state stays as it was."""

    error: PlannerError


Effect = Notice | CancelStroke | Autosave | SaveRoadmap | OpenMap | Fail
"""What an update asks the session to do."""


@dataclass(frozen=True)
class Step(Generic[R]):
    """An update's outcome: the new ``state``, the ``effects`` to perform in order, the ``result``."""

    state: State
    effects: tuple[Effect, ...] = ()
    result: R | None = None


def edit(st: State, world: World, **changes: Any) -> State:
    """``st`` with ``changes`` and what follows from them (:func:`~eltlvis_web.session.derive.derive`)."""
    return derive(st, changes, world.graph)
