"""What the panel says: plain functions from the session's state to the panel's text, and the
two helpers every tab's widgets share (:func:`set_values`, :func:`from_user`).

The panel's modules (:mod:`eltlvis_web.panel`, :mod:`eltlvis_web.patterns_panel`,
:mod:`eltlvis_web.team_panel`) put these texts into their widgets; here they are tested without
a server (docs/interface.md says what a student reads at a glance).

>>> error_html("plan: no run satisfies G !q0")
'<div style="color:#c0282d;font-size:0.85em;padding:2px 0 4px 0">✗ plan&#58; no run satisfies G &#33;q0</div>'
>>> from eltlvis_web.session import Session
>>> s = Session()
>>> s.add_node(0.0, 0.0)
'q0'
>>> status_text(s)
'**Nodes: 1 · Edges: 0 · Sketches: 0**<br/>Formula: *none yet*'
"""

from __future__ import annotations

from typing import Any, Callable, Sequence

from planner.ltlvis import SpecGraph, explain
from planner.maps.clearance import Breach
from planner.planning.plan import Plan

from eltlvis_web.markup import as_text, code
from eltlvis_web.palette import LEGEND, hex_colour
from eltlvis_web.session import Session, State

HINTS = {
    "roadmap": (
        "**Roadmap mode.** Click the map to add a node. Click a node to select it (green, its "
        "neighbours red), then click another node to add or remove the edge between them. Drag "
        "a node to move it. The roadmap is saved beside the map when you leave this mode."
    ),
    "sketch": (
        "**Sketch mode.** Drag from near a node across the map to the node where the path ends: "
        "the best matching path (gold) follows your stroke and stays when you let go."
    ),
    "ltl": (
        "**LTL mode.** Green nodes are places to visit, red ones places to avoid. Click the map "
        "for a new node (labelled from the nearest roadmap node); drag from one node to another "
        "for an edge; click a node or an edge's label to edit it below. **Patterns** adds a "
        "mission pattern: pick one, then click the roadmap nodes it names, in order."
    ),
}
"""The Edit tab's hint in each mode."""
TERMS = (
    "<small>**p⁰**: the samples of your stroke, one every d_m along it and wherever it turns "
    "more than θ_m. **CWPD**: the sum of the samples' distances to the path (m); the best "
    "matching path is the roadmap walk of least CWPD.</small>"
)
STATUS_MARKS = {"met": "✔", "pending": "…", "violated": "✘"}
BREACHES_LISTED = 8
"""The Roadmap folder names this many clearance breaches (and counts the rest)."""


def set_values(handle: Any, **values: Any) -> None:
    """Set widget properties only where they differ (each set is a message to every browser)."""
    for key, value in values.items():
        if getattr(handle, key) != value:
            setattr(handle, key, value)


def from_user(handler: Callable[[Any], None]) -> Callable[[Any], Any]:
    """A widget callback that runs ``handler`` only for a user's change, not for the echo of a
    value set from Python (``event.client`` is None then). It is ``async``: viser runs it on its
    event loop in the order the events came, the handler reads the widgets at once, and the
    ``act`` it calls queues the intent (:mod:`eltlvis_web.jobs`), so the loop never waits."""
    async def callback(event: Any) -> None:
        if event.client is not None:
            handler(event)
    return callback


def error_html(text: str) -> str:
    """An error line in the panel (red, with a cross), or nothing for ``""``."""
    if not text:
        return ""
    return f'<div style="color:#c0282d;font-size:0.85em;padding:2px 0 4px 0">✗ {as_text(text)}</div>'


def legend_html(kinds: list[str] | None = None) -> str:
    """The legend: one swatch per kind of drawn thing, in the picture's colours (:data:`LEGEND`)."""
    rows = []
    for kind in kinds if kinds is not None else list(LEGEND):
        shape, rgb, text = LEGEND[kind]
        colour = hex_colour(rgb)
        swatch = {
            "disc": f'<circle cx="9" cy="7" r="5" fill="{colour}"/>',
            "dot": f'<circle cx="9" cy="7" r="3.5" fill="{colour}"/>',
            "line": f'<line x1="1" y1="7" x2="17" y2="7" stroke="{colour}" stroke-width="2.5"/>',
            "band": f'<line x1="1" y1="7" x2="17" y2="7" stroke="{colour}" stroke-width="7" stroke-opacity="0.7"/>',
            "arrow": f'<line x1="1" y1="7" x2="12" y2="7" stroke="{colour}" stroke-width="2.5"/>'
                     f'<polygon points="11,3 17,7 11,11" fill="{colour}"/>',
        }[shape]
        rows.append(f'<div data-legend="{kind}" style="display:flex;align-items:center;gap:6px;font-size:0.85em">'
                    f'<svg width="18" height="14">{swatch}</svg><span>{text.replace("p^0", "p⁰")}</span></div>')
    return "".join(rows)


def status_text(session: Session) -> str:
    """The line under the mode: the roadmap's and the sketches' counts and the formula (or why
    there is none)."""
    st = session.state
    shown = code(session.formula) if session.formula else (
        f"*none: {as_text(session.formula_error)}*" if session.formula_error else "*none yet*")
    source = " (typed)" if st.formula_text else ""
    return (f"**Nodes: {len(st.roadmap.nodes)} · Edges: {len(st.roadmap.edges)} · Sketches: {len(st.sketches)}**"
            f"<br/>Formula{source}: {shown}")


def breaches_text(found: Sequence[Breach]) -> str:
    """The roadmap's clearance breaches, the first :data:`BREACHES_LISTED` named (``""``: none)."""
    if not found:
        return ""
    more = [f"… and {len(found) - BREACHES_LISTED} more"] if len(found) > BREACHES_LISTED else []
    return "<br/>".join([f"**{len(found)} in red, left out of planning:**"]
                        + [as_text(b.describe()) for b in found[:BREACHES_LISTED]] + more)


def node_text(st: State) -> str:
    """What the Roadmap folder says of the selected node (or that none is)."""
    if st.selected is None or st.selected not in st.roadmap.ids:
        return "*No node selected: click one.*"
    node = st.roadmap.node(st.selected)
    start = " (start)" if node.id == st.roadmap.start else ""
    return f"Selected **{as_text(node.id)}**{start} at ({node.x:.2f}, {node.y:.2f}) m"


def sketch_list(st: State) -> str:
    """The sketches, each with its best matching path and CWPD (or why it does not match)."""
    lines = []
    for i, sk in enumerate(st.sketches):
        if sk.match is None:
            lines.append(f"{i + 1}. *no match:* {as_text(sk.error)}")
        else:
            lines.append(f"{i + 1}. {as_text(' → '.join(sk.match.nodes))} (CWPD {sk.match.cwpd:.2f} m)")
        if sk.robot:
            lines[-1] += f", for robot {as_text(sk.robot)}"
    return "\n".join(lines) if lines else "*No sketches yet: drag across the map.*"


def edge_choices(spec: SpecGraph | None) -> dict[str, tuple[str, str]]:
    """The LTLvis edges by what they say (``q0 → q3``, their nodes' labels), ids added only to
    tell apart two edges whose labels read the same.

    >>> s = Session()
    >>> a, b = s.add_spec_node(0.0, 0.0, "q0"), s.add_spec_node(1.0, 0.0, "q3")
    >>> s.add_spec_edge(a, b)
    >>> edge_choices(s.state.spec)
    {'q0 → q3': ('n0', 'n1')}
    """
    if spec is None:
        return {}
    texts = [f"{spec.node(e.u).label} → {spec.node(e.v).label}" for e in spec.edges]
    return {(text if texts.count(text) == 1 else f"{text} ({e.u}→{e.v})"): (e.u, e.v) for text, e in zip(texts, spec.edges)}


def spec_text(spec: SpecGraph | None, node: str | None, edge: tuple[str, str] | None) -> str:
    """What the LTL folder says of the selected graph node or edge (by their labels), or how to
    select one."""
    if spec is not None and node is not None:
        n = spec.node(node)
        start = " (start v0)" if spec.start == node else ""
        return f"Selected graph node **{as_text(n.label)}**{start}, {as_text(n.color)}"
    if spec is not None and edge is not None:
        text = f"{spec.node(edge[0]).label} → {spec.node(edge[1]).label}"
        return f"Selected edge **{as_text(text)}**: {as_text(explain(spec.edge(*edge).label, spec.node(edge[1]).color))}"
    if spec is not None and spec.nodes:
        return "*Click a graph node, or pick an edge below.*"
    return "*No graph yet: click the map for a node, or sketch a path first.*"


def sketch_report(report: Any) -> str:
    """A plan's report on one sketch (:class:`planner.planning.plan.SketchReport`) as the panel says it:
    ``Sketch 2: **adjusted** (q2 must be avoided: G !q2; CWPD 0.10 → 0.45 m)``."""
    text = f"Sketch {report.index + 1}: **{report.status}**"
    if report.status == "adjusted":
        text += f" ({as_text(report.reason)}; CWPD {report.cwpd_drawn:.2f} → {report.cwpd_used:.2f} m)"
    elif report.reason:
        text += f" ({as_text(report.reason)})"
    return text


def plan_text(plan: Plan | None) -> str:
    """The plan: its cost, prefix and suffix, the automaton's and search's sizes, the time each
    step took and each sketch's report."""
    if plan is None:
        return "No plan yet: press **Plan**."
    c = plan.cost
    lines = [
        f"**Cost {c.total:.2f} m** = prefix {c.prefix:.2f} + {c.suffix_weight:g} × suffix {c.suffix:.2f}",
        f"Prefix: {as_text(' → '.join(plan.prefix)) or '(empty)'}",
        f"Suffix (forever): {as_text(' → '.join(plan.suffix))}",
    ]
    if plan.automaton is not None and plan.product is not None:
        lines.append(f"Automaton: {plan.automaton.states} states · search: {plan.product.states:,} states")
    if plan.timing_ms:
        lines.append("Time: " + ", ".join(f"{k} {v:.1f} ms" for k, v in plan.timing_ms.items()))
    return "<br/>".join(lines + [sketch_report(report) for report in plan.sketches])


def run_text(run: Any) -> str:
    """The robot's run (:class:`robot_sim.Run`): time, distance, collisions, the nodes reached
    and the LTL monitor's verdict (``""``: no run)."""
    if run is None:
        return ""
    return (f"Run: {run.duration:.1f} s, {run.distance:.2f} m, collisions {run.collisions}, "
            f"reached {as_text(' → '.join(run.reached))}; LTL monitor: {as_text(run.monitor)}")


def live_text(run: Any) -> str:
    """The panel's text for a live run (``""`` when there is none): time, place, what is left,
    the status of each top-level conjunct and the last replans, newest first."""
    if run is None:
        return ""
    left = run.states[-1][2] if run.states else str(run.formula)
    place = f"at {as_text(run.word[-1])}" if not run.off_roadmap else (
        f"off the roadmap, driving back to {as_text(run.replans[-1].start)}" if run.way else "off the roadmap")
    lines = [f"**Live** t = {run.time:.1f} s · {place} · left to do: {code(left)}"]
    if run.stopped is not None:
        lines.append(f"**Stopped:** {as_text(run.stopped)}")
    lines += [f"{STATUS_MARKS[c.status]} {as_text(c)}" for c in run.monitor]
    for r in reversed(run.replans[-6:]):
        did = f"stopped ({r.ms:.1f} ms)" if r.stopped is not None else (
            f"{as_text(' → '.join(r.prefix + r.suffix))} ↻ ({r.ms:.1f} ms)")
        lines.append(f"{r.time:.1f} s, {as_text(r.reason)}: {did}")
    return "<br/>".join(lines)
