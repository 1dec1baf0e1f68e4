"""Inverse dynamics by the recursive Newton-Euler method, in the world frame T0.

An implementation independent of the virtual-powers code (eq. 20-21 of the seed paper): it works on
plain NumPy arrays of world-frame vectors, shape (N, 3), and matrices, shape (N, 3, 3), and applies
Newton's and Euler's laws to each body in turn. The paper (section 2) states that this method gives
the same actuator forces as virtual powers; the tests check it.

Forward recursion, from the base outwards, with ``z_k`` the joint axis of body k in T0 (the third
column of the orientation ``a_{k0}^T``), ``d_k`` the vector from O_{k-1} to O_k and
``rho_k`` from O_k to the centre of mass C_k:

.. math::
    \\omega_k = \\omega_{k-1} + \\dot\\varphi_k z_k,\\qquad
    \\dot\\omega_k = \\dot\\omega_{k-1} + \\ddot\\varphi_k z_k + \\dot\\varphi_k\\,\\omega_{k-1}\\times z_k,

    a_{O_k} = a_{O_{k-1}} + \\dot\\omega_{k-1}\\times d_k + \\omega_{k-1}\\times(\\omega_{k-1}\\times d_k)
        + \\ddot\\lambda_k z_k + 2\\dot\\lambda_k\\,\\omega_{k-1}\\times z_k,

    a_{C_k} = a_{O_k} + \\dot\\omega_k\\times\\rho_k + \\omega_k\\times(\\omega_k\\times\\rho_k),

(revolute joints contribute the ``phi`` terms, prismatic joints the ``lambda`` terms). Backward
recursion of the force ``f_k`` and moment ``n_k`` (about O_k) that body k-1 exerts on body k, with
``g`` the gravity vector and ``I_k`` the inertia about C_k in T0:

.. math::
    f_k = f_{k+1} + m_k (a_{C_k} - g),\\qquad
    n_k = n_{k+1} + d_{k+1}\\times f_{k+1} + \\rho_k\\times m_k (a_{C_k} - g)
        + I_k\\dot\\omega_k + \\omega_k\\times I_k\\omega_k,

and the actuator force is the projection of the joint reaction on the joint axis:
``Q_k = z_k . f_k`` (prismatic) or ``Q_k = z_k . n_k`` (revolute).

References
----------
J. Y. S. Luh, M. W. Walker, R. P. C. Paul, "On-line computational scheme for mechanical
manipulators", J. Dyn. Sys., Meas., Control 102 (1980) 69-76.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from serialdyn.dynamics.common import JointForces, Method, check_finite
from serialdyn.model import JointType, Robot
from serialdyn.motion.core import Motion

DEFAULT_CHUNK = 16384
"""Samples evaluated together: large enough to amortise Python overhead, small enough for memory."""


@dataclass(frozen=True)
class ChainPlacement:
    """Where each body is, in T0.

    Attributes
    ----------
    orientation : ndarray, shape (N, n, 3, 3)
        Columns are the axes of frame k in T0 (the paper's ``a_{k0}^T``).
    origin : ndarray, shape (N, n, 3)
        O_k in T0, m.
    axis : ndarray, shape (N, n, 3)
        Joint axis ``z_k`` of body k in T0 (unit vector).
    com : ndarray, shape (N, n, 3)
        Centre of mass C_k in T0, m.
    """

    orientation: np.ndarray
    origin: np.ndarray
    axis: np.ndarray
    com: np.ndarray


def rotation_z(angle: np.ndarray) -> np.ndarray:
    """Rotation about z by ``angle`` (N,) as (N, 3, 3): maps frame coordinates to parent ones."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros((*np.shape(angle), 3, 3))
    out[..., 0, 0] = c
    out[..., 0, 1] = -s
    out[..., 1, 0] = s
    out[..., 1, 1] = c
    out[..., 2, 2] = 1.0
    return out


def chain_placement(robot: Robot, q: np.ndarray) -> ChainPlacement:
    """Orientations, origins, joint axes and centres of mass of all bodies in T0 at ``q`` (N, n).

    The orientation of frame k in frame k-1 is ``rotation^T Rz(q_k)`` for a revolute joint and
    ``rotation^T`` for a prismatic one; O_k is at ``offset (+ q_k z_k)`` in frame k-1.
    """
    samples = q.shape[0]
    orientation = np.empty((samples, robot.n, 3, 3))
    origin = np.empty((samples, robot.n, 3))
    axis = np.empty((samples, robot.n, 3))
    com = np.empty((samples, robot.n, 3))
    r_prev = np.broadcast_to(np.eye(3), (samples, 3, 3))
    p_prev = np.zeros((samples, 3))
    for k, body in enumerate(robot.bodies):
        fixed = r_prev @ body.rotation.T
        z = fixed[:, :, 2]
        p = p_prev + r_prev @ body.offset
        if body.joint is JointType.REVOLUTE:
            r_k = fixed @ rotation_z(q[:, k])
        else:
            r_k = fixed
            p = p + q[:, k, None] * z
        orientation[:, k] = r_k
        origin[:, k] = p
        axis[:, k] = z
        com[:, k] = p + r_k @ body.com
        r_prev, p_prev = r_k, p
    return ChainPlacement(orientation, origin, axis, com)


def newton_euler_forces(robot: Robot, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray,
                        gravity: np.ndarray | None = None) -> np.ndarray:
    """Actuator forces and torques Q (N, n) at the states ``(q, dq, ddq)``, each (N, n).

    ``gravity`` (3,) replaces the robot's gravity vector (a zero vector switches it off, as the
    mass-matrix computation needs). Samples are evaluated :data:`DEFAULT_CHUNK` at a time.
    """
    g = robot.gravity if gravity is None else np.asarray(gravity, dtype=float)
    out = np.empty(q.shape)
    for start in range(0, q.shape[0], DEFAULT_CHUNK):
        sl = slice(start, start + DEFAULT_CHUNK)
        out[sl] = _forces(robot, q[sl], dq[sl], ddq[sl], g)
    return out


def _forces(robot: Robot, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray, g: np.ndarray) -> np.ndarray:
    place = chain_placement(robot, q)
    samples, n = q.shape
    w_prev = np.zeros((samples, 3))
    dw_prev = np.zeros((samples, 3))
    a_prev = np.zeros((samples, 3))
    p_prev = np.zeros((samples, 3))
    inertial_force = np.empty((samples, n, 3))
    inertial_moment = np.empty((samples, n, 3))
    rho = place.com - place.origin
    for k, body in enumerate(robot.bodies):
        z = place.axis[:, k]
        d = place.origin[:, k] - p_prev
        a_o = a_prev + np.cross(dw_prev, d) + np.cross(w_prev, np.cross(w_prev, d))
        if body.joint is JointType.REVOLUTE:
            w = w_prev + dq[:, k, None] * z
            dw = dw_prev + ddq[:, k, None] * z + dq[:, k, None] * np.cross(w_prev, z)
        else:
            w, dw = w_prev, dw_prev
            a_o = a_o + ddq[:, k, None] * z + 2.0 * dq[:, k, None] * np.cross(w_prev, z)
        r_k = place.orientation[:, k]
        inertia_0 = r_k @ body.inertia_com @ np.swapaxes(r_k, -1, -2)
        a_c = a_o + np.cross(dw, rho[:, k]) + np.cross(w, np.cross(w, rho[:, k]))
        f = body.mass * (a_c - g)
        inertial_force[:, k] = f
        inertial_moment[:, k] = (np.cross(rho[:, k], f) + np.einsum("nij,nj->ni", inertia_0, dw)
                                 + np.cross(w, np.einsum("nij,nj->ni", inertia_0, w)))
        w_prev, dw_prev, a_prev, p_prev = w, dw, a_o, place.origin[:, k]
    out = np.empty((samples, n))
    f_next = np.zeros((samples, 3))
    n_next = np.zeros((samples, 3))
    for k in range(n - 1, -1, -1):
        lever = place.origin[:, k + 1] - place.origin[:, k] if k < n - 1 else np.zeros((samples, 3))
        n_k = n_next + np.cross(lever, f_next) + inertial_moment[:, k]
        f_k = f_next + inertial_force[:, k]
        reaction = f_k if robot.bodies[k].joint is JointType.PRISMATIC else n_k
        out[:, k] = np.einsum("ni,ni->n", reaction, place.axis[:, k])
        f_next, n_next = f_k, n_k
    return out


def newton_euler(robot: Robot, motion: Motion) -> JointForces:
    """Actuator forces and torques along ``motion`` by recursive Newton-Euler in T0.

    Parameters
    ----------
    robot : Robot
    motion : Motion
        With ``motion.n == robot.n``.

    Returns
    -------
    JointForces
        ``Q`` of shape (N, n), in N (prismatic) or N m (revolute).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.dynamics import virtual_powers
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> robot, motion = ttr_robot(), ttr_motion(samples=201)
    >>> np.allclose(newton_euler(robot, motion).Q, virtual_powers(robot, motion).Q)
    True
    """
    motion.require_joints(robot)
    with np.errstate(over="ignore", invalid="ignore"):
        # An overflow is reported by check_finite, with the joint and the sample.
        out = newton_euler_forces(robot, motion.q, motion.dq, motion.ddq)
    check_finite(out, robot.joint_names, motion.t, f"{robot.name}: Newton-Euler force", robot=robot,
                 motion=motion)
    return JointForces.of(robot, motion.t, out, Method.NEWTON_EULER.value)

