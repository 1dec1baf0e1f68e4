"""Mass matrix, bias forces and forward dynamics: structure, and the round trip through inverse dynamics."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from serialdyn.dynamics import inverse_dynamics
from serialdyn.dynamics.forward import SingularMassMatrix, bias_forces, forward_dynamics, mass_matrix
from serialdyn.dynamics.rne import newton_euler_forces
from serialdyn.model import Body, JointType, Robot
from serialdyn.robots.ttr import ttr_motion, ttr_robot
from tests.chains import SineMotion
from tests.helpers import RTOL_METHODS, RTOL_ROUNDING, assert_rel_close
from tests.oracles import random_states, seeded_chain


@settings(max_examples=30, deadline=None)
@given(n=st.integers(1, 7), seed=st.integers(0, 2**32 - 1))
def test_mass_matrix_is_symmetric_positive_definite(n, seed):
    robot = seeded_chain(seed, n)
    q, _, _ = random_states(np.random.default_rng(seed), n, 15)
    mass = mass_matrix(robot, q)
    assert mass.shape == (15, n, n)
    np.testing.assert_array_equal(mass, mass.swapaxes(1, 2))
    assert np.linalg.eigvalsh(mass).min() > 0


@settings(max_examples=30, deadline=None)
@given(n=st.integers(1, 7), seed=st.integers(0, 2**32 - 1))
def test_equations_of_motion_rebuild_the_inverse_dynamics(n, seed):
    """M(q) ddq + h(q, dq) is the force of the recursion, and forward dynamics undoes it."""
    robot = seeded_chain(seed, n)
    motion = SineMotion(np.random.default_rng(seed), n).motion(np.linspace(0.0, 2.0, 20))
    forces = inverse_dynamics(robot, motion, "virtual-powers").Q
    mass = mass_matrix(robot, motion.q)
    rebuilt = np.einsum("nij,nj->ni", mass, motion.ddq) + bias_forces(robot, motion.q, motion.dq)
    assert_rel_close(rebuilt, forces, RTOL_METHODS, f"{n} joints: M ddq + h vs virtual powers")
    forward = forward_dynamics(robot, motion.t, motion.q, motion.dq, forces)
    assert_rel_close(forward.ddq, motion.ddq, RTOL_METHODS, f"{n} joints: forward(inverse(ddq)) vs ddq")
    np.testing.assert_array_equal(forward.q, motion.q)
    np.testing.assert_array_equal(forward.t, motion.t)


def test_ttr_round_trip_and_gravity_at_rest():
    robot, motion = ttr_robot(), ttr_motion()
    forces = inverse_dynamics(robot, motion).Q
    forward = forward_dynamics(robot, motion.t, motion.q, motion.dq, forces)
    assert_rel_close(forward.ddq, motion.ddq, RTOL_METHODS, "TTR: forward(inverse(ddq))")
    hold = bias_forces(robot, motion.q, np.zeros_like(motion.q))
    still = newton_euler_forces(robot, motion.q, np.zeros_like(motion.q), np.zeros_like(motion.q))
    assert_rel_close(hold, still, RTOL_ROUNDING, "TTR: h(q, 0) is the gravity load")


def test_bias_is_inverse_dynamics_at_zero_acceleration():
    robot = seeded_chain(31, 5)
    q, dq, _ = random_states(np.random.default_rng(31), 5, 10)
    assert_rel_close(bias_forces(robot, q, dq), newton_euler_forces(robot, q, dq, np.zeros_like(q)),
                     RTOL_ROUNDING, "h(q, dq) vs ID(q, dq, 0)")


def test_a_joint_that_moves_nothing_names_the_sample():
    # A point mass on the axis of a revolute joint: turning it needs no torque.
    point_on_axis = Robot("point", (Body("b1", JointType.PRISMATIC), Body("b2", JointType.REVOLUTE, mass=1.0)))
    q = np.zeros((3, 2))
    expected = r"point: mass matrix is not positive definite at sample 0 \(t = 0.0 s\)"
    with pytest.raises(SingularMassMatrix, match=expected):
        forward_dynamics(point_on_axis, np.arange(3.0), q, q, q)


def test_bad_shapes_are_named():
    robot = seeded_chain(32, 2)
    with pytest.raises(ValueError, match=r"q: expected shape \(N, 2\)"):
        mass_matrix(robot, np.zeros((4, 3)))
    with pytest.raises(ValueError, match="dq: expected 4 samples"):
        bias_forces(robot, np.zeros((4, 2)), np.zeros((5, 2)))
    with pytest.raises(ValueError, match="t: expected shape"):
        forward_dynamics(robot, np.zeros(3), np.zeros((4, 2)), np.zeros((4, 2)), np.zeros((4, 2)))
    with pytest.raises(ValueError, match="Q: non-finite value nan at sample 1, joint 'q2'"):
        forward_dynamics(robot, np.arange(2.0), np.zeros((2, 2)), np.zeros((2, 2)), [[0, 0], [0, np.nan]])
