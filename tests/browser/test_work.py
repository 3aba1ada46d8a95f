"""The automaton drawing a page starts, in a real headless Chromium (docs/security.md, "Work
bounds"): a formula whose automaton is refused shows the budget error and a second browser is
served; a slow drawing shows Cancel, blocks no click, and Cancel stops it. One browser for the
module.
"""

from __future__ import annotations

import threading
from typing import Iterator

import pytest

from browser_harness import Ui, need_a_browser, open_ui, wait_for
from planner.budget import check

need_a_browser()
pytestmark = pytest.mark.browser

LAB_CHAIN = " <-> ".join(f"q{i % 6}" for i in range(200))


@pytest.fixture(scope="module")
def ui(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Ui]:
    with open_ui(tmp_path_factory.mktemp("work")) as out:
        yield out


def use_formula(ui: Ui, text: str) -> None:
    ui.page.get_by_role("tab", name="Edit").click()
    ui.session.set_mode("ltl")
    typed = ui.page.locator("xpath=//label[normalize-space()='Typed formula']/ancestor::div[.//input][1]//input").first
    typed.fill(text)
    typed.press("Enter")
    ui.page.get_by_role("button", name="Use typed formula").click()
    wait_for(lambda: ui.session.formula == text)
    ui.page.get_by_role("tab", name="Plan & run").click()  # where the automaton is drawn


def test_a_refused_automaton_shows_its_budget_error_and_a_second_browser_is_served(ui: Ui) -> None:
    use_formula(ui, LAB_CHAIN)
    error = ui.page.get_by_text("No automaton: budget: formula: this formula would pass 100,000 operators")
    error.wait_for(timeout=30000)
    page = ui.page.context.browser.new_page(viewport={"width": 1280, "height": 800})  # a second browser tab
    page.goto(f"http://127.0.0.1:{ui.app.server.get_port()}/?fixedDpr=1")
    wait_for(lambda: len(ui.app.server.get_clients()) == 2, timeout=30)
    page.get_by_role("tab", name="Plan & run").click()
    page.get_by_text("No automaton: budget: formula").wait_for(timeout=30000)  # served, and it sees the error too
    page.close()
    wait_for(lambda: len(ui.app.server.get_clients()) == 1, timeout=30)


def test_a_slow_drawing_shows_cancel_blocks_no_click_and_stops_on_cancel(ui: Ui, monkeypatch: pytest.MonkeyPatch) -> None:
    started = threading.Event()

    def slow(formula: str) -> None:
        started.set()
        while True:
            check("automaton")  # ends only at a budget: the deadline or Cancel

    monkeypatch.setattr("eltlvis_web.playback.translate", slow)
    use_formula(ui, "G F q1 & G F q3")
    assert started.wait(30)
    ui.page.get_by_text("Translating the formula into its automaton").wait_for(timeout=30000)
    cancel = ui.page.get_by_role("button", name="Cancel", exact=True)
    cancel.wait_for(timeout=30000)
    s = ui.session
    nodes = len(s.state.roadmap.nodes)
    ui.app.act(None, s.add_node, 1.2, 2.6)  # a click's intent, queued while the drawing goes on
    wait_for(lambda: len(s.state.roadmap.nodes) == nodes + 1)
    assert ui.app.jobs.running_aside is not None
    cancel.click()
    ui.page.get_by_text("No automaton: budget: automaton: cancelled").wait_for(timeout=30000)
    wait_for(lambda: not ui.app.panel.cancel.visible)
    ui.page.get_by_role("tab", name="Edit").click()
