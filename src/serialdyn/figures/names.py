"""Names and units on the figures' axes: the actuators' outputs and the joint variables."""

from __future__ import annotations

from serialdyn.model import JointType, Robot


def actuator_names(robot: Robot) -> tuple[str, ...]:
    """The robot's actuator names where it has them (the TTR robot's f10, f21, m32), else its joint names."""
    return tuple(getattr(robot, "actuators", ()) or robot.joint_names)


def position_units(robot: Robot) -> tuple[str, ...]:
    return tuple("m" if b.joint is JointType.PRISMATIC else "rad" for b in robot.bodies)


def force_units(robot: Robot) -> tuple[str, ...]:
    return tuple("N" if b.joint is JointType.PRISMATIC else "N m" for b in robot.bodies)
