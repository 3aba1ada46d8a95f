"""The Robots tab: place a team on the roadmap, share a mission out or give each robot a task
(typed, or the LTLvis graph), give sketches to robots, plan the team, and watch every robot
drive in its colour.

Like the rest of the panel it holds no state: the team is the session's ``robots``,
``team_mode``, ``team_tasks``, each sketch's ``robot``, ``team_plan`` and ``team_run``
(:mod:`eltlvis_web.session.team_mode`). Robots are drawn in the colours of the exported picture
(:data:`eltlvis_web.picture.TEAM`): a ring on each start node, its sketches' strokes, each
robot's plan, and during **Run robots** each robot's disc and trail, played back at the panel's
speed. After **Plan team** each robot lists its sketches' reports as the Plan & run tab does.

>>> from eltlvis_web.session import Session
>>> s = Session()
>>> s.add_node(0.0, 0.0), s.add_node(1.0, 0.0)
('q0', 'q1')
>>> s.add_edge("q0", "q1"); s.add_robot("q0"); s.sketch([[0.0, 0.1], [1.0, 0.1]])
'r1'
Sketch(...)
>>> s.assign_sketch(0, "r1"); s.set_formula("F q1"); _ = s.plan_team()
>>> print(team_text(s).splitlines()[1])
    - Sketch 1: **followed**
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
import viser

from eltlvis_web import scene as S
from eltlvis_web.markup import as_text, code
from eltlvis_web.panel import from_user, sketch_report
from eltlvis_web.picture import TEAM
from eltlvis_web.scene import SceneView, plan_walks, polyline
from eltlvis_web.session import Session
from eltlvis_web.ticker import Ticker

Act = Callable[..., Any]
MODES = {"mission": "Team mission (the specification, shared out)", "tasks": "A task per robot"}
NONE = "-"


def _set(handle: Any, **values: Any) -> None:
    for key, value in values.items():
        if getattr(handle, key) != value:
            setattr(handle, key, value)


def colour(index: int) -> tuple[int, int, int]:
    """The colour of the team's ``index``-th robot (the picture's)."""
    return TEAM[index % len(TEAM)]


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


class TeamControl:
    """The widgets of the Robots tab (made inside the caller's tab) and the team's drawing on the map."""

    def __init__(self, server: viser.ViserServer, session: Session, view: SceneView,
                 drawn: Callable[[float], float]) -> None:
        self.server = server
        self.session = session
        self.view = view
        self.drawn = drawn
        """A robot's radius → its radius on the map (at least a few pixels at the current zoom)."""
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
        self.t = 0.0
        self.playing = False
        self._clock = Ticker("eltlvis-team", self._tick)

    def bind(self, act: Act, speed: Callable[[], float]) -> None:
        """Connect the widgets to the session (``speed()``: the panel's playback speed factor)."""
        s, user = self.session, from_user
        self.speed = speed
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
        _set(self.sketch_robot, value=(sketches[k].robot or NONE) if k is not None and k < len(sketches) else NONE,
             disabled=k is None)

    def refresh(self, changed: frozenset[str]) -> None:
        """Show what changed (``changed`` as the session's events name it)."""
        st = self.session.state
        if changed & {"robot_pick"}:
            _set(self.place, value=st.robot_pick)
        if changed & {"robots", "team_mode", "team_tasks", "team_plan", "team_run", "roadmap", "map", "sketches"}:
            _set(self.team, content=team_text(self.session))
            _set(self.mode, value=MODES[st.team_mode])
            names = tuple(name for name, _ in st.robots) or (NONE,)
            _set(self.robot, options=names)
            if self.robot.value not in names:
                _set(self.robot, value=names[0])
            _set(self.task, value=dict(st.team_tasks).get(self.robot.value, ""), disabled=st.team_mode != "tasks")
            _set(self.set_task, disabled=st.team_mode != "tasks" or not st.robots)
            _set(self.run, disabled=st.team_plan is None)
            _set(self.graph_task, disabled=st.team_mode != "tasks" or not st.robots)
        if changed & {"robots", "sketches", "map"}:
            sketches = tuple(f"Sketch {i + 1}" for i in range(len(st.sketches))) or (NONE,)
            _set(self.sketch, options=sketches)
            if self.sketch.value not in sketches:
                _set(self.sketch, value=sketches[-1])
            _set(self.sketch_robot, options=(NONE,) + tuple(name for name, _ in st.robots))
            self.show_owner()
        if changed & {"robots", "team_plan", "roadmap", "map"}:
            self.draw_team()
        if "team_run" in changed:
            self.reset(play=st.team_run is not None)

    def draw_team(self) -> None:
        """A ring on each robot's start and each robot's plan (its detour once a run took one), in its colour."""
        st = self.session.state
        where = {n.id: (n.x, n.y) for n in st.roadmap.nodes}
        starts = [(i, where[node]) for i, (_, node) in enumerate(st.robots) if node in where]
        r = self.session.node_radius
        self.view.discs("/team/starts", np.array([xy for _, xy in starts], dtype=np.float32).reshape(-1, 2),
                        np.array([colour(i) for i, _ in starts], dtype=np.uint8).reshape(-1, 3), 2.2 * r,
                        S.LEVEL["nodes"] - 0.0005, shape="ring")
        plans = st.team_plan.plans if st.team_plan is not None else {}
        if st.team_run is not None:
            plans = {**plans, **st.team_run.detours}
        for i, (name, _) in enumerate(st.robots):
            plan = plans.get(name)
            if plan is None:
                self.view.clear(f"/team/plan/{name}")
                continue
            prefix, loop = plan_walks(st.roadmap, plan.prefix, plan.suffix)
            shift = (i % 3 - 1) * 0.35 * r
            segs = [polyline([(x + shift, y + shift) for x, y in walk], S.LEVEL["plan"]) for walk in (prefix, loop)
                    if len(walk) >= 2]
            self.view.segments(f"/team/plan/{name}", np.concatenate(segs) if segs else np.zeros((0, 2, 3)),
                               colour(i), 0.5 * r)
        for name in {n.split("/")[-1] for n in self.view.lines if n.startswith("/team/plan/")} - set(plans):
            self.view.clear(f"/team/plan/{name}")

    # ------------------------------------------------------------------ playback

    def reset(self, play: bool) -> None:
        """Start the team's run from its beginning (and play it when ``play``)."""
        self.t = 0.0
        self.playing = play
        self.draw_robots()
        if play:
            self._clock.start()

    def close(self) -> None:
        """Stop the playback thread."""
        self._clock.close()

    def _tick(self, dt: float) -> None:
        run = self.session.state.team_run
        if self.playing and run is not None:
            self.t = min(self.t + dt * self.speed(), run.duration)
            self.draw_robots()
            self.playing = self.t < run.duration

    def draw_robots(self) -> None:
        """Each robot's disc at the playback time, and its trail so far."""
        run = self.session.state.team_run
        names = [name for name, _ in self.session.state.robots]
        if run is None:
            self.view.discs("/team/robots", np.zeros((0, 2)), np.zeros((0, 3)), 0.1, S.LEVEL["robot"])
            for name in names:
                self.view.clear(f"/team/trail/{name}")
            return
        poses, colours = [], []
        with self.server.atomic():
            for i, name in enumerate(names):
                if name not in run.runs:
                    continue
                traj = run.runs[name].trajectory
                k = max(0, min(int(np.searchsorted(traj[:, 0], self.t, side="right")) - 1, len(traj) - 1))
                poses.append(traj[k, 1:3])
                colours.append(colour(i))
                trail = traj[: k + 1 : max(1, k // 400), 1:3]
                if len(trail) >= 2:
                    self.view.segments(f"/team/trail/{name}", polyline(trail, S.LEVEL["robot"] - 0.005), colour(i),
                                       run.robot.radius * 0.15)
            self.view.discs("/team/robots", np.array(poses, dtype=np.float32).reshape(-1, 2),
                            np.array(colours, dtype=np.uint8).reshape(-1, 3), self.drawn(run.robot.radius),
                            S.LEVEL["robot"])
