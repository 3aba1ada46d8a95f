"""The Robots tab in a real headless Chromium: a sketch drawn with the mouse is given to a robot,
drawn in that robot's colour, and after Plan team the robot's sketch report is in the panel.
"""

from __future__ import annotations

from typing import Iterator

import numpy as np
import pytest

from browser_harness import Ui, need_a_browser, open_ui, wait_for
from eltlvis_web.layers import team_colour as colour

need_a_browser()
pytestmark = pytest.mark.browser


@pytest.fixture(scope="module")
def ui(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Ui]:
    with open_ui(tmp_path_factory.mktemp("team")) as out:
        yield out


def field(ui: Ui, label: str) -> object:
    """The input of the panel row labelled ``label`` (viser's labels do not point at their inputs)."""
    return ui.page.locator(f"xpath=//label[normalize-space()='{label}']/ancestor::div[.//input][1]//input").first


def panel_text(ui: Ui) -> str:
    return ui.page.locator("body").inner_text()


def near(px: np.ndarray, at: tuple[float, float], rgb: tuple[int, int, int], reach: int = 4) -> bool:
    """Whether a pixel within ``reach`` of ``at`` (page pixels) has about this colour."""
    u, v = int(at[0]), int(at[1])
    patch = px[v - reach: v + reach + 1, u - reach: u + reach + 1]
    return bool((np.abs(patch - np.asarray(rgb)).max(axis=2) < 40).any())


def test_a_sketch_given_to_a_robot_is_drawn_in_its_colour_and_reported_after_plan_team(ui: Ui) -> None:
    s = ui.session
    s.set_mode("sketch")
    ui.settle()
    q0, q1, q3, q2, q5 = (s.state.roadmap.node(q) for q in ("q0", "q1", "q3", "q2", "q5"))
    route = [(q0.x, q0.y), (q1.x + 0.05, q1.y), (q3.x + 0.05, q3.y), (q2.x, q2.y)]
    points = [(a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)
              for a, b in zip(route, route[1:]) for t in np.linspace(0, 1, 5)[:-1]] + [route[-1]]
    ui.page.mouse.move(*ui.screen(*points[0]))
    ui.page.mouse.down()
    for p in points[1:]:
        ui.page.mouse.move(*ui.screen(*p), steps=2)
    ui.page.mouse.up()
    wait_for(lambda: len(s.state.sketches) == 1 and s.state.sketches[0].match is not None)
    assert "q3" in s.state.sketches[0].match.nodes

    ui.page.get_by_role("tab", name="Robots").click()
    ui.page.get_by_text("Click nodes to place robots", exact=True).click()
    wait_for(lambda: s.state.robot_pick)
    for node in (q0, q5):
        ui.page.mouse.click(*ui.screen(node.x, node.y))
    wait_for(lambda: s.state.robots == (("r1", "q0"), ("r2", "q5")))
    s.set_team_mode("tasks")
    s.set_robot_task("r1", "F q2")

    picker = field(ui, "For robot")
    wait_for(lambda: picker.is_enabled())
    picker.click()
    ui.page.get_by_role("option", name="r1", exact=True).click()
    wait_for(lambda: s.state.sketches[0].robot == "r1")
    assert s.script().actions[-1] == {"do": "assign_sketch", "index": 0, "robot": "r1"}
    wait_for(lambda: "Sketch 1" in panel_text(ui).split("r1 at q0")[-1])  # listed under r1
    ui.settle()
    mid = ui.screen((q1.x + q3.x) / 2 + 0.05, (q1.y + q3.y) / 2)
    assert near(ui.pixels(), mid, colour(0)), "the stroke is not drawn in r1's colour"

    ui.page.get_by_role("button", name="Plan team").click()
    wait_for(lambda: s.state.team_plan is not None)
    report = s.state.team_plan.plans["r1"].sketches
    assert [(r.index, r.status) for r in report] == [(0, "followed")]
    wait_for(lambda: "Sketch 1: followed" in panel_text(ui))
    r1 = panel_text(ui).split("r1 at q0")[1].split("r2 at q5")[0]
    assert "Sketch 1: followed" in r1  # under r1, not r2
    ui.shot("robots-sketch.png")
