"""The specification's monitor: how far is each part of the mission on the word the robot has
driven (docs/live.md, "The monitor")?

:func:`conjunct_progress` reads the word against the specification itself: each top-level
conjunct is progressed (:func:`planner.ltl.progress`) through the labels seen, and is *met* once
nothing is left of it, *violated* once it is false, else *pending* with what is left.

>>> w = [{"q0"}, {"q1"}, {"q2"}]
>>> [str(c) for c in conjunct_progress("F q1 & G !q3 & G F q0", w, [0.0, 4.2, 9.0])]
['F q1: met at 4.2 s', 'G !q3: pending', 'G F q0: pending']
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Literal

from planner.errors import PlannerError
from planner.ltl.formula import FALSE, TRUE, Formula, conjuncts
from planner.ltl.parser import parse
from planner.ltl.progression import progress


@dataclass(frozen=True)
class ConjunctStatus:
    """One top-level conjunct of the specification on the word seen so far.

    ``time`` and ``step`` (position in the word) say when a ``met`` or ``violated`` conjunct was
    decided (None while ``pending``); ``left`` is what remains of it (``true`` once met).
    """

    conjunct: str
    status: Literal["met", "pending", "violated"]
    time: float | None
    step: int | None
    left: str

    def __str__(self) -> str:
        if self.status == "pending":
            return f"{self.conjunct}: pending"
        return f"{self.conjunct}: {self.status} at {self.time:.1f} s"


def conjunct_progress(
    formula: str | Formula, word: Sequence[Iterable[str]], times: Sequence[float]
) -> list[ConjunctStatus]:
    """The status of each top-level conjunct of ``formula`` after the word ``word``.

    ``word[k]`` is the label set of the k-th node the robot entered, ``times[k]`` when (seconds).
    The verdicts are the syntactic ones of progression: a conjunct whose rest is unsatisfiable
    without being ``false`` (``F a & G !a``) stays pending.
    """
    if len(times) != len(word):
        raise PlannerError("monitor", "times", f"one time per letter of the word ({len(word)}), got {len(times)}")
    tree = parse(formula) if isinstance(formula, str) else formula
    out = []
    for part in conjuncts(tree):
        left, decided = part, None
        for k, letter in enumerate(word):
            left = progress(left, frozenset(letter))
            if left in (TRUE, FALSE):
                decided = k
                break
        status = "pending" if decided is None else "met" if left == TRUE else "violated"
        when = None if decided is None else float(times[decided])
        out.append(ConjunctStatus(str(part), status, when, decided, str(left)))
    return out
