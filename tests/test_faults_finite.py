"""Non-finite intermediates traced to their inputs: finite but extreme inputs (huge masses and
accelerations, rates whose squares overflow) end in one located error that names the quantity, the
sample and its time, and the inputs to reduce, from the library and from the command line."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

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


@pytest.fixture(scope="module")
def heavy(tmp_path_factory):
    path = tmp_path_factory.mktemp("heavy") / "heavy.urdf"
    path.write_text(HEAVY)
    return load_robot(path)


def _backends() -> list[str]:
    from serialdyn.codegen import _numba_installed

    return ["numpy", "numba"] if _numba_installed() else ["numpy"]


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning",
                            "ignore:invalid value encountered:RuntimeWarning")
@pytest.mark.parametrize("backend", _backends())
def test_the_generated_kernel_names_the_inputs_of_an_overflowing_force(heavy, backend):
    """The planted case of the recursion's test above, through the generated closed form, with an
    acceleration of 1e305 rad/s^2 (its folded constants, mass times lever, keep 1e300 finite)."""
    from serialdyn.codegen import generated_inverse_dynamics

    motion = Motion([0.0, 0.1], [[0.0] * 3] * 2, [[0.0] * 3] * 2, [[0.0] * 3, [0.0, 1e305, 0.0]])
    with pytest.raises(NonFiniteError) as info:
        generated_inverse_dynamics(heavy, motion, backend=backend)
    err = info.value
    assert str(err).startswith("c3: generated force: non-finite value for joint 'j")
    assert (err.sample, err.t) == (1, 0.1)
    assert err.culprits[0] == "ddj2 = 1e+305 rad/s^2"
    assert any(c.startswith("mass of body 'l") and c.endswith("= 1e+09 kg") for c in err.culprits)


GENERATED_RTOL = 1e-9
"""The closed form against the recursion, relative to a sample's largest force: rounding of two
orders of summation over terms up to 1e9 kg times the planted value."""

EXPONENTS = st.integers(min_value=0, max_value=300)
"""Magnitudes 1e0 to 1e300 of a planted joint rate or acceleration: from harmless to overflowing."""


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning",
                            "ignore:invalid value encountered:RuntimeWarning")
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(order=st.sampled_from([1, 2]), sample=st.integers(0, 3), joint=st.integers(0, 2), exponent=EXPONENTS,
       sign=st.sampled_from([-1.0, 1.0]))
def test_the_generated_kernel_returns_the_recursion_s_forces_or_names_the_planted_input(heavy, order, sample, joint,
                                                                                       exponent, sign):
    """One planted rate or acceleration of any magnitude: the closed form returns finite forces,
    the recursion's wherever the recursion's are finite, or refuses at the planted sample naming the
    planted value first; never a NaN. (Its folded constants can keep finite a force whose recursion
    overflows, never the other way round by more than rounding.)"""
    from serialdyn.codegen import generated_inverse_dynamics
    from serialdyn.dynamics import virtual_powers

    arrays = [np.full((4, 3), 0.1) for _ in range(3)]
    value = sign * 10.0**exponent
    arrays[order][sample, joint] = value
    motion = Motion(np.arange(4) * 0.1, *arrays)
    try:
        forces = generated_inverse_dynamics(heavy, motion)
    except NonFiniteError as exc:
        assert exc.sample == sample
        assert exc.culprits[0] == f"{'d' * order}j{joint + 1} = {value:.6g} rad/s{'^2' if order == 2 else ''}"
        return
    assert np.isfinite(forces.Q).all()
    try:
        reference = virtual_powers(heavy, motion).Q
    except NonFiniteError:
        return
    scale = np.abs(reference).max(axis=1, keepdims=True)
    assert np.all(np.abs(forces.Q - reference) <= GENERATED_RTOL * scale)
