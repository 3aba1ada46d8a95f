"""The simulated TurtleBot: pymunk physics drives a plan on the map (algorithms.md §7).

``simulate(roadmap, plan, occupancy_map=…, loops=…, seed=…)`` returns a :class:`Run`;
:class:`Simulation` is the same run one step at a time, for the browser.
"""

from robot_sim.monitor import Verdict, check_word
from robot_sim.robot import TurtleBot
from robot_sim.run import Run, Simulation, simulate

__all__ = ["Run", "Simulation", "TurtleBot", "Verdict", "check_word", "simulate"]
