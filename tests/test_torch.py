"""Torch frames along a seam: exact rates, angles held to 1e-9 rad by the 6-row IK on a circular arc
(checked against Pinocchio's frame placement on the UR5 of example-robot-data), joint motions
continuous to the second derivative where the angle laws blend, and the 5-axis task."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from serialdyn.ik import NumericalIK, PointTarget, redundancy_cost
from serialdyn.kinematics import kinematics
from serialdyn.model import BodyPoint
from serialdyn.motion.seamfile import SeamFileError, load_weld, parse_weld
from serialdyn.motion.seams import ArcSeam, SplineSeam
from serialdyn.motion.timelaws import TravelLaw, sample_times
from serialdyn.motion.torch import AngleLaw, PointNormals, Torch, torch_angles, torch_frames
from serialdyn.motion.weaving import weld_path
from serialdyn.weld import weld
from tests.helpers import RTOL_FINITE_DIFF, assert_rel_close, central_difference
from tests.test_io_urdf import UR5, pinocchio_configuration, robot_data
from tests.weld_robots import ur5_like

EXAMPLES = Path(__file__).parents[1] / "examples" / "seams"

ANGLE_ATOL = 1e-9
"""Torch angles held by the IK (the issue's requirement); Newton converges to about 1e-15 rad."""

TCP_OFFSET = np.array([0.0, 0.0, 0.1])

RTOL_SAMPLED_DIFF = 1e-4
"""Fourth-order differences at the motion's own sampling (10 to 40 ms), away from the ends of the
quintic ramps (where the fifth derivative steps under the stencil): truncation of order h^4."""


def body_rotations(robot, motion, body: int) -> np.ndarray:
    """Columns: the axes of body ``body``'s frame in T0, (N, 3, 3)."""
    return np.swapaxes(kinematics(robot, motion).a_k0[:, body], 1, 2)


def test_torch_frame_rates_are_the_derivatives_of_the_frames():
    seam = SplineSeam([[0.6, 0.1, 0.2], [0.55, 0.0, 0.22], [0.6, -0.1, 0.25], [0.52, -0.2, 0.22]])
    normals = PointNormals([[0.0, 0.1, 1.0], [0.2, 0.0, 1.0], [0.0, -0.2, 1.0], [-0.1, 0.0, 1.0]])
    torch = Torch(AngleLaw((0.05, 0.2), (0.1, 0.4)), AngleLaw((0.0, 0.3), (-0.2, 0.3)), AngleLaw.constant(0.5),
                  normals)
    law = TravelLaw(seam.length, 0.02, 1.0, "quintic")
    t = np.linspace(0.2, law.duration - 0.2, 97)

    def frames(tt):
        return torch_frames(seam, weld_path(seam, law, tt).travel, torch)

    f = frames(t)
    h = 1e-3
    dr = central_difference(lambda tt: frames(tt).rotation, t, h)
    w = dr @ np.swapaxes(f.rotation, 1, 2)
    omega = 0.5 * np.stack([w[:, 2, 1] - w[:, 1, 2], w[:, 0, 2] - w[:, 2, 0], w[:, 1, 0] - w[:, 0, 1]], axis=-1)
    assert_rel_close(omega, f.angular_velocity, RTOL_FINITE_DIFF, "omega vs d/dt of the frames")
    eps = central_difference(lambda tt: frames(tt).angular_velocity, t, h)
    assert_rel_close(eps, f.angular_acceleration, RTOL_FINITE_DIFF, "epsilon vs d/dt of omega")
    alpha, tau, gamma = torch_angles(f.rotation, f.seam_frame)
    s = weld_path(seam, law, t).travel.value
    for got, law_, what in ((alpha, torch.work, "work"), (tau, torch.travel, "travel"), (gamma, torch.rotation,
                                                                                        "rotation")):
        assert np.abs(got - law_.evaluate(s)[0]).max() <= 1e-14, what


def test_the_ur5_holds_the_torch_angles_on_a_circular_arc():
    spec = load_weld(EXAMPLES / "arc_torch.toml")
    robot = ur5_like()
    result = weld(robot, spec)
    m = result.motion
    frames = torch_frames(spec.seam, result.path.travel, spec.torch)
    alpha, tau, gamma = torch_angles(body_rotations(robot, m, 5), frames.seam_frame)
    assert np.abs(alpha - 0.3490658503988659).max() <= ANGLE_ATOL
    assert np.abs(tau - 0.2617993877991494).max() <= ANGLE_ATOL
    assert np.abs(gamma).max() <= ANGLE_ATOL
    assert np.abs(result.tracked.position_0 - result.path.tool.position).max() <= 1e-12
    # q, dq, ddq are derivatives of one another: the frames' rates are those of the joints (away from
    # the ramps' ends, where the fifth derivative steps under the difference stencil)
    dt = m.t[1] - m.t[0]
    centre = m.t[2:-2]
    smooth = np.all(np.abs(centre[:, None] - spec.law.breakpoints[None, :]) > 2.5 * dt, axis=1)
    for f, df, what in ((m.q, m.dq, "dq"), (m.dq, m.ddq, "ddq")):
        diff = (-f[4:] + 8 * f[3:-1] - 8 * f[1:-3] + f[:-4]) / (12 * dt)
        assert_rel_close(diff[smooth], df[2:-2][smooth], RTOL_SAMPLED_DIFF, f"{what} vs differences (h = {dt:.3g} s)")
    assert "orientation held" in result.summary_markdown()


def test_the_urdf_ur5_torch_pose_agrees_with_pinocchio_frame_placement():
    import pinocchio as pin

    urdf = robot_data(UR5)
    spec = load_weld(EXAMPLES / "arc_torch.toml")
    spec = replace(spec, sample_rate=20.0)
    result = weld(str(urdf), spec)
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    frame = model.getFrameId("tool0")
    frames = torch_frames(spec.seam, result.path.travel, spec.torch)
    rot, pos = [], []
    for q in result.motion.q:
        pin.forwardKinematics(model, data, pinocchio_configuration(model, q))
        pin.updateFramePlacements(model, data)
        placement = data.oMf[frame]
        rot.append(np.array(placement.rotation))
        pos.append(np.array(placement.translation) + np.array(placement.rotation) @ TCP_OFFSET)
    rot, pos = np.array(rot), np.array(pos)
    assert np.abs(pos - result.path.tool.position).max() <= 1e-9, "TCP from Pinocchio's tool0 on the seam"
    alpha, tau, gamma = torch_angles(rot, frames.seam_frame)
    assert np.abs(alpha - 0.3490658503988659).max() <= ANGLE_ATOL
    assert np.abs(tau - 0.2617993877991494).max() <= ANGLE_ATOL
    # The torch frame is that of the body that carries tool0 (wrist_3_link); the URDF's tool0 frame is
    # turned from it by a constant angle about their common z axis.
    assert np.abs(gamma - gamma[0]).max() <= ANGLE_ATOL


def arc_target(torch: Torch, law: TravelLaw, seam: ArcSeam, t: np.ndarray) -> PointTarget:
    path = weld_path(seam, law, t)
    f = torch_frames(seam, path.travel, torch)
    return PointTarget(t, path.tool.position, path.tool.velocity, path.tool.acceleration,
                       f.rotation @ torch.body_rotation.T, f.angular_velocity, f.angular_acceleration)


UR5_START = np.array([0.0, -1.2, 1.6, -1.97, -1.5708, 0.0])


def ur5_arc() -> tuple[ArcSeam, TravelLaw]:
    seam = ArcSeam([0.55, 0.0, 0.22], [0.65, 0.0, 0.22], [0.0, 0.0, 1.0], math.pi / 2)
    return seam, TravelLaw(seam.length, 0.01, 0.5, "quintic")


def test_the_joint_motion_is_continuous_to_the_acceleration_where_the_angles_blend():
    seam, law = ur5_arc()
    torch = Torch(AngleLaw((0.03, 0.09), (0.0, 0.35)), AngleLaw((0.05, 0.12), (0.0, 0.26)))
    robot = ur5_like()
    tcp = BodyPoint("TCP", 5, np.array([0.0, 0.0, 0.0823]) + TCP_OFFSET)
    solver = NumericalIK(robot, tcp, initial=UR5_START, orientation=True)
    t = sample_times(law.duration, 50)
    solution = solver.solve(arc_target(torch, law, seam, t))
    from serialdyn.motion.weaving import travel_times

    breaks = travel_times(seam, law, np.array(torch.breakpoints))
    delta = 1e-7
    for tb in breaks:
        near = np.array([tb - delta, tb + delta])
        i = int(np.searchsorted(t, tb))
        guess = np.tile(solution.motion.q[i], (2, 1))
        state = solver.at(arc_target(torch, law, seam, near), guess)
        scale = np.abs(solution.motion.ddq).max()
        # continuous: across 2e-7 s the acceleration changes by about the jerk times 2e-7
        assert np.abs(np.diff(state.ddq, axis=0)).max() <= 1e-5 * scale
        assert np.abs(np.diff(state.dq, axis=0)).max() <= 1e-6 * np.abs(solution.motion.dq).max()
    alpha, tau, _ = torch_angles(body_rotations(robot, solution.motion, 5),
                                 torch_frames(seam, weld_path(seam, law, t).travel, torch).seam_frame)
    s = weld_path(seam, law, t).travel.value
    assert np.abs(alpha - torch.work.evaluate(s)[0]).max() <= ANGLE_ATOL
    assert np.abs(tau - torch.travel.evaluate(s)[0]).max() <= ANGLE_ATOL


def test_the_five_axis_task_keeps_the_axis_and_spends_the_spin_away_from_singular_poses():
    """A torch bent by 0.4 rad from the flange axis: spinning it about its own axis moves the wrist,
    so the free spin of the 5-axis task can carry the arm away from a singular pose (with a straight
    torch the spin is the last joint alone, which changes no singular value)."""
    seam, law = ur5_arc()
    torch = Torch(AngleLaw.constant(0.3), AngleLaw.constant(0.2), free_rotation=True, bend=0.4)
    robot = ur5_like()
    tcp = BodyPoint("TCP", 5, np.array([0.0, 0.0, 0.0823]) + 0.1 * torch.axis_in_body)
    t = sample_times(law.duration, 25)
    target = arc_target(torch, law, seam, t)
    solutions = {avoid: NumericalIK(robot, tcp, initial=UR5_START, orientation=True, free_axis=True, avoid=avoid,
                                    axis=torch.axis_in_body).solve(target) for avoid in (False, True)}
    axis = (target.rotations() @ torch.body_rotation)[:, :, 2]
    for solution in solutions.values():
        z = body_rotations(robot, solution.motion, 5) @ torch.axis_in_body
        angle = np.arctan2(np.linalg.norm(np.cross(z, axis), axis=1), np.einsum("ni,ni->n", z, axis))
        assert angle.max() <= ANGLE_ATOL, "the torch axis is held"
        m = solution.motion
        dt = m.t[1] - m.t[0]
        smooth = np.all(np.abs(m.t[2:-2, None] - law.breakpoints[None, :]) > 2.5 * dt, axis=1)
        diff = (-m.dq[4:] + 8 * m.dq[3:-1] - 8 * m.dq[1:-3] + m.dq[:-4]) / (12 * dt)
        # h = 40 ms here: the truncation h^4 q^(5) / 30 is some 1e-3 of the scale (it falls as h^4)
        assert_rel_close(diff[smooth], m.ddq[2:-2][smooth], 20 * RTOL_SAMPLED_DIFF, "ddq vs differences of dq")
    held, avoided = solutions[False], solutions[True]
    costs = [float(redundancy_cost(robot, tcp, s.motion.q[:1], s.active)[0]) for s in (held, avoided)]
    assert costs[1] < costs[0] - 0.1, costs
    assert avoided.ratio.min() > held.ratio.min()


BAD_TORCH = [
    ('[torch]\nwork_angle = "steep"\n', 9, r"\[torch\] work_angle: expected the work angle: an angle in rad"),
    ('[torch]\nwork_angle = [[0.0, 0.1], [0.0, 0.2]]\n', 9, r"\[torch\] work_angle: angle law: the arc lengths must "
                                                          r"increase"),
    ('[torch]\nnormals = [[0, 0, 1]]\n', 9, r"\[torch\] normals: normals go with a spline"),
    ('[torch]\nfree_rotation = 1\n', 9, r"\[torch\] free_rotation: expected true or false"),
    ('[torch]\nnormal = [0, 0, 0]\n', 9, r"\[torch\] normal: surface normal: expected 3 finite numbers, not all zero"),
    ('[tool]\nx_axis = [1, 0, 0]\n[torch]\nwork_angle = 0.1\n', 9, r"\[tool\] x_axis: a \[torch\] sets the "
                                                                  r"orientation"),
]


@pytest.mark.parametrize(("body", "line", "match"), BAD_TORCH)
def test_bad_torch_tables_name_the_line_and_what_was_expected(body, line, match):
    head = '[seam]\ntype = "line"\nstart = [0.5, 0.1, 0.2]\nend = [0.5, 0.2, 0.2]\n[time]\nspeed = 0.01\n\n'
    with pytest.raises(SeamFileError, match=match) as info:
        parse_weld(head + body, "bad.toml")
    assert str(info.value).startswith(f"bad.toml:{line}: "), str(info.value)


def test_weld_chooses_the_spin_of_a_bent_torch_along_the_seam():
    """examples/seams/arc_torch_5axis.toml: the spin about the torch axis is chosen along the seam by
    the null-space gradient of the redundancy cost, then followed as a 6-row task."""
    spec = load_weld(EXAMPLES / "arc_torch_5axis.toml")
    robot = ur5_like()
    result = weld(robot, spec)
    spin = result.spin
    assert spin is not None and spin.iterations >= 1
    assert spin.cost < spin.cost_start and spin.ratio >= spin.ratio_start
    torch = result.spec.torch
    assert not torch.free_rotation and torch.rotation == spin.law
    frames = torch_frames(spec.seam, result.path.travel, torch)
    alpha, tau, gamma = torch_angles(body_rotations(robot, result.motion, 5) @ torch.body_rotation,
                                     frames.seam_frame)
    assert np.abs(alpha - 0.3).max() <= ANGLE_ATOL and np.abs(tau - 0.2).max() <= ANGLE_ATOL
    assert np.abs(gamma - spin.law.evaluate(result.path.travel.value)[0]).max() <= ANGLE_ATOL
    assert np.abs(result.tracked.position_0 - result.path.tool.position).max() <= 1e-12
    assert "5-axis task: spin about the torch axis chosen along the seam" in result.summary_markdown()
