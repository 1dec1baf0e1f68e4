"""A weld whose path or joint motion is not finite stops with the seam file's value at fault: its
key, file and line (or the option that gave it), never a NaN in the tables nor a traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from serialdyn.finite import NonFiniteError
from serialdyn.ik import PointTarget
from serialdyn.motion import Motion, load_weld
from serialdyn.motion.timelaws import sample_times
from serialdyn.robots import BUILTIN
from serialdyn.robots.ttr import ttr_robot
from serialdyn.weld import weld
from serialdyn.weld.pipeline import guard_motion
from tests.weld_robots import ur5_like

REPO = Path(__file__).parents[1]
EXAMPLES = REPO / "examples" / "seams"

SHORT = 1e-300
"""A ramp this short (s) makes the weave's acceleration ~ amplitude / ramp^2 overflow: finite,
in-range inputs whose path is not finite."""


def seam_with(tmp_path: Path, name: str, old: str, new: str) -> tuple[Path, int]:
    """The shipped seam ``name`` with the line ``old`` replaced by ``new``; and that line's number."""
    lines = (EXAMPLES / f"{name}.toml").read_text().splitlines()
    number = next(i for i, line in enumerate(lines, start=1) if line.startswith(old))
    lines[number - 1] = new
    path = tmp_path / f"{name}.toml"
    path.write_text("\n".join(lines) + "\n")
    return path, number


@pytest.mark.parametrize(("robot", "seam", "key", "sample", "found", "column"), [
    # Joint weave: the weave's acceleration, in the limit at t = 0 from before the start (the
    # breakpoints' one-sided limits), and at the last sample.
    ("ttr", "ttr_line", "ramp_in", 0, "the weld's tool path at its breakpoints, from the left",
     "weave acceleration [rad/s^2]"),
    ("ttr", "ttr_line", "ramp_out", -1, "the weld's tool path", "weave acceleration [rad/s^2]"),
    # Geometric weave: the tool's acceleration, likewise.
    ("ur5_like", "line_zigzag", "ramp_in", 0, "the weld's tool path at its breakpoints, from the left",
     "tool a_x [m/s^2]"),
    ("ur5_like", "line_zigzag", "ramp_out", -1, "the weld's tool path", "tool a_x [m/s^2]"),
])
def test_a_non_finite_path_names_the_seam_files_key_and_line(tmp_path, monkeypatch, robot, seam, key, sample, found,
                                                            column):
    monkeypatch.setitem(BUILTIN, "ur5_like", ur5_like)
    path, line = seam_with(tmp_path, seam, f"{key} =", f"{key} = {SHORT!r}")
    spec = load_weld(path, {"time": {"sample_rate": (20.0, "--rate")}})
    with pytest.raises(NonFiniteError) as info:
        weld(robot, spec)
    err = info.value
    samples = sample_times(spec.law.duration, spec.sample_rate, joints=3).size
    assert (err.sample, err.column) == (sample % samples, column)
    assert err.t == (0.0 if sample == 0 else pytest.approx(spec.law.duration, rel=1e-12))
    assert err.culprits == (f"1 / {key} = 1e+300 ({path}:{line}: [weave]: {key})",)
    assert str(err).startswith(f"{path}: {found}: non-finite value for {column}")


def test_the_command_reports_it_without_a_traceback_and_writes_nothing(tmp_path):
    path, line = seam_with(tmp_path, "ttr_line", "ramp_in =", f"ramp_in = {SHORT!r}")
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "serialdyn", "weld", "ttr", "--seam", str(path), "--rate", "20",
                           "--out", str(out)], capture_output=True, text=True, cwd=tmp_path,
                          env={"PYTHONPATH": str(REPO / "src"), "PATH": "/usr/bin:/bin"}, timeout=300)
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    assert f"1 / ramp_in = 1e+300 ({path}:{line}: [weave]: ramp_in)" in done.stderr
    assert f"Nothing was written to {out}" in done.stderr
    assert not out.exists()
    # An override is named by its option.
    done = subprocess.run([sys.executable, "-m", "serialdyn", "weld", "ttr", "--seam", str(EXAMPLES / "ttr_line.toml"),
                           "--rate", "20", "--ramp-out", "1e-300", "--out", str(out)], capture_output=True, text=True,
                          cwd=tmp_path, env={"PYTHONPATH": str(REPO / "src"), "PATH": "/usr/bin:/bin"}, timeout=300)
    assert done.returncode == 2 and "1 / ramp_out = 1e+300 (--ramp-out)" in done.stderr, done.stderr


def test_a_non_finite_joint_motion_names_the_joint_and_the_target_at_fault():
    # The inverse kinematics' own output: a joint acceleration that overflowed from a target
    # acceleration near the largest double.
    robot, spec = ttr_robot(), load_weld(EXAMPLES / "ttr_line.toml")
    t = np.array([0.0, 0.5, 1.0])
    zero = np.zeros((3, 3))
    acceleration = np.zeros((3, 3))
    acceleration[1, 0] = 1e300
    target = PointTarget(t, zero, zero, acceleration)
    ddq = zero.copy()
    ddq[1, 1] = np.inf
    motion = Motion.__new__(Motion)
    object.__setattr__(motion, "t", t)
    for name, value in (("q", zero), ("dq", zero), ("ddq", ddq)):
        object.__setattr__(motion, name, value)
    with pytest.raises(NonFiniteError) as info:
        guard_motion(robot, motion, target, spec)
    err = info.value
    assert (err.sample, err.t, err.column) == (1, 0.5, "ddlambda21 [m/s^2]")
    assert err.culprits == ("target a_x = 1e+300 m/s^2",)
    assert str(err).startswith(f"{spec.source}: the weld's inverse kinematics: non-finite value for ddlambda21")


def test_a_finite_weld_passes_the_guards():
    run = weld("ttr", EXAMPLES / "ttr_line.toml", time={"sample_rate": 20.0})
    assert np.isfinite(run.motion.ddq).all() and np.isfinite(run.forces.Q).all()
