"""Newton-Euler in T0 against virtual powers (eq. 20-21), the TTR closed form and the power balance."""

from __future__ import annotations

import ast
import importlib
import inspect

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from serialdyn.dynamics import Method, inverse_dynamics, newton_euler, virtual_powers
from serialdyn.kinematics import kinematics
from serialdyn.motion import Motion
from serialdyn.robots.ttr import TTRParameters, ttr_closed_form_forces, ttr_motion, ttr_robot
from tests.chains import SineMotion
from tests.helpers import RTOL_FINITE_DIFF, RTOL_METHODS, assert_rel_close, central_difference
from tests.oracles import seeded_chain


def test_imports_neither_virtual_powers_nor_the_kinematic_recursion():
    tree = ast.parse(inspect.getsource(importlib.import_module("serialdyn.dynamics.rne")))
    imported = {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    imported |= {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names}
    assert "serialdyn.model" in imported
    assert "serialdyn.dynamics.powers" not in imported
    assert "serialdyn.kinematics" not in imported
    assert "serialdyn._vec" not in imported


def test_ttr_paper_motion_matches_virtual_powers_and_closed_form():
    params = TTRParameters()
    robot, motion = ttr_robot(params), ttr_motion(params)
    forces = newton_euler(robot, motion)
    assert forces.method == Method.NEWTON_EULER.value
    assert forces.joint_names == robot.joint_names
    assert forces.Q.shape == (motion.samples, 3)
    assert_rel_close(forces.Q, virtual_powers(robot, motion).Q, RTOL_METHODS, "TTR: Newton-Euler vs virtual powers")
    closed = ttr_closed_form_forces(params, motion).Q
    for j in range(3):
        assert_rel_close(forces.Q[:, j], closed[:, j], RTOL_METHODS, f"TTR joint {j}: Newton-Euler vs closed form")


@settings(max_examples=40, deadline=None)
@given(n=st.integers(1, 7), seed=st.integers(0, 2**32 - 1))
def test_random_chains_match_virtual_powers(n, seed):
    rng = np.random.default_rng(seed)
    robot = seeded_chain(seed, n)
    motion = SineMotion(rng, n).motion(np.linspace(0.0, 2.0, 25))
    assert_rel_close(newton_euler(robot, motion).Q, virtual_powers(robot, motion).Q, RTOL_METHODS,
                     f"{n} joints: Newton-Euler vs virtual powers")


def test_registered_as_a_method():
    robot = seeded_chain(3, 4)
    motion = SineMotion(np.random.default_rng(3), 4).motion(np.linspace(0.0, 1.0, 5))
    by_name = inverse_dynamics(robot, motion, "newton-euler")
    np.testing.assert_array_equal(by_name.Q, newton_euler(robot, motion).Q)


def _energy(robot, motion) -> np.ndarray:
    """Kinetic plus potential energy (N,), J, from the paper's recursion (body-frame quantities)."""
    kin = kinematics(robot, motion)
    total = np.zeros(motion.samples)
    for k, body in enumerate(robot.bodies):
        w = kin.omega[:, k]
        v_c = kin.v[:, k] + np.cross(w, body.com)
        com_0 = kin.origin_0[:, k] + np.einsum("nji,j->ni", kin.a_k0[:, k], body.com)
        total += 0.5 * body.mass * np.einsum("ni,ni->n", v_c, v_c)
        total += 0.5 * np.einsum("ni,ij,nj->n", w, body.inertia_com, w)
        total -= body.mass * com_0 @ robot.gravity
    return total


@pytest.mark.parametrize(("seed", "n"), [(21, 1), (22, 3), (23, 5), (24, 7)])
def test_power_balance(seed, n):
    """The actuators' power sum(Q dq) is the rate of change of kinetic plus potential energy."""
    robot = seeded_chain(seed, n)
    law = SineMotion(np.random.default_rng(seed), n)
    t = np.linspace(0.0, 2.0, 41)
    power = np.sum(newton_euler(robot, law.motion(t)).Q * law.dq(t), axis=1)
    rate = central_difference(lambda s: _energy(robot, law.motion(s)), t, 1e-3)
    assert_rel_close(power, rate, RTOL_FINITE_DIFF, f"{n} joints: sum(Q dq) vs d(T + V)/dt")


def test_one_sample_keeps_the_time_axis():
    robot = seeded_chain(5, 2)
    motion = Motion([0.0], [[0.1, 0.2]], [[0.3, 0.4]], [[0.5, 0.6]])
    assert newton_euler(robot, motion).Q.shape == (1, 2)


def test_wrong_number_of_joint_columns():
    robot = seeded_chain(5, 2)
    motion = Motion([0.0], [[0.1, 0.2, 0.3]], [[0.0] * 3], [[0.0] * 3])
    with pytest.raises(ValueError, match="motion has 3 joint columns, robot 'random2' has 2 joints"):
        newton_euler(robot, motion)


def test_overflow_is_reported_not_returned():
    robot = seeded_chain(6, 2, "RR")
    motion = Motion([0.0], [[0.0, 0.0]], [[1e200, 1e200]], [[0.0, 0.0]])
    with pytest.raises(FloatingPointError, match="non-finite value for joint"):
        newton_euler(robot, motion)
