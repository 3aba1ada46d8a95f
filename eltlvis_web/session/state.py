"""What the interface shows, as one immutable value: :class:`State` and its :class:`DrawnSketch` es.

>>> st = State()
>>> st.mode, st.angle_deg, st.plan
('roadmap', 30.0, None)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from planner.ltlvis import SpecGraph
from planner.planning.plan import Plan
from planner.roadmap import Roadmap
from planner.sketch import Match
from planner.team import TeamPlan
from robot_sim import Execution, Run
from robot_sim.team import TeamRun

MODES = ("roadmap", "sketch", "ltl")

Mode = Literal["roadmap", "sketch", "ltl"]
Point = tuple[float, float]
Selection = tuple[Literal["node"], str] | tuple[Literal["edge"], tuple[str, str]]
"""What is selected in LTL mode: a graph node by id, or an edge by its ends."""


@dataclass(frozen=True)
class DrawnSketch:
    """One sketched stroke (raw points, map metres) and its match on the current roadmap.

    ``match`` is the stroke's :class:`~planner.sketch.Match` (samples p^0, path, BMP nodes, CWPD), or
    ``None`` with ``error`` saying why when the stroke no longer matches the roadmap (e.g. after
    its nodes were deleted); such a sketch is kept but takes no part in planning. ``robot`` is the
    team robot the sketch is for (the Robots tab), ``""`` for none: Plan team gives each robot
    its own sketches (docs/team.md), Plan follows every sketch.
    """

    points: tuple[Point, ...]
    match: Match | None = None
    error: str = ""
    robot: str = ""


@dataclass(frozen=True)
class PatternPick:
    """The mission pattern the Patterns control is filling in, and the locations picked so far."""

    name: str
    times: int | None = None
    locations: tuple[str, ...] = ()


@dataclass(frozen=True)
class State:
    """Everything the interface shows, as one immutable value (one undo step each)."""

    map_path: str | None = None
    roadmap: Roadmap = field(default_factory=Roadmap)
    mode: Mode = "roadmap"
    selected: str | None = None
    """The roadmap node selected in Roadmap mode (drawn green, its neighbours red)."""
    sketches: tuple[DrawnSketch, ...] = ()
    distance: float | None = None
    """d_m, the sample spacing in metres; ``None`` means half the median edge length."""
    angle_deg: float = 30.0
    """θ_m, the heading change that keeps a sample."""
    spec: SpecGraph | None = None
    """The LTLvis graph (:class:`planner.ltlvis.SpecGraph`); ``None`` until the first edit."""
    spec_auto: bool = True
    """The graph is still the default one built from the sketches (no hand edit yet)."""
    spec_selected: Selection | None = None
    """``("node", id)`` or ``("edge", index)`` in LTL mode."""
    formula_text: str = ""
    """A formula typed by hand; when not empty it replaces the graph's formula."""
    pattern_pick: PatternPick | None = None
    """The pattern the next clicks on roadmap nodes in LTL mode go to (the Patterns control)."""
    plan: Plan | None = None
    run: Run | None = None
    """The robot's simulated run of ``plan`` (:class:`robot_sim.Run`)."""
    execution: Execution | None = None
    """The last live run, driven again headless (:class:`robot_sim.Execution`)."""
    robots: tuple[tuple[str, str], ...] = ()
    """The team: (robot name, start node), in the order they were placed."""
    robot_pick: bool = False
    """Clicks on roadmap nodes place or take away robots (the Robots tab)."""
    team_mode: Literal["mission", "tasks"] = "mission"
    """``"mission"``: the specification is shared out; ``"tasks"``: each robot's own formula."""
    team_tasks: tuple[tuple[str, str], ...] = ()
    """(robot name, formula) of the robots that have a task of their own."""
    team_plan: TeamPlan | None = None
    """The team's plan (:class:`planner.team.TeamPlan`)."""
    team_run: TeamRun | None = None
    """The team's simulated run (:class:`robot_sim.team.TeamRun`)."""
