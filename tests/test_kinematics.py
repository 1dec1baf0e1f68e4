"""Recursive kinematics (eq. 3-14): velocities and accelerations against finite differences of
positions on random chains, and the paper's closed forms for the TTR robot (eq. 9-14)."""

import numpy as np
import pytest

from serialdyn.kinematics import kinematics, point_kinematics
from serialdyn.model import BodyPoint
from serialdyn.motion import elliptic_seam
from serialdyn.robots.ttr import TTRParameters, ttr_motion, ttr_robot, ttr_tip_closed_form
from tests.chains import SineMotion, random_robot
from tests.helpers import RTOL_FINITE_DIFF, RTOL_ROUNDING, assert_rel_close, central_difference

H = 1e-3
T = np.linspace(0.0, 2.0, 9)


def _world(a_k0, vec):
    """Body-frame vectors (N, n, 3) to T0 with a_k0^T."""
    return np.einsum("nkji,nkj->nki", a_k0, vec)


@pytest.mark.parametrize("seed", range(6))
def test_body_rates_are_derivatives_of_positions(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 8))
    robot = random_robot(rng, n)
    law = SineMotion(rng, n)
    kin = kinematics(robot, law.motion(T))

    def frames(t):
        return kinematics(robot, law.motion(t)).a_k0

    def origins(t):
        return kinematics(robot, law.motion(t)).origin_0

    def omega_0(t):
        k = kinematics(robot, law.motion(t))
        return _world(k.a_k0, k.omega)

    def v_0(t):
        k = kinematics(robot, law.motion(t))
        return _world(k.a_k0, k.v)

    # omega~ in T0 is (d a_k0^T / dt) a_k0.
    d_at = np.swapaxes(central_difference(frames, T, H), -1, -2)
    w_skew = d_at @ kin.a_k0
    w_fd = np.stack([w_skew[..., 2, 1], w_skew[..., 0, 2], w_skew[..., 1, 0]], axis=-1)
    scale_w = max(np.abs(omega_0(T)).max(), 1.0)
    assert np.abs(w_fd - omega_0(T)).max() <= RTOL_FINITE_DIFF * scale_w
    assert_rel_close(_world(kin.a_k0, kin.v), central_difference(origins, T, H), RTOL_FINITE_DIFF, "v")
    assert_rel_close(_world(kin.a_k0, kin.epsilon), central_difference(omega_0, T, H), RTOL_FINITE_DIFF, "epsilon")
    assert_rel_close(_world(kin.a_k0, kin.gamma), central_difference(v_0, T, H), RTOL_FINITE_DIFF, "gamma")
    assert np.abs(kin.a_k0 @ np.swapaxes(kin.a_k0, -1, -2) - np.eye(3)).max() < 1e-13


@pytest.mark.parametrize("seed", range(4))
def test_point_rates_are_derivatives_of_positions(seed):
    rng = np.random.default_rng(100 + seed)
    n = int(rng.integers(1, 7))
    robot = random_robot(rng, n)
    law = SineMotion(rng, n)
    point = BodyPoint("P", n - 1, rng.normal(size=3))
    pk = point_kinematics(robot, law.motion(T), point)

    def pos(t):
        return point_kinematics(robot, law.motion(t), point).position_0

    def vel(t):
        return point_kinematics(robot, law.motion(t), point).velocity_0

    assert_rel_close(pk.velocity_0, central_difference(pos, T, H), RTOL_FINITE_DIFF, "v_P")
    assert_rel_close(pk.acceleration_0, central_difference(vel, T, H), RTOL_FINITE_DIFF, "a_P")
    kin = kinematics(robot, law.motion(T))
    a = kin.a_k0[:, n - 1]
    assert_rel_close(np.einsum("nji,nj->ni", a, pk.velocity), pk.velocity_0, RTOL_ROUNDING, "frames")


def test_ttr_positions_match_eq_4_to_10():
    p = TTRParameters()
    robot, motion = ttr_robot(p), ttr_motion(p)
    kin = kinematics(robot, motion)
    lam10, lam21, _ = motion.q.T
    zeros = np.zeros_like(lam10)
    # Eq. 4 with eq. 9: O1 = [lambda10, 0, 0], O2 = [lambda10, lambda21, l1], O3 = O2 + l2 y0.
    np.testing.assert_allclose(kin.origin_0[:, 0], np.column_stack([lam10, zeros, zeros]), atol=1e-15)
    np.testing.assert_allclose(kin.origin_0[:, 1], np.column_stack([lam10, lam21, zeros + p.l1]), atol=1e-15)
    o3 = kin.origin_0[:, 2]
    np.testing.assert_allclose(o3[:, 0] ** 2 / p.r**2 + (o3[:, 1] - p.l2 - 2 * p.r) ** 2 / (2 * p.r) ** 2, 1.0,
                               rtol=RTOL_ROUNDING)
    # Eq. 9 inverts eq. 4 along the seam of eq. 8: O3 is on the seam.
    seam = elliptic_seam(motion.t, p.r, p.T, p.l1, p.l2)
    assert_rel_close(o3, seam.position, RTOL_ROUNDING, "O3 on the seam (eq. 8-9)")
    g = point_kinematics(robot, motion, "G")
    assert_rel_close(g.position_0, ttr_tip_closed_form(p, motion.q), RTOL_ROUNDING, "eq. 10")


def test_ttr_velocities_and_accelerations_match_eq_11_to_14():
    p = TTRParameters()
    robot, motion = ttr_robot(p), ttr_motion(p, samples=201)
    kin = kinematics(robot, motion)
    d10, d21, dphi = motion.dq.T
    dd10, dd21, ddphi = motion.ddq.T
    _, _, phi = motion.q.T
    c, s = np.cos(phi), np.sin(phi)
    zeros = np.zeros_like(c)
    # Eq. 12-13: v10 = dlambda10 u3, v20 = a21 v10 + dlambda21 u3, v30 = a32 v20 (a21 u3 = -u1).
    np.testing.assert_allclose(kin.v[:, 0], np.column_stack([zeros, zeros, d10]), atol=1e-18)
    np.testing.assert_allclose(kin.v[:, 1], np.column_stack([-d10, zeros, d21]), atol=1e-18)
    assert_rel_close(kin.v[:, 2], np.column_stack([-c * d10, s * d10, d21]), RTOL_ROUNDING, "v30")
    assert_rel_close(kin.gamma[:, 2], np.column_stack([-c * dd10, s * dd10, dd21]), RTOL_ROUNDING, "gamma30")
    assert_rel_close(kin.omega[:, 2], np.column_stack([zeros, zeros, dphi]), RTOL_ROUNDING, "omega30")
    assert_rel_close(kin.epsilon[:, 2], np.column_stack([zeros, zeros, ddphi]), RTOL_ROUNDING, "epsilon30")
    # Eq. 14 with erratum 2 (u~3^2): v_G = v30 + dphi u~3 r3G, gamma_G = gamma30 + (ddphi u~3 + dphi^2 u~3^2) r3G.
    g = point_kinematics(robot, motion, "G")
    v_g = np.column_stack([-c * d10 + p.l3 * dphi, s * d10, d21])
    a_g = np.column_stack([-c * dd10 + p.l3 * ddphi, s * dd10 + p.l3 * dphi**2, dd21])
    assert_rel_close(g.velocity, v_g, RTOL_ROUNDING, "v_G")
    assert_rel_close(g.acceleration, a_g, RTOL_ROUNDING, "gamma_G")


def test_motion_with_wrong_joint_count_is_rejected():
    with pytest.raises(ValueError, match="motion has 2 joint columns, robot 'ttr' has 3 joints"):
        kinematics(ttr_robot(), SineMotion(np.random.default_rng(0), 2).motion(T))


def test_the_kinematics_module_imports_as_a_module_and_the_call_stays_public():
    import importlib
    import inspect
    import pkgutil

    import serialdyn
    import serialdyn.kinematics as K

    assert inspect.ismodule(K) and K.kinematics is kinematics
    assert serialdyn.body_kinematics is kinematics and "body_kinematics" in serialdyn.__all__
    robot, motion = ttr_robot(), ttr_motion(samples=5)
    np.testing.assert_array_equal(serialdyn.body_kinematics(robot, motion).omega, K.kinematics(robot, motion).omega)
    # Every package of serialdyn, not only the top one: ``import serialdyn.a.b as m`` must give the module.
    shadowed = []
    for info in pkgutil.walk_packages(serialdyn.__path__, "serialdyn."):
        parent, _, leaf = info.name.rpartition(".")
        if leaf == "__main__":
            continue
        package = importlib.import_module(parent)
        if hasattr(package, leaf) and getattr(package, leaf) is not importlib.import_module(info.name):
            shadowed.append(info.name)
    assert not shadowed, f"names that hide the modules of serialdyn: {shadowed}"
