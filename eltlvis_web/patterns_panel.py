"""The Patterns control of the LTL folder: choose a mission pattern, give it its locations, add it.

Like the rest of the panel it holds no state: the pattern being filled in is the session's
``pattern_pick`` (:mod:`eltlvis_web.session.pattern_picks`). Choosing a pattern arms it; each
click on a roadmap node, or each label picked from the list, gives it its next location; a
pattern with a fixed number of locations is added at the last one, the others by "Add pattern".
The intent sentence, the template and the locations still wanted are shown as it fills in.
"""

from __future__ import annotations

from typing import Any, Callable

import viser

from eltlvis_web.markup import code
from eltlvis_web.panel_text import set_values
from eltlvis_web.session import Session
from planner.patterns import PATTERNS

NONE = "(none)"
PICK_LABEL = "(pick a label)"

Act = Callable[..., Any]


def labels(session: Session) -> tuple[str, ...]:
    """The labels a location can take on the current roadmap: each node's propositions joined by
    ``&``, and each proposition alone, sorted."""
    found: set[str] = set()
    for node in session.state.roadmap.nodes:
        if node.props:
            found.add(" & ".join(node.props))
            found.update(node.props)
    return tuple(sorted(found))


def wanted(name: str, picked: tuple[str, ...]) -> str:
    """What the pattern still takes, in words: the next role, or "more locations, or Add"."""
    roles = PATTERNS[name].roles
    if roles == ("locations",):
        return "a location (click a roadmap node), or **Add pattern**" if picked else "a location (click a roadmap node)"
    return f"the {roles[len(picked)]} (click a roadmap node)"


class PatternsControl:
    """The widgets of the Patterns control (inside the LTL folder)."""

    def __init__(self, gui: viser.GuiApi, session: Session) -> None:
        self.session = session
        with gui.add_folder("Patterns"):
            self.pattern = gui.add_dropdown("Pattern", (NONE, *PATTERNS),
                                            hint="a mission pattern (Menghi et al.): pick it, then click the roadmap nodes it names, in order")
            self.about = gui.add_markdown("*Pick a pattern to add it to the graph with AND.*")
            self.times = gui.add_number("Times", 2, min=1, max=20, step=1, visible=False,
                                        hint="how many times the robot is in the location")
            self.label = gui.add_dropdown("Location label", (PICK_LABEL,), hint="instead of clicking a roadmap node")
            self.buttons = gui.add_button_group("Pattern", ("Add pattern", "Cancel"))

    def bind(self, act: Act, user: Callable[[Callable[[Any], None]], Callable[[Any], None]]) -> None:
        s = self.session
        self.pattern.on_update(user(lambda e: self._arm(e.client, act)))
        self.times.on_update(user(lambda e: self._arm(e.client, act)))
        self.label.on_update(user(lambda e: act(e.client, s.pick_location, self.label.value)
                                  if self.label.value != PICK_LABEL else None))
        self.buttons.on_click(user(lambda e: act(
            e.client, s.finish_pattern if self.buttons.value == "Add pattern" else (lambda: s.arm_pattern(None)))))

    def _arm(self, client: Any, act: Act) -> None:
        name = self.pattern.value
        if name == NONE:
            act(client, self.session.arm_pattern, None)
            return
        times = int(self.times.value) if PATTERNS[name].parameters else None
        act(client, self.session.arm_pattern, name, times)

    def refresh(self, changed: frozenset[str]) -> None:
        """Show the pattern being filled in (``changed`` as the session's events name it)."""
        if changed & {"roadmap", "map"}:
            options = (PICK_LABEL, *labels(self.session))
            if tuple(self.label.options) != options:
                self.label.options = options
        if not changed & {"pattern_pick", "roadmap", "map", "spec", "formula_text"}:
            return
        pick = self.session.state.pattern_pick
        set_values(self.label, value=PICK_LABEL)
        set_values(self.pattern, value=NONE if pick is None else pick.name)
        set_values(self.label, disabled=pick is None)
        if pick is None:
            set_values(self.times, visible=False)
            set_values(self.about, content="*Pick a pattern to add it to the graph with AND.*")
            return
        entry = PATTERNS[pick.name]
        set_values(self.times, visible=bool(entry.parameters))
        if pick.times is not None:
            set_values(self.times, value=pick.times)
        so_far = ", ".join(code(loc) for loc in pick.locations) or "none yet"
        set_values(self.about, content=(
            f"**{entry.name}** ({entry.group}): {entry.intent}<br/>`{entry.template}`<br/>"
            f"Locations: {so_far}. Next: {wanted(pick.name, pick.locations)}."
        ))
