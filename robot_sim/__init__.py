"""The simulated TurtleBot: pymunk physics drives a plan on the map (docs/design/algorithms.md §7).

``simulate(roadmap, plan, robot=TurtleBot(), occupancy_map=…, loops=…, seed=…)`` returns a
:class:`Run` (which keeps its robot); :class:`Simulation` is the same run one step at a time.
``execute(roadmap, formula, events=…)`` drives a mission live and replans when doors close,
boxes appear or the robot is pushed (:class:`LiveRun` is its stepping API; what to drive after
each event is decided by :func:`planner.planning.replan.replan`).
"""

from robot_sim.live import BlockEdge, Execution, LiveRun, Obstacle, Push, Replan, UnblockEdge, execute
from robot_sim.monitor import Verdict, check_word
from robot_sim.robot import TurtleBot
from robot_sim.run import Run, Simulation, simulate

__all__ = ["BlockEdge", "Execution", "LiveRun", "Obstacle", "Push", "Replan", "Run", "Simulation", "TurtleBot",
           "UnblockEdge", "Verdict", "check_word", "execute", "simulate"]
