"""Inverse kinematics along a path: joint motions that make a body point follow a target.

:class:`NumericalIK` solves it for any chain: Newton steps with damped least squares on the analytic
Jacobian (:func:`serialdyn.jacobians.jacobian_columns`), continued along the path (each block of
samples starts from a Taylor prediction of the last solved sample), within the joint limits
``Body.q_min``/``q_max``. A robot type may offer a closed form for some points, with the same result
objects (:attr:`serialdyn.robots.Capabilities.closed_form_ik`, such as eq. 9 of the seed paper).

Two strategies give the same joint motion (to the convergence tolerance :data:`IK_RTOL`) and the same
stops. ``"continuation"`` solves block after block with the pseudo-inverse of the task Jacobian (an
SVD per sample and Newton step). ``"batched"`` (the default) first follows every
:data:`COARSE_STRIDE`-th sample, block by block from the last solved one, then runs Newton on all
samples at once, :data:`NEWTON_CHUNK` at a time, each started from the Taylor prediction of the
coarse sample before it; both passes take a damped least-squares step (:func:`damped_step`, one
k x k solve per sample instead of an SVD) and the rates from one LU solve per sample; from the first
sample where anything fails (no convergence, a jump, a limit, a singular pose, a rate off the task)
the continuation takes over, so that an error stops at the same sample with the same reason.

Rates and accelerations are never differenced: ``dq = J^+ v`` and ``ddq = J^+ (a - dJ/dt dq)``,
where ``dJ/dt dq`` is the point's acceleration at ``ddq = 0`` from the kinematic recursion.

The task is the position of the point (3 rows) or, when an orientation is requested, the position
and the orientation of its body (6 rows). A joint that cannot move the point (one beyond its body,
or the revolute joint of its own body when the point is on that axis) is left out and keeps its
initial value. When more joints than task rows remain, the redundancy is
resolved by holding the null-space coordinates of the first sample fixed: ``Z^T (q - q_0) = 0``
with ``Z`` a constant basis of the null space of ``J(q_0)``. This makes ``q(t)`` a function of
the path alone, so that ``q``, ``dq`` and ``ddq`` stay derivatives of one another.

An unreachable point, a joint beyond its limits or a singular Jacobian stops the solution with an
:class:`IKError` that gives the time and the point and carries the samples solved before it.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

from serialdyn import _vec as V
from serialdyn.jacobians import SINGULAR_RTOL, jacobian_columns
from serialdyn.kinematics import chain_state, point_state, stack_vecs
from serialdyn.model import BodyPoint, JointType, Robot, find_point, joint_units
from serialdyn.motion.core import Motion
from serialdyn.motion.paper import ScalarLaw
from serialdyn.parallel import ordered_map

IK_RTOL = 1e-12
"""Largest position error accepted, as a fraction of the size of the problem (the largest
coordinate of the path or of the robot's offsets); orientation errors in rad times that size."""

AVOID_ITERATIONS = 60
AVOID_MAX_STEP = 0.2
"""Largest change of the joints in one step down the redundancy cost, rad or m."""
AVOID_GRADIENT_STEP = 1e-6
"""Central-difference step for the gradient of the redundancy cost in joint space (a search
direction, not a rate: the motion's rates stay analytic)."""
AVOID_RTOL = 1e-9
"""The descent stops when a step lowers the cost by less than this fraction."""

MAX_BLOCK = 512
"""Most samples solved together from one prediction."""

COARSE_STRIDE = 16
"""The batched strategy follows every 16th sample by continuation first; every other sample starts
Newton from the prediction of the coarse sample before it, at most 15 samples away."""

NEWTON_CHUNK = 8192

COARSE_BLOCK = 64
"""Coarse samples in the first block of the coarse pass; a block doubles while Newton converges on
all its samples in a few steps, and shrinks to what converged otherwise."""
"""Samples solved together by the batched strategy: memory stays bounded at any length."""

DLS_DAMPING = 1e-12
"""Damping of a least-squares step, a fraction of the mean squared singular value of the task
Jacobian (``trace(A^T A) / k``): below the rounding error of ``A^T A`` wherever a pose is accepted
(``sigma_min / sigma_max`` far above ``sqrt(DLS_DAMPING)``), so Newton converges as with the
pseudo-inverse, and the solve never fails on a rank-deficient matrix."""

STRATEGIES = ("batched", "continuation")
"""How :meth:`NumericalIK.solve` follows a path (see the module's description)."""

NEWTON_ITERATIONS = 12

BOUND_SIZES = 16
"""Batch sizes for which a solver keeps its recorded kinematics bound to buffers (the coarse pass's
blocks vary in size; the sizes beyond are bound again)."""
LM_ITERATIONS = 400


class IKError(RuntimeError):
    """The path cannot be followed beyond some sample.

    Attributes
    ----------
    reason : str
        ``"unreachable"``, ``"joint limit"``, ``"singular"`` or ``"jump"``.
    t : float
        Time of the first sample that failed, s.
    point : ndarray, shape (3,)
        The target position there, m, T0.
    sample : int
        Its index.
    partial : IKSolution or None
        The samples before it (None when the first sample failed).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.ik import IKError, NumericalIK, PointTarget
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> far = PointTarget(np.array([0.0]), np.array([[0.0, 0.2, 2.0]]), np.zeros((1, 3)), np.zeros((1, 3)))
    >>> try:
    ...     NumericalIK(ttr_robot(), "O3").solve(far)  # O3 stays at the height l1 = 1 m
    ... except IKError as exc:
    ...     print(exc.reason, exc.sample, exc.partial)
    unreachable 0 None
    """

    def __init__(self, reason: str, message: str, t: float, point: np.ndarray, sample: int,
                 partial: IKSolution | None):
        super().__init__(message)
        self.reason = reason
        self.t = t
        self.point = np.asarray(point, dtype=float)
        self.sample = sample
        self.partial = partial


@dataclass(frozen=True)
class PointTarget:
    """Where a point must be along time.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Time, s.
    position, velocity, acceleration : ndarray, shape (N, 3)
        In T0: m, m/s, m/s^2.
    orientation : ndarray, shape (3, 3) or (N, 3, 3), or None
        The orientation of the point's body, constant or at each sample: its columns are the body
        frame's x, y, z axes in T0 (the transpose of the paper's ``a_k0``). None leaves it free.
    angular_velocity, angular_acceleration : ndarray, shape (N, 3), or None
        ``omega`` (rad/s) and ``epsilon`` (rad/s^2) of that orientation in T0 (None: it is constant),
        for instance a torch frame turning with the seam (:func:`serialdyn.motion.torch.torch_frames`).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.ik import PointTarget
    >>> t = np.linspace(0.0, 1.0, 3)
    >>> target = PointTarget(t, np.column_stack([0.1 * t, np.full(3, 0.2), np.ones(3)]),
    ...                      np.tile([0.1, 0.0, 0.0], (3, 1)), np.zeros((3, 3)))
    >>> target.slice(slice(1, 3)).position.tolist()
    [[0.05, 0.2, 1.0], [0.1, 0.2, 1.0]]
    >>> target.rates()[0].shape  # no orientation: omega and epsilon are zero
    (3, 3)
    """

    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    orientation: np.ndarray | None = None
    angular_velocity: np.ndarray | None = None
    angular_acceleration: np.ndarray | None = None

    def slice(self, idx) -> PointTarget:
        orientation = self.orientation
        if orientation is not None and np.ndim(orientation) == 3:
            orientation = orientation[idx]
        w, e = self.angular_velocity, self.angular_acceleration
        return PointTarget(self.t[idx], self.position[idx], self.velocity[idx], self.acceleration[idx],
                           orientation, None if w is None else w[idx], None if e is None else e[idx])

    def rotations(self) -> np.ndarray:
        """The orientation at every sample, (N, 3, 3)."""
        return np.broadcast_to(self.orientation, (self.t.shape[0], 3, 3))

    def rates(self) -> tuple[np.ndarray, np.ndarray]:
        """``omega`` and ``epsilon`` at every sample (zero for a constant orientation), each (N, 3)."""
        zero = np.zeros((self.t.shape[0], 3))
        return (zero if self.angular_velocity is None else self.angular_velocity,
                zero if self.angular_acceleration is None else self.angular_acceleration)


@dataclass(frozen=True)
class IKSolution:
    """A joint motion that follows a target.

    Attributes
    ----------
    motion : Motion
        ``q``, ``dq``, ``ddq`` over the target's samples.
    point : BodyPoint
        The point that follows the target.
    active : tuple of int
        The joints the solver moves (0-based); the others keep their initial values.
    residual : ndarray, shape (N,)
        Largest position error (m) and orientation error (rad) left at each sample.
    ratio : ndarray, shape (N,)
        Smallest over largest singular value of the task Jacobian over the active joints.
    manipulability : ndarray, shape (N,)
        Product of its singular values, ``sqrt(det(J J^T))`` when it has at most as many rows as
        columns (m^k for k positional rows).
    method : str

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.ik import NumericalIK, PointTarget
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> t = np.linspace(0.0, 1.0, 3)
    >>> target = PointTarget(t, np.column_stack([0.1 * t, np.full(3, 0.2), np.ones(3)]),
    ...                      np.tile([0.1, 0.0, 0.0], (3, 1)), np.zeros((3, 3)))
    >>> solution = NumericalIK(ttr_robot(), "O3").solve(target)
    >>> solution.point.name, solution.active, float(solution.residual.max()) < 1e-12
    ('O3', (0, 1), True)
    >>> print(solution.ratio, solution.manipulability)  # two orthogonal slides: perfectly conditioned
    [1. 1. 1.] [1. 1. 1.]
    """

    motion: Motion
    point: BodyPoint
    active: tuple[int, ...]
    residual: np.ndarray
    ratio: np.ndarray
    manipulability: np.ndarray
    method: str


def active_joints(robot: Robot, point: BodyPoint, orientation: bool) -> tuple[int, ...]:
    """Joints that can move ``point`` (and its body's orientation when ``orientation``).

    Examples
    --------
    >>> from serialdyn.ik import active_joints
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> robot = ttr_robot()
    >>> active_joints(robot, robot.point("O3"), False), active_joints(robot, robot.point("G"), False)
    ((0, 1), (0, 1, 2))
    """
    on_axis = not np.any(point.position[:2])
    out = []
    for j in range(point.body + 1):
        if (not orientation and j == point.body and on_axis
                and robot.bodies[j].joint is JointType.REVOLUTE):
            continue
        out.append(j)
    return tuple(out)


def rotation_vector(r: np.ndarray) -> np.ndarray:
    """The rotation vector (axis times angle, rad) of rotation matrices ``r`` (N, 3, 3).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.ik import rotation_vector
    >>> quarter_turn_z = np.array([[[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]])
    >>> print(rotation_vector(quarter_turn_z).round(6))  # rad
    [[0.       0.       1.570796]]
    """
    v = 0.5 * np.stack([r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1]], axis=-1)
    c = np.clip(0.5 * (np.trace(r, axis1=1, axis2=2) - 1.0), -1.0, 1.0)
    s = np.linalg.norm(v, axis=-1)
    angle = np.arctan2(s, c)
    factor = np.where(s > 1e-8, angle / np.where(s > 1e-8, s, 1.0), 1.0 + s**2 / 6.0)
    out = v * factor[:, None]
    flip = c < -0.9
    if flip.any():
        # (R + R^T) / 2 - cos(angle) E = (1 - cos(angle)) a a^T: its largest column gives the axis a
        sym = 0.5 * (r[flip] + np.swapaxes(r[flip], 1, 2)) - c[flip][:, None, None] * np.eye(3)
        col = np.argmax(np.einsum("nii->ni", sym), axis=1)
        axis = sym[np.arange(col.size), :, col]
        axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
        sign = np.where(np.einsum("ni,ni->n", axis, v[flip]) < 0, -1.0, 1.0)
        out[flip] = axis * (sign * angle[flip])[:, None]
    return out


def _length_scale(robot: Robot, target: PointTarget) -> float:
    offsets = sum(float(np.linalg.norm(b.offset)) for b in robot.bodies)
    points = max((float(np.linalg.norm(p.position)) for p in robot.points), default=0.0)
    return max(float(np.abs(target.position).max()), offsets + points, 1e-3)


def _limit_violation(robot: Robot, q: np.ndarray, slack: float) -> tuple[int, int, str] | None:
    """First (sample, joint, message) where ``q`` leaves the joint limits, or None."""
    lo = np.array([b.q_min for b in robot.bodies])
    hi = np.array([b.q_max for b in robot.bodies])
    bad = (q < lo - slack) | (q > hi + slack)
    if not bad.any():
        return None
    i = int(np.flatnonzero(bad.any(axis=1))[0])
    j = int(np.flatnonzero(bad[i])[0])
    b = robot.bodies[j]
    unit = joint_units(robot).position[j]
    which, limit = ("lower", b.q_min) if q[i, j] < b.q_min else ("upper", b.q_max)
    return i, j, f"joint {b.joint_name!r} reaches {q[i, j]:.6g} {unit}, beyond its {which} limit {limit:.6g} {unit}"


def check_limits(robot: Robot, motion: Motion, point: np.ndarray | None = None) -> None:
    """Raise :class:`IKError` at the first sample where a joint leaves its stroke limits.

    Examples
    --------
    >>> import dataclasses
    >>> import numpy as np
    >>> from serialdyn.ik import IKError, check_limits
    >>> from serialdyn.motion import Motion
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> robot = ttr_robot()
    >>> bar = dataclasses.replace(robot.bodies[0], q_max=0.05)
    >>> short = dataclasses.replace(robot, bodies=(bar, *robot.bodies[1:]))
    >>> q = np.array([[0.0, 0.1, 0.0], [0.1, 0.1, 0.0]])
    >>> try:
    ...     check_limits(short, Motion(np.array([0.0, 1.0]), q, np.zeros((2, 3)), np.zeros((2, 3))))
    ... except IKError as exc:
    ...     print(exc)
    t = 1 s: joint 'lambda10' reaches 0.1 m, beyond its upper limit 0.05 m
    """
    found = _limit_violation(robot, motion.q, 0.0)
    if found is None:
        return
    i, _, msg = found
    where = np.asarray(point[i]) if point is not None else np.full(3, np.nan)
    raise IKError("joint limit", f"t = {motion.t[i]:.6g} s: {msg}", float(motion.t[i]), where, i, None)


def _fmt(p: np.ndarray) -> str:
    return "[" + ", ".join(f"{x:.6g}" for x in p) + "] m"


def redundancy_cost(robot: Robot, point: BodyPoint, q: np.ndarray, active: tuple[int, ...]) -> np.ndarray:
    """What the redundancy of a task is spent on, per configuration ``q`` (N, n): shape (N,).

    .. math::
        H(q) = \\frac{1}{k} \\sum_j \\left(\\frac{q_j - \\bar q_j}{\\Delta_j / 2}\\right)^2
               - \\ln \\frac{\\sigma_{min}}{\\sigma_{max}}

    over the ``k`` active joints with finite limits (``bar q`` the middle of a joint's range, ``Delta``
    its width), and the singular values of the point's 6-row Jacobian over the active joints: 0 at
    the middle of every range in a pose as far from singular as the arm allows, growing without bound
    towards a limit or a singular pose.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.ik import redundancy_cost
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> robot = ttr_robot()  # no joint limits: the cost is that of the conditioning alone
    >>> q = np.array([[0.1, 0.2, 0.3], [0.1, 0.2, 1.2]])
    >>> print(redundancy_cost(robot, robot.point("G"), q, (0, 1, 2)).round(6))
    [0.143111 0.054943]
    """
    lo = np.array([robot.bodies[j].q_min for j in active])
    hi = np.array([robot.bodies[j].q_max for j in active])
    finite = np.isfinite(lo) & np.isfinite(hi) & (hi > lo)
    x = q[:, list(active)][:, finite]
    lo, hi = lo[finite], hi[finite]
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    limits = (((x - mid) / half) ** 2).sum(axis=1) / max(len(active), 1)
    sv = np.linalg.svd(task_jacobian(robot, point, q, active, True), compute_uv=False)
    with np.errstate(divide="ignore"):
        return limits - np.log(sv[:, -1] / sv[:, 0])


def task_jacobian(robot: Robot, point: BodyPoint, q: np.ndarray, active: tuple[int, ...],
                  orientation: bool) -> np.ndarray:
    """The task Jacobian over the active joints at configurations ``q`` (N, n): shape (N, 3 or 6, k),
    rows ``[v_P; omega]`` in T0.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.ik import task_jacobian
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> robot = ttr_robot()
    >>> jac = task_jacobian(robot, robot.point("G"), np.array([[0.1, 0.2, 0.3]]), (0, 1, 2), False)
    >>> print(jac[0].round(6))  # dG/dq in T0: m/m, m/m, m/rad
    [[ 1.        0.       -0.1433  ]
     [ 0.        1.        0.      ]
     [ 0.        0.        0.044328]]
    """
    cols = [np.ascontiguousarray(c) for c in q.T[: point.body + 1]]
    zeros = [0] * len(cols)
    state = chain_state(robot.bodies[: point.body + 1], cols, zeros, zeros)
    return task_jacobian_of(state, point, active, orientation, q.shape[0])


def task_jacobian_of(state, point: BodyPoint, active, orientation: bool, n: int) -> np.ndarray:
    """:func:`task_jacobian` from the chain's state at N samples (:func:`serialdyn.kinematics.chain_state`
    of at least the bodies up to the point's), which other quantities of the motion share.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.ik import task_jacobian, task_jacobian_of
    >>> from serialdyn.kinematics import chain_state
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> robot, q = ttr_robot(), np.array([[0.1, 0.2, 0.3]])
    >>> state = chain_state(robot.bodies, list(q.T), [0, 0, 0], [0, 0, 0])
    >>> G = robot.point("G")
    >>> np.array_equal(task_jacobian_of(state, G, (0, 1, 2), True, 1), task_jacobian(robot, G, q, (0, 1, 2), True))
    True
    """
    columns = jacobian_columns(state, point.body, V.as_vec(point.position))
    lin = np.swapaxes(stack_vecs([columns[j][0] for j in active], n), 1, 2)
    if not orientation:
        return lin
    ang = np.swapaxes(stack_vecs([columns[j][1] for j in active], n), 1, 2)
    return np.concatenate([lin, ang], axis=1)


def damped_step(a: np.ndarray, rhs: np.ndarray, damping: float = DLS_DAMPING) -> np.ndarray:
    """Damped least-squares steps ``x = (A^T A + mu E)^{-1} A^T r`` for a batch of matrices.

    ``a`` is (N, m, k), ``rhs`` (N, m), the result (N, k); ``mu = damping * trace(A^T A) / k`` per
    sample (a floor keeps it positive for a zero matrix). One k x k solve per sample instead of an SVD:
    a Newton step on a full-rank task is the pseudo-inverse's to rounding, and a rank-deficient one
    still has a finite, small step.

    Examples
    --------
    >>> import numpy as np
    >>> a = np.array([[[2.0, 0.0], [0.0, 4.0]]])
    >>> np.allclose(damped_step(a, np.array([[2.0, 4.0]])), [[1.0, 1.0]])
    True
    >>> damped_step(np.zeros((1, 2, 2)), np.ones((1, 2)))
    array([[0., 0.]])
    """
    at = np.swapaxes(a, 1, 2)
    ata = at @ a
    k = ata.shape[-1]
    mu = np.maximum(damping * np.trace(ata, axis1=1, axis2=2) / k, np.finfo(float).tiny)
    diag = np.arange(k)
    ata[:, diag, diag] += mu[:, None]
    return np.linalg.solve(ata, (at @ rhs[:, :, None]))[:, :, 0]


def _pseudo_inverse_solver(a: np.ndarray, lu: bool):
    """``r -> A^+ r`` for right-hand sides (N, m): by LU solves where ``lu`` and ``A`` is square (the
    pseudo-inverse of a non-singular matrix is its inverse, and LU costs a fraction of the SVD), by
    the SVD otherwise. Raises ``numpy.linalg.LinAlgError`` for an exactly singular square matrix."""
    if lu and a.shape[1] == a.shape[2]:
        return lambda r: np.linalg.solve(a, r[:, :, None])[:, :, 0]
    pinv = np.linalg.pinv(a)
    return lambda r: np.einsum("nij,nj->ni", pinv, r)


def _conditioning(jac: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    sv = np.linalg.svd(jac, compute_uv=False)
    ratio = np.divide(sv[:, -1], sv[:, 0], out=np.zeros(sv.shape[0]), where=sv[:, 0] > 0)
    return ratio, np.prod(sv, axis=1)


class _Arrays:
    """The solution being built, sample by sample."""

    def __init__(self, q: np.ndarray, n: int):
        self.q = q
        self.dq = np.zeros_like(q)
        self.ddq = np.zeros_like(q)
        self.ratio = np.zeros(n)
        self.manip = np.zeros(n)
        self.resid = np.zeros(n)


class NumericalIK:
    """Numerical inverse kinematics of any chain along a path.

    Parameters
    ----------
    robot : Robot
    point : str, BodyPoint or None
        The point that follows the path (see :func:`serialdyn.model.find_point`); default the robot's tip.
    initial : array_like, shape (n,), or None
        Where the search for the first sample starts, and the value of the joints left out of the
        task. Default: 0 clipped into each joint's limits. It selects the solution branch.
    orientation : bool
        Whether targets carry an orientation (6 task rows) or not (3 rows).
    free_axis : bool
        With ``orientation``: follow only the direction of the torch axis ``axis`` (fixed in the body),
        leaving the rotation about it free (5 task rows, a 5-axis task). The redundancy this leaves on
        a six-joint arm is resolved as for any redundant task (see :meth:`solve`), after ``avoid``
        has used it at the first sample.
    axis : array_like, shape (3,)
        The torch axis in the frame of the point's body (default its z axis; a bent torch's is tilted).
    avoid : bool
        For a redundant task: before following the path, move the first sample along the null space
        of the task, down the gradient of :func:`redundancy_cost` (joint limits and singular poses),
        and hold the null-space coordinates there.
    singular_rtol : float
        Stop where the task Jacobian's ``sigma_min / sigma_max`` falls to this (the criterion of
        :func:`serialdyn.jacobians.singularities`), or where it has a local minimum below its square
        root (a singular pose crossed between samples).
    strategy : {"batched", "continuation"}
        How :meth:`solve` follows the path: Newton on all samples at once from a coarse continuation,
        or the continuation block by block with the pseudo-inverse (see the module's description).
        Both give the same motion to the convergence tolerance and stop at the same sample.

    :meth:`solve` fixes the redundancy from the first sample of the path it is given; :meth:`at`
    then evaluates states of that same solution between samples.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.ik import NumericalIK, PointTarget
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> t = np.linspace(0.0, 1.0, 3)
    >>> target = PointTarget(t, np.column_stack([0.1 * t, np.full(3, 0.2), np.ones(3)]),  # O3 along x0
    ...                      np.tile([0.1, 0.0, 0.0], (3, 1)), np.zeros((3, 3)))
    >>> motion = NumericalIK(ttr_robot(), "O3").solve(target).motion
    >>> print(motion.q.round(9) + 0.0)  # lambda10, lambda21 (m), phi32 (rad): O3 = [lambda10, lambda21 + l2, l1]
    [[0.   0.1  0.  ]
     [0.05 0.1  0.  ]
     [0.1  0.1  0.  ]]
    >>> print(motion.dq[0].round(9) + 0.0)  # from the Jacobian, not differenced, m/s
    [0.1 0.  0. ]
    """

    def __init__(self, robot: Robot, point=None, initial=None, orientation: bool = False,
                 singular_rtol: float = SINGULAR_RTOL, free_axis: bool = False, avoid: bool = False,
                 axis=(0.0, 0.0, 1.0), strategy: str = "batched"):
        if strategy not in STRATEGIES:
            raise ValueError(f"strategy={strategy!r}: expected one of {', '.join(STRATEGIES)}")
        self.strategy = strategy
        self.robot = robot
        axis = np.asarray(axis, dtype=float)
        if axis.shape != (3,) or not np.linalg.norm(axis) > 0:
            raise ValueError(f"axis: expected a non-zero 3-vector in the body's frame, got {axis!r}")
        # The axis and two directions across it, fixed in the body: their images by the target's
        # orientation are the torch axis and the directions in which its error is measured.
        self._axes = np.linalg.svd(np.outer(axis, axis))[0][:, [1, 2, 0]]
        self._axes[:, 2] = axis / np.linalg.norm(axis)
        self.point = find_point(robot, point)
        self.orientation = bool(orientation)
        self.free_axis = bool(free_axis) and self.orientation
        self.avoid = bool(avoid)
        self.active = active_joints(robot, self.point, self.orientation)
        if not self.active:
            raise ValueError(f"no joint of robot {robot.name!r} moves point {self.point.name!r}")
        self.rows = (5 if self.free_axis else 6) if self.orientation else 3
        lo = np.array([b.q_min for b in robot.bodies])
        hi = np.array([b.q_max for b in robot.bodies])
        if initial is None:
            q0 = np.clip(np.zeros(robot.n), lo, hi)
        else:
            q0 = np.array(initial, dtype=float)
            if q0.shape != (robot.n,) or not np.all(np.isfinite(q0)):
                raise ValueError(f"initial joint values: expected {robot.n} finite numbers, got {initial!r}")
        self.initial = q0
        self.lo, self.hi = lo, hi
        self.singular_rtol = singular_rtol
        self.bodies = robot.bodies[: self.point.body + 1]
        self.r = V.as_vec(self.point.position)
        # Set by solve() from its first sample when the task is redundant: the held null-space
        # coordinates Z^T (q - q_ref) = 0, weighted by a length so that all rows are in m.
        self._z: np.ndarray | None = None
        self._q_ref: np.ndarray | None = None
        self._z_scale = 1.0
        self._programs: dict[str, V.Program] = {}
        self._bound: dict = {}

    # -- kinematics of the task ------------------------------------------------------------------
    def _frames(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """The point's position (N, 3) in T0, the task Jacobian (N, 3 or 6, k) before weighting, and
        the orientation of its body (N, 3, 3; columns its axes in T0; None without an orientation
        task) at ``q`` (N, n), by the recorded recursion."""
        n = q.shape[0]
        rows = 6 if self.orientation else 3
        values = self._replay("frames", q)
        k = len(self.active)
        jac = np.swapaxes(values[:, 3: 3 + rows * k].reshape(n, rows // 3, k, 3), 2, 3).reshape(n, rows, k)
        rot = np.swapaxes(values[:, 3 + rows * k:].reshape(n, 3, 3), 1, 2) if self.orientation else None
        return values[:, :3], jac, rot

    def _replay(self, name: str, q: np.ndarray, dq: np.ndarray | None = None) -> np.ndarray:
        """The outputs (N, m) of the recorded recursion ``name`` (:meth:`_program`) at ``q`` (and ``dq``)."""
        n = q.shape[0]
        # The buffers of a bound program are its own: each thread binds its own copy, kept while the
        # thread lives.
        key = (name, n, threading.get_ident())
        evaluate = self._bound.get(key)
        if evaluate is None:
            alive = {thread.ident for thread in threading.enumerate()}
            for old in [k for k in self._bound if k[2] not in alive]:
                del self._bound[old]
            if len(self._bound) >= BOUND_SIZES:
                self._bound.clear()
            evaluate = self._bound[key] = self._program(name).bind(n)
        columns = [np.ascontiguousarray(c) for c in q.T[: len(self.bodies)]]
        if dq is not None:
            columns += [np.ascontiguousarray(c) for c in dq.T[: len(self.bodies)]]
        outputs = evaluate(columns)
        values = np.empty((n, len(outputs)))
        for i, value in enumerate(outputs):
            values[:, i] = value
        return values

    def _program(self, name: str) -> V.Program:
        """The forward recursion (eq. 1-14) recorded once on traced joint values, and rates for
        ``"bias"`` (:class:`serialdyn._vec.Tape`): the array operations left after the exact zeros
        and ones of the robot's constant rotations and offsets are skipped, replayed on every batch
        without the recursion's Python bookkeeping, with the same results bit for bit.

        ``"frames"``: the point in T0, the Jacobian's linear then angular columns of the active joints
        (eq. 15-16), a_k0. ``"bias"``: the point's acceleration in T0 at ``ddq = 0``, then a_k0,
        epsilon_k0 and omega_k0 of its body (in the body's frame)."""
        program = self._programs.get(name)
        if program is None:
            tape = V.Tape()
            q = [tape.variable() for _ in self.bodies]
            zeros = [0] * len(q)
            dq = [tape.variable() for _ in self.bodies] if name == "bias" else zeros
            state = chain_state(self.bodies, q, dq, zeros)
            body = self.point.body
            rotation = [x for row in state.a_k0[body] for x in row]
            if name == "bias":
                outputs = [*point_state(state, body, self.r).acceleration_0, *rotation, *state.epsilon[body],
                           *state.omega[body]]
            else:
                columns = jacobian_columns(state, body, self.r)
                outputs = list(point_state(state, body, self.r).position_0)
                for part in (0, 1) if self.orientation else (0,):
                    for j in self.active:
                        outputs += list(columns[j][part])
                if self.orientation:
                    outputs += rotation
            program = self._programs[name] = tape.program(outputs)
        return program

    def _evaluate(self, q: np.ndarray, target: PointTarget, scale: float):
        """Weighted task error (N, rows) and Jacobian (N, rows, k) at ``q`` (N, n)."""
        position, jac, rot = self._frames(q)
        err = target.position - position
        if self.orientation:
            goal = target.rotations()
            if self.free_axis:
                # The rotation vector that turns the body's torch axis onto the target's, and the angular
                # velocity, both seen along two directions across the target's axis: the spin about it is
                # left free.
                zc, zt = rot @ self._axes[:, 2], goal @ self._axes[:, 2]
                c = np.cross(zc, zt)
                sn = np.linalg.norm(c, axis=1)
                angle = np.arctan2(sn, np.einsum("ni,ni->n", zc, zt))
                factor = np.divide(angle, sn, out=np.ones_like(sn), where=sn > 1e-300)
                u = goal @ self._axes[:, :2]
                err_r = np.einsum("nik,ni->nk", u, c * factor[:, None])
                jac = np.concatenate([jac[:, :3], np.einsum("nik,nij->nkj", u, jac[:, 3:])], axis=1)
            else:
                err_r = rotation_vector(goal @ np.swapaxes(rot, 1, 2))
                jac = jac.copy()
            err = np.concatenate([err, scale * err_r], axis=1)
            jac[:, 3:] *= scale
        return err, jac

    def _bias(self, q: np.ndarray, dq: np.ndarray, scale: float, target: PointTarget) -> np.ndarray:
        """``dJ/dt dq``: the task acceleration at ``ddq = 0`` (weighted like the task rows).

        For a free axis the rows are ``u_i . omega`` with ``u_i`` the target's x and y axes, which turn
        with the target (``du_i/dt = omega_t x u_i``): keeping ``u_i . (omega - omega_t) = 0`` asks
        ``u_i . epsilon = u_i . epsilon_t - (omega_t x u_i) . (omega - omega_t)``, whose second term
        goes with the bias.
        """
        n = q.shape[0]
        values = self._replay("bias", q, dq)
        acc = values[:, :3]
        if not self.orientation:
            return acc
        a_k0 = values[:, 3:12].reshape(n, 3, 3)
        eps = np.einsum("nji,nj->ni", a_k0, values[:, 12:15])
        if self.free_axis:
            omega = np.einsum("nji,nj->ni", a_k0, values[:, 15:18])
            w_t, _ = target.rates()
            u = target.rotations() @ self._axes[:, :2]
            turn = np.einsum("nik,ni->nk", np.cross(w_t[:, :, None], u, axis=1), omega - w_t)
            eps = np.einsum("nik,ni->nk", u, eps) + turn
        return np.concatenate([acc, scale * eps], axis=1)

    def _task_rates(self, target: PointTarget, scale: float) -> tuple[np.ndarray, np.ndarray]:
        """The task's velocity and acceleration rows (weighted like the task rows)."""
        if not self.orientation:
            return target.velocity, target.acceleration
        w, e = target.rates()
        if self.free_axis:
            u = target.rotations() @ self._axes[:, :2]
            w, e = np.einsum("nik,ni->nk", u, w), np.einsum("nik,ni->nk", u, e)
        return (np.concatenate([target.velocity, scale * w], axis=1),
                np.concatenate([target.acceleration, scale * e], axis=1))

    # -- solving -----------------------------------------------------------------------------------
    def _first(self, target: PointTarget, scale: float, tol: float) -> np.ndarray:
        """Levenberg-Marquardt from the initial guess for one sample (within the joint limits)."""
        act = list(self.active)
        q = self.initial.copy()[None, :]
        err, jac = self._evaluate(q, target, scale)
        cost = float(np.linalg.norm(err))
        lam = 1e-3
        for _ in range(LM_ITERATIONS):
            if np.abs(err).max() <= tol:
                return q[0]
            jtj = jac[0].T @ jac[0]
            g = jac[0].T @ err[0]
            mu = lam * max(float(np.trace(jtj)) / len(act), 1e-300)
            step = np.linalg.solve(jtj + mu * np.eye(len(act)), g)
            trial = q.copy()
            trial[0, act] = np.clip(q[0, act] + step, self.lo[act], self.hi[act])
            err_t, jac_t = self._evaluate(trial, target, scale)
            cost_t = float(np.linalg.norm(err_t))
            if cost_t < cost:
                moved = float(np.abs(trial - q).max())
                q, err, jac, cost = trial, err_t, jac_t, cost_t
                lam = max(lam / 5.0, 1e-12)
                if moved <= 1e-15 * max(1.0, float(np.abs(q).max())) and np.abs(err).max() > tol:
                    break
            else:
                lam *= 4.0
                if lam > 1e12:
                    break
        if np.abs(err).max() <= tol:
            return q[0]
        raise IKError(
            "unreachable",
            f"t = {target.t[0]:.6g} s: point {self.point.name!r} cannot reach {_fmt(target.position[0])} "
            f"(closest {np.abs(err).max():.3g} m away after searching from the initial joint values); "
            f"expected a target within reach, or initial joint values near a solution",
            float(target.t[0]), target.position[0], 0, None,
        )

    def _newton(self, q: np.ndarray, target: PointTarget, scale: float, tol: float):
        """Newton steps on the augmented task for a block of samples; returns (q, converged, iterations)."""
        act = list(self.active)
        for it in range(1, NEWTON_ITERATIONS + 1):
            err, jac = self._evaluate(q, target, scale)
            null = self._null_residual(q)
            done = (np.abs(err).max(axis=1) <= tol) & (np.abs(null).max(axis=1, initial=0.0) <= tol)
            a = self._augment(jac)
            rhs = np.concatenate([err, null], axis=1)
            step = np.einsum("nij,nj->ni", np.linalg.pinv(a), rhs)
            if not np.all(np.isfinite(step)):
                return q, False, it
            q = q.copy()
            # One more step once converged costs no evaluation and takes Newton's error to rounding.
            q[:, act] += step
            if done.all():
                return q, True, it
        err, _ = self._evaluate(q, target, scale)
        null = self._null_residual(q)
        ok = (np.abs(err).max() <= tol) and (np.abs(null).max(initial=0.0) <= tol)
        return q, bool(ok), NEWTON_ITERATIONS

    def _augment(self, jac: np.ndarray) -> np.ndarray:
        if self._z is None:
            return jac
        rows = self._z_scale * self._z
        return np.concatenate([jac, np.broadcast_to(rows, (jac.shape[0], *rows.shape))], axis=1)

    def _null_residual(self, q: np.ndarray) -> np.ndarray:
        if self._z is None:
            return np.zeros((q.shape[0], 0))
        return -(q[:, list(self.active)] - self._q_ref) @ self._z.T * self._z_scale

    def _rates(self, q: np.ndarray, target: PointTarget, scale: float, lu: bool = False):
        """``dq = A^+ [v; 0]``, ``ddq = A^+ [a - dJ/dt dq; 0]`` on the active joints (``lu``: by LU
        solves where ``A`` is square and not singular)."""
        act = list(self.active)
        n = q.shape[0]
        err, jac = self._evaluate(q, target, scale)
        aug = self._augment(jac)
        pad = np.zeros((n, 0 if self._z is None else self._z.shape[0]))
        vel, acc = self._task_rates(target, scale)
        dq = np.zeros_like(q)
        try:
            solve = _pseudo_inverse_solver(aug, lu)
            dq[:, act] = solve(np.concatenate([vel, pad], axis=1))
        except np.linalg.LinAlgError:
            solve = _pseudo_inverse_solver(aug, False)
            dq[:, act] = solve(np.concatenate([vel, pad], axis=1))
        rhs = acc - self._bias(q, dq, scale, target)
        ddq = np.zeros_like(q)
        ddq[:, act] = solve(np.concatenate([rhs, pad], axis=1))
        miss_v = np.abs(np.einsum("nij,nj->ni", jac, dq[:, act]) - vel).max(axis=1)
        miss_a = np.abs(np.einsum("nij,nj->ni", jac, ddq[:, act]) - rhs).max(axis=1)
        ratio, manip = _conditioning(jac)
        if self._z is not None:
            ratio = np.minimum(ratio, _conditioning(self._augment(jac))[0])
        return dq, ddq, ratio, manip, miss_v, miss_a, np.abs(err).max(axis=1)

    def solve(self, target: PointTarget) -> IKSolution:
        """Follow ``target`` sample by sample; raises :class:`IKError` where it cannot."""
        if self.orientation and target.orientation is None:
            raise ValueError("this solver follows an orientation; the target has none")
        t = np.asarray(target.t, dtype=float)
        n_samples = t.shape[0]
        scale = _length_scale(self.robot, target)
        tol = IK_RTOL * scale
        self._z, self._q_ref, self._z_scale = None, None, 1.0
        out = _Arrays(np.tile(self.initial, (n_samples, 1)), n_samples)
        first = target.slice(slice(0, 1))
        q_first = self._first(first, scale, tol)
        if self.avoid and len(self.active) > self.rows:
            q_first = self._away_from_limits(q_first, first, scale, tol)
        self._setup_null_space(q_first, first, scale)
        q_first, ok, _ = self._newton(q_first[None, :], first, scale, tol)
        if not ok:
            raise IKError("unreachable", f"t = {t[0]:.6g} s: no converged solution at {_fmt(target.position[0])}",
                          float(t[0]), target.position[0], 0, None)
        self._store(out, slice(0, 1), q_first, target, scale, tol)
        i = self._batched(out, target, scale, tol) if self.strategy == "batched" else 0
        self._continue(out, target, i, scale, tol)
        how = "batched Newton from a coarse continuation" if self.strategy == "batched" else "continuation"
        return IKSolution(Motion(t, out.q, out.dq, out.ddq), self.point, self.active, out.resid, out.ratio,
                          out.manip, f"numerical (damped least squares, {how})")

    def _continue(self, out: _Arrays, target: PointTarget, i: int, scale: float, tol: float) -> None:
        """Solve the samples after ``i`` block by block, each from the Taylor prediction of the last
        solved sample, with the pseudo-inverse; a block that fails is halved down to one sample."""
        t = target.t
        n_samples = t.shape[0]
        block = 32
        while i < n_samples - 1:
            j = min(n_samples - 1, i + block)
            idx = slice(i + 1, j + 1)
            dt = (t[idx] - t[i])[:, None]
            guess = out.q[i] + out.dq[i] * dt + 0.5 * out.ddq[i] * dt**2
            blk = target.slice(idx)
            qb, ok, iters = self._newton(guess, blk, scale, tol)
            rates = self._rates(qb, blk, scale) if ok else None
            if ok and not self._continuous(out.q[i], out.dq[i], t[i], qb, rates[0], blk.t):
                ok = False
            if not ok:
                if block == 1:
                    self._fail_at(out, target, i + 1, scale, tol)
                block = max(1, block // 2)
                continue
            self._store(out, idx, qb, target, scale, tol, rates)
            i = j
            if iters <= 5:
                block = min(2 * block, MAX_BLOCK)

    def _batched(self, out: _Arrays, target: PointTarget, scale: float, tol: float) -> int:
        """Solve the samples after the first together: every :data:`COARSE_STRIDE`-th sample first
        (:meth:`_coarse`), then Newton with damped least-squares steps on all samples,
        :data:`NEWTON_CHUNK` at a time, each from the prediction of the coarse sample before it.
        Returns the last sample accepted: the one before the first that does not converge, jumps, or
        meets a check of :meth:`_store` (the continuation goes on from there)."""
        t = target.t
        n_samples = t.shape[0]
        if n_samples <= 2 * COARSE_STRIDE:
            return 0
        idx = np.unique(np.append(np.arange(0, n_samples, COARSE_STRIDE), n_samples - 1))
        coarse = target.slice(idx)
        c = _Arrays(np.tile(self.initial, (idx.size, 1)), idx.size)
        for name in ("q", "dq", "ddq", "ratio", "manip", "resid"):
            getattr(c, name)[0] = getattr(out, name)[0]
        solved = self._coarse(c, coarse, scale, tol)
        end = int(idx[solved - 1])

        def newton(sl: slice):
            k = np.searchsorted(idx[:solved], np.arange(sl.start, sl.stop), side="right") - 1
            dt = (t[sl] - coarse.t[k])[:, None]
            blk = target.slice(sl)
            qb, converged = self._newton_all(c.q[k] + c.dq[k] * dt + 0.5 * c.ddq[k] * dt**2, blk, scale, tol)
            return blk, qb, converged, self._rates(qb, blk, scale, lu=True)

        # Each chunk starts from the coarse samples alone: the chunks are solved side by side, and
        # checked in order, each against the last sample of the one before.
        chunks = [slice(start, min(start + NEWTON_CHUNK, end + 1)) for start in range(1, end + 1, NEWTON_CHUNK)]
        i = 0
        for sl, (blk, qb, converged, rates) in zip(chunks, ordered_map(newton, chunks), strict=True):
            bad = [int(x) for x in np.flatnonzero(~converged)[:1]]
            jump = self._first_jump(out.q[i], out.dq[i], t[i], qb, rates[0], blk.t)
            bad += [] if jump is None else [jump]
            self._keep(out, sl, qb, rates)
            found = self._problems(out, sl, qb, target, tol, rates)
            bad += [] if found is None else [found[0]]
            if bad:
                return sl.start + min(bad) - 1
            i = sl.stop - 1
        return i

    def _coarse(self, out: _Arrays, target: PointTarget, scale: float, tol: float) -> int:
        """Follow the coarse samples block by block: Newton with damped least-squares steps from the
        last solved sample, keeping the samples that converge and continue it (up to the first that
        does not). Returns how many samples are solved (at least the first)."""
        t = target.t
        n = t.shape[0]
        i, block = 0, COARSE_BLOCK
        while i < n - 1:
            sl = slice(i + 1, min(n, i + 1 + block))
            blk = target.slice(sl)
            # Newton's first step from the last solved sample is the first-order prediction along the
            # target's own displacement, which follows a weave over many cycles (a Taylor prediction in
            # time does not).
            guess = np.broadcast_to(out.q[i], (sl.stop - sl.start, out.q.shape[1])).copy()
            qb, converged, iters = self._newton_all(guess, blk, scale, tol, count=True)
            good = int(np.argmin(converged)) if not converged.all() else converged.size
            if good:
                sub = slice(sl.start, sl.start + good)
                rates = self._rates(qb[:good], target.slice(sub), scale, lu=True)
                jump = self._first_jump(out.q[i], out.dq[i], t[i], qb[:good], rates[0], t[sub])
                good = good if jump is None else jump
            if not good:
                if block == 1:
                    return i + 1
                block = max(1, block // 4)
                continue
            sub = slice(sl.start, sl.start + good)
            self._keep(out, sub, qb[:good], tuple(x[:good] for x in rates))
            i = sub.stop - 1
            block = min(2 * block, NEWTON_CHUNK) if good == sl.stop - sl.start and iters <= 5 else max(good, 1)

        return n

    def _newton_all(self, q: np.ndarray, target: PointTarget, scale: float, tol: float, count: bool = False):
        """Newton steps with :func:`damped_step` on every sample; returns (q, converged (N,) bool)."""
        act = list(self.active)
        for it in range(1, NEWTON_ITERATIONS + 1):
            err, jac = self._evaluate(q, target, scale)
            null = self._null_residual(q)
            done = (np.abs(err).max(axis=1) <= tol) & (np.abs(null).max(axis=1, initial=0.0) <= tol)
            step = damped_step(self._augment(jac), np.concatenate([err, null], axis=1))
            step[~np.all(np.isfinite(step), axis=1)] = 0.0
            q = q.copy()
            # As in _newton: the step after convergence takes the error to rounding.
            q[:, act] += step
            if done.all():
                return (q, done, it) if count else (q, done)
        err, _ = self._evaluate(q, target, scale)
        null = self._null_residual(q)
        done = (np.abs(err).max(axis=1) <= tol) & (np.abs(null).max(axis=1, initial=0.0) <= tol)
        return (q, done, NEWTON_ITERATIONS) if count else (q, done)

    def _away_from_limits(self, q: np.ndarray, target: PointTarget, scale: float, tol: float) -> np.ndarray:
        """Descend :func:`redundancy_cost` along the null space of the task at one sample: the step is
        ``-Z Z^T grad`` (``Z`` the null space of the task Jacobian), halved until the cost falls, and
        each trial is brought back onto the task by Newton's method."""
        act = list(self.active)

        def cost(x: np.ndarray) -> float:
            return float(redundancy_cost(self.robot, self.point, x[None, :], self.active)[0])

        current = cost(q)
        for _ in range(AVOID_ITERATIONS):
            _, jac = self._evaluate(q[None, :], target, scale)
            z = np.linalg.svd(jac[0])[2][self.rows:]
            grad = np.zeros(len(act))
            for i, j in enumerate(act):
                e = np.zeros_like(q)
                e[j] = AVOID_GRADIENT_STEP
                grad[i] = (cost(q + e) - cost(q - e)) / (2 * AVOID_GRADIENT_STEP)
            step = -z.T @ (z @ grad)
            size = float(np.linalg.norm(step))
            if size <= 1e-12:
                break
            step *= min(1.0, AVOID_MAX_STEP / size)
            for _ in range(20):
                trial = q.copy()
                trial[act] += step
                trial, ok, _ = self._newton(trial[None, :], target, scale, tol)
                trial = trial[0]
                if ok and _limit_violation(self.robot, trial[None, :], 0.0) is None and cost(trial) < current:
                    break
                step *= 0.5
            else:
                break
            if current - cost(trial) <= AVOID_RTOL * abs(current):
                q = trial
                break
            q, current = trial, cost(trial)
        return q

    def _setup_null_space(self, q0: np.ndarray, target: PointTarget, scale: float) -> None:
        k = len(self.active)
        if k <= self.rows:
            return
        _, jac = self._evaluate(q0[None, :], target, scale)
        _, _, vt = np.linalg.svd(jac[0])
        self._z = vt[self.rows:]
        self._q_ref = q0[list(self.active)].copy()
        self._z_scale = scale

    @staticmethod
    def _first_jump(q_prev, dq_prev, t_prev, q_blk, dq_blk, t_blk) -> int | None:
        """The first sample of a block (index in it) that does not continue the one before it but jumps
        to another branch, or None: each increment of q must be of the size the rates predict."""
        qs = np.vstack([q_prev, q_blk])
        rates = np.vstack([dq_prev, dq_blk])
        dt = np.diff(np.concatenate([[t_prev], t_blk]))[:, None]
        step = np.diff(qs, axis=0)
        mean = 0.5 * (rates[1:] + rates[:-1]) * dt
        allowed = (np.abs(rates[1:]) + np.abs(rates[:-1])) * dt + 1e-9 * (1.0 + np.abs(qs[1:]))
        bad = np.flatnonzero(np.any(np.abs(step - mean) > allowed, axis=1))
        return int(bad[0]) if bad.size else None

    @classmethod
    def _continuous(cls, q_prev, dq_prev, t_prev, q_blk, dq_blk, t_blk) -> bool:
        """Whether a block's solutions continue the last solved sample (:meth:`_first_jump`)."""
        return cls._first_jump(q_prev, dq_prev, t_prev, q_blk, dq_blk, t_blk) is None

    @staticmethod
    def _keep(out: _Arrays, idx: slice, q_blk, rates) -> None:
        d1, d2, r, mnp, _, _, resid = rates
        out.q[idx], out.dq[idx], out.ddq[idx], out.ratio[idx], out.manip[idx] = q_blk, d1, d2, r, mnp
        out.resid[idx] = resid

    def _store(self, out: _Arrays, idx: slice, q_blk, target: PointTarget, scale, tol, rates=None) -> None:
        """Keep a solved block, then stop at its first sample beyond a limit, singular or off the path's
        directions."""
        rates = rates if rates is not None else self._rates(q_blk, target.slice(idx), scale)
        self._keep(out, idx, q_blk, rates)
        found = self._problems(out, idx, q_blk, target, tol, rates)
        if found:
            k, reason, msg = found
            self._raise(reason, msg, out, target, idx.start + k)

    def _problems(self, out: _Arrays, idx: slice, q_blk, target: PointTarget, tol, rates):
        """The first sample of a kept block (index in it) beyond a limit, singular or off the path's
        directions, as ``(index, reason, message)``, or None."""
        _, _, r, _, miss_v, miss_a, _ = rates
        found = []
        vio = _limit_violation(self.robot, q_blk, 0.0)
        if vio is not None:
            found.append((vio[0], "joint limit", vio[2]))
        sing = np.flatnonzero(r <= self.singular_rtol)
        if sing.size:
            k = int(sing[0])
            found.append((k, "singular", f"the Jacobian of point {self.point.name!r} is singular "
                                         f"(sigma_min / sigma_max = {r[k]:.3g} <= {self.singular_rtol:g})"))
        near = self._near_singular(out, idx, r)
        if near is not None:
            found.append((near, "singular", f"the path passes through a singular pose of point {self.point.name!r} "
                                            f"(sigma_min / sigma_max dips to {r[near]:.3g} between its neighbours)"))
        vscale = max(float(np.abs(target.velocity).max()), tol)
        ascale = max(float(np.abs(target.acceleration).max()), tol)
        miss = np.flatnonzero((miss_v > 1e-8 * vscale) | (miss_a > 1e-8 * ascale))
        if miss.size:
            found.append((int(miss[0]), "unreachable", f"the path's velocity or acceleration leaves the "
                                                       f"directions point {self.point.name!r} can move in"))
        return min(found) if found else None

    def _near_singular(self, out: _Arrays, idx: slice, r: np.ndarray) -> int | None:
        """The first sample of a block where the ratio has a local minimum below ``sqrt(singular_rtol)``:
        a singular pose crossed between samples, where the solution is determined only to about the
        square root of the rounding error. Index within the block, or None."""
        start = idx.start
        before = out.ratio[start - 1: start] if start > 0 else np.empty(0)
        series = np.concatenate([before, r])
        offset = before.size
        if series.size < 3:
            return None
        mid = series[1:-1]
        inner = (mid <= series[:-2]) & (mid < series[2:]) & (mid <= np.sqrt(self.singular_rtol))
        hits = np.flatnonzero(inner) + 1 - offset
        hits = hits[hits >= 0]
        return int(hits[0]) if hits.size else None

    def _raise(self, reason: str, msg: str, out: _Arrays, target: PointTarget, k: int):
        partial = None
        if k > 0:
            partial = IKSolution(Motion(target.t[:k], out.q[:k], out.dq[:k], out.ddq[:k]), self.point, self.active,
                                 out.resid[:k], out.ratio[:k], out.manip[:k], "numerical (partial)")
        raise IKError(reason, f"t = {target.t[k]:.6g} s, target {_fmt(target.position[k])}: {msg}",
                      float(target.t[k]), target.position[k], k, partial)

    def _fail_at(self, out: _Arrays, target: PointTarget, k: int, scale: float, tol: float):
        blk = target.slice(slice(k, k + 1))
        _, ok, _ = self._newton(out.q[k - 1][None, :], blk, scale, tol)
        if not ok:
            msg = (f"point {self.point.name!r} cannot follow the path here (no converged solution near the "
                   f"previous sample); expected a target within reach")
            self._raise("unreachable", msg, out, target, k)
        msg = (f"the solution jumps after t = {target.t[k - 1]:.6g} s (the change of the joints does not match "
               f"their rates): near a singularity or a change of branch; expected a finer sampling or a path "
               f"away from singular poses")
        self._raise("jump", msg, out, target, k)

    def at(self, target: PointTarget, guess: np.ndarray) -> Motion:
        """The joint state at the target's times starting Newton from ``guess`` (N, n), for instance
        to evaluate one-sided limits at a breakpoint between samples of a solved path."""
        if self._q_ref is None and len(self.active) > self.rows:
            raise RuntimeError("call solve() first: the redundancy is fixed by the first sample of a solved path")
        scale = _length_scale(self.robot, target)
        tol = IK_RTOL * scale
        q, ok, _ = self._newton(np.array(guess, dtype=float), target, scale, tol)
        if not ok:
            raise IKError("unreachable", f"no converged solution at t = {target.t[0]:.6g} s",
                          float(target.t[0]), target.position[0], 0, None)
        dq, ddq, *_ = self._rates(q, target, scale)
        return Motion(target.t, q, dq, ddq)


def add_joint_weave(motion: Motion, joint: int, weave: ScalarLaw) -> Motion:
    """``motion`` with ``weave`` (value, rate, acceleration over its samples) added to one joint.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.ik import add_joint_weave
    >>> from serialdyn.motion import Motion, raised_cosine_weave
    >>> t = np.array([0.0, 0.5, 1.0])
    >>> still = Motion(t, np.zeros((3, 3)), np.zeros((3, 3)), np.zeros((3, 3)))
    >>> woven = add_joint_weave(still, 2, raised_cosine_weave(t, 0.02, 0.5))  # phi32 swings
    >>> print(woven.q[:, 2].round(6))
    [0.   0.02 0.04]
    """
    q, dq, ddq = motion.q.copy(), motion.dq.copy(), motion.ddq.copy()
    q[:, joint] += weave.value
    dq[:, joint] += weave.rate
    ddq[:, joint] += weave.acceleration
    return Motion(motion.t, q, dq, ddq)


__all__ = [
    "IKError", "IKSolution", "NumericalIK", "PointTarget", "active_joints", "add_joint_weave", "check_limits",
    "damped_step", "redundancy_cost", "rotation_vector", "task_jacobian", "task_jacobian_of",
]
