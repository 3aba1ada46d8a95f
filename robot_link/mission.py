"""A mission driven by a robot we do not simulate: the word, what is left to do, and replanning
on the edges found blocked (docs/ros.md, "The real robot"; docs/design/algorithms.md §7).

The robot's pose comes from outside (nav2 through rosbridge); :class:`Mission` is told when it
reaches the node it was sent to (:meth:`Mission.reached`) and when a leg cannot be driven
(:meth:`Mission.block`: nav2 aborted the goal, or the robot made no progress). It keeps the word
of entered nodes and the formula progressed through it (:func:`planner.ltl.progress`), and
plans what is left as a live run does (:func:`planner.replan.replan`): from the node last
entered, with the formula progressed through the word without its last letter (the plan's first
letter is that node's), on the roadmap without its blocked edges
(:func:`planner.mission.plan_mission`). With no plan the robot is held at the node last entered
and the replan says why; opening an edge (:meth:`Mission.unblock`) replans and resumes.

>>> from planner.roadmap import Roadmap
>>> rm = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": i, "y": 0} for i in range(3)] +
...     [{"id": "d", "x": 1, "y": 1}], "edges": [{"u": "q0", "v": "q1"}, {"u": "q1", "v": "q2"},
...     {"u": "q1", "v": "d"}, {"u": "d", "v": "q2"}]})
>>> m = Mission(rm, "F q2", start="q0")
>>> m.target, m.reached(1.0), m.target
('q1', 'q1', 'q2')
>>> m.block("q1", "q2", 2.0, "nav2 aborted the goal").prefix
('q1', 'd')
>>> [m.reached(3.0), m.reached(4.0)], m.done
(['d', 'q2'], True)
"""

from __future__ import annotations

import dataclasses
import time
from typing import Sequence

from planner.errors import NoPlanError, PlannerError
from planner.ltl import TRUE, Formula, parse, progress
from planner.ltl.monitor import ConjunctStatus, conjunct_progress
from planner.mission import plan_mission
from planner.plan import Plan
from planner.replan import Replan
from planner.roadmap import Roadmap


def edge_key(u: str, v: str) -> tuple[str, str]:
    """An undirected edge as (u, v) with u ≤ v."""
    return (u, v) if u <= v else (v, u)


class Mission:
    """The word, the formula left, the blocked edges, the plan and the nodes still to drive."""

    def __init__(self, roadmap: Roadmap, formula: str | Formula, *, start: str | None = None,
                 sketches: Sequence = (), t: float = 0.0) -> None:
        self.roadmap = roadmap
        self.formula = parse(formula) if isinstance(formula, str) else formula
        self.sketches = tuple(sketches)
        self.nodes = {node.id: node for node in roadmap.nodes}
        start = roadmap.start if start is None else start
        if start not in self.nodes:
            raise PlannerError("robot", f"start {start!r}", "no such node in the roadmap")
        self.edges = {edge_key(e.u, e.v) for e in roadmap.edges}
        self.word: list[str] = []
        self.times: list[float] = []
        self.left: list[Formula] = [self.formula]
        self.closed: dict[tuple[str, str], float] = {}
        self.replans: list[Replan] = []
        self.plan: Plan | None = None
        self.route: list[str] = []
        """The nodes still to drive, the next target first (one more round of the suffix is
        added whenever the last is reached)."""
        self._enter(start, t)
        self.replan("start", t)

    def begin(self, t: float) -> None:
        """Set the start to the robot's clock ``t`` (its first pose), before any node is reached."""
        if len(self.word) != 1:
            raise PlannerError("robot", "begin", "the run has already begun")
        self.times[0] = t
        self.replans = [dataclasses.replace(r, time=t) for r in self.replans]

    @property
    def here(self) -> str:
        """The node last entered."""
        return self.word[-1]

    @property
    def target(self) -> str | None:
        """The node to drive to next, or None when the robot holds (no plan, or it stays)."""
        return self.route[0] if self.route else None

    @property
    def done(self) -> bool:
        """What is left to do is ``true``: every continuation satisfies the formula."""
        return self.left[-1] == TRUE

    @property
    def stopped(self) -> str | None:
        """Why the robot holds (the last replan found no plan), else None."""
        return self.replans[-1].stopped if self.replans else None

    def _enter(self, node: str, t: float) -> None:
        self.word.append(node)
        self.times.append(t)
        self.left.append(progress(self.left[-1], frozenset(self.nodes[node].props)))

    def reached(self, t: float) -> str:
        """The robot has reached :attr:`target`: it is the next letter of the word. Returns it."""
        if not self.route:
            raise PlannerError("robot", "reached", "there is no target to reach")
        node = self.route.pop(0)
        self._enter(node, t)
        if not self.route and self.plan is not None and len(self.plan.suffix) > 1:
            self.route = list(self.plan.suffix[1:]) + [self.plan.suffix[0]]
        return node

    def leg(self) -> tuple[str, str] | None:
        """The edge being driven (u ≤ v), if the target is another node."""
        target = self.target
        return edge_key(self.here, target) if target is not None and target != self.here else None

    def block(self, u: str, v: str, t: float, why: str) -> Replan:
        """Edge u–v cannot be driven (``why``): close it and replan from the node last entered."""
        key = edge_key(u, v)
        if key not in self.edges:
            raise PlannerError("robot", f"edge {u},{v}", "no such edge in the roadmap")
        self.closed.setdefault(key, t)
        return self.replan(f"{u}–{v} taken as closed: {why}", t)

    def unblock(self, u: str, v: str, t: float) -> Replan:
        """Edge u–v is open again: replan from the node last entered."""
        self.closed.pop(edge_key(u, v), None)
        return self.replan(f"{u}–{v} opened", t)

    def replan(self, reason: str, t: float) -> Replan:
        """Plan what is left from the node last entered on the open roadmap, or hold there."""
        clock = time.perf_counter()
        node, consumed = self.here, len(self.word) - 1
        roadmap = self.roadmap.model_copy(update={
            "edges": tuple(e for e in self.roadmap.edges if edge_key(e.u, e.v) not in self.closed),
            "start": node})
        try:
            plan = plan_mission(roadmap, self.left[consumed], list(self.sketches), start=node)
        except NoPlanError as error:
            self.plan, self.route = None, []
            closures = ", ".join(f"{a}–{b}" for a, b in sorted(self.closed))
            replan = Replan(t, reason, (time.perf_counter() - clock) * 1e3, node, str(self.left[consumed]),
                            stopped=error.why + (f" (closed: {closures})" if closures else ""))
        else:
            self.plan = plan
            self.route = plan.run()[1:] + [plan.suffix[0]] if len(plan.suffix) > 1 else plan.run()[1:]
            replan = Replan(t, reason, (time.perf_counter() - clock) * 1e3, node, str(self.left[consumed]),
                            tuple(plan.prefix), tuple(plan.suffix), plan.cost.total)
        self.replans.append(replan)
        return replan

    def monitor(self) -> list[ConjunctStatus]:
        """Each top-level conjunct of the formula on the word so far."""
        return conjunct_progress(self.formula, [self.nodes[n].props for n in self.word], self.times)
