"""Dynamics at given joint states: one state ``(n,)`` or a batch ``(N, n)``, as a controller calls it.

These are the calls for one control tick, in the manner of ``pinocchio.rnea(model, data, q, v, a)``,
without a :class:`~serialdyn.motion.Motion` and its time axis:

- :func:`inverse_dynamics_at` ``Q = ID(q, dq, ddq)``, eq. (20)-(21) of the seed paper;
- :func:`mass_matrix_at` ``M(q)`` and :func:`bias_forces_at` ``h(q, dq) = ID(q, dq, 0)``;
- :func:`forward_dynamics_at` ``ddq = M^-1 (Q - h)``;
- :func:`tip_pose` the tip's frame in T0 and :func:`jacobian` a point's geometric Jacobian in T0.

A state of shape ``(n,)`` gives a result without the sample axis (``Q`` of shape ``(n,)``, ``M``
``(n, n)``); a batch ``(N, n)`` gives ``(N, n)``, ``(N, n, n)``: the leading axis is the batch's.

The recursion is the compiled one of :mod:`serialdyn.dynamics.kernel` (eq. 3-14 forward, eq. 21
wrenches, eq. 20 projected from the last body inwards): one state through its scalar form, batches
through its block form, the mass matrix by composite bodies. With numba installed (the ``jit``
extra) one call of ``inverse_dynamics(robot, q, dq, ddq)`` costs less than ``pinocchio.rnea``
from Python (``benchmarks/single_state.py``: about 0.3 us against 0.6 us for the TTR robot,
0.5 us against 1.0 us for UR5). The first one-state call keeps on the robot a direct call
(:data:`ONE_STATE`, a :class:`serialdyn._onestate.OneState`, a small C extension built with the
package): for contiguous float64 arrays of shape ``(n,)`` it checks the types in C, allocates the
result and calls the kernel's recursion compiled as a C function (numba's argument unboxing, which
alone cost as much as Pinocchio's whole call, is skipped). Everything else it declines, and the
checked path here converts (lists, integers, strided arrays) or explains (shape, non-finite values)
as for any call. Where the extension was not built (no C compiler at install), one state goes
to the kernel's checked entry point through numba's dispatch, a few microseconds. Without numba
the calls run through the vectorised NumPy recursion, with the same results to rounding.
"""

from __future__ import annotations

import numpy as np

from serialdyn.model import BodyPoint, Robot, find_point

ONE_STATE = "_serialdyn_one_state_call"
"""The key under which a robot keeps its direct one-state call, a :class:`serialdyn._onestate.OneState`
(in ``robot.__dict__``; robots are frozen, so it never goes stale). Called with ``(q, dq, ddq)``, it
returns the forces, or None for anything the checked path must convert or explain."""

_KERNEL = None
_TRIED = False
_DIRECT = None
""":class:`serialdyn._onestate.OneState`, or False where the extension was not built."""


def _kernels():
    """:mod:`serialdyn.dynamics.kernel` where numba is installed, else None.

    Imported on the first call, not with the module: numba takes a noticeable time to import, which
    the commands that never call these functions should not pay.
    """
    global _KERNEL, _TRIED
    if not _TRIED:
        _TRIED = True
        from serialdyn.dynamics.compiled import available

        if available():
            from serialdyn.progress import waiting

            with waiting("loading or compiling the compiled recursion (numba; once per machine)"):
                from serialdyn.dynamics import kernel
            _KERNEL = kernel
    return _KERNEL


def compiled() -> bool:
    """Whether the single-state calls run compiled (numba installed).

    Examples
    --------
    >>> isinstance(compiled(), bool)
    True
    """
    return _kernels() is not None


def _one_state(robot: Robot, kernel, q, dq, ddq) -> np.ndarray | None:
    """The forces of one state converted to float (lists, integers, strides) by the kernel's entry
    point, which checks lengths and finiteness itself; None for the checks of
    :func:`inverse_dynamics_at` to explain. Makes the robot's direct call on its first success."""
    q, dq, ddq = np.asarray(q, dtype=float), np.asarray(dq, dtype=float), np.asarray(ddq, dtype=float)
    if not q.ndim == dq.ndim == ddq.ndim == 1:
        return None
    tables = kernel.robot_tables(robot)
    out = np.empty(robot.n)
    if kernel.one_state(tables, q, dq, ddq, out):
        return None
    if robot.__dict__.get(ONE_STATE) is None:
        _prepare_direct(robot, kernel, tables)
    return out


def _prepare_direct(robot: Robot, kernel, tables: np.ndarray) -> None:
    """Keep on ``robot`` its direct one-state call (:data:`ONE_STATE`), where the extension is built."""
    global _DIRECT
    if _DIRECT is None:
        try:
            from serialdyn._onestate import OneState
        except ImportError:  # installed without a C compiler: the checked path serves every call
            OneState = False
        _DIRECT = OneState
    if _DIRECT:
        from serialdyn.progress import waiting

        with waiting("loading or compiling the one-state recursion (numba; once per machine)"):
            address = kernel.one_state_address()
        if address is not None:
            robot.__dict__[ONE_STATE] = _DIRECT(tables, robot.n, address)


# -- the public calls -------------------------------------------------------------------------------

def _state(robot: Robot, name: str, value, shape: tuple[int, ...] | None = None) -> np.ndarray:
    """``value`` as a float array (n,) or (N, n) for ``robot``, refused with a clear message otherwise."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim not in (1, 2) or arr.shape[-1] != robot.n:
        raise ValueError(f"{name}: expected shape ({robot.n},) or (N, {robot.n}) for robot {robot.name!r}, "
                         f"got {arr.shape}")
    if shape is not None and arr.shape != shape:
        raise ValueError(f"{name}: expected shape {shape} (as q), got {arr.shape}")
    if not np.isfinite(arr).all():
        index = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        raise ValueError(f"{name}: non-finite value {float(arr[index])!r} at index {index}")
    return arr


def _finite(robot: Robot, what: str, out: np.ndarray) -> np.ndarray:
    if not np.isfinite(out).all():
        index = tuple(int(i) for i in np.argwhere(~np.isfinite(out))[0])
        raise FloatingPointError(f"{robot.name}: non-finite {what} at index {index} from finite inputs; the state "
                                 "overflows the model's arithmetic")
    return out


def _batch(*arrays: np.ndarray) -> tuple[np.ndarray, ...]:
    return tuple(np.ascontiguousarray(a.reshape(-1, a.shape[-1])) for a in arrays)


def inverse_dynamics_at(robot: Robot, q, dq, ddq) -> np.ndarray:
    """Actuator forces and torques at joint states, eq. (20)-(21) of the seed paper.

    Parameters
    ----------
    robot : Robot
    q, dq, ddq : array_like, shape (n,) or (N, n)
        Joint values (m or rad), rates (m/s or rad/s) and accelerations (m/s^2 or rad/s^2), all of
        one shape.

    Returns
    -------
    ndarray, shape (n,) or (N, n)
        ``Q`` in N (prismatic) or N m (revolute), in the order of ``robot.actuator_names``.

    Examples
    --------
    >>> from serialdyn.dynamics import inverse_dynamics
    >>> from serialdyn.robots import ttr_robot
    >>> inverse_dynamics(ttr_robot(), [0.1, 0.2, 0.3], [0, 0, 0], [1.0, 0, 0]).round(4)
    array([7.5   , 0.    , 0.2187])

    The 7.5 kg the first actuator carries, accelerated at 1 m/s^2, take f10 = 7.5 N; m32 holds the
    arm against gravity.
    """
    direct = robot.__dict__.get(ONE_STATE)
    if direct is not None:
        # One state of contiguous floats, the control tick: straight to the compiled recursion; the
        # checks below explain what it declined.
        out = direct(q, dq, ddq)
        if out is not None:
            return out
    kernel = _kernels()
    if kernel is not None:
        out = _one_state(robot, kernel, q, dq, ddq)
        if out is not None:
            return out
    q = _state(robot, "q", q)
    dq = _state(robot, "dq", dq, q.shape)
    ddq = _state(robot, "ddq", ddq, q.shape)
    if kernel is None:
        from serialdyn.dynamics.rne import newton_euler_forces

        out = newton_euler_forces(robot, *_batch(q, dq, ddq))
    elif q.ndim == 1:
        # Valid inputs whose forces overflow: computed again for _finite to name the index.
        out = np.empty(robot.n)
        kernel.one_state(kernel.robot_tables(robot), q, dq, ddq, out)
    else:
        from serialdyn.dynamics.compiled import compiled_forces

        out = compiled_forces(robot, *_batch(q, dq, ddq))
    return _finite(robot, "force", out).reshape(q.shape)


def mass_matrix_at(robot: Robot, q) -> np.ndarray:
    """The joint-space mass matrix ``M(q)`` at joint values.

    Parameters
    ----------
    robot : Robot
    q : array_like, shape (n,) or (N, n)
        Joint values, m or rad.

    Returns
    -------
    ndarray, shape (n, n) or (N, n, n)
        Symmetric, positive definite for a robot whose every joint moves mass; entry (i, j) in kg,
        kg m or kg m^2 by the joint types.

    Examples
    --------
    >>> from serialdyn.dynamics import mass_matrix
    >>> from serialdyn.robots import ttr_robot
    >>> mass_matrix(ttr_robot(), [0.1, 0.2, 0.0]).shape
    (3, 3)
    """
    q = _state(robot, "q", q)
    kernel = _kernels()
    if kernel is None:
        from serialdyn.dynamics.forward import mass_matrix

        out = mass_matrix(robot, *_batch(q))
    else:
        (bq,) = _batch(q)
        out = np.empty((bq.shape[0], robot.n, robot.n))
        kernel.mass_batch(kernel.robot_tables(robot), bq, out)
    return _finite(robot, "mass matrix", out).reshape((*q.shape, robot.n))


def bias_forces_at(robot: Robot, q, dq) -> np.ndarray:
    """Coriolis, centrifugal and gravity forces ``h(q, dq) = ID(q, dq, 0)``.

    Parameters
    ----------
    robot : Robot
    q, dq : array_like, shape (n,) or (N, n)
        Joint values (m or rad) and rates (m/s or rad/s).

    Returns
    -------
    ndarray, shape (n,) or (N, n)
        In N or N m: the actuator forces that hold the joints at zero acceleration.

    Examples
    --------
    >>> from serialdyn.dynamics import bias_forces
    >>> from serialdyn.robots import ttr_robot
    >>> bias_forces(ttr_robot(), [[0.1, 0.2, 0.3], [0.0, 0.0, 0.0]], [[0, 0, 0], [0, 0, 0]]).shape
    (2, 3)
    """
    q = _state(robot, "q", q)
    dq = _state(robot, "dq", dq, q.shape)
    if _kernels() is None:
        from serialdyn.dynamics.forward import bias_forces

        out = bias_forces(robot, *_batch(q, dq))
    else:
        from serialdyn.dynamics.compiled import compiled_forces

        bq, bdq = _batch(q, dq)
        out = compiled_forces(robot, bq, bdq, np.zeros_like(bq))
    return _finite(robot, "bias force", out).reshape(q.shape)


def forward_dynamics_at(robot: Robot, q, dq, Q) -> np.ndarray:
    """Joint accelerations produced by actuator forces: ``ddq = M(q)^-1 (Q - h(q, dq))``.

    Parameters
    ----------
    robot : Robot
    q, dq : array_like, shape (n,) or (N, n)
        Joint values (m or rad) and rates (m/s or rad/s).
    Q : array_like, shape (n,) or (N, n)
        Actuator forces and torques, N or N m.

    Returns
    -------
    ndarray, shape (n,) or (N, n)
        ``ddq`` in m/s^2 or rad/s^2; its inverse dynamics is ``Q``.

    Raises
    ------
    serialdyn.dynamics.forward.SingularMassMatrix
        Where M is not positive definite (a joint that moves no mass), naming the state.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.dynamics import forward_dynamics, inverse_dynamics
    >>> from serialdyn.robots import ttr_robot
    >>> robot, q, dq = ttr_robot(), np.array([0.1, 0.2, 0.3]), np.array([0.01, 0.0, 0.5])
    >>> ddq = forward_dynamics(robot, q, dq, [1.0, 50.0, 0.0])
    >>> np.allclose(inverse_dynamics(robot, q, dq, ddq), [1.0, 50.0, 0.0])
    True
    """
    from serialdyn.dynamics.forward import check_positive_definite

    q = _state(robot, "q", q)
    dq = _state(robot, "dq", dq, q.shape)
    force = _state(robot, "Q", Q, q.shape)
    mass = mass_matrix_at(robot, q).reshape(-1, robot.n, robot.n)
    check_positive_definite(robot, mass)
    rhs = (force - bias_forces_at(robot, q, dq)).reshape(-1, robot.n, 1)
    ddq = np.linalg.solve(mass, rhs)[..., 0]
    return _finite(robot, "acceleration", ddq).reshape(q.shape)


def tip_pose(robot: Robot, q, point: BodyPoint | str | None = None) -> np.ndarray:
    """The homogeneous transform in T0 of the tip's frame (eq. 4, 7): rotation ``a_k0^T``, origin the point.

    Parameters
    ----------
    robot : Robot
    q : array_like, shape (n,) or (N, n)
        Joint values, m or rad.
    point : str or BodyPoint, optional
        The point (see :func:`serialdyn.model.find_point`); default the robot's tip.

    Returns
    -------
    ndarray, shape (4, 4) or (N, 4, 4)
        ``[[R, p], [0, 1]]``: R (3, 3) the axes of the point's body frame as columns in T0, p the
        point in T0, m.

    Examples
    --------
    >>> from serialdyn.dynamics import tip_pose
    >>> from serialdyn.robots import ttr_robot
    >>> tip_pose(ttr_robot(), [0.1, 0.2, 0.0], "O3")[:3, 3].round(6)
    array([0.1, 0.3, 1. ])
    """
    q = _state(robot, "q", q)
    pt = find_point(robot, point)
    if _kernels() is None:
        return _pose_numpy(robot, q, pt)
    return _frames(robot, q, pt)[1]


def jacobian(robot: Robot, q, point: BodyPoint | str | None = None) -> np.ndarray:
    """The geometric Jacobian in T0 of a body point at joint values (eq. 15-16, in T0).

    Parameters
    ----------
    robot : Robot
    q : array_like, shape (n,) or (N, n)
        Joint values, m or rad.
    point : str or BodyPoint, optional
        The point (see :func:`serialdyn.model.find_point`); default the robot's tip.

    Returns
    -------
    ndarray, shape (6, n) or (N, 6, n)
        Rows ``[v_P; omega]`` in T0 (m/s and rad/s per unit joint rate), columns in joint order.

    Examples
    --------
    >>> from serialdyn.dynamics import jacobian
    >>> from serialdyn.robots import ttr_robot
    >>> jacobian(ttr_robot(), [0.1, 0.2, 0.0], "O3")[:3].round(6)  # lambda10 moves O3 along x0, lambda21 along y0
    array([[1., 0., 0.],
           [0., 1., 0.],
           [0., 0., 0.]])
    """
    q = _state(robot, "q", q)
    pt = find_point(robot, point)
    if _kernels() is not None:
        return _frames(robot, q, pt)[0]
    from serialdyn.jacobians import point_jacobian_0
    from serialdyn.motion.core import Motion

    bq = q.reshape(-1, robot.n)
    zeros = np.zeros_like(bq)
    out = point_jacobian_0(robot, Motion(np.arange(bq.shape[0], dtype=float), bq, zeros, zeros), pt)
    return out.reshape((*q.shape[:-1], 6, robot.n))


def _frames(robot: Robot, q: np.ndarray, pt: BodyPoint) -> tuple[np.ndarray, np.ndarray]:
    """The compiled Jacobian (..., 6, n) and pose (..., 4, 4) of ``pt`` at ``q``."""
    (bq,) = _batch(q)
    jac = np.empty((bq.shape[0], 6, robot.n))
    pose = np.empty((bq.shape[0], 4, 4))
    _KERNEL.frame_batch(_KERNEL.robot_tables(robot), bq, pt.body, np.asarray(pt.position, dtype=float), jac, pose)
    lead = q.shape[:-1]
    return jac.reshape((*lead, 6, robot.n)), pose.reshape((*lead, 4, 4))


def _pose_numpy(robot: Robot, q: np.ndarray, pt: BodyPoint) -> np.ndarray:
    from serialdyn.kinematics import kinematics
    from serialdyn.motion.core import Motion

    bq = q.reshape(-1, robot.n)
    zeros = np.zeros_like(bq)
    kin = kinematics(robot, Motion(np.arange(bq.shape[0], dtype=float), bq, zeros, zeros))
    rt = np.swapaxes(kin.a_k0[:, pt.body], 1, 2)
    out = np.zeros((bq.shape[0], 4, 4))
    out[:, :3, :3] = rt
    out[:, :3, 3] = kin.origin_0[:, pt.body] + rt @ pt.position
    out[:, 3, 3] = 1.0
    return out.reshape((*q.shape[:-1], 4, 4))
