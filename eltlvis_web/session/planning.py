"""Plan and Run robot's update functions: the cheapest run of the specification, and the robot driving it.

Each is an update ``f(st, world, **arguments) -> Step`` (:mod:`~eltlvis_web.session.step`). The
specification is the typed formula, else the LTLvis graph's (:func:`~eltlvis_web.session.derive.spec_formula`);
the roadmap is planned on without the nodes and edges that break its clearance on ``world.map``
(each left out is a notice, also when no plan can be made: the step then ends in
:class:`~eltlvis_web.session.step.Fail`).

>>> from eltlvis_web.session.ltl_mode import set_formula
>>> from eltlvis_web.session.roadmap_mode import add_edge, add_node
>>> world = World()
>>> st = add_node(add_node(State(), world, 0.0, 0.0).state, world, 1.0, 0.0).state
>>> st = set_formula(add_edge(st, world, "q0", "q1").state, world, "F q1").state
>>> step = plan(st, world); step.result.prefix, step.state.plan is step.result
(['q0'], True)
>>> simulate(step.state, world).result.reached
('q0', 'q1', 'q1')
"""

from __future__ import annotations

from planner.errors import PlannerError, SpecError
from planner.maps.clearance import for_planning, keeps_to
from planner.planning.mission import plan_mission
from planner.planning.plan import Plan
from robot_sim import Run
from robot_sim import simulate as drive

from eltlvis_web.session.derive import spec_formula
from eltlvis_web.session.intents import SessionError
from eltlvis_web.session.state import State
from eltlvis_web.session.step import Fail, Notice, Step, World, edit


def plan(st: State, world: World) -> Step[Plan]:
    """Compute the cheapest run that satisfies the specification, following the sketches.

    Only the sketches that match the roadmap take part; the plan's sketch reports are
    numbered as the session's sketches (``Plan.sketches[k].index`` is the position in
    ``state.sketches``, so the panel's "Sketch k" is the k-th sketch in the list)."""
    formula, why = spec_formula(st)
    if not formula:
        raise SpecError(
            "specification", "", why or "there is none yet: sketch a path, build a graph in LTL mode or type a formula"
        )
    roadmap, notes = for_planning(st.roadmap, world.map)
    # a sketch whose match drives a node or edge left out of planning is left out too
    matches = [sk.match if sk.match is not None and keeps_to(sk.match.nodes, roadmap) else None
               for sk in st.sketches]
    notices = tuple(Notice(note) for note in notes)
    try:
        made = plan_mission(roadmap, formula, matches, distance=st.distance, angle_deg=st.angle_deg)
    except PlannerError as exc:
        return Step(st, notices + (Fail(exc),))
    return Step(edit(st, world, plan=made, run=None), notices, made)


def simulate(st: State, world: World, loops: int = 1, seed: int = 0) -> Step[Run]:
    """Drive the plan with the simulated TurtleBot (prefix, then the suffix ``loops`` times)
    among the map's walls."""
    if st.plan is None:
        raise SessionError("run robot", "", "there is no plan yet: press Plan first")
    run = drive(st.roadmap, st.plan, loops=loops, seed=seed, segments=world.segments())
    return Step(edit(st, world, run=run), result=run)


UPDATES = (plan, simulate)
"""Plan and Run robot's intents."""
