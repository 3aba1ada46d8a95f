"""What happens to the world while a mission is driven (docs/live.md): a door closes or opens, a
box appears, the robot is carried somewhere else, or it cannot drive on to where it goes.

The first four are what a user does to a live run (the browser's clicks, a session script's
``execute`` action, ``eltlvis execute --event``) and are written as plain JSON records
(``record()``, read back by :func:`event_from_record`); :class:`Stuck` is what the robot itself reports, so a replay meets it
again by driving. :func:`planner.planning.replan.replan` reads every one of them.

>>> BlockEdge(5.0, "q1", "q3").record(), Obstacle(2.0, 1.0, 0.5, 0.2).record()
({'t': 5.0, 'block': ['q1', 'q3']}, {'t': 2.0, 'box': [1.0, 0.5, 0.2]})
>>> event_from_record({"t": 3, "push": [1.5, 2]})
Push(t=3.0, x=1.5, y=2.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from planner.errors import PlannerError

__all__ = ["BlockEdge", "Event", "Obstacle", "Push", "Stuck", "UnblockEdge", "event_from_record"]


@dataclass(frozen=True)
class _Door:
    """At ``t`` seconds something happens to the door on edge u–v (``kind`` says what)."""

    kind: ClassVar[str]
    t: float
    u: str
    v: str

    def record(self) -> dict:
        """The event as plain JSON data (how session scripts and ``Execution.to_json`` write it)."""
        return {"t": self.t, self.kind: [self.u, self.v]}


@dataclass(frozen=True)
class BlockEdge(_Door):
    """At ``t`` seconds the door on edge u–v closes."""

    kind: ClassVar[str] = "block"


@dataclass(frozen=True)
class UnblockEdge(_Door):
    """At ``t`` seconds the door on edge u–v opens."""

    kind: ClassVar[str] = "unblock"


@dataclass(frozen=True)
class Obstacle:
    """At ``t`` seconds a round box of ``radius`` metres appears at (x, y)."""

    t: float
    x: float
    y: float
    radius: float

    def record(self) -> dict:
        """The event as plain JSON data."""
        return {"t": self.t, "box": [self.x, self.y, self.radius]}


@dataclass(frozen=True)
class Push:
    """At ``t`` seconds the robot is carried to (x, y)."""

    t: float
    x: float
    y: float

    def record(self) -> dict:
        """The event as plain JSON data."""
        return {"t": self.t, "push": [self.x, self.y]}


@dataclass(frozen=True)
class Stuck:
    """At ``t`` seconds the robot reports that it cannot drive on to ``node``, ``why`` in words
    (the simulated one: it has not come closer for a while; a real one: its navigation aborted):
    the planner takes the leg as a closed door."""

    t: float
    node: str
    why: str


Event = BlockEdge | UnblockEdge | Obstacle | Push
"""An event a user makes (and a session records)."""


def event_from_record(record: dict, where: str = "event") -> Event:
    """The inverse of an event's ``record()``; ``PlannerError`` at ``where`` on anything else."""
    kinds = {"block": 2, "unblock": 2, "box": 3, "push": 2}
    kind = [k for k in kinds if k in record] if isinstance(record, dict) else []
    shape = "{'t': seconds, and one of 'block'/'unblock': [u, v], 'box': [x, y, radius], 'push': [x, y]}"
    if len(kind) != 1 or set(record) != {"t", kind[0]} or not isinstance(record[kind[0]], list) \
            or len(record[kind[0]]) != kinds[kind[0]]:
        raise PlannerError("event", where, f"write {shape}, got {str(record)[:80]}")
    args = record[kind[0]]
    try:
        t = float(record["t"])
        if kind[0] in ("block", "unblock"):
            if not all(isinstance(a, str) for a in args):
                raise ValueError
            return (BlockEdge if kind[0] == "block" else UnblockEdge)(t, *args)
        numbers = [float(a) for a in args]
    except (TypeError, ValueError, OverflowError):  # OverflowError: an integer too large for a float
        raise PlannerError("event", where, f"write {shape}, got {str(record)[:80]}") from None
    if not all(math.isfinite(v) for v in [t, *numbers]):
        raise PlannerError("event", where, f"numbers must be finite, got {str(record)[:80]}")
    return Obstacle(t, *numbers) if kind[0] == "box" else Push(t, *numbers)
