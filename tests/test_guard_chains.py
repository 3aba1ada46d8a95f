"""Long flat chains are one level of nesting, and the command line has a deadline (docs/security.md).

A chain ``a1 & … & a1000`` is a tree 1,000 deep: every consumer of formulas walks it without
recursion. ``p0 <-> … <-> p15`` needs exponentially many transitions: ``eltlvis translate``
stops at its ``--timeout``.
"""

from __future__ import annotations

import json
import threading
from pathlib import Path

import pytest

from eltlvis_web import cli
from planner.budget import BudgetError, limits
from planner.buchi import translate
from planner.ltl import holds, parse, progress, simplify, to_nnf
from planner.buchi.rewrite import chain
from planner.ltl.formula import Prop, conjuncts
from planner.team.mission import split_mission

LAB = str(Path(__file__).resolve().parent.parent / "maps" / "lab" / "lab.roadmap.json")
DISTINCT = " & ".join(f"p{i}" for i in range(1000))
FEW = " & ".join(f"p{i % 3}" for i in range(1000))


def test_every_consumer_walks_a_chain_of_a_thousand_conjuncts() -> None:
    chain, few = parse(DISTINCT), parse(FEW)
    assert parse(str(chain)) == chain
    assert to_nnf(chain) == chain and simplify(chain).props() == chain.props()
    assert len(conjuncts(chain)) == 1000 and len(split_mission(chain)[0]) == 1000
    everything = {f"p{i}" for i in range(1000)}
    assert holds(chain, [], [everything]) and not holds(chain, [], [everything - {"p999"}])
    assert progress(chain, everything).op == "true"
    automaton = translate(few)
    assert automaton.accepts([{"p0", "p1", "p2"}], [set()])
    assert not automaton.accepts([{"p0", "p1"}], [set()])


def test_a_chain_of_a_thousand_propositions_plans_on_the_lab_or_says_why_not(
    capsys: pytest.CaptureFixture[str],
) -> None:
    runs = []
    for formula in (" & ".join(["q0"] * 1000), "q0"):
        assert cli.main(["plan", LAB, "--formula", formula]) == 0
        plan = json.loads(capsys.readouterr().out)
        runs.append((plan["start"], plan["prefix"], plan["suffix"], plan["cost"]))
    assert runs[0] == runs[1]
    assert cli.main(["plan", LAB, "--formula", " & ".join(f"q{i % 6}" for i in range(1000))]) == 3
    out, err = capsys.readouterr()
    assert json.loads(out)["plan"] is None and err.startswith("error: no plan: ")


def test_translate_stops_at_its_timeout(capsys: pytest.CaptureFixture[str]) -> None:
    chain = " <-> ".join(f"p{i}" for i in range(14))  # 15 and more: the formula budget, at once
    assert cli.main(["translate", chain, "--timeout", "0.2"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.startswith("error: budget: ") and err.endswith("it took longer than 0.2 s\n")
    assert cli.main(["translate", "a", "--timeout", "0"]) == 2
    assert capsys.readouterr().err == "error: --timeout: 0.0: must be a positive number of seconds\n"


def test_the_rewriting_of_a_long_chain_checks_the_budget() -> None:
    cancel = threading.Event()
    cancel.set()
    disjuncts = [Prop(f"r{i}") for i in range(1000)]  # names not rewritten before (cached)
    with limits(cancel=cancel), pytest.raises(BudgetError, match="budget: rewrite: cancelled"):
        chain(disjuncts, "|")
    with limits(cancel=cancel), pytest.raises(BudgetError, match="budget: formula: cancelled"):
        translate(" | ".join(f"s{i}" for i in range(1000)))  # the negation normal form, before
