"""The session's one dispatcher: an intent to the update function of its mode (docs/design/architecture.md).

An intent is what a session script records, ``{"do": name, **arguments}``. :func:`update` gives
its :class:`~eltlvis_web.session.step.Step` from the state and the world, in the spirit of the
Elm architecture: the state is a frozen value, each mode's update functions compute the next
one and the effects, and :class:`~eltlvis_web.session.Session` (the shell) locks, records,
undoes and performs the effects. The updates come from one module per mode:
:mod:`~eltlvis_web.session.map_files`, :mod:`~eltlvis_web.session.roadmap_mode`,
:mod:`~eltlvis_web.session.gestures`, :mod:`~eltlvis_web.session.sketch_mode`,
:mod:`~eltlvis_web.session.ltl_mode`, :mod:`~eltlvis_web.session.pattern_picks`,
:mod:`~eltlvis_web.session.team_mode`, :mod:`~eltlvis_web.session.planning` and
:mod:`~eltlvis_web.session.live_mode`.

>>> world, st = World(), State()
>>> for intent in [{"do": "add_node", "x": 0.0, "y": 0.0}, {"do": "add_node", "x": 1.0, "y": 0.0},
...                {"do": "add_edge", "u": "q0", "v": "q1"}]:
...     st = update(st, intent, world).state
>>> [(e.u, e.v) for e in st.roadmap.edges]
[('q0', 'q1')]
"""

from __future__ import annotations

from typing import Any, Callable, Mapping

from eltlvis_web.session import (gestures, live_mode, ltl_mode, map_files, pattern_picks, planning, roadmap_mode,
                                 sketch_mode, team_mode)
from eltlvis_web.session.intents import SessionError
from eltlvis_web.session.state import State
from eltlvis_web.session.step import Step, World

Intent = Mapping[str, Any]
"""``{"do": name, **arguments}``, as in a session script."""

Update = Callable[..., Step[Any]]
"""``update(st: State, world: World, **arguments) -> Step``."""

UPDATES: dict[str, Update] = {
    f.__name__: f
    for module in (map_files, roadmap_mode, gestures, sketch_mode, ltl_mode, pattern_picks, team_mode, planning,
                   live_mode)
    for f in module.UPDATES
}
"""Every intent's update function by name."""


def update(st: State, intent: Intent, world: World) -> Step[Any]:
    """The step of ``intent`` from ``st`` in ``world``; ``st`` stays as it is."""
    name = intent.get("do")
    if not isinstance(name, str) or name not in UPDATES:
        raise SessionError("intent", "do", f"unknown intent {name!r}")
    return UPDATES[name](st, world, **{k: v for k, v in intent.items() if k != "do"})
