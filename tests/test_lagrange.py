"""Lagrange's equations (SymPy, lambdified) against Newton-Euler, virtual powers and the TTR closed form."""

from __future__ import annotations

import ast
import importlib
import inspect

import numpy as np
import pytest

from serialdyn.dynamics import Method, inverse_dynamics, newton_euler, virtual_powers
from serialdyn.dynamics.forward import bias_forces, mass_matrix
from serialdyn.dynamics.lagrange import MAX_JOINTS, lagrange, lagrange_model
from serialdyn.robots.ttr import TTRParameters, ttr_closed_form_forces, ttr_motion, ttr_robot
from tests.chains import SineMotion
from tests.helpers import RTOL_METHODS, assert_rel_close
from tests.oracles import LAGRANGE_CHAINS, random_states, seeded_chain


def test_imports_no_recursion():
    # The package exports a function of the same name, so fetch the module itself.
    tree = ast.parse(inspect.getsource(importlib.import_module("serialdyn.dynamics.lagrange")))
    imported = {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    imported |= {alias.name for node in ast.walk(tree) if isinstance(node, ast.Import) for alias in node.names}
    assert "serialdyn.model" in imported
    assert not imported & {"serialdyn.dynamics.powers", "serialdyn.dynamics.rne",
                           "serialdyn.kinematics", "serialdyn._vec"}


def test_ttr_paper_motion_matches_closed_form_and_virtual_powers():
    params = TTRParameters()
    robot, motion = ttr_robot(params), ttr_motion(params)
    forces = lagrange(robot, motion)
    assert forces.method == Method.LAGRANGE.value
    assert_rel_close(forces.Q, virtual_powers(robot, motion).Q, RTOL_METHODS, "TTR: Lagrange vs virtual powers")
    closed = ttr_closed_form_forces(params, motion).Q
    for j in range(3):
        assert_rel_close(forces.Q[:, j], closed[:, j], RTOL_METHODS, f"TTR joint {j}: Lagrange vs closed form")


@pytest.mark.parametrize(("seed", "n"), LAGRANGE_CHAINS)
def test_random_chains_match_both_recursions(seed, n):
    robot = seeded_chain(seed, n)
    motion = SineMotion(np.random.default_rng(seed), n).motion(np.linspace(0.0, 2.0, 30))
    q_lagrange = inverse_dynamics(robot, motion, "lagrange").Q
    assert_rel_close(q_lagrange, newton_euler(robot, motion).Q, RTOL_METHODS, f"{n} joints: Lagrange vs Newton-Euler")
    assert_rel_close(q_lagrange, virtual_powers(robot, motion).Q, RTOL_METHODS,
                     f"{n} joints: Lagrange vs virtual powers")


@pytest.mark.parametrize(("seed", "n"), LAGRANGE_CHAINS)
def test_mass_matrix_and_bias_match_the_recursion(seed, n):
    robot = seeded_chain(seed, n)
    q, dq, _ = random_states(np.random.default_rng(seed), n, 20)
    mass, bias = lagrange_model(robot).terms(q, dq)
    assert_rel_close(mass, mass_matrix(robot, q), RTOL_METHODS, f"{n} joints: Lagrange M vs recursion")
    assert_rel_close(bias, bias_forces(robot, q, dq), RTOL_METHODS, f"{n} joints: Lagrange h vs recursion")


def test_six_revolute_joints():
    """The costliest derivation: every body turns, so every orientation depends on every earlier joint."""
    robot = seeded_chain(17, 6, "RRRRRR")
    motion = SineMotion(np.random.default_rng(17), 6).motion(np.linspace(0.0, 1.0, 20))
    assert_rel_close(lagrange(robot, motion).Q, newton_euler(robot, motion).Q, RTOL_METHODS, "6R: Lagrange vs NE")


def test_derivation_is_cached_by_the_robots_numbers():
    seed, n = LAGRANGE_CHAINS[2]
    assert lagrange_model(seeded_chain(seed, n)) is lagrange_model(seeded_chain(seed, n))
    assert lagrange_model(seeded_chain(seed, n)) is not lagrange_model(seeded_chain(seed + 100, n))


def test_more_than_six_joints_is_refused():
    robot = seeded_chain(3, MAX_JOINTS + 1)
    motion = SineMotion(np.random.default_rng(3), robot.n).motion(np.linspace(0.0, 1.0, 3))
    with pytest.raises(ValueError, match="has 7 joints; the symbolic Lagrange method is limited to 6 joints"):
        lagrange(robot, motion)


def test_wrong_number_of_joint_columns():
    robot = seeded_chain(*LAGRANGE_CHAINS[1])
    motion = SineMotion(np.random.default_rng(3), 3).motion(np.linspace(0.0, 1.0, 3))
    with pytest.raises(ValueError, match="motion has 3 joint columns"):
        lagrange(robot, motion)
