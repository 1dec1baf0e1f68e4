"""The numeric inverse kinematics on the compiled poses and Jacobians (numba's
:func:`serialdyn.dynamics.single.jacobian` kernel) against the vectorised recursion it replaces
where numba is installed: the same task errors and Jacobians on random states, and the same joint
motion along the shipped UR5 seams."""

from __future__ import annotations

import numpy as np
import pytest

import serialdyn.ik as ik
from serialdyn.dynamics.single import compiled
from serialdyn.ik import NumericalIK, task_jacobian
from serialdyn.model import BodyPoint
from serialdyn.robots.ttr import TTRParameters, ttr_robot
from tests.helpers import assert_rel_close
from tests.test_ik_strategies import seam_target
from tests.weld_robots import ur5_like

pytestmark = pytest.mark.skipif(not compiled(), reason="the compiled kernels need numba (the jit extra)")

RTOL_FRAMES = 1e-13
"""Two evaluations of one product of 6 rotations and offsets, in different orders of operations:
a few ulp of the largest entry."""

RTOL_SOLVES = 1e-10
"""Newton stops at a residual of IK_RTOL (1e-12) of the problem's size from either kinematics;
the joint motions differ by that times the conditioning of the task."""


def numpy_frames(monkeypatch) -> None:
    monkeypatch.setattr(ik, "compiled_frames", lambda: False)


def random_states(robot, samples: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, (samples, robot.n))


@pytest.mark.parametrize("orientation, free_axis", [(False, False), (True, False), (True, True)])
def test_the_task_error_and_jacobian_agree_on_random_states(monkeypatch, orientation, free_axis):
    robot = ur5_like()
    tcp = BodyPoint("TCP", 5, robot.points[0].position + np.array([0.01, -0.02, 0.1]))
    solver = NumericalIK(robot, tcp, orientation=orientation, free_axis=free_axis, axis=(0.2, 0.0, 1.0))
    q = random_states(robot, 200, 1)
    rng = np.random.default_rng(2)
    goal = np.linalg.qr(rng.standard_normal((200, 3, 3)))[0]
    goal *= np.sign(np.linalg.det(goal))[:, None, None]  # rotations, not reflections
    target = ik.PointTarget(np.arange(200.0), rng.uniform(-0.5, 0.5, (200, 3)), np.zeros((200, 3)),
                            np.zeros((200, 3)), goal if orientation else None)
    err_c, jac_c = solver._evaluate(q, target, 0.8)
    numpy_frames(monkeypatch)
    err_n, jac_n = solver._evaluate(q, target, 0.8)
    assert_rel_close(err_c, err_n, RTOL_FRAMES, "task error")
    assert_rel_close(jac_c, jac_n, RTOL_FRAMES, "task Jacobian")


@pytest.mark.parametrize("point, active", [("G", (0, 1, 2)), ("O3", (0, 1))])
def test_task_jacobian_agrees_on_the_ttr_robot(monkeypatch, point, active):
    robot = ttr_robot(TTRParameters())
    q = random_states(robot, 100, 3)
    compiled_jac = task_jacobian(robot, robot.point(point), q, active, True)
    numpy_frames(monkeypatch)
    assert_rel_close(compiled_jac, task_jacobian(robot, robot.point(point), q, active, True), RTOL_FRAMES,
                     "task Jacobian")


@pytest.mark.parametrize("seam, rate", [("line_zigzag", 200.0), ("arc_torch", 100.0), ("corner", 100.0)])
def test_the_solution_along_a_seam_agrees(monkeypatch, seam, rate):
    robot = ur5_like()
    target, options = seam_target(robot, seam, rate)
    fast = NumericalIK(robot, **options).solve(target)
    numpy_frames(monkeypatch)
    reference = NumericalIK(robot, **options).solve(target)
    for f in ("q", "dq", "ddq"):
        assert_rel_close(getattr(fast.motion, f), getattr(reference.motion, f), RTOL_SOLVES, f)
    assert_rel_close(fast.ratio, reference.ratio, RTOL_SOLVES, "sigma_min / sigma_max")
    assert_rel_close(fast.manipulability, reference.manipulability, RTOL_SOLVES, "manipulability")
