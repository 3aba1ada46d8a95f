"""The runtime monitor against an independent statement of "agrees with the word so far"."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from robot_sim.monitor import check_word

letters = st.frozensets(st.sampled_from(["q0", "q1", "q2", "r"]), max_size=2)


def first_mismatch(word: list[frozenset[str]], seen: list[frozenset[str]], finished: bool) -> int | None:
    for k in range(max(len(word), len(seen))):
        if k >= len(seen):
            return k if finished else None
        if k >= len(word) or word[k] != seen[k]:
            return k
    return None


@settings(max_examples=300, deadline=None)
@given(st.lists(letters, max_size=8), st.lists(letters, max_size=8), st.booleans())
def test_verdict_is_the_first_mismatch(word, seen, finished) -> None:
    verdict = check_word(word, seen, finished=finished)
    assert verdict.step == first_mismatch(word, seen, finished)
    assert verdict.satisfied == (verdict.step is None)
    text = str(verdict)
    assert text == "satisfied so far" if verdict.satisfied else text.startswith(f"violated at step {verdict.step}:")


@settings(max_examples=100, deadline=None)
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
