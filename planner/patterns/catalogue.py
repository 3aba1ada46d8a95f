"""The catalogue of mission specification patterns, as data (docs/ltlvis.md, "Mission patterns").

The 22 patterns of Menghi et al., "Specification Patterns for Robotic Missions" (IEEE TSE 2019),
in three groups: core movement, avoidance and triggers. Each :class:`Pattern` names its group,
says its intent in one line, gives its LTL template in the paper's notation and the roles of the
locations it takes, in order. ``l1 … ln`` are location propositions; ``succ(i)`` is ``i + 1`` and
``succ(n) = 1`` (the paper's ``(i+1)%n`` read cyclically over 1 … n).

>>> PATTERNS["ordered_patrolling"].group, PATTERNS["wait"].roles
('core movement', ('location', 'condition'))
>>> len(PATTERNS), pattern("visit").arity
(22, (1, None))
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

from planner.errors import PlannerError


@dataclass(frozen=True)
class Pattern:
    """One catalogue entry.

    ``roles`` names the locations in the order they are given; a pattern whose single role is
    ``"locations"`` takes one or more of them (l1 … ln). ``parameters`` maps each extra argument
    (``times`` for the restricted avoidances) to its default.
    """

    name: str
    group: str
    intent: str
    template: str
    roles: tuple[str, ...] = ("locations",)
    parameters: Mapping[str, int] = field(default_factory=dict)

    @property
    def arity(self) -> tuple[int, int | None]:
        """(fewest, most) locations the pattern takes; ``None``: no upper bound."""
        if self.roles == ("locations",):
            return (1, None)
        return (len(self.roles), len(self.roles))


CORE = "core movement"
AVOIDANCE = "avoidance"
TRIGGERS = "triggers"
GROUPS = (CORE, AVOIDANCE, TRIGGERS)

SEQUENCE = "F (l1 & F (l2 & … F ln))"
ORDER = "&_{i<n} (!l(i+1) U li)"
RETURN = "&_{i≤n} G (l(succ i) -> X (!l(succ i) U li))"
FAIR = "&_{i≤n} G (li -> X (!li W l(succ i)))"
TIMES = {"times": 2}
MAX_TIMES = 50
"""The largest ``times`` of a restricted avoidance: each time nests about three operators, and
a formula nested deeper than 200 cannot be planned (docs/ltl-syntax.md)."""

_ENTRIES = (
    Pattern("visit", CORE, "Visit every location, in any order.", "&_i F li"),
    Pattern("sequenced_visit", CORE, "Visit the locations in sequence: each one some time after the one before.",
            SEQUENCE),
    Pattern("ordered_visit", CORE, "Visit the locations in order: none before the one that precedes it.",
            f"{SEQUENCE} & {ORDER}"),
    Pattern("strict_ordered_visit", CORE,
            "Visit the locations in order, and none again before the next one is reached.",
            f"{SEQUENCE} & {ORDER} & &_{{i<n}} (!li U (li & X (!li U l(i+1))))"),
    Pattern("fair_visit", CORE, "Visit every location, none of them twice before the next one.",
            f"&_i F li & {FAIR}"),
    Pattern("patrolling", CORE, "Keep visiting every location, in any order.", "&_i G F li"),
    Pattern("sequenced_patrolling", CORE, "Keep visiting the locations in sequence.", f"G {SEQUENCE}"),
    Pattern("ordered_patrolling", CORE,
            "Keep visiting the locations in order: never one before the one that precedes it.",
            f"G {SEQUENCE} & {ORDER} & {RETURN}"),
    Pattern("strict_ordered_patrolling", CORE,
            "Keep visiting the locations in order, none again before the next one is reached.",
            f"G {SEQUENCE} & {ORDER} & {RETURN} & &_{{i<n}} G (li -> X (!li U l(i+1)))"),
    Pattern("fair_patrolling", CORE, "Keep visiting every location, none of them twice before the next one.",
            f"&_i G F li & {FAIR}"),
    Pattern("past_avoidance", AVOIDANCE, "Stay out of the location until the condition holds.", "!l1 U p",
            roles=("location", "condition")),
    Pattern("global_avoidance", AVOIDANCE, "Never enter any of the locations.", "&_i G !li"),
    Pattern("future_avoidance", AVOIDANCE, "Once the condition holds, never enter the location again.",
            "G (c -> G !l1)", roles=("condition", "location")),
    Pattern("lower_restricted_avoidance", AVOIDANCE, "Be in the location at least `times` times.",
            "F (l1 & X F (l1 & … X F l1)) with times copies of l1", roles=("location",), parameters=TIMES),
    Pattern("upper_restricted_avoidance", AVOIDANCE, "Be in the location at most `times` times.",
            "!F (l1 & X F (l1 & … X F l1)) with times + 1 copies of l1", roles=("location",), parameters=TIMES),
    Pattern("exact_restricted_avoidance", AVOIDANCE, "Be in the location exactly `times` times.",
            "!l1 U (l1 & X (!l1 U (l1 & … X (!l1 U (l1 & X G !l1))))) with times copies of l1",
            roles=("location",), parameters=TIMES),
    Pattern("wait", TRIGGERS, "Stay in the location until the condition holds.", "l1 U p",
            roles=("location", "condition")),
    Pattern("instantaneous_reaction", TRIGGERS, "Whenever the condition holds, the reaction holds at once.",
            "G (p1 -> p2)", roles=("condition", "reaction")),
    Pattern("delayed_reaction", TRIGGERS, "Whenever the condition holds, the reaction follows some time later.",
            "G (p1 -> F p2)", roles=("condition", "reaction")),
    Pattern("prompt_reaction", TRIGGERS, "Whenever the condition holds, the reaction holds at the next step.",
            "G (p1 -> X p2)", roles=("condition", "reaction")),
    Pattern("bound_reaction", TRIGGERS, "The reaction holds exactly when the condition holds.",
            "G (p1 <-> p2)", roles=("condition", "reaction")),
    Pattern("bound_delay", TRIGGERS, "The reaction holds at the next step exactly when the condition holds now.",
            "G (p1 <-> X p2)", roles=("condition", "reaction")),
)

PATTERNS: dict[str, Pattern] = {entry.name: entry for entry in _ENTRIES}
"""Every pattern by name, in the paper's order (core movement, avoidance, triggers)."""


def pattern(name: str) -> Pattern:
    """The catalogue entry ``name``; :class:`PlannerError` naming the known ones if there is none."""
    if name not in PATTERNS:
        raise PlannerError("pattern", repr(name), "unknown pattern; the patterns are " + ", ".join(PATTERNS))
    return PATTERNS[name]


def check_arguments(name: str, locations: Sequence[str], args: Mapping[str, object]) -> dict[str, int]:
    """The pattern's parameters (defaults filled in) after checking ``locations`` and ``args``.

    >>> check_arguments("upper_restricted_avoidance", ["kitchen"], {})
    {'times': 2}
    >>> check_arguments("wait", ["a"], {})
    Traceback (most recent call last):
    ...
    planner.errors.PlannerError: pattern wait: locations: takes 2 (location, condition), got 1
    >>> check_arguments("lower_restricted_avoidance", ["kitchen"], {"times": 100000000})
    Traceback (most recent call last):
    ...
    planner.errors.PlannerError: pattern lower_restricted_avoidance: times: must be a whole number from 1 to 50, got 100000000
    """
    entry = pattern(name)
    fewest, most = entry.arity
    if len(locations) < fewest or (most is not None and len(locations) > most):
        wanted = f"{fewest} or more" if most is None else f"{fewest} ({', '.join(entry.roles)})"
        raise PlannerError(f"pattern {name}", "locations", f"takes {wanted}, got {len(locations)}")
    unknown = sorted(set(args) - set(entry.parameters))
    if unknown:
        known = ", ".join(entry.parameters) or "none"
        raise PlannerError(f"pattern {name}", unknown[0], f"unknown argument; this pattern takes: {known}")
    values = {**entry.parameters, **args}
    for key, value in values.items():
        if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= MAX_TIMES:
            raise PlannerError(f"pattern {name}", key, f"must be a whole number from 1 to {MAX_TIMES}, "
                               f"got {str(value)[:20]}")
    return values  # type: ignore[return-value]
