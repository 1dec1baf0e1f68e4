"""The recorded recursion (``_vec.Tape``) performs the recursion's own operations: its forces equal
the recursion evaluated as it runs, bit for bit, for any chunk size and thread count."""

import numpy as np
import pytest
import sympy as sp

from serialdyn import _vec as V
from serialdyn.dynamics import virtual_powers
from serialdyn.dynamics.powers import _program, virtual_powers_components
from serialdyn.kinematics import chain_state, joint_columns
from serialdyn.robots.ttr import ttr_motion, ttr_robot
from tests.chains import SineMotion, random_robot


def _as_it_runs(robot, motion):
    comps = virtual_powers_components(robot.bodies, chain_state(robot.bodies, *joint_columns(motion)), robot.gravity)
    return np.column_stack([np.broadcast_to(np.asarray(c, dtype=float), (motion.samples,)) for c in comps])


@pytest.mark.parametrize("seed", range(4))
def test_recorded_forces_equal_the_recursion_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 9))
    robot = random_robot(rng, n)
    motion = SineMotion(rng, n).motion(np.linspace(0.0, 3.0, 2001))
    expected = _as_it_runs(robot, motion)
    for chunk, threads in ((100, 1), (777, 2), (2000, 3), (4096, 1)):
        got = virtual_powers(robot, motion, chunk=chunk, threads=threads).Q
        assert got.tobytes() == expected.tobytes(), (chunk, threads)


def test_ttr_recorded_and_direct_paths_agree():
    robot, motion = ttr_robot(), ttr_motion(samples=3001)
    direct = virtual_powers(ttr_robot(), motion, chunk=4000).Q
    recorded = virtual_powers(robot, motion, chunk=1000, threads=2).Q
    assert direct.tobytes() == recorded.tobytes() == _as_it_runs(robot, motion).tobytes()


def test_program_has_only_the_operations_the_forces_need():
    robot = ttr_robot()
    tape = V.Tape()
    leaves = [tape.variable() for _ in range(9)]
    state = chain_state(robot.bodies, leaves[:3], leaves[3:6], leaves[6:])
    forces = virtual_powers_components(robot.bodies, state, robot.gravity)
    origins = [c for vec in state.origin_0 for c in vec if isinstance(c, V.Traced)]
    # The recursion also gives the origins in T0; the forces' program leaves them out.
    assert tape.program(forces + origins).operations > tape.program(forces).operations == _program(robot).operations
    # Bodies 1 and 2 only translate: only the arm's angle needs a cosine and a sine.
    assert sorted(f.__name__ for f, *_ in _program(robot).calls if f.__name__ in ("cos", "sin")) == ["cos", "sin"]


def test_tape_shares_identical_operations_and_folds_negations():
    tape = V.Tape()
    x, y = tape.variable(), tape.variable()
    assert x * y is y * x
    assert (x + (-y)) is (x - y)
    assert (2.0 * (-x)) is (-2.0 * x)
    minus_x = -x
    assert -minus_x is x
    program = tape.program([x * y - (-x) * 3.0, 0])
    assert program.operations == 3
    a = np.array([0.0, -0.0, 1.5, -2.0, 3.0])
    b = np.array([-0.0, 0.0, -1.0, 0.5, 7.0])
    out = program.bind(5)([a, b])
    expected = a * b - (-a) * 3.0
    assert out[0].tobytes() == expected.tobytes() and out[1] == 0


def test_tape_takes_only_its_variables_and_numbers():
    tape = V.Tape()
    x = tape.variable()
    with pytest.raises(TypeError, match="traced variables and numbers"):
        x * sp.Symbol("s")
    with pytest.raises(ValueError, match="two tapes"):
        x + V.Tape().variable()
