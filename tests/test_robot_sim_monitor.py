"""The runtime monitor against an independent statement of "agrees with the word so far"."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import examples
from ltl_strategies import formulas, words
from planner.ltl import holds, parse
from planner.ltl.monitor import conjunct_progress
from robot_sim.monitor import check_word

letters = st.frozensets(st.sampled_from(["q0", "q1", "q2", "r"]), max_size=2)


def first_mismatch(word: list[frozenset[str]], seen: list[frozenset[str]], finished: bool) -> int | None:
    for k in range(max(len(word), len(seen))):
        if k >= len(seen):
            return k if finished else None
        if k >= len(word) or word[k] != seen[k]:
            return k
    return None


@settings(max_examples=examples(300), deadline=None)
@given(st.lists(letters, max_size=8), st.lists(letters, max_size=8), st.booleans())
def test_verdict_is_the_first_mismatch(word, seen, finished) -> None:
    verdict = check_word(word, seen, finished=finished)
    assert verdict.step == first_mismatch(word, seen, finished)
    assert verdict.satisfied == (verdict.step is None)
    text = str(verdict)
    assert text == "satisfied so far" if verdict.satisfied else text.startswith(f"violated at step {verdict.step}:")


@settings(max_examples=examples(100), deadline=None)
@given(st.lists(letters, min_size=1, max_size=8), st.data())
def test_every_prefix_of_the_word_is_fine_and_a_skipped_node_is_flagged(word, data) -> None:
    for k in range(len(word) + 1):
        assert check_word(word, word[:k]).satisfied
    assert check_word(word, word, finished=True).satisfied
    k = data.draw(st.integers(0, len(word) - 1))
    skipped = word[:k] + word[k + 1:]
    verdict = check_word(word, skipped, finished=True)
    # dropping position k shows at k, or later where the word repeats itself (a stutter)
    assert not verdict.satisfied and verdict.step >= k
    assert all(word[i] == word[i + 1] for i in range(k, verdict.step))


conjunct_letters = st.frozensets(st.sampled_from(["a", "b", "c"]))


@settings(max_examples=examples(300), deadline=None)
@given(formulas(max_ops=6), st.lists(conjunct_letters, max_size=8), words())
def test_conjunct_verdicts_hold_for_every_continuation(f, seen, rest) -> None:
    """A met conjunct holds on the word seen followed by any lasso, a violated one on none,
    and the decision is at the first letter after which that is so."""
    times = [0.5 * k for k in range(len(seen))]
    for status in conjunct_progress(f, seen, times):
        part = parse(status.conjunct)
        if status.status == "pending":
            assert status.time is None and status.step is None
            continue
        k = status.step
        assert status.time == times[k]
        word = (list(seen[: k + 1]) + rest[0], rest[1])
        assert holds(part, *word) == (status.status == "met")


def test_conjunct_progress_names_the_time_a_goal_was_met() -> None:
    word = [{"q0"}, {"q1"}, {"q3"}]
    out = conjunct_progress("q0 & F q1 & G !q3 & G F q2", word, [0.0, 3.0, 7.5])
    assert [(c.conjunct, c.status, c.time) for c in out] == [
        ("q0", "met", 0.0), ("F q1", "met", 3.0), ("G !q3", "violated", 7.5), ("G F q2", "pending", None)]
    assert out[3].left == "G F q2"
