"""``serialdyn check`` never fails a correct robot whose forces are exactly zero, and still catches a
planted error of 1e-8: its tolerance has a relative term and an absolute floor from the robot's scale."""

from __future__ import annotations

import numpy as np
import pytest

from serialdyn import cli
from serialdyn.dynamics import METHODS, JointForces, Method
from serialdyn.model import Body, JointType, Robot, inertia_about_origin
from serialdyn.robots import BUILTIN
from serialdyn.tolerance import robot_scales
from tests.test_io_docs import blocks

ZERO = np.zeros((3, 3))


def point_mass_on_vertical_axis() -> Robot:
    """One revolute joint about the vertical z0, its 2 kg point mass on the axis: Q = M = h = 0."""
    return Robot("axis", (Body("b1", JointType.REVOLUTE, mass=2.0, com=np.zeros(3), inertia=ZERO, joint_name="q1"),))


def coaxial_joints() -> Robot:
    """Two revolute joints on one vertical axis, a point mass and a slender rod along it: no moment
    of inertia about the axis and no gravity torque, so Q, M and h are all zero."""
    rod_com = np.array([0.0, 0.0, 0.1])
    rod = inertia_about_origin(3.0, rod_com, np.diag([0.01, 0.01, 0.0]))
    return Robot("coaxial", (
        Body("b1", JointType.REVOLUTE, offset=np.array([0.0, 0.0, 0.3]), mass=1.0, com=np.zeros(3), inertia=ZERO,
             joint_name="q1"),
        Body("b2", JointType.REVOLUTE, offset=np.array([0.0, 0.0, 0.2]), mass=3.0, com=rod_com, inertia=rod,
             joint_name="q2"),
    ))


@pytest.mark.parametrize("make", [point_mass_on_vertical_axis, coaxial_joints])
def test_zero_forces_are_not_failures(monkeypatch, capsys, make):
    monkeypatch.setitem(BUILTIN, "zero", make)
    assert cli.main(["check", "zero", "--samples", "20"]) == 0, capsys.readouterr().out
    out = capsys.readouterr().out
    assert "FAIL" not in out and "ok: all" in out


def test_the_urdf_example_of_the_formats_document_passes(tmp_path, capsys):
    (text,) = blocks("xml")[:1]
    path = tmp_path / "small.urdf"
    path.write_text(text)
    assert cli.main(["check", str(path), "--samples", "20"]) == 0, capsys.readouterr().out


@pytest.mark.parametrize("make", [point_mass_on_vertical_axis, coaxial_joints])
def test_a_planted_error_of_1e8_is_still_caught(monkeypatch, capsys, make):
    """A bias of 1e-8 of the robot's force scale on one method's forces."""
    robot = make()
    monkeypatch.setitem(BUILTIN, "zero", make)
    exact = METHODS[Method.NEWTON_EULER]

    def planted(robot_, motion):
        forces = exact(robot_, motion)
        floor = robot_scales(robot, motion.dq, motion.ddq).Q
        return JointForces(forces.t, forces.Q + 1e-8 * floor, forces.method, forces.joint_names)

    monkeypatch.setitem(METHODS, Method.NEWTON_EULER, planted)
    assert cli.main(["check", "zero", "--samples", "20"]) == 1
    out = capsys.readouterr().out
    assert any(line.startswith("Q") and "newton-euler" in line and line.endswith("FAIL") for line in out.splitlines())


def test_a_relative_error_of_1e8_on_the_paper_robot_is_caught(monkeypatch, capsys):
    exact = METHODS[Method.VIRTUAL_POWERS]

    def planted(robot, motion):
        forces = exact(robot, motion)
        return JointForces(forces.t, forces.Q * (1 + 1e-8), forces.method, forces.joint_names)

    monkeypatch.setitem(METHODS, Method.VIRTUAL_POWERS, planted)
    assert cli.main(["check", "ttr", "--samples", "10"]) == 1
    out = capsys.readouterr().out
    assert any("virtual-powers" in line and line.endswith("FAIL") for line in out.splitlines())


def test_scales_of_a_point_mass():
    scales = robot_scales(point_mass_on_vertical_axis(), np.array([[2.0]]), np.array([[3.0]]))
    assert scales.mass == 2.0 and scales.reach == 0.0
    assert scales.M == pytest.approx(2.0 * 1.0 + 0.0 + 2.0)
    assert scales.h == pytest.approx(scales.M * 4.0 + 2.0 * 9.81 * 1.0)
    assert scales.Q == pytest.approx(scales.h + scales.M * 3.0)
