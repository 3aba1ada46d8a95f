"""The Robots tab's update functions: robots on roadmap nodes, a team mission or a task each, the plan.

Each is an update ``f(st, world, **arguments) -> Step`` (:mod:`~eltlvis_web.session.step`). While
:func:`arm_robots` is on, a click on a roadmap node (any mode, see
:func:`~eltlvis_web.session.gestures.click`) puts a robot there, or takes away the robot that
stands there. In ``"mission"`` mode the session's specification (the LTLvis graph or the typed
formula) is the team mission, shared out by :func:`planner.team.plan_team`; in ``"tasks"`` mode
each robot has its own formula, typed or the LTLvis graph's (:func:`use_graph_for_robot`). A
sketch can be given to a robot (:func:`assign_sketch`): Plan team has each robot follow its own
sketches, and each robot's plan reports them numbered as the session's sketches. Robots are named
``r1``, ``r2``, … (docs/team.md).

>>> from eltlvis_web.session.ltl_mode import set_formula
>>> from eltlvis_web.session.roadmap_mode import add_edge, add_node
>>> world, st = World(), State()
>>> for x in range(4):
...     st = add_node(st, world, float(x), 0.0).state
>>> for u, v in [("q0", "q1"), ("q1", "q2"), ("q2", "q3")]:
...     st = add_edge(st, world, u, v).state
>>> st = add_robot(add_robot(st, world, "q0").state, world, "q3").state
>>> st = set_formula(st, world, "G F q1 & G F q2").state
>>> plan_team(st, world).result.allocation
{'G F q1': 'r1', 'G F q2': 'r2'}
"""

from __future__ import annotations

from dataclasses import replace
from typing import Literal

from planner.errors import SketchError, SpecError
from planner.ltl import parse
from planner.ltlvis import to_formula
from planner.team import TeamPlan
from planner.team import plan_team as share_out
from planner.team import schedule_team
from robot_sim.run import check_loops
from robot_sim.team import TeamRun
from robot_sim.team import simulate_team as drive_team

from eltlvis_web.session.derive import spec_formula
from eltlvis_web.session.intents import SessionError
from eltlvis_web.session.state import State
from eltlvis_web.session.step import Step, World, edit

MAX_ROBOTS = 10
"""The most robots the Robots tab places."""


def arm_robots(st: State, world: World, on: bool) -> Step[None]:
    """Whether clicks on roadmap nodes place (or take away) robots."""
    if not isinstance(on, bool):
        raise SessionError("robots", "on", f"true or false, got {on!r}")
    return Step(edit(st, world, robot_pick=on))


def add_robot(st: State, world: World, node: str) -> Step[str]:
    """Put a new robot on roadmap node ``node``; returns its name."""
    st.roadmap.node(node)
    if any(at == node for _, at in st.robots):
        raise SessionError("robots", node, "a robot already stands there")
    if len(st.robots) >= MAX_ROBOTS:
        raise SessionError("robots", node, f"a team has at most {MAX_ROBOTS} robots here")
    taken = {name for name, _ in st.robots}
    name = next(f"r{i}" for i in range(1, MAX_ROBOTS + 2) if f"r{i}" not in taken)
    return Step(edit(st, world, robots=st.robots + ((name, node),)), result=name)


def remove_robot(st: State, world: World, name: str) -> Step[None]:
    """Take robot ``name`` (and its task) away."""
    if name not in dict(st.robots):
        raise SessionError("robots", repr(name), "no such robot")
    return Step(edit(st, world, robots=tuple(r for r in st.robots if r[0] != name),
                     team_tasks=tuple(t for t in st.team_tasks if t[0] != name)))


def set_team_mode(st: State, world: World, mode: Literal["mission", "tasks"]) -> Step[None]:
    """``"mission"``: the specification is shared out; ``"tasks"``: each robot's own formula."""
    if mode not in ("mission", "tasks"):
        raise SessionError("team mode", repr(mode), "'mission' or 'tasks'")
    return Step(edit(st, world, team_mode=mode))


def set_robot_task(st: State, world: World, name: str, formula: str) -> Step[None]:
    """Robot ``name``'s own formula in ``"tasks"`` mode (empty: it stays where it is)."""
    if name not in dict(st.robots):
        raise SessionError("robots", repr(name), "no such robot")
    if not isinstance(formula, str):
        raise SessionError("robot task", name, f"a formula as text, got {formula!r}")
    if formula.strip():
        parse(formula)
    tasks = tuple(t for t in st.team_tasks if t[0] != name)
    return Step(edit(st, world, team_tasks=tasks + ((name, formula.strip()),) if formula.strip() else tasks))


def use_graph_for_robot(st: State, world: World, name: str) -> Step[str]:
    """Robot ``name``'s own formula is the LTLvis graph's (as it reads now); returns it."""
    if name not in dict(st.robots):
        raise SessionError("robots", repr(name), "no such robot")
    if st.spec is None or not st.spec.nodes:
        raise SpecError("robot task", name, "there is no LTLvis graph yet: build one in LTL mode")
    formula = to_formula(st.spec)
    tasks = tuple(t for t in st.team_tasks if t[0] != name) + ((name, formula),)
    return Step(edit(st, world, team_tasks=tasks), result=formula)


def assign_sketch(st: State, world: World, index: int, robot: str) -> Step[None]:
    """Sketch number ``index`` (0-based) is for team robot ``robot`` (``""``: for none)."""
    sketches = st.sketches
    if not (isinstance(index, int) and 0 <= index < len(sketches)):
        raise SketchError("sketch", f"number {index!r}", f"no such sketch (there are {len(sketches)})")
    if robot and robot not in dict(st.robots):
        raise SessionError("robots", repr(robot), "no such robot")
    if sketches[index].robot == robot:
        return Step(st)
    given = replace(sketches[index], robot=robot)
    return Step(edit(st, world, sketches=sketches[:index] + (given,) + sketches[index + 1 :]))


def plan_team(st: State, world: World) -> Step[TeamPlan]:
    """Plan the team: the mission shared out, or each robot's task (docs/team.md), each robot
    following the sketches given to it. A robot plan's sketch reports are numbered as the
    session's sketches (``plans[r].sketches[k].index`` is the position in ``state.sketches``);
    a sketch that no longer matches the roadmap takes no part."""
    if not st.robots:
        raise SessionError("robots", "", "place robots first: turn on 'click nodes to place robots'")
    robots = dict(st.robots)
    owned: dict[str, list[int]] = {}
    for i, sk in enumerate(st.sketches):
        if sk.robot and sk.match is not None:
            owned.setdefault(sk.robot, []).append(i)
    sketches = {r: [st.sketches[i].match for i in idx] for r, idx in owned.items()}
    if st.team_mode == "tasks":
        made = share_out(st.roadmap, robots, tasks=dict(st.team_tasks), sketches=sketches)
    else:
        formula, _ = spec_formula(st)
        if not formula:
            raise SpecError("team mission", "", "there is no specification yet: build a graph or type a formula")
        made = share_out(st.roadmap, robots, formula=formula, sketches=sketches)
    plans = {r: p.model_copy(update={"sketches": [s.model_copy(update={"index": owned[r][s.index]})
                                                  for s in p.sketches]})
             for r, p in made.plans.items()}
    made = made.model_copy(update={"plans": plans})
    return Step(edit(st, world, team_plan=made, team_run=None), result=made)


def simulate_team(st: State, world: World, loops: int = 1, seed: int = 0) -> Step[TeamRun]:
    """Drive every robot's plan together on the map (each loop ``loops`` times)."""
    if st.team_plan is None:
        raise SessionError("run robots", "", "there is no team plan yet: press Plan team first")
    schedule = schedule_team(st.roadmap, st.team_plan, loops=check_loops(loops))
    run = drive_team(st.roadmap, st.team_plan, schedule, seed=seed, segments=world.segments())
    return Step(edit(st, world, team_run=run), result=run)


UPDATES = (arm_robots, add_robot, remove_robot, set_team_mode, set_robot_task, use_graph_for_robot, assign_sketch,
           plan_team, simulate_team)
"""The Robots tab's intents."""
