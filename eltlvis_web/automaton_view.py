"""The Büchi automaton of the current formula, drawn as SVG for the panel.

The states stand in one column, in breadth-first order from the initial state, so that a run
reads top to bottom; an edge to the next state is a straight arrow, a longer forward edge an arc
to the right, a backward edge an arc to the left and a self-loop a small loop on the left. Each
edge carries its guard (``q1 ∧ ¬q2``; ``true``). Accepting states have a double ring, the
initial one an incoming arrow; the states the run can be in now (:func:`states_after`) are
filled. Below the drawing, the transitions as a list, for when arcs crowd. The automaton comes
from :func:`planner.buchi.translate` (the report's LTL → BA step, docs/design/algorithms.md §2).

>>> from planner.buchi import translate
>>> ba = translate("F q1")
>>> svg = automaton_svg(ba)
>>> svg.count('class="state"'), svg.count('class="accepting"')
(2, 1)
>>> sorted(states_after(ba, [set(), {"q1"}]))
[0, 1]
"""

from __future__ import annotations

from collections import deque
from typing import Iterable, Sequence

from eltlvis_web.markup import as_text
from planner.buchi import BuchiAutomaton
from planner.buchi.output import guard_text

MAX_DRAWN = 14
"""Automata with more states are listed, not drawn."""
MAX_LISTED = 200
"""Transitions listed below the drawing; the rest are counted (an automaton may have 200,000)."""
MAX_GUARD = 160
"""Characters of a listed guard (a guard over many propositions can have thousands of cubes)."""
ROW = 58
"""Vertical distance between two states (px)."""
RADIUS = 13
COLUMN = 120
"""The x of the state column (px)."""
WIDTH = 340
CURRENT = "#ffd43b"


def order(ba: BuchiAutomaton) -> list[int]:
    """The states in breadth-first order from the initial ones (unreachable ones last).

    >>> from planner.buchi import translate
    >>> order(translate("F q1"))
    [0, 1]
    """
    seen: dict[int, None] = {}  # in order, and looked up in constant time
    queue = deque(ba.initial)
    while queue:
        s = queue.popleft()
        if s in seen:
            continue
        seen[s] = None
        queue.extend(t for _, t in ba.out_edges(s) if t not in seen)
    return [*seen, *(s for s in range(ba.num_states) if s not in seen)]


def states_after(ba: BuchiAutomaton, word: Iterable[Iterable[str]]) -> frozenset[int]:
    """The states the automaton can be in after reading ``word`` (one label set per node
    entered); the initial states for the empty word."""
    current = frozenset(ba.initial)
    for props in word:
        letter = ba.letter(props)
        current = frozenset(t for s in current for t in ba.successors(s, letter))
    return current


def _guard(ba: BuchiAutomaton, guard: Sequence[tuple[int, int]]) -> str:
    return guard_text(tuple(guard), ba.aps).replace("!", "¬").replace(" & ", " ∧ ").replace(" | ", " ∨ ")


def _text(x: float, y: float, text: str, anchor: str = "start", size: int = 11) -> str:
    return (f'<text x="{x:.0f}" y="{y:.0f}" font-size="{size}" text-anchor="{anchor}" '
            f'paint-order="stroke" stroke="#fff" stroke-width="3">{as_text(text)}</text>')


def transitions(ba: BuchiAutomaton) -> list[tuple[int, str, int]]:
    """``(source, guard text, target)`` per edge, parallel edges joined by ``∨``, in drawing order."""
    rank = {s: i for i, s in enumerate(order(ba))}
    joined: dict[tuple[int, int], list[str]] = {}
    for src, guard, dst in ba.edges:
        joined.setdefault((src, dst), []).append(_guard(ba, guard))
    return [(u, " ∨ ".join(g), v) for (u, v), g in sorted(joined.items(), key=lambda kv: (rank[kv[0][0]], rank[kv[0][1]]))]


def automaton_svg(ba: BuchiAutomaton, current: Iterable[int] = ()) -> str:
    """The automaton as an SVG drawing plus a list of its transitions (HTML)."""
    now = set(current)
    states = order(ba)
    listed = transitions(ba)
    head = (f"<div style='font-size:0.85em'><b>Büchi automaton</b>: {ba.num_states} states, "
            f"{len(listed)} transitions; double ring = accepting"
            + (", yellow = where the run is now" if now else "") + "</div>")
    listing = "".join(
        f"<div>s{u} → s{v}: {as_text(g if len(g) <= MAX_GUARD else g[: MAX_GUARD - 1] + '…')}</div>"
        for u, g, v in listed[:MAX_LISTED]
    ) + (f"<div>… and {len(listed) - MAX_LISTED:,} more</div>" if len(listed) > MAX_LISTED else "")
    details = f"<details><summary style='font-size:0.85em'>Transitions</summary><div style='font-size:0.8em'>{listing}</div></details>"
    if ba.num_states > MAX_DRAWN:
        return head + "<div style='font-size:0.85em'>(too many states to draw; the list:)</div>" + details
    y = {s: 24 + i * ROW for i, s in enumerate(states)}
    rank = {s: i for i, s in enumerate(states)}
    parts = ['<defs><marker id="ah" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" markerHeight="7" '
             'orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="#343a40"/></marker></defs>']
    labels = []
    for u, g, v in listed:
        if u == v:
            cy = y[u]
            x0 = COLUMN - RADIUS
            parts.append(f'<path d="M{x0},{cy - 5} C{x0 - 30},{cy - 22} {x0 - 30},{cy + 22} {x0},{cy + 5}" '
                         'fill="none" stroke="#343a40" stroke-width="1.3" marker-end="url(#ah)"/>')
            labels.append(_text(x0 - 28, cy + 4, g, "end"))
            continue
        d = rank[v] - rank[u]
        y0, y1 = y[u], y[v]
        if d == 1:
            parts.append(f'<line x1="{COLUMN}" y1="{y0 + RADIUS}" x2="{COLUMN}" y2="{y1 - RADIUS}" stroke="#343a40" '
                         'stroke-width="1.3" marker-end="url(#ah)"/>')
            labels.append(_text(COLUMN + 5, (y0 + y1) / 2 + 4, g))
            continue
        side = 1 if d > 0 else -1
        bulge = side * (RADIUS + 22 * abs(d))
        sx = COLUMN + side * RADIUS * 0.7
        mid = (y0 + y1) / 2
        parts.append(f'<path d="M{sx:.0f},{y0} Q{COLUMN + 2 * bulge:.0f},{mid:.0f} {sx:.0f},{y1}" fill="none" '
                     'stroke="#343a40" stroke-width="1.3" marker-end="url(#ah)"/>')
        labels.append(_text(COLUMN + bulge + side * 4, mid + 4, g, "start" if side > 0 else "end"))
    for s in states:
        fill = CURRENT if s in now else "#fff"
        parts.append(f'<circle class="state" data-state="{s}" cx="{COLUMN}" cy="{y[s]}" r="{RADIUS}" fill="{fill}" '
                     'stroke="#343a40" stroke-width="1.5"/>')
        if s in ba.accepting:
            parts.append(f'<circle class="accepting" cx="{COLUMN}" cy="{y[s]}" r="{RADIUS - 3.5}" fill="none" '
                         'stroke="#343a40" stroke-width="1.2"/>')
        parts.append(_text(COLUMN, y[s] + 4, f"s{s}", "middle", 10))
        if s in ba.initial:
            parts.append(f'<line x1="{COLUMN + 45}" y1="{y[s] - 12}" x2="{COLUMN + RADIUS + 2}" y2="{y[s] - 3}" '
                         'stroke="#343a40" stroke-width="1.3" marker-end="url(#ah)"/>')
            labels.append(_text(COLUMN + 47, y[s] - 12, "start"))
    height = 24 + len(states) * ROW - ROW + 24
    svg = (f'<svg viewBox="0 0 {WIDTH} {height}" width="100%" style="font-family:sans-serif">'
           + "".join(parts) + "".join(labels) + "</svg>")
    return head + svg + details
