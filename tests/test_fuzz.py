"""Property-based inputs: hypothesis builds URDF, robot TOML, DH (TOML and CSV), motion CSV and seam
documents, and mutates them; every loader and the command line give a valid result or a clean,
located error, never another exception, a traceback or a non-finite model."""

from __future__ import annotations

import os
import re
import warnings
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from serialdyn.cli import main
from serialdyn.io import DescriptionError, load_robot
from serialdyn.io.errors import DescriptionWarning
from serialdyn.io.motion_csv import read_motion_csv
from serialdyn.model import ModelError, Robot
from serialdyn.motion.seamfile import SeamFileError, parse_weld
from serialdyn.robots import ttr_robot
from tests.test_io_docs import blocks

EXAMPLES = int(os.environ.get("SERIALDYN_FUZZ_EXAMPLES", "60"))
"""Examples per property (more for a longer search: SERIALDYN_FUZZ_EXAMPLES=2000)."""

SETTINGS = settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                            HealthCheck.too_slow])
SEAMS = sorted((Path(__file__).parents[1] / "examples" / "seams").glob("*.toml"))

NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["0", "-0", "1e-320", "1e308", "-1e308", "1e400", "nan", "inf", "-1", "1_000", "0x10", "1e",
                     "", " ", "abc", "1,5", "1.5.2", "+.5", "٣"]),
    st.integers(-10**30, 10**30).map(str),
)


def number_list(k: int) -> st.SearchStrategy[str]:
    return st.lists(NUMBERS, min_size=k - 1, max_size=k + 1).map(" ".join)


@st.composite
def urdf_documents(draw) -> str:
    """A chain or tree of links and joints of any type, with numbers that may be anything."""
    n = draw(st.integers(1, 5))
    parts = [f'<robot name="{draw(st.sampled_from(["r", "", "a b"]))}">', '<link name="l0"/>']
    for k in range(1, n + 1):
        mass = draw(NUMBERS)
        moments = " ".join(f'{key}="{draw(NUMBERS)}"' for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"))
        inertial = draw(st.sampled_from(["", f'<inertial><origin xyz="{draw(number_list(3))}"/><mass value="{mass}"/>'
                                             f'<inertia {moments}/></inertial>']))
        parts.append(f'<link name="l{k}">{inertial}</link>')
        kind = draw(st.sampled_from(["revolute", "continuous", "prismatic", "fixed", "floating", "planar", "ball"]))
        parent = draw(st.integers(0, k - 1)) if draw(st.booleans()) else k - 1
        odd_limit = (f'<limit lower="{draw(NUMBERS)}" upper="{draw(NUMBERS)}" effort="{draw(NUMBERS)}" '
                     f'velocity="{draw(NUMBERS)}"/>')
        extra = draw(st.sampled_from(["", '<mimic joint="j1"/>', odd_limit,
                                      '<limit lower="1" upper="-1" effort="1" velocity="1"/>']))
        limit = '<limit lower="-1" upper="1" effort="5" velocity="2"/>' if "<limit" not in extra else ""
        parts.append(f'<joint name="j{k}" type="{kind}"><parent link="l{parent}"/><child link="l{k}"/>'
                     f'<origin xyz="{draw(number_list(3))}" rpy="{draw(number_list(3))}"/>'
                     f'<axis xyz="{draw(number_list(3))}"/>{limit}{extra}</joint>')
    parts.append("</robot>")
    return "\n".join(parts)


@st.composite
def mutated(draw, text: str) -> str:
    """``text`` with a few edits: a number replaced, a line dropped or doubled, a slice cut, a byte."""
    for _ in range(draw(st.integers(1, 3))):
        how = draw(st.sampled_from(["number", "drop", "double", "cut", "byte"]))
        lines = text.splitlines(keepends=True) or [""]
        if how == "number":
            spans = [m.span() for m in re.finditer(r"-?\d+(\.\d+)?(e-?\d+)?", text)]
            if spans:
                a, b = draw(st.sampled_from(spans))
                text = text[:a] + draw(NUMBERS) + text[b:]
        elif how == "drop":
            i = draw(st.integers(0, len(lines) - 1))
            text = "".join(lines[:i] + lines[i + 1:])
        elif how == "double":
            i = draw(st.integers(0, len(lines) - 1))
            text = "".join(lines[:i + 1] + lines[i:])
        elif how == "cut":
            a = draw(st.integers(0, len(text)))
            text = text[:a] + text[a + draw(st.integers(0, 40)):]
        else:
            a = draw(st.integers(0, len(text)))
            text = text[:a] + draw(st.sampled_from(["\x00", "\ufeff", "[", "]", "\"", "=", "<", ">", "#", "\n", ","])) \
                + text[a:]
    return text


def assert_valid(robot: Robot) -> None:
    for body in robot.bodies:
        for value in (body.rotation, body.offset, body.com, body.inertia, [body.mass]):
            assert np.all(np.isfinite(value)), body


def load_or_refuse(tmp_path: Path, name: str, text: str, **kwargs) -> Robot | None:
    path = tmp_path / name
    path.write_bytes(text.encode("utf-8", "surrogatepass"))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DescriptionWarning)
        try:
            robot = load_robot(path, **kwargs)
        except (DescriptionError, ModelError) as exc:
            assert str(exc).startswith(str(path)) or str(exc).startswith("robot "), str(exc)
            return None
    assert_valid(robot)
    return robot


@SETTINGS
@given(urdf_documents())
def test_generated_urdf_loads_or_is_refused(tmp_path, text):
    load_or_refuse(tmp_path, "r.urdf", text)
    load_or_refuse(tmp_path, "r.urdf", text, tip="l1")


@SETTINGS
@given(st.data())
def test_mutated_urdf_example_loads_or_is_refused(tmp_path, data):
    (base,) = blocks("xml")[:1]
    load_or_refuse(tmp_path, "m.urdf", data.draw(mutated(base)))


@SETTINGS
@given(st.data(), st.sampled_from([0, 1]))
def test_mutated_robot_toml_loads_or_is_refused(tmp_path, data, which):
    base = blocks("toml")[which]
    load_or_refuse(tmp_path, "m.toml", data.draw(mutated(base)))


@SETTINGS
@given(st.data())
def test_mutated_dh_csv_loads_or_is_refused(tmp_path, data):
    (base,) = [b for b in blocks("") if b.startswith("# A 3-joint arm")]
    load_or_refuse(tmp_path, "m.csv", data.draw(mutated(base)))


MOTION = "t,lambda10,lambda21,phi32,dlambda10,dlambda21,dphi32,ddlambda10,ddlambda21,ddphi32\n" + "".join(
    f"{0.1 * i:.1f},0.1,0.2,0.01,0,0,0,0,0,0\n" for i in range(4))


@SETTINGS
@given(st.data())
def test_mutated_motion_csv_reads_or_is_refused(tmp_path, data):
    path = tmp_path / "motion.csv"
    path.write_bytes(data.draw(mutated(MOTION)).encode("utf-8", "surrogatepass"))
    try:
        motion = read_motion_csv(path, ttr_robot())
    except DescriptionError as exc:
        assert str(exc).startswith(str(path))
        return
    assert np.all(np.isfinite(motion.q)) and np.all(np.diff(motion.t) > 0)


@SETTINGS
@given(st.data(), st.sampled_from(SEAMS))
def test_mutated_seam_files_parse_or_are_refused(data, seam):
    text = data.draw(mutated(seam.read_text()))
    try:
        spec = parse_weld(text, "seam.toml")
    except SeamFileError as exc:
        assert str(exc).startswith(("seam.toml", "--")), str(exc)
        return
    assert spec.sample_rate > 0 and np.isfinite(spec.law.duration)


@settings(max_examples=max(EXAMPLES // 5, 12), deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(st.data())
def test_mutated_seam_and_options_on_the_command_line(tmp_path, capsys, data):
    """The whole weld command: exit 0 or 2 with a one-line message, never a traceback."""
    seam = tmp_path / "seam.toml"
    seam.write_text(data.draw(mutated((SEAMS[-1]).read_text())))
    options = data.draw(st.lists(st.sampled_from([
        ["--speed", data.draw(NUMBERS)], ["--rate", data.draw(NUMBERS)], ["--frequency", data.draw(NUMBERS)],
        ["--amplitude", data.draw(NUMBERS)], ["--weave", "none"], ["--initial", data.draw(NUMBERS)],
        ["--ramp-time", data.draw(NUMBERS)], ["--weave-joint", data.draw(st.sampled_from(["phi32", "0", "x"]))]]),
        max_size=2))
    args = ["weld", "ttr", "--seam", str(seam), "--out", str(tmp_path / "out"), "--no-figures", "--rate", "5"]
    for option in options:
        args += option
    try:
        status = main(args)
    except SystemExit as exc:  # argparse's usage errors
        status = exc.code
    err = capsys.readouterr().err
    assert status in (0, 2), err
    assert "Traceback" not in err and "internal error" not in err, err
