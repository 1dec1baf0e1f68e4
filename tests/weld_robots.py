"""A six-joint arm built by hand for the welding tests: the UR5's standard Denavit-Hartenberg
geometry (d, a, alpha from Universal Robots' published table) in the base frame of the UR5 URDF
(``base_link``, turned by pi about z from the DH base), with its flange ``tool0`` and rough link
masses; SI units. Its ``tool0`` follows the URDF's to the URDF's rounding (checked in test_ik)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from serialdyn.model import Body, BodyPoint, JointType, Robot

UR5_D = (0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823)
UR5_A = (0.0, -0.425, -0.39225, 0.0, 0.0, 0.0)
UR5_ALPHA = (np.pi / 2, 0.0, 0.0, np.pi / 2, -np.pi / 2, 0.0)
UR5_MASS = (3.7, 8.393, 2.275, 1.219, 1.219, 0.1879)


def _rx(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def ur5_like() -> Robot:
    """Body k's frame is DH frame k-1 turned by q_k about its z axis, so the constant part from body k-1
    to body k is ``Tz(d) Tx(a) Rx(alpha)`` of row k-1: ``rotation = Rx(alpha)^T``, ``offset = (a, 0, d)``;
    body 1 is turned by pi about z0 (the URDF's base_link)."""
    bodies = []
    for k in range(6):
        if k == 0:
            rot, off = np.diag([-1.0, -1.0, 1.0]), np.zeros(3)
        else:
            rot, off = _rx(UR5_ALPHA[k - 1]).T, np.array([UR5_A[k - 1], 0.0, UR5_D[k - 1]])
        half = np.array([UR5_A[k] / 2, 0.0, UR5_D[k] / 2])
        m = UR5_MASS[k]
        inertia = m * (0.01 * np.eye(3) + (half @ half) * np.eye(3) - np.outer(half, half))
        bodies.append(Body(f"link{k + 1}", JointType.REVOLUTE, rotation=rot, offset=off, mass=m, com=half,
                           inertia=inertia, joint_name=f"q{k + 1}", q_min=-2 * np.pi, q_max=2 * np.pi))
    flange = BodyPoint("tool0", 5, np.array([0.0, 0.0, UR5_D[5]]))
    return Robot("ur5_like", tuple(bodies), points=(flange,), tip="tool0")


def ur5_base_limited(half: float = 0.05) -> Robot:
    """:func:`ur5_like` with its base joint limited to +-``half`` rad: a seam that turns the base
    further stops at that limit."""
    robot = ur5_like()
    base = replace(robot.bodies[0], q_min=-half, q_max=half)
    return replace(robot, bodies=(base, *robot.bodies[1:]))
