"""The simulated TurtleBot: a round differential-drive robot driven through pymunk (docs/design/algorithms.md §7).

The report's robot is a TurtleBot on an iRobot Create base: round, about 0.34 m across, wheels
about 0.26 m apart, at most 0.5 m/s and 2 rad/s. Here it is a dynamic pymunk disc pulled by a
kinematic *control body* through a pivot joint and a gear joint with bounded forces (pymunk's
"top-down friction" idiom): the control body moves exactly as the wheels ask, the robot
follows as far as the traction force allows, so a wall really stops it. Commands pass through
acceleration limits, are split into left and right wheel speeds, and each wheel slips a
little (a deterministic, seeded, slowly varying loss of speed), so runs look real yet repeat
exactly.

>>> space = pymunk.Space()
>>> bot = Robot(space, TurtleBot(), (0.0, 0.0, 0.0), np.random.default_rng(0))
>>> for _ in range(120):                     # 2 s at full throttle
...     bot.command(1.0, 0.0, 1 / 60)        # asks for more than the limit
...     bot.drive()
...     space.step(1 / 60)
>>> v, w = bot.velocity
>>> 0.45 < v <= 0.5, abs(w) < 0.2
(True, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

#: The collision type of the robot's disc (walls are :data:`robot_sim.world.WALL`).
ROBOT = 2


@dataclass(frozen=True)
class TurtleBot:
    """The robot's size and limits (SI units), the report's TurtleBot by default."""

    radius: float = 0.17
    mass: float = 4.0
    wheel_separation: float = 0.26
    max_speed: float = 0.5
    max_turn_rate: float = 2.0
    max_accel: float = 1.0
    max_turn_accel: float = 4.0
    #: Typical fraction of wheel speed lost to slip (the noise's scale).
    slip: float = 0.03
    #: Traction: the largest force (N) and torque (N·m) the wheels can exert.
    max_force: float = 40.0
    max_torque: float = 4.0


def wheel_speeds(v: float, w: float, separation: float) -> tuple[float, float]:
    """Left and right wheel speeds (m/s) of a differential drive going ``v`` m/s, turning ``w`` rad/s.

    >>> wheel_speeds(0.5, 1.0, 0.26)
    (0.37, 0.63)
    """
    half = w * separation / 2
    return v - half, v + half


def body_speeds(left: float, right: float, separation: float) -> tuple[float, float]:
    """The inverse of :func:`wheel_speeds`: ``(v, w)`` from the two wheel speeds.

    >>> v, w = body_speeds(0.37, 0.63, 0.26)
    >>> round(v, 9), round(w, 9)
    (0.5, 1.0)
    """
    return (left + right) / 2, (right - left) / separation


def _toward(current: float, target: float, step: float) -> float:
    return current + max(-step, min(step, target - current))


def _clamp(value: float, limit: float) -> float:
    return max(-limit, min(limit, value))


class Robot:
    """The TurtleBot in a pymunk space, starting at ``pose`` = (x, y, θ); ``rng`` drives the slip."""

    def __init__(self, space: pymunk.Space, params: TurtleBot, pose: tuple[float, float, float],
                 rng: np.random.Generator) -> None:
        self.params = params
        self.rng = rng
        self.body = pymunk.Body(params.mass, pymunk.moment_for_circle(params.mass, 0, params.radius))
        self.body.position = pose[0], pose[1]
        self.body.angle = pose[2]
        self.shape = pymunk.Circle(self.body, params.radius)
        self.shape.collision_type = ROBOT
        self.shape.friction = 0.5
        self.shape.elasticity = 0.0
        self.control = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self.control.position = self.body.position
        pivot = pymunk.PivotJoint(self.control, self.body, (0, 0), (0, 0))
        pivot.max_bias = 0
        pivot.max_force = params.max_force
        gear = pymunk.GearJoint(self.control, self.body, 0.0, 1.0)
        gear.max_bias = 0
        gear.max_force = params.max_torque
        space.add(self.body, self.shape, self.control, pivot, gear)
        #: The command after acceleration limits (what the wheels are asked for).
        self.v = 0.0
        self.w = 0.0
        self._slip = np.zeros(2)
        #: The wheels' command after slip, as body speeds (what the control body does).
        self.actual = (0.0, 0.0)

    @property
    def pose(self) -> tuple[float, float, float]:
        """(x, y, θ) in map metres and radians."""
        x, y = self.body.position
        return float(x), float(y), float(self.body.angle)

    @property
    def velocity(self) -> tuple[float, float]:
        """Measured forward speed (m/s, along the heading) and turn rate (rad/s)."""
        vx, vy = self.body.velocity
        theta = self.body.angle
        return float(vx * math.cos(theta) + vy * math.sin(theta)), float(self.body.angular_velocity)

    def command(self, v: float, w: float, dt: float) -> None:
        """Ask for ``v`` m/s and ``w`` rad/s for the next ``dt`` s: clamp, limit acceleration, slip."""
        p = self.params
        self.v = _toward(self.v, _clamp(v, p.max_speed), p.max_accel * dt)
        self.w = _toward(self.w, _clamp(w, p.max_turn_rate), p.max_turn_accel * dt)
        # slip: a first-order low-pass of white noise (time constant 0.5 s), a loss of speed only
        keep = math.exp(-dt / 0.5)
        self._slip = keep * self._slip + math.sqrt(1 - keep * keep) * self.rng.standard_normal(2)
        left, right = wheel_speeds(self.v, self.w, p.wheel_separation)
        factor = 1 - p.slip * np.abs(self._slip)
        v_act, w_act = body_speeds(left * factor[0], right * factor[1], p.wheel_separation)
        self.actual = (_clamp(v_act, p.max_speed), _clamp(w_act, p.max_turn_rate))

    def put_down(self, x: float, y: float) -> None:
        """Carry the robot to (x, y) and set it down at rest, heading as it was (a push)."""
        self.body.position = self.control.position = x, y
        self.body.velocity = self.control.velocity = 0, 0
        self.body.angular_velocity = self.control.angular_velocity = 0
        self.v = self.w = 0.0
        self.actual = (0.0, 0.0)

    def drive(self) -> None:
        """Set the control body for the next physics substep (call before every ``space.step``)."""
        v, w = self.actual
        theta = self.body.angle
        self.control.velocity = v * math.cos(theta), v * math.sin(theta)
        self.control.angular_velocity = w
