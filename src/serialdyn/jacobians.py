"""Jacobians of body points, eq. (15)-(19) of the seed paper generalised to any chain.

The geometric Jacobian of a point P on body k maps the joint rates to ``[v_P; omega_k0]``
(stacked ``[linear; angular]`` as in eq. 15). Column j is ``[z_j; 0]`` for a prismatic joint and
``[z_j x (P - O_j); z_j]`` for a revolute joint, where ``z_j = a_j0^T u3`` is the axis of joint j in
T0; columns of joints beyond body k are zero.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from serialdyn import _vec as V
from serialdyn.kinematics import ChainState, chain_state, joint_columns, stack_mats, stack_vecs
from serialdyn.model import BodyPoint, JointType, Robot, find_point
from serialdyn.motion.core import Motion

SINGULAR_RTOL = 1e-9
"""A Jacobian is reported singular where its smallest singular value is at most this fraction of
its largest: far above rounding error (1e-16), far below any pose a controller should use."""


def jacobian_columns(state: ChainState, body: int, r: V.Vec) -> list[tuple[V.Vec, V.Vec]]:
    """Columns ``(linear, angular)`` in T0 of the Jacobian of the point ``r`` (frame ``body``),
    one per joint up to ``body``, in component form.

    Examples
    --------
    >>> from serialdyn.kinematics import chain_state
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> state = chain_state(ttr_robot().bodies, [0.1, 0.2, 0.3], [0, 0, 0], [0, 0, 0])
    >>> jacobian_columns(state, 2, (0.0, 0.0, 0.0))
    [((1, 0, 0), (0, 0, 0)), ((0, 1, 0), (0, 0, 0)), ((0, 0, 0), (0, 1, 0))]

    O3 lies on the revolute axis: the slides move it, the revolute joint only turns its frame.
    """
    a = state.a_k0[body]
    p = V.vadd(state.origin_0[body], V.mat_t_vec(a, r))
    cols = []
    for j in range(body + 1):
        z = state.a_k0[j][2]
        if state.joints[j] is JointType.PRISMATIC:
            cols.append((z, V.ZERO))
        else:
            cols.append((V.cross(z, V.vsub(p, state.origin_0[j])), z))
    return cols


def _jacobian_0(robot: Robot, motion: Motion, pt: BodyPoint) -> tuple[ChainState, np.ndarray]:
    motion.require_joints(robot)
    state = chain_state(robot.bodies[: pt.body + 1], *joint_columns(motion))
    return state, jacobian_0_of(state, robot, motion.samples, pt)


def jacobian_0_of(state: ChainState, robot: Robot, n: int, pt: BodyPoint) -> np.ndarray:
    """:func:`point_jacobian_0` (N, 6, n) from the chain's state at N samples (:func:`chain_state`
    of at least the bodies up to the point's), which other points' kinematics share.

    Examples
    --------
    >>> from serialdyn.kinematics import chain_state, joint_columns
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> robot, motion = ttr_robot(), ttr_motion(samples=5)
    >>> state = chain_state(robot.bodies, *joint_columns(motion))
    >>> (jacobian_0_of(state, robot, 5, robot.point("G")) == point_jacobian_0(robot, motion, "G")).all()
    np.True_
    """
    cols = jacobian_columns(state, pt.body, V.as_vec(pt.position))
    jac = np.zeros((n, 6, robot.n))
    jac[:, :3, : len(cols)] = np.swapaxes(stack_vecs([c[0] for c in cols], n), 1, 2)
    jac[:, 3:, : len(cols)] = np.swapaxes(stack_vecs([c[1] for c in cols], n), 1, 2)
    return jac


def point_jacobian_0(robot: Robot, motion: Motion, point: BodyPoint | str | None = None) -> np.ndarray:
    """Geometric Jacobian in T0 of a body point (default: the robot's tip).

    Returns
    -------
    ndarray, shape (N, 6, n)
        Rows ``[v_P; omega]`` in T0 (m/s and rad/s per unit joint rate); columns in joint order.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> J = point_jacobian_0(ttr_robot(), ttr_motion(samples=5), "G")
    >>> J.shape
    (5, 6, 3)
    >>> J[0, :, :2]
    array([[1., 0.],
           [0., 1.],
           [0., 0.],
           [0., 0.],
           [0., 0.],
           [0., 0.]])

    The two slides move G along x0 and y0 and do not turn it.
    """
    return _jacobian_0(robot, motion, find_point(robot, point))[1]


def point_jacobian_body(robot: Robot, motion: Motion, point: BodyPoint | str | None = None) -> np.ndarray:
    """Geometric Jacobian of a body point expressed in the frame of its body (the paper's [J], eq. 15).

    Returns
    -------
    ndarray, shape (N, 6, n)
        Rows ``[v_P; omega_k0]`` in frame k.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> robot, motion = ttr_robot(), ttr_motion(samples=5)
    >>> J0, Jb = point_jacobian_0(robot, motion, "G"), point_jacobian_body(robot, motion, "G")
    >>> np.allclose(np.linalg.norm(J0[:, :3], axis=1), np.linalg.norm(Jb[:, :3], axis=1))
    True

    The same velocities, in another frame: the columns keep their lengths.
    """
    pt = find_point(robot, point)
    state, jac0 = _jacobian_0(robot, motion, pt)
    a = stack_mats([state.a_k0[pt.body]], motion.samples)[:, 0]
    return np.concatenate([a @ jac0[:, :3], a @ jac0[:, 3:]], axis=1)


@dataclass(frozen=True)
class Singularities:
    """Where a Jacobian loses rank along a motion.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Time, s.
    ratio : ndarray, shape (N,)
        Smallest over largest singular value (1 is isotropic, 0 singular).
    singular : ndarray of bool, shape (N,)
        Samples with ``ratio <= rtol``.
    rtol : float
        The threshold used.

    Examples
    --------
    >>> import numpy as np
    >>> s = singularities(np.array([np.eye(2), [[1.0, 0.0], [0.0, 0.0]]]), np.array([0.0, 1.0]))
    >>> s.ratio, s.singular
    (array([1., 0.]), array([False,  True]))
    """

    t: np.ndarray
    ratio: np.ndarray
    singular: np.ndarray
    rtol: float

    @property
    def instants(self) -> np.ndarray:
        """Time of the least-conditioned sample of each run of singular samples, s."""
        idx = np.flatnonzero(self.singular)
        if idx.size == 0:
            return np.empty(0)
        runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
        return np.array([self.t[run[np.argmin(self.ratio[run])]] for run in runs])

    @property
    def intervals(self) -> list[tuple[float, float, int]]:
        """Runs of consecutive singular samples as ``(t_first, t_last, count)``."""
        idx = np.flatnonzero(self.singular)
        if idx.size == 0:
            return []
        runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
        return [(float(self.t[r[0]]), float(self.t[r[-1]]), int(r.size)) for r in runs]

    @property
    def near_instants(self) -> np.ndarray:
        """Times of the interior local minima of ``ratio`` below ``sqrt(rtol)``: singular instants
        that may fall between samples, s."""
        r = self.ratio
        if r.size < 3:
            return np.empty(0)
        inner = (r[1:-1] <= r[:-2]) & (r[1:-1] < r[2:]) & (r[1:-1] <= np.sqrt(self.rtol))
        return self.t[1:-1][inner & ~self.singular[1:-1]]


def singularities(jacobian: np.ndarray, t: np.ndarray, rtol: float = SINGULAR_RTOL) -> Singularities:
    """Rank loss of a batch of Jacobians ``(N, m, n)`` (for instance the positional rows ``[:, :3]``).

    Examples
    --------
    >>> import numpy as np
    >>> J = np.array([[[1.0, 0.0], [0.0, 2.0]], [[1.0, 2.0], [2.0, 4.0]]])
    >>> singularities(J, np.array([0.0, 0.5])).singular
    array([False,  True])
    """
    sv = np.linalg.svd(jacobian, compute_uv=False)
    largest = sv[:, 0]
    ratio = np.divide(sv[:, -1], largest, out=np.zeros_like(largest), where=largest > 0)
    return Singularities(np.asarray(t), ratio, ratio <= rtol, rtol)
