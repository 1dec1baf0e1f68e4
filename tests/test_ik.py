"""Inverse kinematics: the numerical solver against the TTR closed form (eq. 9), forward kinematics
and finite differences on a six-joint arm, and stops with the time and the point."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from serialdyn.ik import IKError, NumericalIK, PointTarget, rotation_vector
from serialdyn.kinematics import kinematics, point_kinematics
from serialdyn.model import BodyPoint
from serialdyn.motion import Motion
from serialdyn.motion.seams import LineSeam
from serialdyn.motion.timelaws import TravelLaw, sample_times
from serialdyn.motion.weaving import Pattern, Weave, weld_path
from serialdyn.robots.ttr import TTRParameters, ttr_motion, ttr_robot
from serialdyn.robots.ttr.ik import ttr_inverse_kinematics
from tests.helpers import RTOL_FINITE_DIFF, RTOL_METHODS, RTOL_ROUNDING, assert_rel_close, central_difference
from tests.weld_robots import ur5_base_limited, ur5_like

UR5_START = np.array([0.0, -1.2, 1.6, -1.97, -1.5708, 0.0])
O3 = BodyPoint("O3", 2, np.zeros(3))


def target_of(robot, motion, point=None, orientation=None) -> PointTarget:
    pk = point_kinematics(robot, motion, point)
    return PointTarget(motion.t, pk.position_0, pk.velocity_0, pk.acceleration_0, orientation)


def shifted_ttr_motion(offset: float) -> Motion:
    """The paper's motion with the electrode turned by ``offset``, away from det J = 0 (erratum 4)."""
    m = ttr_motion(samples=401)
    q = m.q.copy()
    q[:, 2] += offset
    return Motion(m.t, q, m.dq, m.ddq)


def test_numerical_ik_of_the_ttr_tip_reproduces_the_closed_form():
    p = TTRParameters()
    robot = ttr_robot(p)
    motion = shifted_ttr_motion(0.4)
    solution = NumericalIK(robot, "G", initial=[0.0, 0.0, 0.3]).solve(target_of(robot, motion, "G"))
    assert solution.active == (0, 1, 2)
    for f in ("q", "dq", "ddq"):
        assert_rel_close(getattr(solution.motion, f), getattr(motion, f), RTOL_METHODS, f)
    # det J = -l3 sin phi32 (eq. 16): the ratio of singular values tracks it
    assert solution.ratio.min() > 0.01


def test_numerical_ik_of_o3_leaves_phi32_out_and_matches_eq_9():
    p = TTRParameters()
    robot = ttr_robot(p)
    motion = ttr_motion(p, samples=201)
    target = target_of(robot, motion, O3)
    numeric = NumericalIK(robot, "O3").solve(target)
    closed = ttr_inverse_kinematics(p, target)
    assert numeric.active == (0, 1) and closed.active == (0, 1)
    for f in ("q", "dq", "ddq"):
        assert_rel_close(getattr(numeric.motion, f)[:, :2], getattr(motion, f)[:, :2], RTOL_ROUNDING, f"numeric {f}")
        assert_rel_close(getattr(closed.motion, f)[:, :2], getattr(motion, f)[:, :2], RTOL_ROUNDING, f"eq. 9 {f}")
    assert np.all(numeric.motion.q[:, 2] == 0.0) and np.all(closed.motion.q[:, 2] == 0.0)
    assert_rel_close(closed.manipulability, np.ones(201), RTOL_ROUNDING, "O3 moves as lambda10, lambda21")


def weld_path_ur5(length: float = 0.1, weave: bool = True, t=None):
    p0 = point_kinematics(ur5_like(), Motion([0.0], UR5_START[None], np.zeros((1, 6)), np.zeros((1, 6)))).position_0[0]
    seam = LineSeam(p0, p0 + np.array([0.0, length, 0.0]))
    law = TravelLaw(seam.length, 0.02, 0.5, "quintic")
    t = sample_times(law.duration, 50) if t is None else t
    w = Weave(Pattern.SINE, 0.003, frequency=1.0, ramp_in=0.5) if weave else None
    return law, weld_path(seam, law, t, w)


def weld_target(length: float = 0.1, orientation=None, weave: bool = True, t=None) -> PointTarget:
    _, path = weld_path_ur5(length, weave, t)
    return PointTarget(path.t, path.tool.position, path.tool.velocity, path.tool.acceleration, orientation)


def test_redundant_position_ik_follows_the_path_with_consistent_rates():
    """Three task rows, six joints: the null-space coordinates of the first sample are held, so q, dq
    and ddq are derivatives of one another (checked by finite differences of the solved q)."""
    robot = ur5_like()
    target = weld_target()
    motion = NumericalIK(robot, initial=UR5_START).solve(target).motion
    pk = point_kinematics(robot, motion)
    scale = float(np.abs(target.position).max())
    assert np.abs(pk.position_0 - target.position).max() <= 1e-12 * scale
    assert_rel_close(pk.velocity_0, target.velocity, RTOL_METHODS, "J dq = v")
    assert_rel_close(pk.acceleration_0, target.acceleration, RTOL_METHODS, "J ddq + dJ dq = a")
    h = 1e-3
    law, _ = weld_path_ur5()
    dense = np.arange(0.0, law.duration, h)
    fine = NumericalIK(robot, initial=UR5_START).solve(weld_target(t=dense)).motion
    # away from the breakpoints of the time law and the weave's ramp, where the stencil would straddle a
    # step of a higher derivative
    breaks = np.array([0.5, *law.breakpoints])
    keep = np.arange(2, dense.size - 2)
    keep = keep[np.min(np.abs(dense[keep, None] - breaks[None, :]), axis=1) > 2.5 * h]

    def sampled(values):
        return lambda x: values[np.rint(x / h).astype(int)]

    inner = dense[keep]
    assert_rel_close(central_difference(sampled(fine.q), inner, h), fine.dq[keep], RTOL_FINITE_DIFF, "dq = d/dt q")
    assert_rel_close(central_difference(sampled(fine.dq), inner, h), fine.ddq[keep], RTOL_FINITE_DIFF,
                     "ddq = d/dt dq")


def test_full_pose_ik_holds_the_orientation():
    robot = ur5_like()
    start = kinematics(robot, Motion([0.0], UR5_START[None], np.zeros((1, 6)), np.zeros((1, 6))))
    orientation = start.a_k0[0, 5].T
    target = weld_target(orientation=orientation)
    solution = NumericalIK(robot, initial=UR5_START, orientation=True).solve(target)
    k = kinematics(robot, solution.motion)
    pk = point_kinematics(robot, solution.motion)
    assert np.abs(k.a_k0[:, 5] - orientation.T).max() <= 1e-12
    assert np.abs(k.omega[:, 5]).max() <= 1e-12 and np.abs(k.epsilon[:, 5]).max() <= 1e-11
    assert_rel_close(pk.position_0, target.position, RTOL_ROUNDING, "position")
    assert_rel_close(pk.acceleration_0, target.acceleration, RTOL_METHODS, "acceleration")


def test_a_singular_pose_stops_with_the_time_and_the_point():
    p = TTRParameters()
    robot = ttr_robot(p)
    # the paper's weave starts at phi32 = 0, where det J = -l3 sin phi32 = 0 (erratum 4)
    with pytest.raises(IKError) as err:
        NumericalIK(robot, "G").solve(target_of(robot, ttr_motion(p, samples=101), "G"))
    assert err.value.reason == "singular" and err.value.t == 0.0 and err.value.partial is None
    assert "t = 0 s" in str(err.value) and "singular" in str(err.value)
    # phi32 = 0.3 - 0.1 t crosses 0 at t = 3 s, a sample
    t = np.linspace(0.0, 4.0, 41)
    m = ttr_motion(p, samples=41)
    q = m.q.copy()
    q[:, 2] = 0.3 - 0.1 * t
    dq = m.dq.copy()
    dq[:, 2] = -0.1
    ddq = m.ddq.copy()
    ddq[:, 2] = 0.0
    motion = Motion(m.t * 0.5, q, dq, ddq)
    with pytest.raises(IKError) as err:
        NumericalIK(robot, "G", initial=[0.0, 0.0, 0.3]).solve(target_of(robot, motion, "G"))
    e = err.value
    assert e.reason == "singular"
    assert e.sample == 30 and e.t == pytest.approx(motion.t[30])
    assert_rel_close(e.point, point_kinematics(robot, motion, "G").position_0[30], RTOL_ROUNDING, "point")
    assert e.partial.motion.samples == 30
    assert_rel_close(e.partial.motion.q, q[:30], RTOL_METHODS, "partial result")


def test_an_unreachable_point_stops_and_keeps_what_was_solved():
    robot = ur5_like()
    target = weld_target(length=1.5, weave=False)
    with pytest.raises(IKError) as err:
        NumericalIK(robot, initial=UR5_START).solve(target)
    e = err.value
    assert e.reason in ("unreachable", "singular")
    assert 0 < e.sample < target.t.size
    assert e.partial.motion.samples == e.sample
    assert f"t = {e.t:.6g} s" in str(e)
    reach = np.linalg.norm(e.point - [0.0, 0.0, 0.089159])
    assert reach > 0.8, "it stops near the end of the arm's reach"


def test_a_joint_limit_stops_the_solution():
    with pytest.raises(IKError) as err:
        NumericalIK(ur5_base_limited(), initial=UR5_START).solve(weld_target(weave=False))
    assert err.value.reason == "joint limit"
    assert re.search(r"joint 'q1' reaches -?0\.05\d* rad, beyond its (upper|lower) limit -?0\.05 rad", str(err.value))


def test_closed_form_refuses_a_seam_off_the_plane_of_o3():
    p = TTRParameters()
    robot = ttr_robot(p)
    target = target_of(robot, ttr_motion(p, samples=11), O3)
    pos = target.position.copy()
    pos[6:, 2] += 0.01
    with pytest.raises(IKError) as err:
        ttr_inverse_kinematics(p, PointTarget(target.t, pos, target.velocity, target.acceleration))
    assert err.value.reason == "unreachable" and err.value.sample == 6
    assert "plane z = l1 = 1 m" in str(err.value)
    assert err.value.partial.motion.samples == 6


def test_rotation_vector_matches_scipy():
    rng = np.random.default_rng(3)
    vectors = rng.normal(size=(20, 3))
    vectors *= (rng.uniform(0.0, math.pi * 0.999, 20) / np.linalg.norm(vectors, axis=1))[:, None]
    vectors[0] = 0.0
    vectors[1] = [0.0, 0.0, math.pi - 1e-9]
    mats = Rotation.from_rotvec(vectors).as_matrix()
    assert_rel_close(rotation_vector(mats), vectors, 1e-7, "rotation vector")
