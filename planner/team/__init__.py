"""A team of robots: a mission shared out (:mod:`~planner.team.allocate`), its rules and tasks
(:mod:`~planner.team.mission`), plans per robot (:mod:`~planner.team.plan`) and a schedule on
which the robots never meet (:mod:`~planner.team.schedule`). The design is in docs/team.md."""

from planner.team.allocate import Allocation, allocate
from planner.team.mission import is_rule, split_mission
from planner.team.plan import TeamCost, TeamPlan, plan_team, schedule_team
from planner.team.schedule import DEFAULT_SEPARATION, Conflicts, Schedule, Timing, dependencies, execution, prioritised, schedule

__all__ = [
    "DEFAULT_SEPARATION",
    "Allocation",
    "Conflicts",
    "Schedule",
    "TeamCost",
    "TeamPlan",
    "Timing",
    "allocate",
    "dependencies",
    "execution",
    "is_rule",
    "plan_team",
    "prioritised",
    "schedule",
    "schedule_team",
    "split_mission",
]
