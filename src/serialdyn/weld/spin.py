"""The spin of a torch about its own axis, chosen along the whole seam (the 5-axis task of a weld).

A torch held by its work and travel angles leaves one rotation free: its spin ``gamma`` about its own
axis. :func:`spin_law` spends it along the seam to keep the arm away from joint limits and singular
poses, as a smooth law ``gamma(s)`` (an :class:`~serialdyn.motion.torch.AngleLaw` through a few
knots along the seam), by gradient descent of the mean of the redundancy cost
:func:`serialdyn.ik.redundancy_cost` over samples of the weld. The gradient is the null-space one:
spinning the torch by ``d gamma`` about its axis ``a`` with the tool point fixed moves the joints by
``dq = J^-1 [0; a] d gamma`` (``J`` the 6-row task Jacobian), so that

.. math::
    \\frac{\\partial \\bar H}{\\partial c_k} = \\frac{1}{M} \\sum_i \\nabla H(q_i) \\cdot J_i^{-1}
    \\begin{bmatrix} 0 \\\\ a_i \\end{bmatrix} \\frac{\\partial \\gamma(s_i)}{\\partial c_k},

with ``c_k`` the law's values at its knots. The weld then follows the torch with that law as a
6-row task: the joint motion is a function of the path, and ``q``, ``dq``, ``ddq`` derivatives of one
another, continuous to the acceleration wherever the time law is.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from serialdyn.ik import IKError, NumericalIK, PointTarget, redundancy_cost, task_jacobian
from serialdyn.model import BodyPoint, Robot
from serialdyn.motion.torch import AngleLaw, Torch, torch_frames
from serialdyn.motion.weaving import WeldPath

SPIN_KNOTS = 6
"""Knots of the spin law along the seam (equally spaced in arc length, ends included)."""

SPIN_SAMPLES = 41
"""Samples of the weld over which the mean cost is taken while the law is chosen."""

SPIN_ITERATIONS = 8
SPIN_MAX_STEP = 0.5
"""Largest change of a knot value in one step, rad."""

GRADIENT_STEP = 1e-6
"""Central-difference step of the cost along the null-space direction (a search direction in
joint space, not a rate of the motion)."""


@dataclass(frozen=True)
class SpinChoice:
    """The spin law chosen for a 5-axis weld.

    Attributes
    ----------
    law : AngleLaw
        ``gamma(s)``, rad, through :data:`SPIN_KNOTS` knots.
    cost_start, cost : float
        Mean redundancy cost over the samples with the torch's own rotation law and with ``law``.
    ratio_start, ratio : float
        Smallest ``sigma_min / sigma_max`` of the task Jacobian over the samples, before and after.
    iterations : int

    Examples
    --------
    >>> from serialdyn.motion.torch import AngleLaw
    >>> choice = SpinChoice(AngleLaw((0.0, 0.1), (0.2, 0.9)), 2.31, 2.285, 0.0815, 0.0821, 8)
    >>> print(choice.describe().replace(", smallest", ",\\nsmallest"))
    spin about the torch axis chosen along the seam: mean redundancy cost 2.31 -> 2.285,
    smallest sigma_min / sigma_max 0.0815 -> 0.0821 (8 steps)
    """

    law: AngleLaw
    cost_start: float
    cost: float
    ratio_start: float
    ratio: float
    iterations: int

    def describe(self) -> str:
        return (f"spin about the torch axis chosen along the seam: mean redundancy cost {self.cost_start:.4g} -> "
                f"{self.cost:.4g}, smallest sigma_min / sigma_max {self.ratio_start:.3g} -> {self.ratio:.3g} "
                f"({self.iterations} steps)")


def _basis(knots: np.ndarray, s: np.ndarray) -> np.ndarray:
    """``d gamma(s) / d c_k`` for a law through ``knots``: (M, K)."""
    out = np.empty((s.size, knots.size))
    for k in range(knots.size):
        unit = np.zeros(knots.size)
        unit[k] = 1.0
        out[:, k] = AngleLaw(tuple(knots), tuple(unit)).evaluate(s)[0]
    return out


def spin_law(robot: Robot, point: BodyPoint, torch: Torch, path_at, duration: float, initial=None,
             seam=None, *, samples: int = SPIN_SAMPLES, iterations: int = SPIN_ITERATIONS) -> SpinChoice:
    """Choose the spin ``gamma(s)`` of ``torch`` along a weld.

    Parameters
    ----------
    robot : Robot
    point : BodyPoint
        The tool point, on the body that carries the torch.
    torch : Torch
        Its work and travel angle laws; its own rotation law is where the search starts.
    path_at : callable
        ``path_at(times)`` the weld's :class:`~serialdyn.motion.weaving.WeldPath` at times (N,) in
        ``0..duration`` s.
    duration : float
        Of the weld, s.
    initial : array_like, shape (n,), optional
        Joint values (m or rad) where the search for the first sample starts.
    seam : Seam
        The seam of ``path_at``.
    samples, iterations : int
        Samples of the weld over which the mean cost is taken (:data:`SPIN_SAMPLES`), and the most
        gradient steps (:data:`SPIN_ITERATIONS`).

    Returns
    -------
    SpinChoice
        The law through :data:`SPIN_KNOTS` knots (rad, by arc length along the seam in m), the mean
        cost and the smallest singular-value ratio before and after.

    Examples
    --------
    The bent torch of ``arc_torch_5axis.toml`` on a UR5, the cost taken over 21 samples:

    >>> from serialdyn.io import load_robot
    >>> from serialdyn.motion import load_weld, weld_path
    >>> from serialdyn.weld import tool_point
    >>> spec, robot = load_weld("arc_torch_5axis"), load_robot("ur5")
    >>> choice = spin_law(robot, tool_point(robot, spec), spec.torch, lambda t: weld_path(spec.seam, spec.law, t),
    ...                   spec.law.duration, spec.tool.initial, spec.seam, samples=21, iterations=2)
    >>> choice.cost < choice.cost_start, len(choice.law.values)
    (True, 6)
    """
    t = np.linspace(0.0, duration, samples)
    path: WeldPath = path_at(t)
    s = path.travel.value
    knots = np.linspace(0.0, seam.length, SPIN_KNOTS)
    basis = _basis(knots, s)
    solver = NumericalIK(robot, point, initial=initial, orientation=True)

    def solve(values: np.ndarray):
        law = AngleLaw(tuple(knots), tuple(values))
        frames = torch_frames(seam, path.travel, replace(torch, rotation=law, free_rotation=False))
        target = PointTarget(t, path.tool.position, path.tool.velocity, path.tool.acceleration,
                             frames.rotation @ torch.body_rotation.T, frames.angular_velocity,
                             frames.angular_acceleration)
        solution = solver.solve(target)
        q = solution.motion.q
        return q, frames, float(redundancy_cost(robot, point, q, solution.active).mean()), solution

    values = torch.rotation.evaluate(knots)[0]
    q, frames, cost, solution = solve(values)
    cost_start, ratio_start = cost, float(solution.ratio.min())
    steps = 0
    for _ in range(iterations):
        jac = task_jacobian(robot, point, q, solution.active, True)
        axis = frames.rotation[:, :, 2]
        twist = np.concatenate([np.zeros_like(axis), axis], axis=1)
        direction = np.zeros_like(q)
        direction[:, list(solution.active)] = np.linalg.solve(jac, twist[:, :, None])[:, :, 0]
        h = GRADIENT_STEP
        up = redundancy_cost(robot, point, q + h * direction, solution.active)
        down = redundancy_cost(robot, point, q - h * direction, solution.active)
        grad = basis.T @ ((up - down) / (2 * h)) / t.size
        size = float(np.abs(grad).max())
        if size <= 1e-12:
            break
        step = -grad * (SPIN_MAX_STEP / size)
        for _ in range(12):
            try:
                trial = solve(values + step)
            except IKError:
                trial = None
            if trial is not None and trial[2] < cost:
                break
            step *= 0.5
        else:
            break
        values = values + step
        q, frames, cost, solution = trial
        steps += 1
    return SpinChoice(AngleLaw(tuple(knots), tuple(values)), cost_start, cost, ratio_start,
                      float(solution.ratio.min()), steps)


__all__ = ["SpinChoice", "spin_law"]
