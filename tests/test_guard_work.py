"""Work bounds of formulas: a 200-term ``<->`` chain, an LTLvis graph whose formula would be
huge, the automaton drawing the page starts (docs/security.md, "Work bounds").

The memory figures come from child processes under an address-space cap (:mod:`capped`): the
child ends with one ``error: budget: …`` line, never a ``MemoryError``; nothing is timed.
"""

from __future__ import annotations

import html
import json
import shutil
import threading
from pathlib import Path
from typing import Iterator

import pytest
from hypothesis import given, settings

from capped import GB, ROOT, capped, cli, one_error_line
from conftest import examples
from ltl_strategies import formulas
from test_binding import LAB, Browserless, serving, wait_for

from eltlvis_web.app import App
from eltlvis_web.automaton_view import MAX_LISTED, automaton_svg, transitions
from eltlvis_web.cli import main
from eltlvis_web.jobs import Jobs
from eltlvis_web.session import Session
from planner import ltlvis
from planner.buchi import translate
from planner.budget import LIMITS, BudgetError, check, limits
from planner.ltl import Formula, Not, to_nnf

CHAIN = " <-> ".join(f"p{i}" for i in range(200))
"""1.7 KB; its negation normal form written out has 2^200 leaves (it took 3.4 GB in the server)."""
LAB_CHAIN = " <-> ".join(f"q{i % 6}" for i in range(200))
"""The same over the lab's own propositions (not replaced by ``false`` before translating)."""


@pytest.mark.slow
def test_a_chain_of_two_hundred_equivalences_is_a_budget_error_under_a_gigabyte() -> None:
    for args in (("translate", CHAIN), ("plan", str(ROOT / "maps/lab/lab.roadmap.json"), "--formula", LAB_CHAIN)):
        done = cli(*args, cap=GB)
        assert done.code == 2 and done.out == ""
        assert one_error_line(done.err, "error: budget: formula: this formula would pass 100,000 operators")


@pytest.mark.slow
def test_replay_stops_at_the_same_budget_error(tmp_path: Path) -> None:
    script = tmp_path / "chain.json"
    script.write_text(json.dumps({"format": "eltlvis-session", "version": 1, "map": "maps/lab/lab.yaml",
                                  "actions": [{"do": "set_formula", "text": LAB_CHAIN}, {"do": "plan"}]}))
    done = cli("replay", str(script), "--out", str(tmp_path / "out"), cap=GB)
    assert done.code == 2
    assert one_error_line(done.err, "error: action 2 (plan): budget: formula: this formula would pass")


def test_replay_has_a_deadline(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    script = tmp_path / "slow.json"
    slow = " <-> ".join(f"q{i % 6}" for i in range(14))  # seconds of translation, under every size limit
    script.write_text(json.dumps({"format": "eltlvis-session", "version": 1, "map": "maps/lab/lab.yaml",
                                  "actions": [{"do": "set_formula", "text": slow}, {"do": "plan"}]}))
    assert main(["replay", str(script), "--out", str(tmp_path / "out"), "--timeout", "0.1"]) == 2
    err = capsys.readouterr().err
    assert one_error_line(err, "error: action 2 (plan): budget: ") and err.endswith("it took longer than 0.1 s\n")


def written_out(f: Formula) -> int:
    return sum(1 for _ in f.subformulas())


@settings(max_examples=examples(200), deadline=None)
@given(formulas(max_ops=8))
def test_the_formula_budget_is_the_written_out_size_of_the_negation_normal_form(f: Formula) -> None:
    """Independent oracle: the tree size of ``to_nnf`` of each part, in both polarities."""
    largest = max(max(written_out(to_nnf(g)), written_out(to_nnf(Not(g)))) for g in f.unique_subformulas())
    with limits(formula=largest):
        to_nnf(f)
    with limits(formula=largest - 1), pytest.raises(BudgetError, match="budget: formula: "):
        to_nnf(f)


def test_an_ltlvis_graph_whose_formula_would_be_huge_is_a_budget_error() -> None:
    label = " | ".join(f"q{i}" for i in range(300))  # a node reached along many paths, written each time
    graph = ltlvis.SpecGraph()
    for i in range(30):
        graph = ltlvis.add_node(graph, label, float(i), 0.0)
    for i in range(29):
        graph = ltlvis.add_edge(graph, f"n{i}", f"n{i + 1}")
        if i + 2 < 30:
            graph = ltlvis.add_edge(graph, f"n{i}", f"n{i + 2}")
    with pytest.raises(BudgetError, match=f"budget: spec: the graph's formula would pass {LIMITS['spec']:,} characters"):
        ltlvis.to_formula(graph)


def test_the_panel_lists_a_bounded_part_of_a_large_automaton() -> None:
    ba = translate(" & ".join(f"F p{i}" for i in range(9)))  # 512 states, thousands of transitions
    html = automaton_svg(ba)
    assert html.count("<div>s") == MAX_LISTED and f"… and {len(transitions(ba)) - MAX_LISTED:,} more" in html
    assert len(html) < 100 * MAX_LISTED + 2_000  # it was 700 KB, sent again at every node a run entered


def spin(started: threading.Event) -> None:
    started.set()
    while True:
        check("automaton")


def test_work_aside_is_replaced_by_newer_work_and_keeps_the_queue_free() -> None:
    jobs = Jobs()
    first, failures, done = threading.Event(), [], []
    jobs.aside("first", lambda: spin(first), failed=failures.append)
    assert first.wait(10) and jobs.busy
    jobs.submit("click", lambda: done.append("click"))
    jobs.wait()
    assert done == ["click"] and jobs.running_aside is not None  # the queue did not wait for it
    second = threading.Event()
    jobs.aside("second", lambda: spin(second), failed=failures.append)
    assert second.wait(10)
    wait_for(lambda: len(failures) == 1)
    assert str(failures[0]) == "budget: automaton: cancelled"  # the first, replaced
    assert jobs.cancel()
    wait_for(lambda: len(failures) == 2 and not jobs.busy)
    jobs.close()


def test_a_short_job_has_the_deadline_too(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("eltlvis_web.jobs.JOB_SECONDS", 0.05)
    jobs, failures = Jobs(), []
    jobs.submit("edit", lambda: spin(threading.Event()), failed=failures.append)
    jobs.wait()
    jobs.close()
    assert [str(f) for f in failures] == ["budget: automaton: it took longer than 0.05 s"]


@pytest.fixture()
def served(tmp_path: Path) -> Iterator[tuple[App, Browserless]]:
    shutil.copytree(LAB, tmp_path / "lab")
    with serving(Session(tmp_path / "lab" / "lab.yaml", workdir=tmp_path / "work"), {}) as served_app:
        yield served_app


def type_formula(app: App, client: Browserless, text: str) -> None:
    client.gui(app.panel.typed, text)
    wait_for(lambda: app.panel.typed.value == text)
    client.gui(app.panel.formula_buttons, "Use typed formula")


def test_the_page_started_drawing_of_a_slow_automaton_blocks_no_click_and_shows_cancel(
    served: tuple[App, Browserless], monkeypatch: pytest.MonkeyPatch
) -> None:
    app, client = served
    s = app.session
    started, calls = threading.Event(), []
    monkeypatch.setattr("eltlvis_web.playback.translate", lambda formula: calls.append(formula) or spin(started))
    type_formula(app, client, "G F q1")
    assert started.wait(10)
    wait_for(lambda: app.panel.cancel.visible and "Translating" in app.panel.automaton.content)
    app.draw_automaton()  # a redraw meanwhile (a run enters a node) does not start it again
    assert calls == ["G F q1"] and not app.jobs.running_aside.cancel.is_set()
    client.gui(app.panel.mode, "Roadmap")
    wait_for(lambda: s.state.mode == "roadmap")
    nodes = len(s.state.roadmap.nodes)
    client.click(1.2, 2.6)  # served while the drawing goes on
    wait_for(lambda: len(s.state.roadmap.nodes) == nodes + 1)
    other = Browserless(app.server.get_port())
    other.camera()
    wait_for(lambda: len(app.server.get_clients()) == 2)
    assert app.jobs.running_aside is not None
    client.gui(app.panel.cancel, True)
    wait_for(lambda: "No automaton: budget: automaton: cancelled" in html.unescape(app.panel.automaton.content))
    wait_for(lambda: not app.panel.cancel.visible)
    other.close()


SERVED = f"""
import html, shutil, tempfile
from pathlib import Path
from test_binding import LAB, Browserless, serving, wait_for
from eltlvis_web.session import Session
folder = Path(tempfile.mkdtemp())
shutil.copytree(LAB, folder / "lab")
with serving(Session(folder / "lab" / "lab.yaml", workdir=folder / "work"), {{}}) as (app, client):
    client.gui(app.panel.typed, {LAB_CHAIN!r})
    wait_for(lambda: app.panel.typed.value == {LAB_CHAIN!r})
    client.gui(app.panel.formula_buttons, "Use typed formula")
    wait_for(lambda: "No automaton: budget: formula" in html.unescape(app.panel.automaton.content))
    other = Browserless(app.server.get_port())
    other.camera()
    wait_for(lambda: len(app.server.get_clients()) == 2)
    other.close()
    print("served a second client")
shutil.rmtree(folder)
"""


@pytest.mark.slow
def test_the_server_drawing_the_chains_automaton_stays_under_a_gigabyte() -> None:
    done = capped(SERVED, cap=GB)
    assert done.code == 0, done.err
    assert "served a second client" in done.out


def test_the_page_shows_the_budget_error_of_a_chain_of_equivalences(served: tuple[App, Browserless]) -> None:
    app, client = served
    type_formula(app, client, LAB_CHAIN)
    wait_for(lambda: "No automaton: budget: formula: this formula would pass" in html.unescape(app.panel.automaton.content))
    type_formula(app, client, "G F q1")  # and the next formula is drawn
    wait_for(lambda: 'class="state"' in app.panel.automaton.content)
