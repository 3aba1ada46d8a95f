"""What the panel says, from the session's state (eltlvis_web.panel_text), without a server."""

from __future__ import annotations

import html

import pytest

from eltlvis_web.panel_text import (BREACHES_LISTED, breaches_text, error_html, node_text, plan_text, sketch_list,
                                    spec_text, status_text)
from eltlvis_web.session import Session
from planner.maps.clearance import Breach
from planner.planning.plan import Cost, Plan


def test_the_status_line_counts_and_says_where_the_formula_comes_from() -> None:
    s = Session()
    s.add_node(0.0, 0.0)
    assert status_text(s) == "**Nodes: 1 · Edges: 0 · Sketches: 0**<br/>Formula: *none yet*"
    s.add_spec_node(0.0, 0.0, "q0", color="red")
    assert html.unescape(status_text(s)).endswith("Formula: <code>!q0</code>")
    s.set_formula("F q0")
    assert html.unescape(status_text(s)).endswith("Formula (typed): <code>F q0</code>")


@pytest.mark.parametrize("count", [0, 1, BREACHES_LISTED, BREACHES_LISTED + 5])
def test_breaches_are_counted_and_the_first_ones_named(count: int) -> None:
    found = [Breach("node", (f"q{i}",), 0.1, (0.0, 0.0), (float(i), 0.0), 0.25) for i in range(count)]
    text = breaches_text(found)
    if count == 0:
        assert text == ""
        return
    lines = text.split("<br/>")
    assert lines[0] == f"**{count} in red, left out of planning:**"
    assert len(lines) == 1 + min(count, BREACHES_LISTED) + (count > BREACHES_LISTED)
    assert (f"… and {count - BREACHES_LISTED} more" in text) == (count > BREACHES_LISTED)


def test_the_selection_texts_name_what_is_selected_or_say_how_to_select() -> None:
    s = Session()
    s.add_node(1.0, 2.0)
    assert node_text(s.state) == "*No node selected: click one.*"
    s.select("q0")
    assert node_text(s.state) == "Selected **q0** (start) at (1.00, 2.00) m"
    assert spec_text(None, None, None).startswith("*No graph yet")
    a, b = s.add_spec_node(0.0, 0.0, "q0"), s.add_spec_node(1.0, 0.0, "q1", color="red")
    s.add_spec_edge(a, b)
    assert spec_text(s.state.spec, b, None) == "Selected graph node **q1**, red"
    assert spec_text(s.state.spec, None, (a, b)).startswith("Selected edge **q0 → q1**: ")


def test_the_plan_and_sketch_texts() -> None:
    assert plan_text(None) == "No plan yet: press **Plan**."
    plan = Plan(formula="F q1", start="q0", prefix=["q0"], suffix=["q1"], cost=Cost(prefix=1, suffix=0, total=1))
    lines = plan_text(plan).split("<br/>")
    assert lines[:3] == ["**Cost 1.00 m** = prefix 1.00 + 1 × suffix 0.00", "Prefix: q0", "Suffix (forever): q1"]
    s = Session()
    assert sketch_list(s.state) == "*No sketches yet: drag across the map.*"


def test_an_error_line_shows_markup_as_text() -> None:
    assert error_html("") == ""
    line = error_html("label <b>: bad")
    assert "<b>" not in line and html.unescape(line).endswith("✗ label <b>: bad</div>")
