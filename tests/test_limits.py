"""Sizes that real users hit: large URDF files load in time linear in their size (counted in
operations, not timed: the timing is a row of ``benchmarks/loaders.py``) and give the same dynamics
as Pinocchio's parse of the same file."""

from __future__ import annotations

import sys

import numpy as np
import pinocchio as pin
import pytest
from benchmarks.loaders import interleaved_urdf, tail_urdf

from serialdyn.dynamics import virtual_powers
from serialdyn.io import load_robot
from tests.helpers import RTOL_METHODS, assert_rel_close
from tests.test_io_urdf import pinocchio_forces, random_motion

LINEAR_GROWTH = 12.0
"""Largest ratio of operation counts accepted for a file ten times as large: about 10 when the
load is linear, 100 when it is quadratic (the walk up from each moving joint was)."""


def operations(path) -> int:
    """Python and C function calls made while loading ``path``: a count of work, not of time."""
    count = 0

    def profile(_frame, _event, _arg):
        nonlocal count
        count += 1

    sys.setprofile(profile)
    try:
        load_robot(path)
    finally:
        sys.setprofile(None)
    return count


@pytest.mark.parametrize(("shape", "build"), [
    ("tail", lambda fixed: tail_urdf(fixed)),
    ("interleaved", lambda fixed: interleaved_urdf(fixed, joints=fixed // 10)),
])
def test_loading_is_linear_in_the_number_of_links(tmp_path, shape, build):
    counts = []
    for fixed in (1_000, 10_000):
        path = tmp_path / f"{shape}{fixed}.urdf"
        path.write_text(build(fixed))
        counts.append(operations(path))
    assert counts[1] <= LINEAR_GROWTH * counts[0], counts


@pytest.mark.parametrize("build", [tail_urdf, interleaved_urdf], ids=["tail", "interleaved"])
def test_fixed_links_between_and_after_joints_give_pinocchio_s_dynamics(tmp_path, build):
    """Hundreds of fixed links, each with mass, a turned inertial and a turned origin, merged into
    the bodies, against Pinocchio, which merges them too."""
    path = tmp_path / "merged.urdf"
    path.write_text(build(600, joints=6))
    robot = load_robot(path)
    model = pin.buildModelFromUrdf(str(path))
    assert robot.n == model.nv == 6
    motion = random_motion(np.random.default_rng(3), robot.n)
    assert_rel_close(virtual_powers(robot, motion).Q, pinocchio_forces(model, motion), RTOL_METHODS, build.__name__)
    assert len(robot.points) == 600


def test_40000_fixed_links_load_and_keep_every_link_as_a_point(tmp_path):
    path = tmp_path / "tail.urdf"
    path.write_text(tail_urdf())
    robot = load_robot(path)
    assert robot.n == 6 and len(robot.points) == 40_000
    assert robot.bodies[-1].mass == pytest.approx(0.001 * 40_001, rel=1e-12)
