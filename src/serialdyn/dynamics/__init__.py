"""Dynamics of a robot: along a motion, or at given joint states.

Along a :class:`~serialdyn.motion.Motion` (N samples of time), ``inverse_dynamics(robot, motion,
method)`` returns :class:`JointForces` by the chosen method (eq. 20-21 by default). At joint
states, shape ``(n,)`` for one or ``(N, n)`` for a batch, as a controller calls them:
``inverse_dynamics(robot, q, dq, ddq)``, :func:`mass_matrix`, :func:`bias_forces`,
:func:`forward_dynamics`, :func:`tip_pose` and :func:`jacobian` (see
:mod:`serialdyn.dynamics.single`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from serialdyn.dynamics.common import JointForces, Method
from serialdyn.dynamics.newton_euler import newton_euler
from serialdyn.dynamics.single import bias_forces_at as bias_forces
from serialdyn.dynamics.single import forward_dynamics_at as forward_dynamics
from serialdyn.dynamics.single import inverse_dynamics_at, jacobian, tip_pose
from serialdyn.dynamics.single import mass_matrix_at as mass_matrix
from serialdyn.dynamics.virtual_powers import virtual_powers
from serialdyn.model import Robot
from serialdyn.motion.core import Motion


def _lagrange(robot: Robot, motion: Motion) -> JointForces:
    """Lagrange's equations (imported on use: it needs SymPy)."""
    from serialdyn.dynamics.lagrange import lagrange

    return lagrange(robot, motion)


def _generated(robot: Robot, motion: Motion) -> JointForces:
    """Eq. (20)-(21) through the generated closed-form kernel (imported on use: it needs SymPy)."""
    from serialdyn.codegen import generated_inverse_dynamics

    return generated_inverse_dynamics(robot, motion)


METHODS: dict[Method, Callable[[Robot, Motion], JointForces]] = {
    Method.VIRTUAL_POWERS: virtual_powers,
    Method.NEWTON_EULER: newton_euler,
    Method.LAGRANGE: _lagrange,
    Method.GENERATED: _generated,
}
"""Each inverse-dynamics method by name; all return the same forces to rounding error."""


def inverse_dynamics(robot: Robot, motion, dq=None, ddq=None, method: Method | str = Method.VIRTUAL_POWERS):
    """Actuator forces and torques along a motion, or at joint states.

    Two forms:

    - ``inverse_dynamics(robot, motion, method="virtual-powers")``: along a :class:`Motion` by the
      chosen method (a :class:`Method`; default eq. 20-21); returns :class:`JointForces` with ``Q``
      of shape (N, n).
    - ``inverse_dynamics(robot, q, dq, ddq)``: at joint states of shape (n,) or (N, n); returns
      ``Q`` of the same shape, N or N m (see :func:`serialdyn.dynamics.single.inverse_dynamics_at`).

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> robot, motion = ttr_robot(), ttr_motion(samples=5)
    >>> inverse_dynamics(robot, motion, "newton-euler").Q.shape
    (5, 3)
    >>> inverse_dynamics(robot, motion.q[0], motion.dq[0], motion.ddq[0]).shape
    (3,)
    """
    if type(motion) is np.ndarray or not isinstance(motion, Motion):
        if dq is None or ddq is None:
            raise TypeError("inverse_dynamics(robot, q, dq, ddq): give q, dq and ddq, or a Motion")
        return inverse_dynamics_at(robot, motion, dq, ddq)
    if ddq is not None:
        raise TypeError("inverse_dynamics(robot, motion, method): a Motion carries dq and ddq")
    if dq is not None:
        method = dq
    try:
        key = Method(method)
    except ValueError:
        valid = ", ".join(m.value for m in METHODS)
        raise ValueError(f"unknown method {method!r}; expected one of {valid}") from None
    return METHODS[key](robot, motion)


__all__ = ["METHODS", "JointForces", "Method", "bias_forces", "forward_dynamics", "inverse_dynamics", "jacobian",
           "mass_matrix", "newton_euler", "tip_pose", "virtual_powers"]
