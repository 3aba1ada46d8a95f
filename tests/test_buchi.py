"""The translator against the semantics: ``translate(f).accepts(word) == holds(f, word)``."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
from ltl_strategies import formulas, words

from planner.buchi import translate
from planner.ltl import holds, parse


@settings(max_examples=1500, deadline=None)
@given(formulas(max_ops=12), st.lists(words(), min_size=1, max_size=4))
def test_accepts_equals_semantics(formula, lassos):
    ba = translate(formula)
    for prefix, loop in lassos:
        assert ba.accepts(prefix, loop) == holds(formula, prefix, loop), (str(formula), prefix, loop)


def test_report_experiment_1_is_small_and_right():
    ba = translate("(q0 -> X q1) && (q0 && <> q2)")
    assert ba.num_states <= 5
    assert ba.accepts([{"q0"}, {"q1"}], [{"q2"}])
    assert not ba.accepts([{"q0"}, set()], [{"q2"}])
    assert not ba.accepts([{"q1"}], [{"q2"}])


def test_translate_is_cached_and_keeps_the_formula():
    assert translate("a U b") is translate(parse("a U b"))
    assert translate("a U b").formula == str(parse("a U b"))
