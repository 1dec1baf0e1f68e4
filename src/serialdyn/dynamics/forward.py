"""Joint-space dynamics for control: mass matrix, bias forces and forward dynamics.

The equations of motion of the chain are

.. math::
    M(q)\\,\\ddot q + h(q, \\dot q) = Q,

with ``M`` the symmetric positive definite mass matrix and ``h`` the Coriolis, centrifugal and
gravity forces. Both come from the inverse-dynamics recursion (Newton-Euler, which the tests hold
equal to the seed paper's eq. 20-21): ``h = ID(q, dq, 0)``, and column j of ``M`` is the force
that gives joint j a unit acceleration from rest without gravity. All functions are vectorised
over samples: every sample's n columns go through one batched recursion.
"""

from __future__ import annotations

import numpy as np

from serialdyn.dynamics.common import check_finite
from serialdyn.dynamics.rne import DEFAULT_CHUNK, newton_euler_forces
from serialdyn.model import Robot
from serialdyn.motion.core import Motion

SYMMETRY_RTOL = 1e-9
"""Largest ``|M - M^T|`` accepted, relative to the largest entry of M (rounding is ~1e-15)."""

DEFINITE_RTOL = 1e-12
"""Smallest eigenvalue of M accepted, relative to its largest; below it M is taken as singular
(a body with no mass or inertia that a joint moves alone)."""


class SingularMassMatrix(ValueError):
    """The mass matrix is not symmetric positive definite at some sample; the message names it.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> try:
    ...     check_positive_definite(ttr_robot(), np.zeros((1, 3, 3)))
    ... except SingularMassMatrix as exc:
    ...     print(str(exc)[:53])
    ttr: mass matrix is not positive definite at sample 0
    """


def _states(robot: Robot, **arrays: np.ndarray) -> dict[str, np.ndarray]:
    out = {}
    samples = None
    for name, value in arrays.items():
        arr = np.asarray(value, dtype=float)
        if arr.ndim != 2 or arr.shape[1] != robot.n:
            raise ValueError(
                f"{name}: expected shape (N, {robot.n}) for robot {robot.name!r} with time first, got {arr.shape}"
            )
        if samples is not None and arr.shape[0] != samples:
            raise ValueError(f"{name}: expected {samples} samples (as {next(iter(out))}), got {arr.shape[0]}")
        bad = ~np.isfinite(arr)
        if bad.any():
            i, j = (int(x) for x in np.argwhere(bad)[0])
            raise ValueError(
                f"{name}: non-finite value {float(arr[i, j])!r} at sample {i}, joint {robot.joint_names[j]!r}"
            )
        samples = arr.shape[0]
        out[name] = arr
    return out


def mass_matrix(robot: Robot, q: np.ndarray) -> np.ndarray:
    """The joint-space mass matrix ``M(q)``.

    Parameters
    ----------
    robot : Robot
    q : ndarray, shape (N, n)
        Joint positions, m or rad.

    Returns
    -------
    ndarray, shape (N, n, n)
        Symmetric; entry (i, j) in kg, kg m or kg m^2 according to the joint types.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> M = mass_matrix(ttr_robot(), ttr_motion(samples=5).q)
    >>> M.shape, M[0].round(3)
    ((5, 3, 3), array([[ 7.5  ,  0.   , -0.112],
           [ 0.   ,  4.   ,  0.   ],
           [-0.112,  0.   ,  0.011]]))
    """
    q = _states(robot, q=q)["q"]
    samples, n = q.shape
    mass = np.empty((samples, n, n))
    chunk = max(1, DEFAULT_CHUNK // n)
    for start in range(0, samples, chunk):
        part = q[start:start + chunk]
        # Sample s, column j sits at row s * n + j of the stacked states.
        q_rep = np.repeat(part, n, axis=0)
        unit = np.tile(np.eye(n), (part.shape[0], 1))
        columns = newton_euler_forces(robot, q_rep, np.zeros_like(q_rep), unit, gravity=np.zeros(3))
        mass[start:start + chunk] = columns.reshape(part.shape[0], n, n).swapaxes(1, 2)
    _check_symmetric(robot, mass)
    return 0.5 * (mass + mass.swapaxes(1, 2))


def _check_symmetric(robot: Robot, mass: np.ndarray) -> None:
    asym = np.abs(mass - mass.swapaxes(1, 2)).max(axis=(1, 2))
    scale = np.abs(mass).max(axis=(1, 2))
    bad = np.flatnonzero(asym > SYMMETRY_RTOL * scale)
    if bad.size:
        i = int(bad[0])
        raise SingularMassMatrix(
            f"{robot.name}: mass matrix is not symmetric at sample {i} "
            f"(|M - M^T| = {asym[i]:.3g}, largest entry {scale[i]:.3g})"
        )


def bias_forces(robot: Robot, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """Coriolis, centrifugal and gravity forces ``h(q, dq) = ID(q, dq, 0)``.

    Parameters
    ----------
    robot : Robot
    q, dq : ndarray, shape (N, n)
        Joint positions (m or rad) and rates (m/s or rad/s).

    Returns
    -------
    ndarray, shape (N, n)
        In N (prismatic) or N m (revolute): the actuator forces that hold the joints at zero
        acceleration.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> bias_forces(ttr_robot(), np.array([[0.1, 0.2, 0.3]]), np.zeros((1, 3))).round(4)
    array([[0.    , 0.    , 0.3261]])

    At rest, only gravity on the electrode arm remains: the slides carry no weight.
    """
    s = _states(robot, q=q, dq=dq)
    return newton_euler_forces(robot, s["q"], s["dq"], np.zeros_like(s["q"]))


def check_positive_definite(robot: Robot, mass: np.ndarray, t: np.ndarray | None = None) -> None:
    """Raise :class:`SingularMassMatrix` naming the first sample where ``mass`` (N, n, n) is not
    positive definite (smallest eigenvalue at most :data:`DEFINITE_RTOL` times the largest).

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> robot = ttr_robot()
    >>> check_positive_definite(robot, mass_matrix(robot, ttr_motion(samples=5).q)) is None
    True
    """
    eig = np.linalg.eigvalsh(mass)
    bad = np.flatnonzero(eig[:, 0] <= DEFINITE_RTOL * np.abs(eig).max(axis=1))
    if bad.size:
        i = int(bad[0])
        when = f" (t = {float(t[i])!r} s)" if t is not None else ""
        raise SingularMassMatrix(
            f"{robot.name}: mass matrix is not positive definite at sample {i}{when}: eigenvalues "
            f"{eig[i].tolist()}; a joint moves no mass or inertia (check the masses and inertias)"
        )


def forward_dynamics(robot: Robot, t: np.ndarray, q: np.ndarray, dq: np.ndarray, Q: np.ndarray) -> Motion:
    """Joint accelerations produced by the actuator forces ``Q``: ``ddq = M^-1 (Q - h)``.

    Parameters
    ----------
    robot : Robot
    t : ndarray, shape (N,)
        Time, s, strictly increasing.
    q, dq : ndarray, shape (N, n)
        Joint positions (m or rad) and rates (m/s or rad/s).
    Q : ndarray, shape (N, n)
        Actuator forces and torques, N or N m.

    Returns
    -------
    Motion
        ``t``, ``q``, ``dq`` as given and ``ddq`` (N, n) in m/s^2 or rad/s^2: the motion whose
        inverse dynamics is ``Q``.

    Raises
    ------
    SingularMassMatrix
        If M is not positive definite at some sample (named in the message).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.dynamics import virtual_powers
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> robot, motion = ttr_robot(), ttr_motion(samples=201)
    >>> Q = virtual_powers(robot, motion).Q
    >>> np.allclose(forward_dynamics(robot, motion.t, motion.q, motion.dq, Q).ddq, motion.ddq)
    True
    """
    s = _states(robot, q=q, dq=dq, Q=Q)
    t = np.asarray(t, dtype=float)
    if t.shape != (s["q"].shape[0],):
        raise ValueError(f"t: expected shape ({s['q'].shape[0]},) (one time per sample of q), got {t.shape}")
    mass = mass_matrix(robot, s["q"])
    check_positive_definite(robot, mass, t)
    rhs = s["Q"] - bias_forces(robot, s["q"], s["dq"])
    factor = np.linalg.cholesky(mass)
    y = np.linalg.solve(factor, rhs[..., None])
    ddq = np.linalg.solve(factor.swapaxes(1, 2), y)[..., 0]
    check_finite(ddq, robot.joint_names, t, f"{robot.name}: forward-dynamics acceleration")
    return Motion(t, s["q"], s["dq"], ddq)
