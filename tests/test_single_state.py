"""Dynamics at joint states, one ``(n,)`` or a batch ``(N, n)``: shapes, agreement with the
Motion-based calls, with Pinocchio, with finite differences, and the errors."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from serialdyn import dynamics as D
from serialdyn.dynamics import forward as F
from serialdyn.dynamics import single
from serialdyn.io import load_robot
from serialdyn.jacobians import point_jacobian_0
from serialdyn.kinematics import kinematics, point_kinematics
from serialdyn.model import PointError
from serialdyn.motion import Motion
from serialdyn.oracles import PinocchioModel
from serialdyn.robots.random import random_chain
from serialdyn.robots.ttr import ttr_motion, ttr_robot
from tests.helpers import RTOL_FINITE_DIFF, RTOL_METHODS, RTOL_ROUNDING, assert_rel_close
from tests.test_io_urdf import UR5, pinocchio_configuration, random_motion, robot_data

ROBOTS = {
    "ttr": ttr_robot,
    "ur5": lambda: load_robot(robot_data(UR5)),
    "chain": lambda: random_chain(np.random.default_rng(3), 5),
}


@pytest.fixture(scope="module", params=sorted(ROBOTS))
def robot(request):
    return ROBOTS[request.param]()


def states(robot, samples=6, seed=1) -> Motion:
    return random_motion(np.random.default_rng(seed), robot.n, samples)


def test_one_state_and_a_batch_have_matching_shapes(robot):
    m, n = states(robot), robot.n
    for i in (0, m.samples - 1):
        one = (m.q[i], m.dq[i], m.ddq[i])
        assert D.inverse_dynamics(robot, *one).shape == (n,)
        assert D.mass_matrix(robot, one[0]).shape == (n, n)
        assert D.bias_forces(robot, *one[:2]).shape == (n,)
        assert D.forward_dynamics(robot, *one).shape == (n,)
        assert D.tip_pose(robot, one[0]).shape == (4, 4)
        assert D.jacobian(robot, one[0]).shape == (6, n)
    N = m.samples
    assert D.inverse_dynamics(robot, m.q, m.dq, m.ddq).shape == (N, n)
    assert D.mass_matrix(robot, m.q).shape == (N, n, n)
    assert D.bias_forces(robot, m.q, m.dq).shape == (N, n)
    assert D.forward_dynamics(robot, m.q, m.dq, m.ddq).shape == (N, n)
    assert D.tip_pose(robot, m.q).shape == (N, 4, 4)
    assert D.jacobian(robot, m.q).shape == (N, 6, n)
    assert D.inverse_dynamics(robot, m.q[:1], m.dq[:1], m.ddq[:1]).shape == (1, n)


def test_states_agree_with_the_motion_based_calls(robot):
    m = states(robot)
    Q = D.inverse_dynamics(robot, m).Q
    assert_rel_close(D.inverse_dynamics(robot, m.q, m.dq, m.ddq), Q, RTOL_ROUNDING, "batch vs Motion")
    for i in range(m.samples):
        assert_rel_close(D.inverse_dynamics(robot, m.q[i], m.dq[i], m.ddq[i]), Q[i], RTOL_ROUNDING, "one state")
    assert_rel_close(D.mass_matrix(robot, m.q), F.mass_matrix(robot, m.q), RTOL_ROUNDING, "M")
    assert_rel_close(D.bias_forces(robot, m.q, m.dq), F.bias_forces(robot, m.q, m.dq), RTOL_ROUNDING, "h")
    assert_rel_close(D.forward_dynamics(robot, m.q, m.dq, Q), m.ddq, RTOL_METHODS, "FD(ID(ddq)) = ddq")
    assert_rel_close(D.jacobian(robot, m.q), point_jacobian_0(robot, m), RTOL_ROUNDING, "J")
    pose = D.tip_pose(robot, m.q)
    assert_rel_close(pose[:, :3, 3], point_kinematics(robot, m).position_0, RTOL_ROUNDING, "tip position")
    tip = robot.tip_point.body
    assert_rel_close(pose[:, :3, :3], np.swapaxes(kinematics(robot, m).a_k0[:, tip], 1, 2), RTOL_ROUNDING, "R")
    assert np.array_equal(pose[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (m.samples, 1)))


def test_states_agree_with_pinocchio(robot):
    m = states(robot, seed=4)
    engine = PinocchioModel(robot)
    data = engine.model.createData()
    for q, dq, ddq in zip(m.q, m.dq, m.ddq, strict=True):
        qp = pinocchio_configuration(engine.model, q)
        assert_rel_close(D.inverse_dynamics(robot, q, dq, ddq), pin.rnea(engine.model, data, qp, dq, ddq),
                         RTOL_METHODS, "Q vs pin.rnea")
        mass = pin.crba(engine.model, data, qp)
        mass = np.triu(mass) + np.triu(mass, 1).T
        assert_rel_close(D.mass_matrix(robot, q), mass, RTOL_METHODS, "M vs pin.crba")
        assert_rel_close(D.bias_forces(robot, q, dq), pin.nonLinearEffects(engine.model, data, qp, dq),
                         RTOL_METHODS, "h vs pin.nonLinearEffects")


def test_the_jacobian_is_the_derivative_of_the_tip_position(robot):
    rng = np.random.default_rng(9)
    q, dq = rng.uniform(-1, 1, robot.n), rng.uniform(-1, 1, robot.n)
    h = 1e-6
    numeric = (D.tip_pose(robot, q + h * dq)[:3, 3] - D.tip_pose(robot, q - h * dq)[:3, 3]) / (2 * h)
    assert_rel_close(D.jacobian(robot, q)[:3] @ dq, numeric, RTOL_FINITE_DIFF, "J dq vs finite difference")


def test_a_named_point_and_an_origin_are_found_by_the_one_lookup():
    robot = ttr_robot()
    q = np.array([0.1, 0.2, 0.3])
    assert_rel_close(D.tip_pose(robot, q, "G"), D.tip_pose(robot, q), RTOL_ROUNDING, "G is the tip")
    motion = Motion(np.zeros(1), q[None], np.zeros((1, 3)), np.zeros((1, 3)))
    assert_rel_close(D.tip_pose(robot, q, "O3")[:3, 3], point_kinematics(robot, motion, "O3").position_0[0],
                     RTOL_ROUNDING, "O3")
    with pytest.raises(PointError, match=r"robot 'ttr' has no point 'X'; expected one of C, G, O1\.\.O3"):
        D.jacobian(robot, q, "X")


def test_the_paper_case_one_sample_at_a_time():
    robot, motion = ttr_robot(), ttr_motion(samples=9)
    Q = D.inverse_dynamics(robot, motion).Q
    rows = np.array([D.inverse_dynamics(robot, q, dq, ddq) for q, dq, ddq in zip(motion.q, motion.dq, motion.ddq,
                                                                                   strict=True)])
    assert_rel_close(rows, Q, RTOL_ROUNDING, "one state at a time")


@pytest.mark.parametrize(("args", "message"), [
    (([0.0, 0.0], [0.0] * 3, [0.0] * 3), r"q: expected shape \(3,\) or \(N, 3\) for robot 'ttr', got \(2,\)"),
    (([0.0] * 3, [0.0] * 2, [0.0] * 3), r"dq: expected shape \(3,\) or \(N, 3\) for robot 'ttr', got \(2,\)"),
    (([0.0] * 3, [0.0] * 3, [0.0, np.nan, 0.0]), r"ddq: non-finite value nan at index \(1,\)"),
    ((np.zeros((2, 2, 3)), np.zeros((2, 2, 3)), np.zeros((2, 2, 3))), r"q: expected shape \(3,\) or \(N, 3\)"),
])
def test_bad_states_are_refused_with_the_argument_and_shape(args, message):
    robot = ttr_robot()
    with pytest.raises(ValueError, match=message):
        D.inverse_dynamics(robot, *[np.asarray(a, dtype=float) for a in args])
    with pytest.raises(ValueError, match=message):
        D.inverse_dynamics(robot, *[np.asarray(a).tolist() for a in args])


def test_the_motion_form_still_takes_the_method_positionally():
    robot, motion = ttr_robot(), ttr_motion(samples=5)
    assert D.inverse_dynamics(robot, motion, "newton-euler").method == "newton-euler"
    assert D.inverse_dynamics(robot, motion, method="newton-euler").method == "newton-euler"
    with pytest.raises(TypeError, match="give q, dq and ddq"):
        D.inverse_dynamics(robot, motion.q[0])


def test_the_numpy_path_gives_the_same_results(monkeypatch, robot):
    m = states(robot, samples=3)
    compiled = (D.inverse_dynamics(robot, m.q, m.dq, m.ddq), D.mass_matrix(robot, m.q), D.jacobian(robot, m.q),
                D.tip_pose(robot, m.q), D.forward_dynamics(robot, m.q, m.dq, m.ddq))
    monkeypatch.setattr(single, "_kernels", lambda: None)
    monkeypatch.setattr(single, "_ONE", None)
    numpy = (D.inverse_dynamics(robot, m.q, m.dq, m.ddq), D.mass_matrix(robot, m.q), D.jacobian(robot, m.q),
             D.tip_pose(robot, m.q), D.forward_dynamics(robot, m.q, m.dq, m.ddq))
    for a, b, what in zip(compiled, numpy, ("Q", "M", "J", "pose", "ddq"), strict=True):
        assert_rel_close(a, b, RTOL_METHODS, what)


def test_the_benchmark_of_one_call_compares_agreeing_forces():
    from benchmarks import single_state

    rows = single_state.run(quick=True)
    assert [r["robot"] for r in rows] == ["ttr", "ur5"]
    assert all(r["agree"] and r["serialdyn_s"] > 0 and r["pinocchio_s"] > 0 for r in rows)
    assert "| ttr | 3 |" in single_state.markdown(rows)


def test_strided_read_only_and_integer_states_give_the_same_forces():
    robot = ttr_robot()
    q, dq, ddq = np.array([0.1, 0.2, 0.3]), np.array([0.5, -0.1, 2.0]), np.array([1.0, 2.0, -3.0])
    D.inverse_dynamics(robot, q, dq, ddq)
    reference = D.inverse_dynamics(robot, q, dq, ddq)
    wide = np.zeros((3, 6))
    wide[:, ::2] = [q, dq, ddq]
    frozen = [a.copy() for a in (q, dq, ddq)]
    for a in frozen:
        a.flags.writeable = False
    assert np.array_equal(D.inverse_dynamics(robot, *wide[:, ::2]), reference)
    assert np.array_equal(D.inverse_dynamics(robot, *frozen), reference)
    assert np.array_equal(D.inverse_dynamics(robot, [0, 0, 0], [0, 0, 0], [1, 0, 0]),
                          D.inverse_dynamics(robot, np.zeros(3), np.zeros(3), np.array([1.0, 0, 0])))
