"""A mission driven by a robot we do not simulate: the word, what is left to do, and the plan
to drive, replanned by :func:`planner.planning.replan.replan` (docs/ros.md, "The real robot";
docs/live.md, "The replanning function"; docs/design/algorithms.md §7).

The robot's pose comes from outside (nav2 through rosbridge); :class:`Mission` is told when it
reaches the node it was sent to (:meth:`Mission.reached`) and when it cannot drive on to it
(:meth:`Mission.stuck`: nav2 aborted the goal, or the robot made no progress), which is a
:class:`planner.planning.events.Stuck` event: the planner takes the leg as a closed door and plans what
is left from the node last entered. With no plan the robot is held at the node last entered
and the replan says why; opening an edge (:meth:`Mission.unblock`, an
:class:`planner.planning.events.UnblockEdge`) replans and resumes. The planner's plain data are kept
here: :attr:`Mission.spec`, :attr:`Mission.progress` and :attr:`Mission.world`.

>>> from planner.roadmap import Roadmap
>>> rm = Roadmap.model_validate({"nodes": [{"id": f"q{i}", "x": i, "y": 0} for i in range(3)] +
...     [{"id": "d", "x": 1, "y": 1}], "edges": [{"u": "q0", "v": "q1"}, {"u": "q1", "v": "q2"},
...     {"u": "q1", "v": "d"}, {"u": "d", "v": "q2"}]})
>>> m = Mission(rm, "F q2", start="q0")
>>> m.target, m.reached(1.0), m.target
('q1', 'q1', 'q2')
>>> m.stuck(2.0, "nav2 aborted the goal").prefix
('q1', 'd')
>>> [m.reached(3.0), m.reached(4.0)], m.done
(['d', 'q2'], True)
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Sequence

from planner.errors import PlannerError
from planner.planning.events import Stuck, UnblockEdge
from planner.ltl import TRUE, Formula
from planner.ltl.monitor import ConjunctStatus
from planner.planning.plan import Plan
from planner.planning.replan import Mission as Specification
from planner.planning.replan import Progress, Replan, Where, World, replan
from planner.roadmap import Roadmap


class Mission:
    """The word, the formula left, the closed edges, the plan and the nodes still to drive."""

    def __init__(self, roadmap: Roadmap, formula: str | Formula, *, start: str | None = None,
                 sketches: Sequence = (), t: float = 0.0) -> None:
        self.roadmap = roadmap
        self.spec = Specification(roadmap, formula, sketches)
        self.nodes = {node.id: node for node in roadmap.nodes}
        start = roadmap.start if start is None else start
        if start not in self.nodes:
            raise PlannerError("robot", f"start {start!r}", "no such node in the roadmap")
        self.progress = self._started(start, t)
        self.world = World()
        self.replans: list[Replan] = []
        self.plan: Plan | None = None
        self.route: list[str] = []
        """The nodes still to drive, the next target first (one more round of the suffix is
        added whenever the last is reached)."""
        self._replan(None, t)

    def _started(self, start: str, t: float) -> Progress:
        return Progress.begin(self.spec.formula).enter(start, frozenset(self.nodes[start].props), t)

    def begin(self, t: float) -> None:
        """Set the start to the robot's clock ``t`` (its first pose), before any node is reached."""
        if len(self.word) != 1:
            raise PlannerError("robot", "begin", "the run has already begun")
        self.progress = self._started(self.here, t)
        self.replans = [dataclasses.replace(r, time=t) for r in self.replans]

    @property
    def formula(self) -> Formula:
        """The specification."""
        return self.spec.formula

    @property
    def word(self) -> tuple[str, ...]:
        """The nodes entered, the start first."""
        return self.progress.word

    @property
    def closed(self) -> Mapping[tuple[str, str], float]:
        """The edges taken as closed (u ≤ v) → when."""
        return self.world.closed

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
        return self.progress.left[-1] == TRUE

    @property
    def stopped(self) -> str | None:
        """Why the robot holds (the last replan found no plan), else None."""
        return self.replans[-1].stopped if self.replans else None

    def reached(self, t: float) -> str:
        """The robot has reached :attr:`target`: it is the next letter of the word. Returns it."""
        if not self.route:
            raise PlannerError("robot", "reached", "there is no target to reach")
        node = self.route.pop(0)
        self.progress = self.progress.enter(node, frozenset(self.nodes[node].props), t)
        if not self.route and self.plan is not None and len(self.plan.suffix) > 1:
            self.route = list(self.plan.suffix[1:]) + [self.plan.suffix[0]]
        return node

    def stuck(self, t: float, why: str) -> Replan:
        """The robot cannot drive on to :attr:`target` (``why``): the planner takes the leg as
        closed and plans from the node last entered."""
        if self.target is None:
            raise PlannerError("robot", "stuck", "there is no target to drive to")
        return self._replan(Stuck(t, self.target, why), t)

    def unblock(self, u: str, v: str, t: float) -> Replan:
        """Edge u–v is open again: replan."""
        return self._replan(UnblockEdge(t, u, v), t)

    def _replan(self, event: Stuck | UnblockEdge | None, t: float) -> Replan:
        """Replan on ``event`` (None: the start) with :func:`planner.planning.replan.replan` and drive the
        result: the plan's nodes not yet entered, or hold where the robot is."""
        target = self.target
        where = Where(target=target) if target is not None and target != self.here else Where()
        self.world, replanned = replan(self.spec, self.progress, self.world, where, event, t)
        self.replans.append(replanned)
        self.plan = replanned.plan
        if self.plan is None:
            self.route = []
        else:
            self.route = self.plan.run()[len(self.word) - replanned.read:]
            if len(self.plan.suffix) > 1:
                self.route.append(self.plan.suffix[0])
        return replanned

    def monitor(self) -> list[ConjunctStatus]:
        """Each top-level conjunct of the formula on the word so far."""
        return self.progress.monitor()
