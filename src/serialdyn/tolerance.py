"""A robot's own scales, for tolerances that have an absolute floor.

A relative disagreement ``|a - b| / max|a|`` is meaningless where a quantity is exactly zero (a
point mass on a vertical axis has no gravity torque; coaxial joints leave entries of the mass
matrix at zero): rounding of 1e-18 then counts as 100 %. The floor is the size the quantity would
have on this robot, built from its masses, inertias, reach and the motion's rates, so that a
disagreement far below it is rounding, whatever the quantity's own value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from serialdyn.model import JointType, Robot

LENGTH_FLOOR = 1.0
"""Reach used at least, m: keeps the force and torque scales commensurate on small robots (a torque
floor of m g L and a force floor of m g from one number)."""


@dataclass(frozen=True)
class RobotScales:
    """Sizes of the dynamic quantities of a robot along a motion (the floors of tolerances).

    Attributes
    ----------
    mass : float
        Total mass, kg.
    reach : float
        Sum of the bodies' offsets, centres of mass and prismatic strokes, m.
    inertia : float
        Sum of the bodies' traces of inertia about the centre of mass, kg m^2.
    M : float
        Size of the mass-matrix entries, kg m^2 (and kg): ``m L^2 + I + m``.
    h : float
        Size of the bias forces, N m (and N): ``M max|dq|^2 + m |g| L``.
    Q : float
        Size of the actuator forces, N m (and N): ``h + M max|ddq|``.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> scales = robot_scales(ttr_robot())
    >>> round(scales.mass, 2), round(scales.M, 2)
    (7.5, 83.11)
    """

    mass: float
    reach: float
    inertia: float
    M: float
    h: float
    Q: float


def robot_scales(robot: Robot, dq: np.ndarray | None = None, ddq: np.ndarray | None = None,
                 stroke: float = 1.0) -> RobotScales:
    """The scales of ``robot`` for rates ``dq`` and accelerations ``ddq`` (any shape, time first).

    ``stroke`` (m) stands for a prismatic joint's travel where its limits are not given.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> at_rest = robot_scales(ttr_robot())
    >>> moving = robot_scales(ttr_robot(), dq=np.array([[0.1, 0.2, 1.0]]), ddq=np.array([[0.0, 0.0, 2.0]]))
    >>> round(at_rest.h, 1), round(moving.h, 1), round(moving.Q, 1)  # N m: gravity, + rates, + accelerations
    (233.6, 316.7, 482.9)
    """
    mass = sum(b.mass for b in robot.bodies)
    inertia = sum(float(np.trace(b.inertia_com)) for b in robot.bodies)
    reach = 0.0
    for b in robot.bodies:
        reach += float(np.linalg.norm(b.offset)) + float(np.linalg.norm(b.com))
        if b.joint is JointType.PRISMATIC:
            limits = [abs(x) for x in (b.q_min, b.q_max) if math.isfinite(x)]
            reach += max(limits) if limits else stroke
    length = max(reach, LENGTH_FLOOR)
    rate = float(np.abs(dq).max()) if dq is not None and np.size(dq) else 0.0
    acc = float(np.abs(ddq).max()) if ddq is not None and np.size(ddq) else 0.0
    g = float(np.linalg.norm(robot.gravity))
    m_scale = mass * length**2 + inertia + mass
    h_scale = m_scale * rate**2 + mass * g * length
    return RobotScales(mass, reach, inertia, m_scale, h_scale, h_scale + m_scale * acc)
