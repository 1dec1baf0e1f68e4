"""Recursive kinematics of a serial chain, eq. (3)-(7) and (11)-(14) of the seed paper.

The recursion is written once on component tuples (see ``serialdyn._vec``), so it runs on NumPy
arrays over all samples of a motion at once and on SymPy symbols for closed forms. Velocities and
accelerations of body k are expressed in frame k, as in the paper:

.. math::
    \\omega_{k0} = a_{k,k-1}\\omega_{k-1,0} + \\dot\\varphi_k u_3,\\qquad
    v_{k0} = a_{k,k-1}(v_{k-1,0} + \\tilde\\omega_{k-1,0} r_{k,k-1}) + \\dot\\lambda_k u_3,

    \\varepsilon_{k0} = a_{k,k-1}\\varepsilon_{k-1,0} + \\ddot\\varphi_k u_3
        + \\dot\\varphi_k \\tilde\\omega_{k0} u_3,

    \\gamma_{k0} = a_{k,k-1}(\\gamma_{k-1,0} + (\\tilde\\omega_{k-1,0}^2
        + \\tilde\\varepsilon_{k-1,0}) r_{k,k-1}) + \\ddot\\lambda_k u_3
        + 2\\dot\\lambda_k \\tilde\\omega_{k0} u_3 .

For the TTR robot these reduce to the paper's eq. (11)-(13), where bodies 1 and 2 only translate.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any

import numpy as np

from serialdyn import _vec as V
from serialdyn.model import BodyPoint, JointType, Robot, find_point
from serialdyn.motion.core import Motion

NUMERIC_TRIG = SimpleNamespace(sin=np.sin, cos=np.cos)
"""The functions the recursion needs, for NumPy samples; the symbolic path passes SymPy's."""


@dataclass(frozen=True)
class ChainState:
    """Component form of the recursion (lists over bodies of ``_vec`` tuples).

    ``a_kk1[k]`` is a_{k,k-1}, ``r_kk1[k]`` is r_{k,k-1} in frame k-1, ``a_k0[k]`` and
    ``origin_0[k]`` the orientation and origin of frame k in T0; ``omega``, ``epsilon``, ``v``,
    ``gamma`` the angular velocity and acceleration of body k and the velocity and acceleration
    of O_k, all in frame k.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> state = chain_state(ttr_robot().bodies, [0.1, 0.2, 0.3], [0, 0, 0], [0, 0, 0])
    >>> len(state.origin_0), [round(float(x), 3) for x in state.origin_0[2]]
    (3, [0.1, 0.3, 1.0])
    """

    joints: tuple[JointType, ...]
    a_kk1: list[V.Mat]
    r_kk1: list[V.Vec]
    a_k0: list[V.Mat]
    origin_0: list[V.Vec]
    omega: list[V.Vec]
    epsilon: list[V.Vec]
    v: list[V.Vec]
    gamma: list[V.Vec]


def chain_state(bodies: Sequence[Any], q: Sequence, dq: Sequence, ddq: Sequence, trig=NUMERIC_TRIG) -> ChainState:
    """Run the forward recursion.

    Parameters
    ----------
    bodies : sequence
        Objects with ``joint``, ``rotation`` (3x3) and ``offset`` (3,), as :class:`Body`.
    q, dq, ddq : sequence of scalars
        One entry per joint: NumPy arrays of shape (N,), numbers or SymPy expressions.
    trig : namespace
        ``sin`` and ``cos`` for the scalar type.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> motion = ttr_motion(samples=5)
    >>> q, dq, ddq = joint_columns(motion)
    >>> state = chain_state(ttr_robot().bodies, q, dq, ddq)
    >>> stack_vecs(state.origin_0, 5).shape
    (5, 3, 3)
    """
    joints = tuple(JointType(b.joint) for b in bodies)
    a_kk1: list[V.Mat] = []
    r_kk1: list[V.Vec] = []
    a_k0: list[V.Mat] = []
    origin_0: list[V.Vec] = []
    omega: list[V.Vec] = []
    epsilon: list[V.Vec] = []
    vel: list[V.Vec] = []
    gamma: list[V.Vec] = []
    a_prev, o_prev = V.IDENTITY, V.ZERO
    w_prev = e_prev = v_prev = g_prev = V.ZERO
    for k, body in enumerate(bodies):
        rot = V.as_mat(body.rotation)
        offset = V.as_vec(body.offset)
        if joints[k] is JointType.REVOLUTE:
            a = V.mat_mat(V.rot_z_paper(trig.cos(q[k]), trig.sin(q[k])), rot)
            r = offset
        else:
            a = rot
            r = V.vadd(offset, V.vscale(q[k], rot[2]))
        w_p = V.cross(w_prev, r)
        e_p = V.vadd(V.cross(e_prev, r), V.cross(w_prev, w_p))
        w_in = V.mat_vec(a, w_prev)
        v_k = V.mat_vec(a, V.vadd(v_prev, w_p))
        gam_k = V.mat_vec(a, V.vadd(g_prev, e_p))
        e_k = V.mat_vec(a, e_prev)
        if joints[k] is JointType.REVOLUTE:
            w_k = V.vadd(w_in, V.vscale(dq[k], V.U3))
            e_k = V.vadd(e_k, V.vadd(V.vscale(ddq[k], V.U3), V.vscale(dq[k], V.cross_u3(w_in))))
        else:
            w_k = w_in
            v_k = V.vadd(v_k, V.vscale(dq[k], V.U3))
            coriolis = V.vscale(V.mul(2, dq[k]), V.cross_u3(w_in))
            gam_k = V.vadd(gam_k, V.vadd(V.vscale(ddq[k], V.U3), coriolis))
        o_k = V.vadd(o_prev, V.mat_t_vec(a_prev, r))
        a_prev = V.mat_mat(a, a_prev)
        o_prev = o_k
        a_kk1.append(a)
        r_kk1.append(r)
        a_k0.append(a_prev)
        origin_0.append(o_k)
        omega.append(w_k)
        epsilon.append(e_k)
        vel.append(v_k)
        gamma.append(gam_k)
        w_prev, e_prev, v_prev, g_prev = w_k, e_k, v_k, gam_k
    return ChainState(joints, a_kk1, r_kk1, a_k0, origin_0, omega, epsilon, vel, gamma)


@dataclass(frozen=True)
class PointState:
    """Component form of a body point's motion: position, velocity, acceleration in T0 and the
    velocity and acceleration in the body's frame (eq. 6, 14).

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> state = chain_state(ttr_robot().bodies, [0.1, 0.2, 0.0], [0, 0, 0], [0, 0, 0])
    >>> tip = point_state(state, 2, (0.0, -0.15, 0.0))
    >>> [round(float(x), 3) for x in tip.position_0]
    [0.1, 0.3, 0.85]
    """

    position_0: V.Vec
    velocity_0: V.Vec
    acceleration_0: V.Vec
    velocity: V.Vec
    acceleration: V.Vec


def point_state(state: ChainState, body: int, r: V.Vec) -> PointState:
    """Motion of the point with coordinates ``r`` in frame ``body`` (eq. 6 and 14):

    ``v_P = v_k0 + w~_k0 r``, ``gamma_P = gamma_k0 + (e~_k0 + w~_k0^2) r``,
    ``r_0^P = r_k0 + a_k0^T r``.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> state = chain_state(ttr_robot().bodies, [0.1, 0.2, 0.0], [1.0, 0, 0], [0, 0, 0])
    >>> [float(x) for x in point_state(state, 2, (0.0, -0.15, 0.0)).velocity_0]
    [1.0, 0.0, 0.0]
    """
    a = state.a_k0[body]
    w, e = state.omega[body], state.epsilon[body]
    w_r = V.cross(w, r)
    vel = V.vadd(state.v[body], w_r)
    acc = V.vadd(state.gamma[body], V.vadd(V.cross(e, r), V.cross(w, w_r)))
    pos = V.vadd(state.origin_0[body], V.mat_t_vec(a, r))
    return PointState(pos, V.mat_t_vec(a, vel), V.mat_t_vec(a, acc), vel, acc)


def joint_columns(motion: Motion) -> tuple[list, list, list]:
    """Contiguous per-joint columns of a motion, as the recursion takes them.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_motion
    >>> q, dq, ddq = joint_columns(ttr_motion(samples=5))
    >>> len(q), q[0].shape
    (3, (5,))
    """
    return (list(np.ascontiguousarray(motion.q.T)), list(np.ascontiguousarray(motion.dq.T)),
            list(np.ascontiguousarray(motion.ddq.T)))


def full(x, n: int) -> np.ndarray:
    """A component (exact number or array over samples) as an array of shape (N,).

    Examples
    --------
    >>> full(2.0, 3)
    array([2., 2., 2.])
    """
    return np.broadcast_to(np.asarray(x, dtype=float), (n,))


def stack_vecs(vecs: Sequence[V.Vec], n: int) -> np.ndarray:
    """Component vectors of several bodies as an array (N, len(vecs), 3).

    Examples
    --------
    >>> stack_vecs([(1.0, 2.0, 3.0)], 2)
    array([[[1., 2., 3.]],
    <BLANKLINE>
           [[1., 2., 3.]]])
    """
    return np.stack([np.stack([full(c, n) for c in vec], axis=-1) for vec in vecs], axis=1)


def stack_mats(mats: Sequence[V.Mat], n: int) -> np.ndarray:
    """Component matrices of several bodies as an array (N, len(mats), 3, 3).

    Examples
    --------
    >>> stack_mats([((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))], 2).shape
    (2, 1, 3, 3)
    """
    return np.stack([np.stack([np.stack([full(c, n) for c in row], axis=-1) for row in m], axis=-2)
                     for m in mats], axis=1)


@dataclass(frozen=True)
class Kinematics:
    """Positions, velocities and accelerations of every body along a motion (eq. 3-7, 11-13).

    Index ``[:, k]`` is the paper's body k + 1. Body quantities are in the body's own frame.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Time, s.
    a_kk1 : ndarray, shape (N, n, 3, 3)
        a_{k,k-1}: frame k-1 coordinates to frame k coordinates.
    r_kk1 : ndarray, shape (N, n, 3)
        r_{k,k-1}: O_k relative to O_{k-1} in frame k-1, m.
    a_k0 : ndarray, shape (N, n, 3, 3)
        a_{k0}: T0 coordinates to frame k coordinates (eq. 7).
    origin_0 : ndarray, shape (N, n, 3)
        O_k in T0, m (eq. 4).
    omega, epsilon : ndarray, shape (N, n, 3)
        omega_k0 (rad/s) and epsilon_k0 (rad/s^2) in frame k.
    v, gamma : ndarray, shape (N, n, 3)
        v_k0 (m/s) and gamma_k0 (m/s^2), velocity and acceleration of O_k, in frame k.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> kin = kinematics(ttr_robot(), ttr_motion(samples=5))
    >>> kin.omega.shape, kin.origin_0.shape
    ((5, 3, 3), (5, 3, 3))
    """

    t: np.ndarray
    a_kk1: np.ndarray
    r_kk1: np.ndarray
    a_k0: np.ndarray
    origin_0: np.ndarray
    omega: np.ndarray
    epsilon: np.ndarray
    v: np.ndarray
    gamma: np.ndarray


def kinematics(robot: Robot, motion: Motion) -> Kinematics:
    """Recursive kinematics of every body along ``motion``.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> kinematics(ttr_robot(), ttr_motion(samples=5)).origin_0[0, 2]
    array([0. , 0.1, 1. ])
    """
    motion.require_joints(robot)
    n = motion.samples
    s = chain_state(robot.bodies, *joint_columns(motion))
    return Kinematics(
        t=motion.t,
        a_kk1=stack_mats(s.a_kk1, n),
        r_kk1=stack_vecs(s.r_kk1, n),
        a_k0=stack_mats(s.a_k0, n),
        origin_0=stack_vecs(s.origin_0, n),
        omega=stack_vecs(s.omega, n),
        epsilon=stack_vecs(s.epsilon, n),
        v=stack_vecs(s.v, n),
        gamma=stack_vecs(s.gamma, n),
    )


@dataclass(frozen=True)
class PointKinematics:
    """Motion of a point fixed on a body (eq. 6, 10, 14 for the tip G).

    Attributes
    ----------
    t : ndarray, shape (N,)
        Time, s.
    position_0, velocity_0, acceleration_0 : ndarray, shape (N, 3)
        In T0: m, m/s, m/s^2.
    velocity, acceleration : ndarray, shape (N, 3)
        The same vectors in the frame of the body that carries the point (the paper's v_G, gamma_G).

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> tip = point_kinematics(ttr_robot(), ttr_motion(samples=5), "G")
    >>> tip.position_0.shape, tip.velocity_0.shape, tip.acceleration_0.shape
    ((5, 3), (5, 3), (5, 3))
    """

    t: np.ndarray
    position_0: np.ndarray
    velocity_0: np.ndarray
    acceleration_0: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


def point_kinematics(robot: Robot, motion: Motion, point: BodyPoint | str | None = None) -> PointKinematics:
    """Position, velocity and acceleration of a body point along ``motion``.

    ``point`` is a :class:`BodyPoint`, the name of one of the robot's points or ``O<k>``, or
    ``None`` for the robot's tip (see :func:`serialdyn.model.find_point`).

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> point_kinematics(ttr_robot(), ttr_motion(samples=5), "G").position_0[0]
    array([0.  , 0.1 , 0.85])
    """
    motion.require_joints(robot)
    point = find_point(robot, point)
    s = chain_state(robot.bodies[: point.body + 1], *joint_columns(motion))
    return point_kinematics_of(s, motion, point)


def point_kinematics_of(state: ChainState, motion: Motion, point: BodyPoint) -> PointKinematics:
    """:func:`point_kinematics` from the chain's state along ``motion`` (:func:`chain_state` of at
    least the bodies up to the point's, at the motion's joint columns): several points, and the
    Jacobians of :func:`serialdyn.jacobians.jacobian_columns`, from one recursion.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> robot, motion = ttr_robot(), ttr_motion(samples=5)
    >>> state = chain_state(robot.bodies, *joint_columns(motion))
    >>> point_kinematics_of(state, motion, robot.point("G")).position_0[0]
    array([0.  , 0.1 , 0.85])
    """
    p = point_state(state, point.body, V.as_vec(point.position))
    vecs = [p.position_0, p.velocity_0, p.acceleration_0, p.velocity, p.acceleration]
    arrays = stack_vecs(vecs, motion.samples)
    return PointKinematics(motion.t, *(arrays[:, i] for i in range(len(vecs))))
