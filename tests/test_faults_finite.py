"""Non-finite intermediates traced to their inputs: finite but extreme inputs (huge masses and
accelerations, rates whose squares overflow) end in one located error that names the quantity, the
sample and its time, and the inputs to reduce, from the library and from the command line."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from serialdyn.dynamics import METHODS, Method
from serialdyn.finite import NonFiniteError, Source, guard
from serialdyn.io import load_robot
from serialdyn.motion import Motion
from tests.test_bad_inputs import chain_urdf

HEAVY = chain_urdf(3).replace('<mass value="1"/>', '<mass value="1e9"/>')
"""A 3-joint chain of 1e9 kg links: the largest mass the model takes."""


def motion_csv(rows: list[list[float]]) -> str:
    head = "t,q1,q2,q3,dq1,dq2,dq3,ddq1,ddq2,ddq3"
    return "\n".join([head, *(",".join(repr(x) for x in row) for row in rows)]) + "\n"


QUIET = [0.0] * 9
"""A sample at rest."""


# NumPy warns of the overflow on its way; the guard's error is what this test reads.
@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning",
                            "ignore:invalid value encountered:RuntimeWarning")
@pytest.mark.parametrize("method", [Method.VIRTUAL_POWERS, Method.NEWTON_EULER, Method.COMPILED])
def test_a_huge_mass_times_a_huge_acceleration_names_both(tmp_path, method):
    if method not in METHODS:
        pytest.skip("the compiled recursion needs the jit extra")
    path = tmp_path / "heavy.urdf"
    path.write_text(HEAVY)
    robot = load_robot(path)
    motion = Motion([0.0, 0.1], [[0.0] * 3] * 2, [[0.0] * 3] * 2, [[0.0] * 3, [0.0, 1e300, 0.0]])
    with pytest.raises(NonFiniteError) as info:
        METHODS[method](robot, motion)
    err = info.value
    assert (err.sample, err.t) == (1, 0.1)
    assert err.culprits[0] == "ddj2 = 1e+300 rad/s^2"
    assert any(c.startswith("mass of body 'l") and c.endswith("= 1e+09 kg") for c in err.culprits)
    assert "gravity" not in str(err)


def test_invdyn_names_the_file_line_and_column_of_the_overflowing_rate(tmp_path):
    """A rate of 1e200 rad/s is finite; its square is not. The CLI points at the row that has it."""
    (tmp_path / "m.csv").write_text("# a comment line\n" + motion_csv([[0.0, *QUIET], [0.1, *QUIET],
                                                                       [0.2, 0, 0, 0, 0, 0, 1e200, 0, 0, 0]]))
    out = tmp_path / "f.csv"
    proc = subprocess.run([sys.executable, "-m", "serialdyn", "invdyn", "ttr", "--motion", str(tmp_path / "m.csv"),
                           "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr and "warns" not in proc.stderr
    (line,) = proc.stderr.strip().splitlines()
    assert line.startswith(f"serialdyn invdyn: error: {tmp_path / 'm.csv'}:5: ttr: virtual-powers force: "
                           "non-finite value for joint")
    assert "at sample 2 (t = 0.2 s), computed from finite inputs; the largest at that sample: dphi32 = 1e+200 rad/s" \
        in line
    assert not out.exists()


def test_a_non_finite_input_is_named_as_such():
    upstream = Source("ik rate", np.array([0.0, np.nan]), "rad/s", "inverse kinematics")
    with pytest.raises(NonFiniteError, match=r"^q: non-finite value \(nan\) at sample 1; non-finite input: "
                                             r"ik rate = nan rad/s \(inverse kinematics\)$"):
        guard(np.array([0.0, np.nan]), "q", sources=[upstream, Source("g", np.array(9.81))])


def test_the_guard_finds_the_first_sample_and_entry():
    values = np.ones((4, 2, 3))
    values[2, 1, 0] = np.inf
    values[3, 0, 0] = np.nan
    columns = [f"{r}{c}" for r in "ab" for c in "xyz"]
    with pytest.raises(NonFiniteError) as info:
        guard(values, "v", t=np.arange(4) * 0.5, columns=columns, sources=lambda: [])
    assert (info.value.sample, info.value.t, info.value.column) == (2, 1.0, "bx")
    assert str(info.value.located("here:3")).startswith("here:3: v: non-finite value for bx (inf) at sample 2")


def test_finite_results_pass_without_building_the_sources():
    def never():
        raise AssertionError("sources are built only for a message")

    guard(np.zeros((3, 2)), "v", sources=never)
