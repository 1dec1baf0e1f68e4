"""The numeric inverse kinematics' poses and Jacobians by its recorded recursion (a
``serialdyn._vec.Tape`` replayed on every batch) against the recursion run directly
(:func:`serialdyn.ik.task_jacobian`, :func:`serialdyn.kinematics.point_kinematics`): the same
numbers bit for bit, on random states of the UR5-like arm and the TTR robot, for position and
orientation tasks, at batch sizes beyond those a solver keeps bound."""

from __future__ import annotations

import numpy as np
import pytest

import serialdyn.ik as ik
from serialdyn.ik import BOUND_SIZES, NumericalIK, task_jacobian
from serialdyn.kinematics import chain_state, kinematics, point_kinematics
from serialdyn.model import BodyPoint
from serialdyn.motion import Motion
from serialdyn.robots.ttr import TTRParameters, ttr_robot
from tests.weld_robots import ur5_like


def direct(robot, point, q, active, orientation):
    zeros = np.zeros_like(q)
    kin = point_kinematics(robot, Motion(np.arange(q.shape[0], dtype=float), q, zeros, zeros), point)
    jac = task_jacobian(robot, point, q, active, orientation)
    state = chain_state(robot.bodies[: point.body + 1], list(q.T[: point.body + 1]), [0] * (point.body + 1),
                        [0] * (point.body + 1))
    a = state.a_k0[point.body]
    rot = np.stack([np.stack([np.broadcast_to(np.asarray(a[j][i], dtype=float), q.shape[:1]) for j in range(3)],
                             axis=-1) for i in range(3)], axis=-2)
    return kin.position_0, jac, rot


@pytest.mark.parametrize("orientation", [False, True])
def test_the_recorded_frames_are_the_direct_recursion_bit_for_bit_on_the_arm(orientation):
    robot = ur5_like()
    tcp = BodyPoint("TCP", 5, robot.points[0].position + np.array([0.01, -0.02, 0.1]))
    solver = NumericalIK(robot, tcp, orientation=orientation)
    rng = np.random.default_rng(5)
    for size in [1, 7, 300, *range(2, BOUND_SIZES + 4)]:
        q = rng.uniform(-np.pi, np.pi, (size, robot.n))
        position, jac, rot = solver._frames(q)
        ref_position, ref_jac, ref_rot = direct(robot, tcp, q, solver.active, orientation)
        assert np.array_equal(position, ref_position)
        assert np.array_equal(jac, ref_jac)
        if orientation:
            assert np.array_equal(rot, ref_rot)
        else:
            assert rot is None
    assert len(solver._bound) <= BOUND_SIZES


@pytest.mark.parametrize("point", ["G", "O3"])
def test_the_recorded_frames_are_the_direct_recursion_on_the_ttr_robot(point):
    robot = ttr_robot(TTRParameters())
    solver = NumericalIK(robot, point, orientation=True)
    q = np.random.default_rng(6).uniform(-1.0, 1.0, (50, robot.n))
    position, jac, rot = solver._frames(q)
    ref_position, ref_jac, ref_rot = direct(robot, robot.point(point), q, solver.active, True)
    assert np.array_equal(position, ref_position) and np.array_equal(jac, ref_jac) and np.array_equal(rot, ref_rot)


@pytest.mark.parametrize("orientation, free_axis", [(False, False), (True, False), (True, True)])
def test_the_recorded_bias_is_the_direct_recursion_bit_for_bit(orientation, free_axis):
    robot = ur5_like()
    tcp = BodyPoint("TCP", 5, robot.points[0].position + np.array([0.01, -0.02, 0.1]))
    solver = NumericalIK(robot, tcp, orientation=orientation, free_axis=free_axis)
    rng = np.random.default_rng(8)
    q, dq = rng.uniform(-np.pi, np.pi, (64, robot.n)), rng.uniform(-2.0, 2.0, (64, robot.n))
    goal = np.linalg.qr(rng.standard_normal((64, 3, 3)))[0]
    goal *= np.sign(np.linalg.det(goal))[:, None, None]
    target = ik.PointTarget(np.arange(64.0), np.zeros((64, 3)), np.zeros((64, 3)), np.zeros((64, 3)),
                            goal if orientation else None, rng.standard_normal((64, 3)) if orientation else None,
                            np.zeros((64, 3)) if orientation else None)
    bias = solver._bias(q, dq, 0.7, target)
    motion = Motion(np.arange(64.0), q, dq, np.zeros_like(q))
    acc = point_kinematics(robot, motion, tcp).acceleration_0
    assert np.array_equal(bias[:, :3], acc)
    if orientation and not free_axis:
        kin = kinematics(robot, motion)
        eps = np.einsum("nji,nj->ni", kin.a_k0[:, 5], kin.epsilon[:, 5])
        assert np.array_equal(bias[:, 3:], 0.7 * eps)
