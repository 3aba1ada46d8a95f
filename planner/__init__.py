"""The planner: everything that decides (E-LTLvis report, §"LTL Path Planning" onwards).

Pure Python + numpy. No interface, no physics. Rooms, one concept a module in each: ``ltl``
(formulas), ``buchi`` (LTL to Büchi), ``planning`` (the transition system, the product, lap
relations, the exact cheapest run, the plan, planning with sketches, ``plan_mission``, the live
replanning), ``sketch`` (sketches and best matching paths), ``maps`` (images, map_server YAML,
roadmap files, the way back), ``patterns``, ``team``, ``io`` (files and their limits). At the
root: ``roadmap`` (the roadmap file), ``ltlvis`` (the graphical language), ``geometry``,
``budget`` (size limits, deadlines, Cancel) and ``errors``, which every room uses.
``planner.plan_mission`` is imported on first use, so ``import planner.errors`` stays light.
"""

from typing import Any


def __getattr__(name: str) -> Any:
    if name == "plan_mission":
        from planner.planning.mission import plan_mission

        return plan_mission
    raise AttributeError(f"module 'planner' has no attribute {name!r}")
