"""The batched inverse kinematics (coarse continuation, then Newton with damped least-squares steps on
all samples) against the continuation with the pseudo-inverse: the same joint motion, conditioning
and residuals on every kind of task (3, 5 and 6 rows, redundant or not, turning frames), and the same
stops (reason, sample, message, partial result) where a path cannot be followed."""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
import pytest

from serialdyn import ik
from serialdyn.ik import COARSE_STRIDE, DLS_DAMPING, IKError, NumericalIK, PointTarget, damped_step
from serialdyn.model import BodyPoint
from serialdyn.motion import Motion
from serialdyn.motion.seamfile import load_weld
from serialdyn.motion.timelaws import sample_times
from serialdyn.motion.torch import torch_frames
from serialdyn.motion.weaving import weld_path
from serialdyn.parallel import limit_threads
from serialdyn.robots.ttr import TTRParameters, ttr_motion, ttr_robot
from tests.helpers import RTOL_METHODS, assert_rel_close
from tests.test_ik import UR5_START, shifted_ttr_motion, target_of, weld_target
from tests.weld_robots import ur5_base_limited, ur5_like

RTOL_STRATEGIES = RTOL_METHODS
"""Both strategies stop Newton at a residual of IK_RTOL (1e-12) of the problem's size; the joint
motions then differ by that residual times the conditioning of the task (1e-15 measured here)."""

SEAMS = "examples/seams"


def seam_target(robot, name: str, rate: float) -> tuple[PointTarget, dict]:
    """The target of a shipped UR5 seam and the options of the solver that follows it, as the weld
    pipeline sets them up (tool offset, orientation or torch frames, 5-axis free spin)."""
    spec = load_weld(f"{SEAMS}/{name}.toml", {"time": {"sample_rate": (rate, "rate")}})
    tcp = BodyPoint("TCP", 5, robot.points[0].position + spec.tool.offset)
    t = sample_times(spec.law.duration, spec.sample_rate, joints=robot.n)
    weave = spec.weave
    path = weld_path(spec.seam, spec.law, t, weave.weave if weave else None, weave.mode if weave else "geometric",
                     spec.tool.z_axis)
    options = {"point": tcp, "initial": spec.tool.initial, "orientation": True}
    if spec.torch is None:
        target = PointTarget(t, path.tool.position, path.tool.velocity, path.tool.acceleration,
                             spec.tool.orientation)
        options["orientation"] = spec.tool.orientation is not None
        return target, options
    torch = spec.torch
    if torch.free_rotation:
        options.update(free_axis=True, avoid=True, axis=torch.axis_in_body)
    frames = torch_frames(spec.seam, path.travel, replace(torch, free_rotation=False))
    target = PointTarget(t, path.tool.position, path.tool.velocity, path.tool.acceleration,
                         frames.rotation @ torch.body_rotation.T, frames.angular_velocity,
                         frames.angular_acceleration)
    return target, options


def both(robot, target: PointTarget, **options):
    return [NumericalIK(robot, strategy=s, **options).solve(target) for s in ("batched", "continuation")]


def assert_same_solution(batched, reference) -> None:
    assert batched.active == reference.active
    assert batched.method.endswith("batched Newton from a coarse continuation)")
    assert reference.method == "numerical (damped least squares, continuation)"
    for f in ("q", "dq", "ddq"):
        assert_rel_close(getattr(batched.motion, f), getattr(reference.motion, f), RTOL_STRATEGIES, f)
    assert_rel_close(batched.ratio, reference.ratio, RTOL_STRATEGIES, "sigma_min / sigma_max")
    assert_rel_close(batched.manipulability, reference.manipulability, RTOL_STRATEGIES, "manipulability")
    scale = float(np.abs(reference.motion.q).max())
    assert batched.residual.max() <= 1e-12 * max(scale, 1.0)


@pytest.mark.parametrize("seam, rate", [
    ("line_zigzag", 200.0),      # 6 rows: the flange's orientation held, zigzag weave
    ("arc_torch", 100.0),        # 6 rows: a torch frame turning with the arc
    ("corner", 100.0),           # 3 rows and 3 redundant joints (null space held), trapezoidal weave
    ("arc_torch_5axis", 50.0),   # 5 rows: a bent torch's axis, its spin free (redundant, moved away from limits)
])
def test_the_strategies_agree_on_the_shipped_ur5_seams(seam, rate):
    robot = ur5_like()
    target, options = seam_target(robot, seam, rate)
    assert target.t.size > 4 * COARSE_STRIDE
    assert_same_solution(*both(robot, target, **options))


def test_the_strategies_agree_on_the_ttr_tip_and_a_redundant_position_task():
    robot = ttr_robot(TTRParameters())
    assert_same_solution(*both(robot, target_of(robot, shifted_ttr_motion(0.4), "G"), point="G",
                               initial=[0.0, 0.0, 0.3]))
    assert_same_solution(*both(ur5_like(), weld_target(t=np.linspace(0.0, 5.5, 700)), initial=UR5_START))


def stops(robot, target, **options) -> list[IKError]:
    out = []
    for strategy in ("batched", "continuation"):
        with pytest.raises(IKError) as err:
            NumericalIK(robot, strategy=strategy, **options).solve(target)
        out.append(err.value)
    return out


def assert_same_stop(batched: IKError, reference: IKError) -> None:
    """Same reason, sample, time, point and partial result. The message is the same but for the value
    it quotes at a singular pose, where the solution is determined only to the square root of the
    rounding error (so the two runs quote different ``sigma_min / sigma_max``, both singular)."""
    assert (batched.reason, batched.sample, batched.t) == (reference.reason, reference.sample, reference.t)
    if reference.reason == "singular":
        assert str(batched).split(": ")[0] == str(reference).split(": ")[0]
        assert "singular" in str(batched)
    else:
        assert str(batched) == str(reference)
    assert np.array_equal(batched.point, reference.point)
    if reference.partial is None:
        assert batched.partial is None
    else:
        assert batched.partial.motion.samples == reference.partial.motion.samples == reference.sample
        assert_rel_close(batched.partial.motion.q, reference.partial.motion.q, RTOL_STRATEGIES, "partial q")


def test_the_strategies_stop_at_the_same_singular_pose():
    p = TTRParameters()
    robot = ttr_robot(p)
    # phi32 = 0.3 - 0.1 t crosses 0, where det J = -l3 sin phi32 = 0 (eq. 16), at sample 300 of 401
    m = ttr_motion(p, samples=401)
    t = np.linspace(0.0, 4.0, 401)
    q, dq, ddq = m.q.copy(), m.dq.copy(), m.ddq.copy()
    q[:, 2], dq[:, 2], ddq[:, 2] = 0.3 - 0.1 * t, -0.1, 0.0
    motion = Motion(m.t * 0.5, q, dq, ddq)
    batched, reference = stops(robot, target_of(robot, motion, "G"), point="G", initial=[0.0, 0.0, 0.3])
    assert reference.reason == "singular" and reference.sample == 300
    assert_same_stop(batched, reference)


def test_the_strategies_stop_at_the_same_unreachable_point():
    target = weld_target(length=1.5, weave=False, t=np.linspace(0.0, 76.0, 1200))
    batched, reference = stops(ur5_like(), target, initial=UR5_START)
    assert reference.reason in ("unreachable", "singular") and reference.sample > 4 * COARSE_STRIDE
    assert_same_stop(batched, reference)


def test_the_strategies_stop_at_the_same_joint_limit():
    batched, reference = stops(ur5_base_limited(), weld_target(weave=False, t=np.linspace(0.0, 5.5, 600)),
                               initial=UR5_START)
    assert reference.reason == "joint limit" and reference.sample > 4 * COARSE_STRIDE
    assert re.search(r"joint 'q1' reaches", str(reference))
    assert_same_stop(batched, reference)


def test_a_damped_step_is_the_pseudo_inverse_step_to_the_damping_times_the_squared_condition():
    """``(A^T A + mu E)^{-1} A^T r`` departs from ``A^+ r`` by about ``mu / sigma_min^2`` (the damping)
    plus the rounding of ``A^T A`` (``eps cond^2``): far below 1 on the accepted poses, so Newton
    converges to the same solution (the step's error only slows it)."""
    rng = np.random.default_rng(7)
    a = rng.normal(size=(400, 6, 6))
    rhs = rng.normal(size=(400, 6))
    exact = np.einsum("nij,nj->ni", np.linalg.pinv(a), rhs)
    cond = np.linalg.cond(a)
    rel = np.linalg.norm(damped_step(a, rhs) - exact, axis=1) / np.linalg.norm(exact, axis=1)
    assert np.all(rel <= 10 * (DLS_DAMPING + np.finfo(float).eps) * cond**2)
    assert np.median(rel) < 1e-9
    # rank-deficient: finite, and none along the missing column
    a[:, :, 5] = 0.0
    step = damped_step(a, rhs)
    assert np.all(np.isfinite(step)) and np.abs(step[:, 5]).max() == 0.0


def test_an_unknown_strategy_is_refused():
    with pytest.raises(ValueError, match=r"strategy='fast': expected one of batched, continuation"):
        NumericalIK(ur5_like(), strategy="fast")


@pytest.fixture
def small_chunks(monkeypatch):
    """Chunks of 97 samples: the batched Newton pass solves a seam of some hundreds of samples in
    many chunks, side by side on the CPUs, as it solves a long seam in chunks of 8192."""
    monkeypatch.setattr(ik, "NEWTON_CHUNK", 97)


def test_chunks_solved_side_by_side_give_the_motion_of_one_thread_bit_for_bit(small_chunks):
    robot = ur5_like()
    target, options = seam_target(robot, "line_zigzag", 200.0)
    assert target.t.size > 8 * ik.NEWTON_CHUNK
    threaded = NumericalIK(robot, **options).solve(target)
    with limit_threads(1):
        alone = NumericalIK(robot, **options).solve(target)
    for name in ("q", "dq", "ddq"):
        assert np.array_equal(getattr(threaded.motion, name), getattr(alone.motion, name)), name
    for name in ("ratio", "manipulability", "residual"):
        assert np.array_equal(getattr(threaded, name), getattr(alone, name)), name
    assert_same_solution(threaded, NumericalIK(robot, strategy="continuation", **options).solve(target))


def test_chunks_solved_side_by_side_stop_where_the_continuation_does(small_chunks):
    target = weld_target(length=1.5, weave=False, t=np.linspace(0.0, 76.0, 1200))
    batched, reference = stops(ur5_like(), target, initial=UR5_START)
    assert reference.sample > 3 * ik.NEWTON_CHUNK
    assert_same_stop(batched, reference)


def test_the_buffers_a_thread_bound_go_with_the_thread(monkeypatch):
    import threading

    monkeypatch.setattr(ik, "BOUND_SIZES", 10**6)  # no clearing by count: only the threads' ends count

    robot = ur5_like()
    target, options = seam_target(robot, "line_zigzag", 200.0)
    solver = NumericalIK(robot, **options)
    with limit_threads(1):
        worker = threading.Thread(target=solver.solve, args=(target,))
        worker.start()
        worker.join()
        assert any(key[2] == worker.ident for key in solver._bound)
        solver.solve(target)
    assert not any(key[2] == worker.ident for key in solver._bound), "kept after its thread ended"
