"""Budgets for expensive work: translation, product and planning stop with a clear error.

An LTL formula can need an automaton exponentially larger than itself (``F p0 & … & F p29``
has 2^30 states), so the loops that grow an automaton or a product call :func:`check` with
the size reached. It raises :class:`BudgetError` past the size limit of that kind of work, past
the deadline of the enclosing :func:`limits` block, or when that block's ``cancel`` event is
set (the interface's Cancel button). Without a ``limits`` block the default sizes apply and
there is no deadline. The block holds for the thread (a context variable), so the interface's
background job sets its own deadline without a parameter through every function.

>>> with limits(automaton=3):
...     check("automaton", 4)
Traceback (most recent call last):
...
planner.budget.BudgetError: budget: automaton: this formula's automaton would pass 3 states
>>> check("automaton", 4)  # the default limit is far larger
"""

from __future__ import annotations

import contextvars
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Iterator

from planner.errors import PlannerError

LIMITS: dict[str, int] = {
    "formula": 100_000,
    "spec": 100_000,
    "automaton": 100_000,
    "transitions": 200_000,
    "terms": 4_096,
    "product": 20_000_000,
    "pairs": 200_000_000,
    "pixels": 1_500_000,
    "nodes": 20_000,
}
"""The default size limits: operators and propositions of a formula written out in negation
normal form (``<->`` writes each side twice, so a chain of 200 ``<->`` would have 2^200),
characters of the formula of an LTLvis graph (a node reached along several paths is written
once per path),
Büchi automaton states (also of the generalized automaton it is
built from), automaton transitions, terms of one state's expansion (compared pairwise, so
their count is kept small: 4,096 lets a state branch on 12 independent propositions), product
states, the product's (node, automaton
state) table (one byte each)."""

WHAT = {
    "formula": "this formula would pass {limit:,} operators in negation normal form (each <-> writes both its sides twice)",
    "spec": "the graph's formula would pass {limit:,} characters (a node reached along several paths is written once per path)",
    "automaton": "this formula's automaton would pass {limit:,} states",
    "transitions": "this formula's automaton would pass {limit:,} transitions",
    "terms": "this formula's automaton would pass {limit:,} transitions out of one state",
    "product": "the product of the roadmap and the automaton would pass {limit:,} states",
    "pairs": "the roadmap has too many nodes for this formula's automaton ({limit:,} node-state pairs)",
    "pixels": "the robot fits on more than {limit:,} pixels of this map, too many to build a roadmap on "
              "(about 300 bytes each); use an image of lower resolution",
    "nodes": "the automatic roadmap would pass {limit:,} nodes; give a larger spacing or fewer samples",
}


class BudgetError(PlannerError):
    """Work stopped at a budget: a size limit, the deadline or a cancel."""

    def __init__(self, where: str, why: str) -> None:
        super().__init__("budget", where, why)


@dataclass(frozen=True)
class Budget:
    """Size limits per kind of work, a ``time.monotonic()`` deadline and a cancel event."""

    sizes: dict[str, int] = field(default_factory=lambda: dict(LIMITS))
    deadline: float | None = None
    seconds: float | None = None
    cancel: threading.Event | None = None


_current: contextvars.ContextVar[Budget] = contextvars.ContextVar("planner_budget", default=Budget())


@contextmanager
def limits(seconds: float | None = None, cancel: threading.Event | None = None, **sizes: int) -> Iterator[Budget]:
    """Run the block under a budget: ``seconds`` from now, ``cancel`` to stop it from another
    thread, and size limits (``automaton=…``, ``transitions=…``, ``product=…``) that replace
    the defaults. Nested blocks keep the tighter deadline."""
    outer = _current.get()
    deadline = time.monotonic() + seconds if seconds is not None else None
    if outer.deadline is not None and (deadline is None or outer.deadline < deadline):
        deadline, seconds = outer.deadline, outer.seconds
    budget = Budget({**outer.sizes, **sizes}, deadline, seconds, cancel or outer.cancel)
    token = _current.set(budget)
    try:
        yield budget
    finally:
        _current.reset(token)


def check(kind: str, size: int = 0) -> None:
    """Raise :class:`BudgetError` when ``size`` passes the limit of ``kind``, the deadline has
    passed or the work was cancelled; otherwise return at once (a few hundred nanoseconds)."""
    budget = _current.get()
    limit = budget.sizes.get(kind)
    if limit is not None and size > limit:
        raise BudgetError(kind, WHAT.get(kind, "{limit:,} passed").format(limit=limit))
    if budget.cancel is not None and budget.cancel.is_set():
        raise BudgetError(kind, "cancelled")
    if budget.deadline is not None and time.monotonic() > budget.deadline:
        raise BudgetError(kind, f"it took longer than {budget.seconds:g} s")
