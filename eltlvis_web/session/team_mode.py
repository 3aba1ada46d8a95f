"""The Robots tab's intents: robots on roadmap nodes, a team mission or a task each, the plan.

Mixed into :class:`~eltlvis_web.session.Session`. While :meth:`TeamIntents.arm_robots` is on, a
click on a roadmap node (any mode, see :meth:`~eltlvis_web.session.gestures.GestureIntents.click`)
puts a robot there, or takes away the robot that stands there. In ``"mission"`` mode the
session's specification (the LTLvis graph or the typed formula) is the team mission, shared out
by :func:`planner.team.plan_team`; in ``"tasks"`` mode each robot has its own formula, typed or
the LTLvis graph's (:meth:`TeamIntents.use_graph_for_robot`). A sketch can be given to a robot
(:meth:`TeamIntents.assign_sketch`): Plan team has each robot follow its own sketches, and each
robot's plan reports them numbered as the session's sketches. Robots are named ``r1``, ``r2``, …
(docs/team.md).

>>> from eltlvis_web.session import Session
>>> s = Session()
>>> nodes = [s.add_node(float(x), 0.0) for x in range(4)]
>>> for u, v in zip(nodes, nodes[1:]):
...     s.add_edge(u, v)
>>> s.add_robot("q0"), s.add_robot("q3")
('r1', 'r2')
>>> s.set_formula("G F q1 & G F q2")
>>> s.plan_team().allocation
{'G F q1': 'r1', 'G F q2': 'r2'}
>>> s.sketch([[0.0, 0.1], [0.5, 0.1], [1.0, 0.0]])
Sketch(...)
>>> s.assign_sketch(0, "r1")
>>> [(r.index, r.status) for r in s.plan_team().plans["r1"].sketches]
[(0, 'followed')]
"""

from __future__ import annotations

from dataclasses import replace
from typing import Literal

from planner.errors import SketchError, SpecError
from planner.ltl import parse
from planner.ltlvis import to_formula
from planner.team import TeamPlan, plan_team
from robot_sim.team import TeamRun, simulate_team

from eltlvis_web.session.intents import IntentMachine, SessionError, action

MAX_ROBOTS = 10
"""The most robots the Robots tab places."""


class TeamIntents(IntentMachine):
    """The team intents of a :class:`~eltlvis_web.session.Session`."""

    @action
    def arm_robots(self, on: bool) -> None:
        """Whether clicks on roadmap nodes place (or take away) robots."""
        if not isinstance(on, bool):
            raise SessionError("robots", "on", f"true or false, got {on!r}")
        self._set(robot_pick=on)

    @action
    def add_robot(self, node: str) -> str:
        """Put a new robot on roadmap node ``node``; returns its name."""
        st = self._state
        st.roadmap.node(node)
        if any(at == node for _, at in st.robots):
            raise SessionError("robots", node, "a robot already stands there")
        if len(st.robots) >= MAX_ROBOTS:
            raise SessionError("robots", node, f"a team has at most {MAX_ROBOTS} robots here")
        taken = {name for name, _ in st.robots}
        name = next(f"r{i}" for i in range(1, MAX_ROBOTS + 2) if f"r{i}" not in taken)
        self._set(robots=st.robots + ((name, node),))
        return name

    @action
    def remove_robot(self, name: str) -> None:
        """Take robot ``name`` (and its task) away."""
        st = self._state
        if name not in dict(st.robots):
            raise SessionError("robots", repr(name), "no such robot")
        self._set(robots=tuple(r for r in st.robots if r[0] != name),
                  team_tasks=tuple(t for t in st.team_tasks if t[0] != name))

    @action
    def set_team_mode(self, mode: Literal["mission", "tasks"]) -> None:
        """``"mission"``: the specification is shared out; ``"tasks"``: each robot's own formula."""
        if mode not in ("mission", "tasks"):
            raise SessionError("team mode", repr(mode), "'mission' or 'tasks'")
        self._set(team_mode=mode)

    @action
    def set_robot_task(self, name: str, formula: str) -> None:
        """Robot ``name``'s own formula in ``"tasks"`` mode (empty: it stays where it is)."""
        if name not in dict(self._state.robots):
            raise SessionError("robots", repr(name), "no such robot")
        if not isinstance(formula, str):
            raise SessionError("robot task", name, f"a formula as text, got {formula!r}")
        if formula.strip():
            parse(formula)
        tasks = tuple(t for t in self._state.team_tasks if t[0] != name)
        self._set(team_tasks=tasks + ((name, formula.strip()),) if formula.strip() else tasks)

    @action
    def use_graph_for_robot(self, name: str) -> str:
        """Robot ``name``'s own formula is the LTLvis graph's (as it reads now); returns it."""
        st = self._state
        if name not in dict(st.robots):
            raise SessionError("robots", repr(name), "no such robot")
        if st.spec is None or not st.spec.nodes:
            raise SpecError("robot task", name, "there is no LTLvis graph yet: build one in LTL mode")
        formula = to_formula(st.spec)
        self._set(team_tasks=tuple(t for t in st.team_tasks if t[0] != name) + ((name, formula),))
        return formula

    @action
    def assign_sketch(self, index: int, robot: str) -> None:
        """Sketch number ``index`` (0-based) is for team robot ``robot`` (``""``: for none)."""
        sketches = self._state.sketches
        if not (isinstance(index, int) and 0 <= index < len(sketches)):
            raise SketchError("sketch", f"number {index!r}", f"no such sketch (there are {len(sketches)})")
        if robot and robot not in dict(self._state.robots):
            raise SessionError("robots", repr(robot), "no such robot")
        if sketches[index].robot != robot:
            given = replace(sketches[index], robot=robot)
            self._set(sketches=sketches[:index] + (given,) + sketches[index + 1 :])

    @action
    def plan_team(self) -> TeamPlan:
        """Plan the team: the mission shared out, or each robot's task (docs/team.md), each robot
        following the sketches given to it. A robot plan's sketch reports are numbered as the
        session's sketches (``plans[r].sketches[k].index`` is the position in ``state.sketches``);
        a sketch that no longer matches the roadmap takes no part."""
        st = self._state
        if not st.robots:
            raise SessionError("robots", "", "place robots first: turn on 'click nodes to place robots'")
        robots = dict(st.robots)
        owned: dict[str, list[int]] = {}
        for i, sk in enumerate(st.sketches):
            if sk.robot and sk.match is not None:
                owned.setdefault(sk.robot, []).append(i)
        sketches = {r: [st.sketches[i].match for i in idx] for r, idx in owned.items()}
        if st.team_mode == "tasks":
            made = plan_team(st.roadmap, robots, tasks=dict(st.team_tasks), sketches=sketches)
        else:
            formula = self.formula  # type: ignore[attr-defined]
            if not formula:
                raise SpecError("team mission", "", "there is no specification yet: build a graph or type a formula")
            made = plan_team(st.roadmap, robots, formula=formula, sketches=sketches)
        plans = {r: p.model_copy(update={"sketches": [s.model_copy(update={"index": owned[r][s.index]})
                                                      for s in p.sketches]})
                 for r, p in made.plans.items()}
        made = made.model_copy(update={"plans": plans})
        self._set(team_plan=made, team_run=None)
        return made

    @action
    def simulate_team(self, loops: int = 1, seed: int = 0) -> TeamRun:
        """Drive every robot's plan together on the map (each loop ``loops`` times)."""
        st = self._state
        if st.team_plan is None:
            raise SessionError("run robots", "", "there is no team plan yet: press Plan team first")
        run = simulate_team(st.roadmap, st.team_plan, loops=loops, seed=seed, segments=self.walls())  # type: ignore[attr-defined]
        self._set(team_run=run)
        return run
