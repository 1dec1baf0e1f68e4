"""The native TOML description: the shipped TTR file is the built-in model, and every malformed
file gets an error with the file, the line and what was expected."""

from __future__ import annotations

import dataclasses
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from serialdyn.dynamics import virtual_powers
from serialdyn.io import DescriptionError, load_robot
from serialdyn.io._toml import TomlLines
from serialdyn.robots.ttr import TTRParameters, ttr_closed_form_forces, ttr_motion, ttr_robot
from tests.helpers import RTOL_METHODS, assert_rel_close

ROOT = Path(__file__).resolve().parents[1]
TTR_TOML = ROOT / "examples" / "ttr.toml"


def assert_same_robot(actual, expected) -> None:
    """Field by field, exactly: arrays bit for bit, names, limits, points, tip, gravity."""
    assert actual.name == expected.name
    assert np.array_equal(actual.gravity, expected.gravity)
    assert actual.tip == expected.tip
    assert len(actual.bodies) == len(expected.bodies)
    for a, e in zip(actual.bodies, expected.bodies, strict=True):
        for f in dataclasses.fields(e):
            x, y = getattr(a, f.name), getattr(e, f.name)
            if isinstance(y, np.ndarray):
                assert np.array_equal(x, y), f"body {e.name!r}: {f.name} {x.tolist()} != {y.tolist()}"
            else:
                assert x == y, f"body {e.name!r}: {f.name} {x!r} != {y!r}"
    assert [(p.name, p.body) for p in actual.points] == [(p.name, p.body) for p in expected.points]
    for a, e in zip(actual.points, expected.points, strict=True):
        assert np.array_equal(a.position, e.position), a.name


def test_ttr_example_is_the_builtin_model():
    assert_same_robot(load_robot(TTR_TOML), ttr_robot())


def test_ttr_example_gives_the_builtin_forces_and_the_closed_form():
    motion = ttr_motion()
    from_file = virtual_powers(load_robot(TTR_TOML), motion).Q
    assert np.array_equal(from_file, virtual_powers(ttr_robot(), motion).Q)
    assert_rel_close(from_file, ttr_closed_form_forces(TTRParameters(), motion).Q, RTOL_METHODS, "TTR forces")


def test_builtin_name_loads_the_builtin_robot():
    assert_same_robot(load_robot("ttr"), ttr_robot())


def write(tmp_path: Path, text: str, name: str = "robot.toml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")
    return path


def line_of(path: Path, marker: str, occurrence: int = 1) -> int:
    """1-based line of the ``occurrence``-th line containing ``marker``: where the error must point."""
    found = [n for n, line in enumerate(path.read_text().splitlines(), start=1) if marker in line]
    assert len(found) >= occurrence, f"{marker!r} not in {path}"
    return found[occurrence - 1]


GOOD = """
name = "two"
gravity = [0.0, 0.0, -9.81]
tip = "end"

[[body]]
name = "upper"
joint = "revolute"
rotation = [["x", 90]]
offset = [0.0, 0.0, 0.5]
mass = 2.0
com = [0.1, 0.0, 0.0]
inertia_com = { ixx = 0.01, iyy = 0.02, izz = 0.02 }
q_min = -1.0
q_max = 1.0

[[body]]
name = "lower"
joint = "prismatic"
joint_name = "stroke"
rotation = [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
offset = [0.3, 0.0, 0.0]
mass = 1.0
com = [0.0, 0.0, 0.2]
inertia_origin = [[0.05, 0.0, 0.0], [0.0, 0.05, 0.0], [0.0, 0.0, 0.001]]

[[point]]
name = "end"
body = "lower"
position = [0.0, 0.0, 0.4]
"""


def test_native_file_against_a_hand_built_robot(tmp_path):
    from serialdyn.model import Body, BodyPoint, JointType, Robot, inertia_about_origin

    expected = Robot("two", (
        Body("upper", JointType.REVOLUTE, rotation=[[1, 0, 0], [0, 0, 1], [0, -1, 0]], offset=[0, 0, 0.5],
             mass=2.0, com=[0.1, 0, 0], inertia=inertia_about_origin(2.0, [0.1, 0, 0], np.diag([0.01, 0.02, 0.02])),
             joint_name="q_upper", q_min=-1.0, q_max=1.0),
        Body("lower", JointType.PRISMATIC, rotation=[[0, 1, 0], [-1, 0, 0], [0, 0, 1]], offset=[0.3, 0, 0],
             mass=1.0, com=[0, 0, 0.2], inertia=np.diag([0.05, 0.05, 0.001]), joint_name="stroke"),
    ), gravity=[0, 0, -9.81], points=(BodyPoint("end", 1, np.array([0, 0, 0.4])),), tip="end")
    assert_same_robot(load_robot(write(tmp_path, GOOD)), expected)


def test_elementary_rotations_are_the_papers_matrices(tmp_path):
    """``a_z^theta = [[c, s, 0], [-s, c, 0], [0, 0, 1]]`` (eq. 1-2), products in the written order."""
    path = write(tmp_path, GOOD.replace('rotation = [["x", 90]]', 'rotation = [["z", 30], ["x", -45]]'))
    c30, s30 = np.cos(np.radians(30)), np.sin(np.radians(30))
    c45, s45 = np.cos(np.radians(-45)), np.sin(np.radians(-45))
    a_z = np.array([[c30, s30, 0], [-s30, c30, 0], [0, 0, 1]])
    a_x = np.array([[1, 0, 0], [0, c45, s45], [0, -s45, c45]])
    np.testing.assert_allclose(load_robot(path).bodies[0].rotation, a_z @ a_x, rtol=0, atol=1e-15)


BAD_CASES = [
    # (description, replace this, by this, marker of the line the error must point at, message part)
    ("missing key", 'mass = 1.0\n', "", ("[[body]]", 2), "missing key 'mass'"),
    ("wrong type", "mass = 2.0", 'mass = "heavy"', 'mass = "heavy"', "mass: expected a number, got the string"),
    ("boolean is no number", "mass = 2.0", "mass = true", "mass = true", "expected a number, got the boolean true"),
    ("unknown key", "q_max = 1.0", "q_max = 1.0\nqmax = 2.0", "qmax = 2.0", "qmax: unknown key"),
    ("unknown top-level key", 'tip = "end"', 'tip = "end"\ncolour = "red"', "colour", "colour: unknown key"),
    ("unknown joint type", 'joint = "prismatic"', 'joint = "spherical"', 'joint = "spherical"',
     "expected one of 'prismatic', 'revolute'"),
    ("short vector", "offset = [0.3, 0.0, 0.0]", "offset = [0.3, 0.0]", "offset = [0.3, 0.0]",
     "offset: expected an array of 3 numbers"),
    ("bad rotation axis", '[["x", 90]]', '[["w", 90]]', '[["w", 90]]', "axis 'x', 'y' or 'z'"),
    ("not a rotation", "[[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]", "[[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]",
     "rotation = [[0.0, 1.0, 0.0], [1.0", "determinant"),
    ("non-physical inertia", "ixx = 0.01, iyy = 0.02, izz = 0.02", "ixx = 0.01, iyy = 0.02, izz = 0.05",
     "inertia_com =", "triangle inequality"),
    ("negative inertia", "ixx = 0.01, iyy = 0.02, izz = 0.02", "ixx = -0.01, iyy = 0.02, izz = 0.02",
     "inertia_com =", "not positive semi-definite"),
    ("both inertias", "inertia_com = {", "inertia_origin = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\ninertia_com = {",
     "inertia_com = {", "not both"),
    ("negative mass", "mass = 2.0", "mass = -2.0", "mass = -2.0", "mass must be a finite number >= 0"),
    ("limits reversed", "q_min = -1.0", "q_min = 3.0", "q_min = 3.0", "q_min 3.0 exceeds q_max 1.0"),
    ("point on unknown body", 'body = "lower"', 'body = "forearm"', 'body = "forearm"', "no body named 'forearm'"),
    ("tip not a point", 'tip = "end"', 'tip = "tcp"', 'tip = "tcp"', "no [[point]] named 'tcp'"),
    ("duplicate body", 'name = "lower"', 'name = "upper"', ('name = "upper"', 2),
     "body name 'upper' is used twice"),
    ("syntax error", "mass = 1.0", "mass = = 1.0", "mass = = 1.0", "invalid TOML"),
    ("misspelt table", "[[body]]", "[[limb]]", "[[limb]]",
     "limb: unknown key; expected one of: name, gravity, tip, body"),
]


@pytest.mark.parametrize(("replace", "by", "marker", "message"),
                         [c[1:] for c in BAD_CASES], ids=[c[0] for c in BAD_CASES])
def test_malformed_native_file_names_file_line_and_expectation(tmp_path, replace, by, marker, message):
    assert replace in GOOD
    path = write(tmp_path, GOOD.replace(replace, by, 1))
    with pytest.raises(DescriptionError) as info:
        load_robot(path)
    err = info.value
    assert err.file == str(path)
    assert message in str(err)
    assert str(err).startswith(str(path))
    if marker is not None:
        expected_line = line_of(path, *marker) if isinstance(marker, tuple) else line_of(path, marker)
        assert err.line == expected_line, f"{err} (expected line {expected_line})"
        assert f"{path}:{expected_line}:" in str(err)


def test_file_without_bodies(tmp_path):
    with pytest.raises(DescriptionError, match=re.escape("missing [[body]] tables")):
        load_robot(write(tmp_path, 'name = "empty"\n'))


def test_error_names_the_body(tmp_path):
    path = write(tmp_path, GOOD.replace("mass = 2.0", 'mass = "heavy"'))
    with pytest.raises(DescriptionError, match=re.escape("body 1 ('upper')")) as info:
        load_robot(path)
    assert info.value.element == "body 1 ('upper')"


def test_missing_file_and_unknown_type(tmp_path):
    with pytest.raises(DescriptionError, match="no such file"):
        load_robot(tmp_path / "absent.toml")
    with pytest.raises(DescriptionError, match=re.escape("unsupported file type '.sdf'")):
        load_robot(write(tmp_path, "", "robot.sdf"))
    with pytest.raises(DescriptionError, match="not a file and not a robot name; robot names: ttr, puma560, "):
        load_robot("puma")
    with pytest.raises(DescriptionError, match="apply to URDF files only"):
        load_robot(TTR_TOML, tip="G")


def test_line_finder_follows_tables_keys_and_multiline_arrays():
    text = textwrap.dedent("""
        name = "x"   # a comment with = sign
        [[body]]
        rotation = [
          [1, 0, 0],
          [0, 1, 0],
          [0, 0, 1],
        ]
        mass = 1
        [body.limits]
        q_min = 0
        [[body]]
        note = \"\"\"
        [not a table]
        mass = 9
        \"\"\"
        "quoted key".inner = 2
        mass = 2
    """).lstrip("\n")
    lines = TomlLines(text)
    assert lines.line(("name",)) == 1
    assert lines.line(("body", 0)) == 2
    assert lines.line(("body", 0, "rotation")) == 3
    assert lines.line(("body", 0, "mass")) == 8
    assert lines.line(("body", 0, "limits", "q_min")) == 10
    assert lines.line(("body", 1)) == 11
    assert lines.line(("body", 1, "quoted key", "inner")) == 16
    assert lines.line(("body", 1, "mass")) == 17
    assert lines.line(("body", 1, "absent")) == 11


def test_the_loaders_pull_in_nothing_heavy():
    """Loading each format imports only the standard library beyond what the model needs."""
    files = [TTR_TOML, ROOT / "examples" / "robots" / "puma560.toml", ROOT / "tests" / "data" / "arm3_modified.csv",
             ROOT / "tests" / "data" / "general_chain.urdf"]
    code = textwrap.dedent(f"""
        import sys
        import serialdyn.model
        before = set(sys.modules)
        import serialdyn.io
        for path in {[str(f) for f in files]!r}:
            serialdyn.io.load_robot(path)
        added = {{m.split(".")[0] for m in set(sys.modules) - before}}
        print(",".join(sorted(added & {{"pinocchio", "sympy", "matplotlib", "scipy", "mujoco", "numba", "pandas"}})))
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={"PYTHONPATH": str(ROOT / "src")})
    assert out.stdout.strip() == ""
