"""The compiled recursion (numba): the same forces as the recorded recursion and Pinocchio on random
chains of 1 to 12 joints, any block and thread split, shapes and errors, and ``method="auto"``."""

import subprocess
import sys

import numpy as np
import pytest

from serialdyn.dynamics import AUTO, METHODS, Method, auto_method, inverse_dynamics, virtual_powers
from serialdyn.dynamics.compiled import compiled_forces, compiled_inverse_dynamics
from serialdyn.motion import Motion
from serialdyn.robots.ttr import TTRParameters, ttr_motion, ttr_robot
from tests.chains import SineMotion
from tests.helpers import RTOL_ROUNDING, assert_rel_close
from tests.oracles import PinocchioModel, random_states, seeded_chain

BLOCK_EDGES = (1, 63, 64, 65, 130)
"""Sample counts around the kernel's block of 64 samples (one short block, whole blocks, a tail)."""


@pytest.mark.parametrize("n", range(1, 13))
def test_agrees_with_the_recursion_and_pinocchio_on_random_chains(n):
    rng = np.random.default_rng(100 + n)
    robot = seeded_chain(200 + n, n)
    q, dq, ddq = random_states(rng, n, 257)
    motion = Motion(np.arange(257) * 1e-3, q, dq, ddq)
    got = compiled_inverse_dynamics(robot, motion)
    assert got.method == Method.COMPILED.value and got.Q.shape == (257, n)
    assert_rel_close(got.Q, virtual_powers(robot, motion).Q, RTOL_ROUNDING, f"{n} joints vs virtual powers")
    assert_rel_close(got.Q, PinocchioModel(robot).inverse_dynamics(q, dq, ddq), RTOL_ROUNDING,
                     f"{n} joints vs Pinocchio")


@pytest.mark.parametrize("joints", ["P", "R", "PP", "RR", "PRRP", "RPRPRP"])
def test_fixed_joint_patterns(joints):
    n = len(joints)
    robot = seeded_chain(31, n, joints)
    motion = SineMotion(np.random.default_rng(32), n).motion(np.linspace(0.0, 2.0, 301))
    assert_rel_close(compiled_inverse_dynamics(robot, motion).Q, virtual_powers(robot, motion).Q, RTOL_ROUNDING,
                     joints)


def test_ttr_robot():
    params = TTRParameters()
    motion = ttr_motion(params)
    robot = ttr_robot(params)
    assert_rel_close(compiled_inverse_dynamics(robot, motion).Q, virtual_powers(robot, motion).Q, RTOL_ROUNDING,
                     "TTR")


@pytest.mark.parametrize("samples", BLOCK_EDGES)
def test_result_does_not_depend_on_blocks_or_threads(samples):
    robot = seeded_chain(41, 5)
    q, dq, ddq = random_states(np.random.default_rng(42), 5, samples)
    one = compiled_forces(robot, q, dq, ddq, threads=1)
    assert np.array_equal(one, compiled_forces(robot, q, dq, ddq, threads=2))
    assert np.array_equal(one, compiled_forces(robot, q, dq, ddq, threads=7))
    # Each sample alone gives the same value as in its block (no state leaks between samples).
    for i in (0, samples - 1):
        assert np.array_equal(one[i], compiled_forces(robot, q[i:i + 1], dq[i:i + 1], ddq[i:i + 1])[0])


def test_large_angles_use_the_c_library():
    """Angles beyond the fast sine's range (1e6 rad) take the C library's sine and cosine."""
    robot = seeded_chain(51, 3, "RRR")
    q, dq, ddq = random_states(np.random.default_rng(52), 3, 100)
    q[10:20, 1] += 3e7
    motion = Motion(np.arange(100.0), q, dq, ddq)
    assert_rel_close(compiled_inverse_dynamics(robot, motion).Q, virtual_powers(robot, motion).Q, RTOL_ROUNDING,
                     "large angles")


def test_input_layouts_and_empty_motion():
    robot = seeded_chain(61, 4)
    q, dq, ddq = random_states(np.random.default_rng(62), 4, 50)
    ref = compiled_forces(robot, q, dq, ddq)
    fortran = [np.asfortranarray(x) for x in (q, dq, ddq)]
    assert np.array_equal(compiled_forces(robot, *fortran), ref)
    assert np.array_equal(compiled_forces(robot, *(x.astype(np.float32).astype(float) for x in (q, dq, ddq))),
                          compiled_forces(robot, *(x.astype(np.float32) for x in (q, dq, ddq))))
    assert compiled_forces(robot, q[:0], dq[:0], ddq[:0]).shape == (0, 4)


def test_errors_name_the_problem():
    robot = seeded_chain(71, 3)
    q, dq, ddq = random_states(np.random.default_rng(72), 3, 10)
    with pytest.raises(ValueError, match=r"q must have shape \(N, 3\).*got \(10, 2\)"):
        compiled_forces(robot, q[:, :2], dq, ddq)
    with pytest.raises(ValueError, match="same shape"):
        compiled_forces(robot, q, dq[:5], ddq)
    with pytest.raises(ValueError, match="threads must be a positive number"):
        compiled_forces(robot, q, dq, ddq, threads=0)
    with pytest.raises(ValueError, match="joint"):
        compiled_inverse_dynamics(seeded_chain(73, 4), Motion(np.arange(10.0), q, dq, ddq))
    dq[3] = 1e300
    with pytest.raises(FloatingPointError, match=r"sample 3"):
        compiled_inverse_dynamics(robot, Motion(np.arange(10.0), q, dq, ddq))


def test_registered_and_auto():
    robot = seeded_chain(81, 3)
    motion = SineMotion(np.random.default_rng(82), 3).motion(np.linspace(0.0, 1.0, 101))
    assert Method.COMPILED in METHODS
    assert inverse_dynamics(robot, motion, "compiled").method == "compiled"
    auto = inverse_dynamics(robot, motion, AUTO)
    assert auto.method == auto_method(robot, motion.samples).value == "compiled"
    params = TTRParameters()
    assert inverse_dynamics(ttr_robot(params), ttr_motion(params), AUTO).method == "virtual-powers"
    assert_rel_close(auto.Q, virtual_powers(robot, motion).Q, RTOL_ROUNDING, "auto")
    with pytest.raises(ValueError, match="auto"):
        inverse_dynamics(robot, motion, "fastest")


def test_without_numba_a_clear_error_and_auto_falls_back():
    """In a process where numba cannot be imported, the compiled method is not registered, asking
    for it names the jit extra, and "auto" runs the recursion."""
    code = """
import sys
sys.modules["numba"] = None
import numpy as np
from serialdyn.dynamics import METHODS, Method, inverse_dynamics
from serialdyn.dynamics.compiled import JitUnavailableError
from serialdyn.robots.ttr import TTRParameters, ttr_motion, ttr_robot
p = TTRParameters()
robot, motion = ttr_robot(p), ttr_motion(p)
assert Method.COMPILED not in METHODS
assert inverse_dynamics(robot, motion, "auto").method == "virtual-powers"
try:
    inverse_dynamics(robot, motion, "compiled")
except JitUnavailableError as exc:
    print(exc)
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "serialdyn[jit]" in done.stdout, done.stdout + done.stderr
