"""The runtime monitor: do the propositions the robot has seen agree with the plan's word?

The plan's word is the sequence of label sets h(q) of the nodes the run visits (the report's TS
labelling, docs/design/algorithms.md §7). The robot "sees" the labels of the nodes it reaches. The run is
fine so far while what it has seen is a prefix of the word; it is violated at step k (0-based
position in the word) at the first label set that differs, or, once the run is over, at the
first position it never reached.

>>> w = [{"q0"}, {"q1"}, {"q2"}]
>>> str(check_word(w, [{"q0"}, {"q1"}]))
'satisfied so far'
>>> str(check_word(w, [{"q0"}, {"q2"}]))
'violated at step 1: expected {q1}, saw {q2}'
>>> str(check_word(w, [{"q0"}, {"q1"}], finished=True))
'violated at step 2: expected {q2}, the run ended'

How far each part of the specification is, read off the word by progression, is the planner's
(:func:`planner.ltl.monitor.conjunct_progress`).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass


def _show(props: frozenset[str]) -> str:
    return "{" + ", ".join(sorted(props)) + "}"


@dataclass(frozen=True)
class Verdict:
    """The monitor's answer: ``step`` is None while the run agrees with the word."""

    step: int | None = None
    expected: frozenset[str] | None = None
    seen: frozenset[str] | None = None

    @property
    def satisfied(self) -> bool:
        """True while nothing the robot has seen contradicts the plan's word."""
        return self.step is None

    def __str__(self) -> str:
        if self.step is None:
            return "satisfied so far"
        expected = _show(self.expected) if self.expected is not None else "the end of the plan"
        saw = f"saw {_show(self.seen)}" if self.seen is not None else "the run ended"
        return f"violated at step {self.step}: expected {expected}, {saw}"


def check_word(
    word: Sequence[Iterable[str]], seen: Sequence[Iterable[str]], *, finished: bool = False
) -> Verdict:
    """Compare the label sets ``seen`` with the plan's ``word`` position by position.

    ``finished`` says the run is over, so a word longer than what was seen is a violation.
    """
    for k, props in enumerate(seen):
        expected = frozenset(word[k]) if k < len(word) else None
        if expected != frozenset(props):
            return Verdict(k, expected, frozenset(props))
    if finished and len(seen) < len(word):
        return Verdict(len(seen), frozenset(word[len(seen)]), None)
    return Verdict()
