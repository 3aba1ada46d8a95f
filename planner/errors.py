"""The planner's one exception family.

Every error carries *what* went wrong, *where* and *why*; ``str(error)`` joins the parts that
are present with ``": "`` so the command line can print ``error: <what>: <where>: <why>``.

>>> str(PlannerError("formula", "column 7", "expected a formula after 'U'"))
"formula: column 7: expected a formula after 'U'"
"""

from __future__ import annotations


class PlannerError(Exception):
    """Base of every error the planner raises on bad input or an impossible request."""

    def __init__(self, what: str, where: str = "", why: str = "") -> None:
        self.what = what
        self.where = where
        self.why = why
        super().__init__(": ".join(part for part in (what, where, why) if part))


class FormulaSyntaxError(PlannerError):
    """An LTL formula that does not parse; ``where`` is ``column N`` (1-based)."""

    def __init__(self, column: int, why: str, text: str = "") -> None:
        self.column = column
        self.text = text
        super().__init__("formula", f"column {column}", why)


class RoadmapError(PlannerError):
    """A roadmap file or model that is malformed (unknown node, bad id, NaN, wrong format…)."""


class MapError(PlannerError):
    """A map image or map_server YAML that cannot be read or makes no sense."""


class SpecError(PlannerError):
    """An LTLvis specification graph that breaks a rule of the graphical language."""


class SketchError(PlannerError):
    """A sketch that cannot be matched to the roadmap (too short, no nodes…)."""


class NoPlanError(PlannerError):
    """No run of the roadmap satisfies the specification; ``why`` says why in plain words."""

    def __init__(self, why: str, where: str = "") -> None:
        super().__init__("no plan", where, why)
