"""The TTR robot's inverse kinematics in closed form, eq. (9) of the seed paper."""

from __future__ import annotations

import numpy as np

from serialdyn.ik import (
    IK_RTOL,
    IKError,
    IKSolution,
    PointTarget,
    _conditioning,
    _fmt,
    _length_scale,
    _limit_violation,
    task_jacobian,
)
from serialdyn.model import BodyPoint, Robot
from serialdyn.motion.core import Motion
from serialdyn.robots.ttr.model import SEAM_POINT, ttr_robot
from serialdyn.robots.ttr.parameters import TTRParameters

PLANE_RTOL = 1e-9
"""Largest departure of the path from the plane ``z = l1`` of O3, relative to the path's size (or to
its largest rate and acceleration), read as rounding rather than a path off the plane."""


def ttr_inverse_kinematics(params: TTRParameters, target: PointTarget, robot: Robot | None = None) -> IKSolution:
    """The seed paper's closed form, eq. (9): ``lambda10 = x30``, ``lambda21 = y30 - l2``, for the
    path of O3 in ``target`` (which must stay at the height ``z30 = l1``); ``phi32 = 0``, to which the
    weave is added. Rates and accelerations follow by differentiating eq. (9): the joint rates are
    the path's ``x`` and ``y`` rates.

    Parameters
    ----------
    params : TTRParameters
        Only ``l1`` and ``l2`` enter.
    target : PointTarget
        The path of O3 in T0 (m, m/s, m/s^2), N samples; its orientation is ignored.
    robot : Robot, optional
        The robot whose joint limits apply; default ``ttr_robot(params)``.

    Raises
    ------
    IKError
        At the first sample off the plane ``z = l1`` or beyond a joint limit.
    """
    robot = robot or ttr_robot(params)
    t = np.asarray(target.t, dtype=float)
    pos, vel, acc = target.position, target.velocity, target.acceleration
    scale = _length_scale(robot, target)
    tol = IK_RTOL * scale
    point = BodyPoint(SEAM_POINT, 2, np.zeros(3))
    off = np.maximum.reduce([np.abs(pos[:, 2] - params.l1) / scale,
                             np.abs(vel[:, 2]) / max(float(np.abs(vel).max()), tol),
                             np.abs(acc[:, 2]) / max(float(np.abs(acc).max()), tol)])
    n = t.shape[0]
    q = np.column_stack([pos[:, 0], pos[:, 1] - params.l2, np.zeros(n)])
    dq = np.column_stack([vel[:, 0], vel[:, 1], np.zeros(n)])
    ddq = np.column_stack([acc[:, 0], acc[:, 1], np.zeros(n)])
    active = (0, 1)
    jac = task_jacobian(robot, point, q, active, False)
    ratio, manip = _conditioning(jac)
    resid = np.abs(pos[:, 2] - params.l1)
    bad = np.flatnonzero(off > PLANE_RTOL)
    vio = _limit_violation(robot, q, 0.0)
    first = []
    if bad.size:
        k = int(bad[0])
        first.append((k, "unreachable", f"O3 moves only in the plane z = l1 = {params.l1:g} m (eq. 9); the path "
                                        f"is at z = {pos[k, 2]:.6g} m (or leaves the plane)"))
    if vio is not None:
        first.append((vio[0], "joint limit", vio[2]))
    if first:
        k, reason, msg = min(first)
        partial = None
        if k > 0:
            partial = IKSolution(Motion(t[:k], q[:k], dq[:k], ddq[:k]), point, active, resid[:k], ratio[:k],
                                 manip[:k], "closed form (eq. 9, partial)")
        raise IKError(reason, f"t = {t[k]:.6g} s, target {_fmt(pos[k])}: {msg}", float(t[k]), pos[k], k, partial)
    return IKSolution(Motion(t, q, dq, ddq), point, active, resid, ratio, manip, "closed form (eq. 9)")
