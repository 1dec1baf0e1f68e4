"""Sizes that real users hit: large URDF files load in time linear in their size (counted in
operations, not timed: the timing is a row of ``benchmarks/loaders.py``) and give the same dynamics
as Pinocchio's parse of the same file."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest
from benchmarks.loaders import interleaved_urdf, tail_urdf

from serialdyn.dynamics import virtual_powers
from serialdyn.io import load_robot
from tests.helpers import RTOL_METHODS, assert_rel_close
from tests.test_bad_inputs import chain_urdf, motion_csv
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


HANG_GUARD_S = 120
"""Timeout of each command run below: not a timing assertion, only a guard against a hang."""


def serialdyn(*args) -> subprocess.CompletedProcess:
    proc = subprocess.run([sys.executable, "-m", "serialdyn", *map(str, args)], capture_output=True, text=True,
                          timeout=HANG_GUARD_S)
    assert "Traceback" not in proc.stderr and "internal error" not in proc.stderr, proc.stderr
    return proc


@pytest.fixture(scope="module")
def long_chains(tmp_path_factory):
    folder = tmp_path_factory.mktemp("long")
    for n in (100, 500):
        (folder / f"c{n}.urdf").write_text(chain_urdf(n))
    (folder / "m100.csv").write_text(motion_csv(100, rows=5))
    return folder


def test_check_on_500_joints_finishes_and_says_what_it_skipped(long_chains):
    proc = serialdyn("check", long_chains / "c500.urdf", "--samples", "20")
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "robot 'c500': 500 joints (j1, j2, j3, j4, j5, j6, j7, j8, j9, j10, ..., j500)" in out
    assert "not evaluated: pinocchio: Pinocchio's data for a chain grows with the cube of its joints" in out
    assert "not evaluated: mujoco: MuJoCo's XML parser reads at most 496 nested bodies" in out
    assert "not evaluated: M and h: newton-euler is their one source for this robot" in out
    assert "ok: all 3 pairs agree within their tolerance" in out


def test_check_on_100_joints_compares_the_mass_matrix_on_fewer_states_and_says_so(long_chains):
    proc = serialdyn("check", long_chains / "c100.urdf", "--samples", "20")
    assert proc.returncode == 0, proc.stderr
    assert "not evaluated: M on 10 of the 20 states: the mass matrix of 100 joints costs 100 inverse dynamics" \
        in proc.stdout
    assert "M  newton-euler    pinocchio" in proc.stdout


@pytest.mark.parametrize(("args", "status", "expected"), [
    (("invdyn", "{c}", "--motion", "{m}", "--out", "{out}/f.csv"), 0, ""),
    (("opcount", "{c}"), 0, "generated kernel: not derived"),
    (("symbolic", "{c}"), 2, "has 100 joints; the symbolic derivation is limited to 32 joints"),
    (("invdyn", "{c}", "--motion", "{m}", "--out", "{out}/g.csv", "--method", "generated"), 2,
     "limited to 32 joints"),
    (("invdyn", "{c}", "--motion", "{m}", "--out", "{out}/l.csv", "--method", "lagrange"), 2,
     "the symbolic Lagrange method is limited to 6 joints"),
    (("ttr", "{c}"), 2, "unrecognized arguments"),
], ids=["invdyn", "opcount", "symbolic", "invdyn-generated", "invdyn-lagrange", "ttr-takes-no-robot"])
def test_every_command_on_100_joints_finishes_or_refuses_with_the_reason(long_chains, tmp_path, args, status,
                                                                         expected):
    fill = {"c": long_chains / "c100.urdf", "m": long_chains / "m100.csv", "out": tmp_path}
    proc = serialdyn(*(a.format(**fill) for a in args))
    assert proc.returncode == status, proc.stderr
    assert expected in proc.stdout + proc.stderr
