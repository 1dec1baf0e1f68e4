"""The scalar form of the one compiled kernel (serialdyn.dynamics.kernel: one state, as the control
loop and the single-state calls run it) against the vectorised dynamics and Jacobians, and against
Pinocchio on random chains of 1 to 12 joints."""

from __future__ import annotations

import numpy as np
import pytest

from serialdyn.dynamics import kernel
from serialdyn.dynamics.forward import bias_forces, mass_matrix
from serialdyn.dynamics.kernel import Kernel
from serialdyn.dynamics.rne import newton_euler_forces
from serialdyn.jacobians import point_jacobian_0
from serialdyn.kinematics import point_kinematics
from serialdyn.model import BodyPoint
from serialdyn.motion.core import Motion
from serialdyn.robots.random import random_chain
from serialdyn.robots.ttr import ttr_robot
from tests.helpers import RTOL_ROUNDING, assert_rel_close
from tests.oracles import PinocchioModel, random_states, seeded_chain

STATES = 5


def _robots():
    rng = np.random.default_rng(11)
    yield "ttr", ttr_robot()
    for n in (1, 2, 4, 6, 7):
        yield f"random{n}", random_chain(rng, n)


@pytest.mark.parametrize(("name", "robot"), list(_robots()), ids=lambda x: x if isinstance(x, str) else "")
def test_kernel_matches_vectorised_recursion(name, robot):
    rng = np.random.default_rng(3)
    n = robot.n
    q, dq, ddq = (rng.uniform(-1.5, 1.5, (STATES, n)) for _ in range(3))
    kern = Kernel(robot)
    M_ref = mass_matrix(robot, q)
    h_ref = bias_forces(robot, q, dq)
    Q_ref = newton_euler_forces(robot, q, dq, ddq)
    tip = robot.tip_point
    point = BodyPoint("P", tip.body, tip.position + rng.uniform(-0.2, 0.2, 3))
    J_ref = point_jacobian_0(robot, Motion(np.arange(STATES, dtype=float), q, dq, ddq), point)[:, :3]
    p_ref = point_kinematics(robot, Motion(np.arange(STATES, dtype=float), q, dq, ddq), point).position_0
    for i in range(STATES):
        M, h = kern.mass_and_bias(q[i], dq[i])
        assert_rel_close(M, M_ref[i], RTOL_ROUNDING, f"{name}: M")
        assert_rel_close(h, h_ref[i], RTOL_ROUNDING, f"{name}: h")
        assert_rel_close(kern.inverse_dynamics(q[i], dq[i], ddq[i]), Q_ref[i], RTOL_ROUNDING, f"{name}: ID")
        p, J = kern.point_and_jacobian(q[i], point.body, point.position)
        assert_rel_close(p, p_ref[i], RTOL_ROUNDING, f"{name}: point")
        assert_rel_close(J, J_ref[i], RTOL_ROUNDING, f"{name}: Jacobian")


@pytest.mark.parametrize("n", range(1, 13))
def test_one_state_mass_matrix_and_bias_agree_with_pinocchio(n):
    robot = seeded_chain(300 + n, n)
    q, dq, ddq = random_states(np.random.default_rng(n), n, STATES)
    pin = PinocchioModel(robot)
    kern = Kernel(robot)
    tables = kernel.robot_tables(robot)
    Q_ref, M_ref, h_ref = pin.inverse_dynamics(q, dq, ddq), pin.mass_matrix(q), pin.bias_forces(q, dq)
    for i in range(STATES):
        out = np.empty(n)
        assert kernel.one_state(tables, q[i], dq[i], ddq[i], out) == 0
        assert_rel_close(out, Q_ref[i], RTOL_ROUNDING, f"{n} joints: one state vs Pinocchio")
        M, h = kern.mass_and_bias(q[i], dq[i])
        assert_rel_close(M, M_ref[i], RTOL_ROUNDING, f"{n} joints: M vs Pinocchio")
        assert_rel_close(h, h_ref[i], RTOL_ROUNDING, f"{n} joints: h vs Pinocchio")


def test_the_one_state_entry_refuses_what_it_cannot_take():
    robot = ttr_robot()
    tables, out = kernel.robot_tables(robot), np.empty(3)
    good = np.array([0.1, 0.2, 0.3])
    assert kernel.one_state(tables, good[:2], good, good, out) == 1
    assert kernel.one_state(tables, good, np.array([0.0, np.inf, 0.0]), good, out) == 2
    # 7.5 kg accelerated at 1e308 m/s^2: f10 overflows from finite inputs.
    assert kernel.one_state(tables, good, good, np.array([1e308, 0.0, 0.0]), out) == 3
    assert kernel.robot_tables(robot) is tables, "the tables are built once per robot"
