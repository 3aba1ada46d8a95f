"""``plan_mission``: the one place that chooses a planner (docs/design/architecture.md).

With sketches that match the roadmap, the extended planner (:func:`planner.planning.extended.plan_with_sketches`,
docs/design/algorithms.md §6); without, the exact cheapest run (:func:`planner.planning.plan.optimal_plan`,
docs/design/exact-lasso.md). The interface (session, ``eltlvis plan``, replay) calls this and
nothing else to plan.

>>> from planner.roadmap import Roadmap
>>> rm = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": i, "y": 0} for i in range(3)],
...     "edges": [{"u": "q0", "v": "q1"}, {"u": "q1", "v": "q2"}]})
>>> plan_mission(rm, "F q2").prefix, plan_mission(rm, "F q2", [None]).sketches
(['q0', 'q1'], [])
"""

from __future__ import annotations

from typing import Literal, Sequence

from planner.errors import PlannerError
from planner.planning.extended import Stroke, plan_with_sketches
from planner.ltl.formula import Formula
from planner.planning.plan import Plan, optimal_plan
from planner.roadmap import Roadmap
from planner.sketch import DEFAULT_ANGLE_DEG, Match


def plan_mission(
    roadmap: Roadmap,
    formula: str | Formula,
    sketches: Sequence[Match | Stroke | None] = (),
    *,
    start: str | None = None,
    suffix_weight: float = 1.0,
    objective: Literal["run", "classic"] = "run",
    method: Literal["closest", "paper"] = "closest",
    distance: float | None = None,
    angle_deg: float = DEFAULT_ANGLE_DEG,
    max_states: int | None = None,
) -> Plan:
    """The plan of ``formula`` on ``roadmap``, following ``sketches`` where the formula allows.

    ``sketches`` are raw strokes, :class:`~planner.sketch.Match` objects, or ``None`` for a
    sketch that does not match the roadmap (it takes no part); each sketch report's ``index`` is
    the sketch's position in ``sketches``. Without a sketch that takes part: the exact plan
    (``objective`` as in :func:`~planner.planning.plan.optimal_plan`); with one, the extended planner
    (``method``, ``distance``, ``angle_deg`` as in :func:`~planner.planning.extended.plan_with_sketches`),
    which has the run objective only. ``max_states`` bounds the exact search of either.
    Raises :class:`~planner.errors.NoPlanError` when no run satisfies the formula.
    """
    taking_part = [i for i, sketch in enumerate(sketches) if sketch is not None]
    if not taking_part:
        return optimal_plan(roadmap, formula, start=start, suffix_weight=suffix_weight, objective=objective,
                            max_states=max_states)
    if objective != "run":
        raise PlannerError("objective", repr(objective), "a plan that follows sketches has the 'run' objective only")
    plan = plan_with_sketches(roadmap, formula, [sketches[i] for i in taking_part], start=start,
                              suffix_weight=suffix_weight, method=method, distance=distance, angle_deg=angle_deg,
                              max_states=max_states)
    reports = [r.model_copy(update={"index": taking_part[r.index]}) for r in plan.sketches]
    return plan.model_copy(update={"sketches": reports})
