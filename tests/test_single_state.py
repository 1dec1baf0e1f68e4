"""Dynamics at joint states, one ``(n,)`` or a batch ``(N, n)``: shapes, agreement with the
Motion-based calls, with Pinocchio, with finite differences, and the errors."""

from __future__ import annotations

import pickle
from concurrent.futures import ThreadPoolExecutor
from copy import deepcopy

import numpy as np
import pinocchio as pin
import pytest

from serialdyn import _onestate
from serialdyn import dynamics as D
from serialdyn.dynamics import forward as F
from serialdyn.dynamics import kernel, single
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
    D.inverse_dynamics(robot, np.zeros(3), np.zeros(3), np.zeros(3))
    assert single.ONE_STATE in robot.__dict__, "the refusals below pass the direct call first"
    with pytest.raises(ValueError, match=message):
        D.inverse_dynamics(robot, *[np.asarray(a, dtype=float) for a in args])
    with pytest.raises(ValueError, match=message):
        D.inverse_dynamics(robot, *[np.asarray(a).tolist() for a in args])


def test_the_motion_form_still_takes_the_method_positionally():
    robot, motion = ttr_robot(), ttr_motion(samples=5)
    D.inverse_dynamics(robot, motion.q[0], motion.dq[0], motion.ddq[0])
    assert D.inverse_dynamics(robot, motion, "newton-euler").method == "newton-euler"
    assert D.inverse_dynamics(robot, motion, method="newton-euler").method == "newton-euler"
    with pytest.raises(TypeError, match="give q, dq and ddq"):
        D.inverse_dynamics(robot, motion.q[0])


def test_the_numpy_path_gives_the_same_results(monkeypatch, robot):
    m = states(robot, samples=3)
    compiled = (D.inverse_dynamics(robot, m.q, m.dq, m.ddq), D.mass_matrix(robot, m.q), D.jacobian(robot, m.q),
                D.tip_pose(robot, m.q), D.forward_dynamics(robot, m.q, m.dq, m.ddq))
    one = D.inverse_dynamics(robot, m.q[0], m.dq[0], m.ddq[0])
    assert single.ONE_STATE in robot.__dict__
    monkeypatch.setattr(single, "_kernels", lambda: None)
    monkeypatch.delitem(robot.__dict__, single.ONE_STATE)
    numpy = (D.inverse_dynamics(robot, m.q, m.dq, m.ddq), D.mass_matrix(robot, m.q), D.jacobian(robot, m.q),
             D.tip_pose(robot, m.q), D.forward_dynamics(robot, m.q, m.dq, m.ddq))
    for a, b, what in zip(compiled, numpy, ("Q", "M", "J", "pose", "ddq"), strict=True):
        assert_rel_close(a, b, RTOL_METHODS, what)
    assert_rel_close(D.inverse_dynamics(robot, m.q[0], m.dq[0], m.ddq[0]), one, RTOL_METHODS, "one state")
    assert single.ONE_STATE not in robot.__dict__, "without numba no direct call is made"


def test_the_benchmark_of_one_call_compares_agreeing_forces():
    from benchmarks import single_state

    rows = single_state.run(quick=True)
    assert [r["robot"] for r in rows] == ["ttr", "ur5"]
    assert all(r["agree"] and r["serialdyn_s"] > 0 and r["pinocchio_s"] > 0 for r in rows)
    assert "| ttr | 3 |" in single_state.markdown(rows)
    assert all(r["direct"] for r in rows), "the benchmark times the direct call"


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


# -- the direct one-state call (serialdyn._onestate over the kernel's compiled recursion) ------------

def _direct(robot):
    """The robot's direct one-state call, made by its first one-state call."""
    D.inverse_dynamics(robot, np.zeros(robot.n), np.zeros(robot.n), np.zeros(robot.n))
    direct = robot.__dict__[single.ONE_STATE]
    assert isinstance(direct, _onestate.OneState)
    return direct


def _checked(robot, q, dq, ddq):
    """The forces by the kernel's checked entry point, which the direct call bypasses."""
    out = np.empty(robot.n)
    assert kernel.one_state(kernel.robot_tables(robot), q, dq, ddq, out) == 0
    return out


@pytest.mark.parametrize("n", range(1, 13))
def test_the_direct_call_is_the_checked_recursion_bit_for_bit(n):
    robot = random_chain(np.random.default_rng(500 + n), n)
    direct = _direct(robot)
    m = states(robot, samples=4, seed=n)
    engine = PinocchioModel(robot)
    data = engine.model.createData()
    for q, dq, ddq in zip(m.q, m.dq, m.ddq, strict=True):
        out = D.inverse_dynamics(robot, q, dq, ddq)
        assert out.shape == (n,) and out.dtype == np.float64 and out.flags.c_contiguous and out.flags.writeable
        assert np.array_equal(out, _checked(robot, q, dq, ddq))
        assert np.array_equal(direct(q, dq, ddq), out)
        assert_rel_close(out, pin.rnea(engine.model, data, q, dq, ddq), RTOL_METHODS, f"{n} joints vs pin.rnea")


def test_the_direct_call_returns_a_new_array_each_time():
    robot = ttr_robot()
    _direct(robot)
    q, dq = np.array([0.1, 0.2, 0.3]), np.array([0.5, -0.1, 2.0])
    first = D.inverse_dynamics(robot, q, dq, np.array([1.0, 2.0, -3.0]))
    kept = first.copy()
    second = D.inverse_dynamics(robot, q, dq, np.zeros(3))
    assert second is not first and not np.shares_memory(first, second)
    assert np.array_equal(first, kept), "a later call leaves an earlier result alone"


def test_the_direct_call_declines_what_the_checked_path_must_convert_or_explain():
    robot = ttr_robot()
    direct = _direct(robot)
    good = np.array([0.1, 0.2, 0.3])
    wide = np.zeros((3, 6))
    wide[:, ::2] = good

    class Sub(np.ndarray):
        pass

    declined = {
        "list": [0.1, 0.2, 0.3],
        "int array": np.array([0, 1, 2]),
        "float32": good.astype(np.float32),
        "big-endian": good.astype(">f8"),
        "strided": wide[0, ::2],
        "2-D": good[None],
        "length 2": good[:2],
        "length 4": np.zeros(4),
        "subclass": good.view(Sub),
        "non-finite": np.array([0.0, np.nan, 0.0]),
    }
    for what, bad in declined.items():
        for args in ((bad, good, good), (good, bad, good), (good, good, bad)):
            assert direct(*args) is None, what
    assert direct(good, good, np.array([1e308, 0.0, 0.0])) is None, "a force that overflows"
    assert direct(good, good) is None and direct(good, good, good, good) is None
    assert direct(good, good, ddq=good) is None
    assert np.array_equal(direct(good, good, good), _checked(robot, good, good, good))
    # What it declines, the checked path takes: the same forces from lists, ints, float32, strides.
    reference = D.inverse_dynamics(robot, good, good, good)
    for what in ("list", "big-endian", "strided", "subclass"):
        assert np.array_equal(D.inverse_dynamics(robot, declined[what], good, good), reference), what
    assert_rel_close(D.inverse_dynamics(robot, declined["float32"], good, good), reference, 1e-6, "float32")


def test_a_force_that_overflows_is_explained_after_the_direct_call_declines():
    robot = ttr_robot()
    _direct(robot)
    good = np.array([0.1, 0.2, 0.3])
    with pytest.raises(FloatingPointError, match=r"ttr: non-finite force at index \(0,\) from finite inputs"):
        D.inverse_dynamics(robot, good, good, np.array([1e308, 0.0, 0.0]))
    with pytest.raises(ValueError, match=r"dq: non-finite value inf at index \(2,\)"):
        D.inverse_dynamics(robot, good, np.array([0.0, 0.0, np.inf]), good)


def test_the_direct_call_checks_the_tables_it_is_made_from():
    robot = ttr_robot()
    tables = kernel.robot_tables(robot)
    address = kernel.one_state_address()
    with pytest.raises(ValueError, match="expected tables of 81 contiguous float64 for n = 3"):
        _onestate.OneState(tables[:-1], 3, address)
    with pytest.raises(ValueError, match="expected n >= 1"):
        _onestate.OneState(tables, 0, address)
    with pytest.raises(ValueError, match="expected n >= 1 and a function address"):
        _onestate.OneState(tables, 3, 0)
    with pytest.raises(TypeError):
        _onestate.OneState(list(tables), 3, address)


def test_threads_calling_one_robot_at_once_get_their_own_forces():
    robot = load_robot(robot_data(UR5))
    _direct(robot)
    m = states(robot, samples=64, seed=7)
    expected = [_checked(robot, m.q[i], m.dq[i], m.ddq[i]) for i in range(m.samples)]

    def run(offset):
        for _ in range(50):
            for i in range(offset, m.samples, 4):
                if not np.array_equal(D.inverse_dynamics(robot, m.q[i], m.dq[i], m.ddq[i]), expected[i]):
                    return False
        return True

    with ThreadPoolExecutor(4) as pool:
        assert all(pool.map(run, range(4)))


def test_a_robot_with_a_direct_call_pickles_and_remakes_it_where_it_lands():
    robot = ttr_robot()
    _direct(robot)
    good = np.array([0.1, 0.2, 0.3])
    reference = D.inverse_dynamics(robot, good, good, good)
    for copy in (pickle.loads(pickle.dumps(robot)), deepcopy(robot)):
        assert copy.__dict__.get(single.ONE_STATE) is None, "a function address does not travel"
        assert np.array_equal(D.inverse_dynamics(copy, good, good, good), reference)
        assert isinstance(copy.__dict__[single.ONE_STATE], _onestate.OneState)


def test_without_the_extension_one_state_takes_the_checked_entry_point(monkeypatch):
    robot = ttr_robot()
    good = np.array([0.1, 0.2, 0.3])
    monkeypatch.setattr(single, "_DIRECT", False)
    out = D.inverse_dynamics(robot, good, good, good)
    assert single.ONE_STATE not in robot.__dict__
    assert np.array_equal(out, _checked(robot, good, good, good))
    with pytest.raises(ValueError, match=r"ddq: non-finite value nan at index \(1,\)"):
        D.inverse_dynamics(robot, good, good, np.array([0.0, np.nan, 0.0]))


def test_a_declined_call_keeps_the_robots_direct_call():
    robot = ttr_robot()
    direct = _direct(robot)
    wide = np.zeros((3, 6))
    D.inverse_dynamics(robot, wide[0, ::2], wide[1, ::2], wide[2, ::2])
    D.inverse_dynamics(robot, [0, 0, 0], [0, 0, 0], [0, 0, 0])
    assert robot.__dict__[single.ONE_STATE] is direct
