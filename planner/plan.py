"""A plan: the robot's run as a lasso, prefix then suffix forever (contracts.md ``plan``).

The data types live here; the search that finds the cheapest plan is added by the planning
issue (``optimal_plan``).

>>> p = Plan(formula="q0 & F q1", start="q0", prefix=["q0"], suffix=["q1"],
...          cost=Cost(prefix=1.0, suffix=0.0, suffix_weight=1.0, total=1.0))
>>> p.run(loops=2)
['q0', 'q1', 'q1']
"""

from __future__ import annotations

from typing import ClassVar, Literal

from pydantic import BaseModel, ConfigDict, Field

from planner.errors import PlannerError
from planner.fileformat import FileModel


class _Part(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Cost(_Part):
    """cost(prefix) + λ·cost(suffix) (algorithms.md §3)."""

    prefix: float
    suffix: float
    suffix_weight: float = 1.0
    total: float


class Size(_Part):
    states: int
    edges: int


class SketchReport(_Part):
    """What the plan did with one sketch (algorithms.md §6)."""

    index: int
    status: Literal["followed", "adjusted", "unused"]
    samples: list[tuple[float, float]] = Field(default_factory=list)
    bmp: list[str] = Field(default_factory=list)
    used: list[str] = Field(default_factory=list)
    cwpd_drawn: float = 0.0
    cwpd_used: float = 0.0
    reason: str = ""


class Plan(FileModel):
    """The optimal lasso run; ``prefix`` may be empty when the run loops from the start."""

    FORMAT: ClassVar[str] = "eltlvis-plan"
    ERROR: ClassVar[type[PlannerError]] = PlannerError
    WHAT: ClassVar[str] = "plan"

    format: Literal["eltlvis-plan"] = "eltlvis-plan"
    version: int = 1
    formula: str
    start: str
    prefix: list[str]
    suffix: list[str] = Field(min_length=1)
    cost: Cost
    automaton: Size | None = None
    product: Size | None = None
    sketches: list[SketchReport] = Field(default_factory=list)
    timing_ms: dict[str, float] = Field(default_factory=dict)

    def run(self, loops: int = 1) -> list[str]:
        """The run's first nodes: the prefix, then the suffix ``loops`` times."""
        return list(self.prefix) + list(self.suffix) * loops
