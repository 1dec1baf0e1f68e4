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
from serialdyn.dynamics.compiled import available as compiled_available
from serialdyn.dynamics.powers import virtual_powers
from serialdyn.dynamics.rne import newton_euler
from serialdyn.dynamics.single import ONE_STATE, inverse_dynamics_at, jacobian, tip_pose
from serialdyn.dynamics.single import bias_forces_at as bias_forces
from serialdyn.dynamics.single import forward_dynamics_at as forward_dynamics
from serialdyn.dynamics.single import mass_matrix_at as mass_matrix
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


def _compiled(robot: Robot, motion: Motion) -> JointForces:
    """Eq. (3)-(21) as one numba kernel, generic in the robot (imported on use: it needs numba)."""
    from serialdyn.dynamics.compiled import compiled_inverse_dynamics

    return compiled_inverse_dynamics(robot, motion)


METHODS: dict[Method, Callable[[Robot, Motion], JointForces]] = {
    Method.VIRTUAL_POWERS: virtual_powers,
    Method.NEWTON_EULER: newton_euler,
    Method.LAGRANGE: _lagrange,
    Method.GENERATED: _generated,
}
"""Each inverse-dynamics method by name; all return the same forces to rounding error. The
compiled recursion is one of them where numba (the ``jit`` extra) is installed."""
if compiled_available():
    METHODS[Method.COMPILED] = _compiled

AUTO = "auto"
"""The method name that picks the fastest tier available (see :func:`auto_method`)."""

AUTO_GENERATED_SAMPLES = 100_000
"""Motions from this many samples on may use a cached generated kernel under ``"auto"``: loading it
imports SymPy (a few tenths of a second), which shorter motions would not repay."""


AUTO_SPARSE_OPERATIONS = 30
"""Recorded array operations per joint below which the recorded recursion beats the compiled one:
the compiled kernel does the full 3x3 algebra of every body (about 33 ns per joint and sample on
one core), the recorded one skips the exact zeros and ones of the robot's constants (the TTR
robot keeps 31 operations for 3 joints and runs in about half the compiled kernel's time; UR5
keeps 481 for 6)."""


def recursion_tier(robot: Robot) -> Method:
    """The faster of the two recursions for ``robot`` where numba is installed (compiled, or
    recorded for robots as sparse as :data:`AUTO_SPARSE_OPERATIONS` says), else the recorded one.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> recursion_tier(ttr_robot()) in (Method.VIRTUAL_POWERS, Method.COMPILED)
    True
    """
    if not compiled_available():
        return Method.VIRTUAL_POWERS
    from serialdyn.dynamics.powers import recorded_operations

    sparse = recorded_operations(robot) < AUTO_SPARSE_OPERATIONS * robot.n
    return Method.VIRTUAL_POWERS if sparse else Method.COMPILED


def auto_method(robot: Robot, samples: int) -> Method:
    """The fastest inverse-dynamics tier available for ``robot`` without waiting for code
    generation: the generated kernel where its numba or C variant is already cached (and the
    motion has at least :data:`AUTO_GENERATED_SAMPLES` samples), else :func:`recursion_tier`.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> method = auto_method(ttr_robot(), 801)
    >>> isinstance(method, Method), method is not Method.LAGRANGE
    (True, True)

    Which tier it picks depends on numba and on the kernels already cached on this machine.
    """
    if samples >= AUTO_GENERATED_SAMPLES:
        from serialdyn.codegen import cached_inverse_dynamics_kernel

        for backend, usable in (("numba", compiled_available()), ("c", True)):
            if usable and cached_inverse_dynamics_kernel(robot, backend) is not None:
                return Method.GENERATED
    return recursion_tier(robot)


def inverse_dynamics(robot: Robot, motion, dq=None, ddq=None, method: Method | str = Method.VIRTUAL_POWERS):
    """Actuator forces and torques along a motion, or at joint states.

    Two forms:

    - ``inverse_dynamics(robot, motion, method="virtual-powers")``: along a :class:`Motion` by the
      chosen method (a :class:`Method`; default eq. 20-21); returns :class:`JointForces` with ``Q``
      of shape (N, n).
    - ``inverse_dynamics(robot, q, dq, ddq)``: at joint states of shape (n,) or (N, n); returns
      ``Q`` of the same shape, N or N m (see :func:`serialdyn.dynamics.single.inverse_dynamics_at`).

    ``method="auto"`` takes the fastest available tier (:func:`auto_method`); the result's
    ``method`` says which ran.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> robot, motion = ttr_robot(), ttr_motion(samples=5)
    >>> inverse_dynamics(robot, motion, "newton-euler").Q.shape
    (5, 3)
    >>> inverse_dynamics(robot, motion.q[0], motion.dq[0], motion.ddq[0]).shape
    (3,)
    """
    direct = robot.__dict__.get(ONE_STATE)
    if direct is not None:
        # The control tick first, before any other test: one state of contiguous float64 arrays
        # (see serialdyn.dynamics.single); None for everything else, which the code below handles.
        out = direct(motion, dq, ddq)
        if out is not None:
            return out
    if type(motion) is np.ndarray or not isinstance(motion, Motion):
        if dq is None or ddq is None:
            raise TypeError("inverse_dynamics(robot, q, dq, ddq): give q, dq and ddq, or a Motion")
        return inverse_dynamics_at(robot, motion, dq, ddq)
    if ddq is not None:
        raise TypeError("inverse_dynamics(robot, motion, method): a Motion carries dq and ddq")
    if dq is not None:
        method = dq
    if method == AUTO:
        key = auto_method(robot, motion.samples)
        if key is Method.GENERATED:
            from serialdyn.codegen import generated_inverse_dynamics

            return generated_inverse_dynamics(robot, motion, backend="auto")
        return METHODS[key](robot, motion)
    try:
        key = Method(method)
    except ValueError:
        valid = ", ".join([*(m.value for m in METHODS), AUTO])
        raise ValueError(f"unknown method {method!r}; expected one of {valid}") from None
    # Without numba, the compiled recursion's own call explains what is missing.
    return METHODS.get(key, _compiled)(robot, motion)


__all__ = ["AUTO", "METHODS", "JointForces", "Method", "auto_method", "bias_forces", "forward_dynamics",
           "inverse_dynamics", "jacobian", "mass_matrix", "newton_euler", "recursion_tier", "tip_pose",
           "virtual_powers"]
