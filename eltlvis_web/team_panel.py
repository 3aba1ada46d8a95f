"""The Robots tab of the panel: place a team on the roadmap, share a mission out or give each
robot a task (typed, or the LTLvis graph), give sketches to robots, plan the team, and watch
every robot drive in its colour.

Like the rest of the panel it holds no state: the team is the session's ``robots``,
``team_mode``, ``team_tasks``, each sketch's ``robot``, ``team_plan`` and ``team_run``
(:mod:`eltlvis_web.session.team_mode`). The tab plays the team's run back (it is a
:class:`eltlvis_web.playback.TeamPlayer`, at the panel's speed); the team is drawn on the map by
:func:`eltlvis_web.layers.team_layer` and :func:`eltlvis_web.layers.team_run_layer` in the
colours of the exported picture. After **Plan team** each robot lists its sketches' reports as
the Plan & run tab does.

>>> from eltlvis_web.session import Session
>>> s = Session()
>>> s.add_node(0.0, 0.0), s.add_node(1.0, 0.0)
('q0', 'q1')
>>> s.add_edge("q0", "q1"); s.add_robot("q0"); s.sketch([[0.0, 0.1], [1.0, 0.1]])
'r1'
DrawnSketch(...)
>>> s.assign_sketch(0, "r1"); s.set_formula("F q1"); _ = s.plan_team()
>>> print(team_text(s).splitlines()[1])
    - Sketch 1: **followed**
"""

from __future__ import annotations

from typing import Any, Callable

import viser

from eltlvis_web.markup import as_text, code
from eltlvis_web.panel_text import from_user, set_values, sketch_report
from eltlvis_web.playback import TeamPlayer
from eltlvis_web.scene import SceneView
from eltlvis_web.session import Session

Act = Callable[..., Any]
MODES = {"mission": "Team mission (the specification, shared out)", "tasks": "A task per robot"}
NONE = "-"


def team_text(session: Session) -> str:
    """The team in words: each robot, where it starts, its share and cost; the run's result."""
    st = session.state
    if not st.robots:
        return "*No robots yet: tick the box above, then click roadmap nodes.*"
    plan, run = st.team_plan, st.team_run
    tasks = dict(st.team_tasks)
    lines = []
    for name, start in st.robots:
        text = f"**{as_text(name)}** at {as_text(start)}"
        if plan is not None and name in plan.plans:
            text += f": {code(plan.shares[name])}, cost {plan.plans[name].cost.total:.2f}"
        elif st.team_mode == "tasks":
            text += f": {code(tasks.get(name, 'stays'))}"
        if run is not None and name in run.detours:
            text += f"; took a detour to wait less, cost {run.detours[name].cost.total:.2f}"
        if run is not None and name in run.runs:
            text += f"; waited {run.runs[name].waited:.0f} s, {as_text(run.runs[name].verdict)}"
        lines.append(f"- {text}")
        if plan is not None and name in plan.plans:
            lines += [f"    - {sketch_report(report)}" for report in plan.plans[name].sketches]
        else:
            lines += [f"    - Sketch {i + 1}" for i, sk in enumerate(st.sketches) if sk.robot == name]
    if plan is not None:
        exact = "exact" if plan.cost.exact else f"heuristic, ≥ {plan.cost.lower_bound:.2f}"
        lines.append(f"\nTeam cost: max {plan.cost.max:.2f}, sum {plan.cost.sum:.2f} ({exact}).")
    if run is not None:
        lines.append(f"Run: {run.robot_contacts} contact(s) between robots, {run.wall_contacts} with walls, "
                     f"{'finished' if run.finished else 'not finished'} in {run.duration:.0f} s.")
    return "\n".join(lines)


class TeamControl(TeamPlayer):
    """The widgets of the Robots tab (made inside the caller's tab), which plays the team's run
    (``drawn``: a robot's radius → its radius on the map; ``speed()``: the panel's speed factor)."""

    def __init__(self, server: viser.ViserServer, session: Session, view: SceneView,
                 drawn: Callable[[float], float], speed: Callable[[], float]) -> None:
        super().__init__(session, view, drawn, speed)
        gui = server.gui
        self.place = gui.add_checkbox("Click nodes to place robots", False,
                                      hint="while ticked, a click on a roadmap node puts a robot there or takes it away")
        self.team = gui.add_markdown("")
        self.mode = gui.add_dropdown("Specification", tuple(MODES.values()),
                                     hint="share the LTL mode's specification out among the robots, or give each its own")
        self.robot = gui.add_dropdown("Robot", (NONE,))
        self.task = gui.add_text("Its task", "", hint="a formula for this robot alone, e.g. G F office1")
        self.set_task = gui.add_button("Set task")
        self.graph_task = gui.add_button("Task from the LTL graph",
                                         hint="this robot's task is the formula of the graph built in LTL mode, as it reads now")
        self.sketch = gui.add_dropdown("Sketch", (NONE,), hint="a sketch drawn in Sketch mode")
        self.sketch_robot = gui.add_dropdown("For robot", (NONE,),
                                             hint="the robot that follows this sketch when the team is planned (- for none)")
        self.plan = gui.add_button("Plan team", color="green",
                                   hint="share the tasks out so the slowest robot is as fast as it can be")
        self.rounds = gui.add_number("Rounds", 1, min=1, max=100, step=1, hint="how many times each robot drives its loop")
        self.run = gui.add_button("Run robots", color="blue")

    def bind(self, act: Act) -> None:
        """Connect the widgets to the session."""
        s, user = self.session, from_user
        by_text = {text: mode for mode, text in MODES.items()}
        self.place.on_update(user(lambda e: act(e.client, s.arm_robots, bool(self.place.value))))
        self.mode.on_update(user(lambda e: act(e.client, s.set_team_mode, by_text[self.mode.value])))
        self.set_task.on_click(user(lambda e: act(e.client, s.set_robot_task, self.robot.value, self.task.value)
                                    if self.robot.value != NONE else None))
        self.graph_task.on_click(user(lambda e: act(e.client, s.use_graph_for_robot, self.robot.value)
                                      if self.robot.value != NONE else None))
        self.sketch.on_update(user(lambda e: self.show_owner()))
        self.sketch_robot.on_update(user(lambda e: act(e.client, s.assign_sketch, self.picked(),
                                                       "" if self.sketch_robot.value == NONE else self.sketch_robot.value)
                                         if self.picked() is not None else None))
        self.plan.on_click(user(lambda e: act(e.client, s.plan_team)))
        self.run.on_click(user(lambda e: act(e.client, s.simulate_team, int(self.rounds.value))))

    # ------------------------------------------------------------------ showing the state

    def picked(self) -> int | None:
        """The index of the sketch picked in the tab, or ``None``."""
        return None if self.sketch.value == NONE else int(self.sketch.value.split()[1]) - 1

    def show_owner(self) -> None:
        """Show the picked sketch's robot in *For robot*."""
        k, sketches = self.picked(), self.session.state.sketches
        set_values(self.sketch_robot, value=(sketches[k].robot or NONE) if k is not None and k < len(sketches) else NONE,
             disabled=k is None)

    def refresh(self, changed: frozenset[str]) -> None:
        """Show what changed (``changed`` as the session's events name it)."""
        st = self.session.state
        if changed & {"robot_pick"}:
            set_values(self.place, value=st.robot_pick)
        if changed & {"robots", "team_mode", "team_tasks", "team_plan", "team_run", "roadmap", "map", "sketches"}:
            set_values(self.team, content=team_text(self.session))
            set_values(self.mode, value=MODES[st.team_mode])
            names = tuple(name for name, _ in st.robots) or (NONE,)
            set_values(self.robot, options=names)
            if self.robot.value not in names:
                set_values(self.robot, value=names[0])
            set_values(self.task, value=dict(st.team_tasks).get(self.robot.value, ""), disabled=st.team_mode != "tasks")
            set_values(self.set_task, disabled=st.team_mode != "tasks" or not st.robots)
            set_values(self.run, disabled=st.team_plan is None)
            set_values(self.graph_task, disabled=st.team_mode != "tasks" or not st.robots)
        if changed & {"robots", "sketches", "map"}:
            sketches = tuple(f"Sketch {i + 1}" for i in range(len(st.sketches))) or (NONE,)
            set_values(self.sketch, options=sketches)
            if self.sketch.value not in sketches:
                set_values(self.sketch, value=sketches[-1])
            set_values(self.sketch_robot, options=(NONE,) + tuple(name for name, _ in st.robots))
            self.show_owner()
