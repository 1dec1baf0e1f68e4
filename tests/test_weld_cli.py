"""``serialdyn weld`` end to end: the paper's case, any robot, atomic output, clear errors."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from serialdyn.cli import main
from serialdyn.motion.seamfile import load_weld
from serialdyn.robots import BUILTIN
from serialdyn.robots.ttr import TTRParameters, ttr_closed_form_forces, ttr_motion
from tests.helpers import RTOL_METHODS, RTOL_ROUNDING, assert_rel_close
from tests.test_io_urdf import UR5, pinocchio_forces, robot_data
from tests.weld_robots import ur5_like

EXAMPLES = Path(__file__).parents[1] / "examples" / "seams"


def table(path: Path) -> tuple[list[str], np.ndarray]:
    with path.open() as f:
        header = f.readline().strip().split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def column(header: list[str], data: np.ndarray, name: str) -> np.ndarray:
    return data[:, header.index(name)]


@pytest.mark.parametrize("robot", ["ttr", str(EXAMPLES.parent / "ttr.toml")], ids=["built-in", "ttr.toml"])
def test_the_papers_seam_and_weave_give_the_papers_forces(tmp_path, capsys, robot):
    out = tmp_path / "paper"
    assert main(["weld", robot, "--seam", str(EXAMPLES / "paper.toml"), "--out", str(out), "--no-figures"]) == 0
    assert "wrote 7 files" in capsys.readouterr().out
    closed = ttr_closed_form_forces(TTRParameters(), ttr_motion())
    header, forces = table(out / "forces.csv")
    assert header[:4] == ["t [s]", "f10 [N]", "f21 [N]", "m32 [N m]"]
    assert np.array_equal(forces[:, 0], closed.t)
    assert_rel_close(forces[:, 1:4], closed.Q, RTOL_ROUNDING, "forces of serialdyn weld vs eq. (20)-(21) by hand")
    _, joints = table(out / "joints.csv")
    m = ttr_motion()
    assert_rel_close(joints[:, 1:], np.column_stack([m.q, m.dq, m.ddq]), RTOL_ROUNDING, "joint motion (eq. 8-9)")
    summary = (out / "summary.md").read_text()
    assert "closed form (eq. 9)" in summary and "ramp_in" in summary
    assert "| 0 | start (from rest) | forces: value |" in summary


def test_figures_and_tables_are_written(tmp_path):
    out = tmp_path / "line"
    assert main(["weld", "ttr", "--seam", str(EXAMPLES / "ttr_line.toml"), "--out", str(out), "--rate", "20"]) == 0
    names = {p.name for p in out.iterdir()}
    for fig in ("joints", "forces", "power", "tip_path_3d", "tip_path_plane", "diagnostics"):
        assert (out / f"{fig}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert b"<svg" in (out / f"{fig}.svg").read_bytes()[:2000]
    assert {"joints.csv", "path.csv", "forces.csv", "diagnostics.csv", "summary.md"} <= names
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")], "no staging folder left behind"
    summary = (out / "summary.md").read_text()
    assert "No value, rate or acceleration steps anywhere." in summary


def test_any_robot_follows_a_weave_of_the_asked_width_and_frequency(tmp_path, monkeypatch):
    monkeypatch.setitem(BUILTIN, "ur5_like", ur5_like)
    out = tmp_path / "ur5"
    seam = EXAMPLES / "line_zigzag.toml"
    assert main(["weld", "ur5_like", "--seam", str(seam), "--out", str(out), "--no-figures"]) == 0
    header, path = table(out / "path.csv")
    t = path[:, 0]
    target = np.column_stack([column(header, path, f"target_{c} [m]") for c in "xyz"])
    torch = np.column_stack([column(header, path, f"TCP_{c} [m]") for c in "xyz"])
    assert np.abs(torch - target).max() <= 1e-12, "forward kinematics of the solved joints is on the target"
    seam_pts = np.column_stack([column(header, path, f"seam_{c} [m]") for c in "xyz"])
    # the seam runs along +y0 with the torch down: the weave frame's y = y0 x (-z0) = -x0
    across = -(torch[:, 0] - seam_pts[:, 0])
    assert np.abs(torch[:, 2] - seam_pts[:, 2]).max() <= 1e-12
    spec = load_weld(seam)
    steady = (t > spec.weave.weave.ramp_in + 0.7) & (t < t[-1] - spec.weave.weave.ramp_out - 0.7)
    width = across[steady].max() - across[steady].min()
    assert width == pytest.approx(0.004, rel=2e-3), "sampled at 100/s, the blended edges are within 0.2 %"
    i = np.flatnonzero(steady[:-1] & (across[:-1] < 0) & (across[1:] >= 0))
    up = t[i] - across[i] * (t[i + 1] - t[i]) / (across[i + 1] - across[i])
    assert 1.0 / np.diff(up) == pytest.approx(np.full(up.size - 1, 1.5), rel=1e-9)
    header, forces = table(out / "forces.csv")
    assert header[1:7] == [f"q{k} [N m]" for k in range(1, 7)] and np.all(np.isfinite(forces))
    summary = (out / "summary.md").read_text()
    assert "numerical (damped least squares, batched Newton from a coarse continuation), orientation held" in summary


def test_an_unreachable_seam_writes_nothing(tmp_path, capsys):
    seam = tmp_path / "high.toml"
    seam.write_text('[seam]\ntype = "line"\nstart = [0.0, 0.1, 1.0]\nend = [0.1, 0.1, 1.02]\n'
                    '[time]\nspeed = 0.01\n')
    out = tmp_path / "out"
    assert main(["weld", "ttr", "--seam", str(seam), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "t = " in err and "target [" in err and "plane z = l1" in err and "Nothing was written" in err
    assert not out.exists()
    out.mkdir()
    (out / "old.txt").write_text("kept")
    assert main(["weld", "ttr", "--seam", str(seam), "--out", str(out)]) == 2
    assert [p.name for p in out.iterdir()] == ["old.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["high.toml", "out"]


GOOD_LINE = '[seam]\ntype = "line"\nstart = [0.0, 0.1, 1.0]\nend = [0.1, 0.1, 1.0]\n'
GOOD_TIME = '[time]\nspeed = 0.01\nramp_time = 0.5\n'

BAD_FILES = [
    ('[seam]\ntype = "line"\ncentre = [0, 0, 0]\n' + GOOD_TIME, 3, r"\[seam\]: centre: unknown key; expected one of"),
    ('title = "x"\n[seam]\ntype = "line"\nstart = [0, 1]\nend = [1, 1, 1]\n' + GOOD_TIME, 4,
     r"\[seam\]: start: expected 3 numbers \[x, y, z\] in m, T0, got \[0, 1\]"),
    (GOOD_LINE, None, r"missing table \[time\]"),
    (GOOD_LINE + '[time\nspeed = 1\n', 5, r"invalid TOML"),
    ('[seam]\ntype = "chain"\n[[seam.segment]]\ntype = "line"\nstart = [0, 0, 1]\nend = [0.1, 0, 1]\n'
     '[[seam.segment]]\ntype = "circle"\n' + GOOD_TIME, 8,
     r"\[seam\.segment\[2\]\]: type: expected one of line, arc, ellipse, polyline, spline, got 'circle'"),
    (GOOD_LINE + GOOD_TIME + '[weave]\npattern = "trapezoidal"\nwidth = 0.004\nfrequency = 1.0\n', 8,
     r"\[weave\]: dwell: a trapezoidal weave dwells at its edges; expected dwell > 0"),
    (GOOD_LINE + '[time]\nlaw = "paper"\nperiod = 32.0\n', 6, r"\[time\]: law: the paper's law \(eq\. 8\) drives"),
    (GOOD_LINE + '[time]\nspeed = -0.01\n', 6, r"\[time\]: speed: expected the travel speed, m/s: a finite number > 0"),
    (GOOD_LINE + GOOD_TIME + '[weave]\npattern = "sine"\nwidth = 0.004\nfrequency = 1.0\ncycle = 0.01\n', 8,
     r"\[weave\]: expected exactly one of 'frequency'"),
    (GOOD_LINE + GOOD_TIME + '[tool]\nx_axis = [0, 0, 1]\n', 9,
     r"\[tool\]: x_axis: expected a direction perpendicular"),
    ('[seam]\ntype = "polyline"\npoints = [\n  [0, 0, 1],\n  [0.1, 0, 1]\n]\nradius = "big"\n' + GOOD_TIME, 7,
     r"\[seam\]: radius: expected the corner radius, m, got 'big'"),
]


@pytest.mark.parametrize(("text", "line", "match"), BAD_FILES)
def test_bad_seam_files_name_the_file_the_line_and_what_was_expected(tmp_path, capsys, text, line, match):
    seam = tmp_path / "bad.toml"
    seam.write_text(text)
    out = tmp_path / "out"
    assert main(["weld", "ttr", "--seam", str(seam), "--out", str(out), "--no-figures"]) == 2
    err = capsys.readouterr().err.strip()
    where = f"{seam}:{line}: " if line is not None else f"{seam}: "
    assert f"serialdyn weld: error: {where}" in err, err
    assert re.search(match, err), err
    assert not out.exists()


@pytest.mark.parametrize(("args", "match"), [
    (["--speed", "-1"], r"--speed: expected the travel speed, m/s: a finite number > 0, got -1"),
    (["--weave", "sine", "--width", "0.01", "--frequency", "1", "--weave-joint", "q9"],
     r"weave joint 'q9': expected one of lambda10, lambda21, phi32 or 1\.\.3"),
    (["--weave", "circular", "--amplitude", "0.01", "--frequency", "1", "--weave-joint", "3"],
     "cannot be on one joint"),
    (["--ik", "closed-form", "--point", "G"], "the closed form \\(eq. 9\\) is for the TTR robot following O3"),
])
def test_bad_options_are_named(tmp_path, capsys, args, match):
    seam = tmp_path / "ok.toml"
    seam.write_text(GOOD_LINE + GOOD_TIME)
    assert main(["weld", "ttr", "--seam", str(seam), "--out", str(tmp_path / "o"), "--no-figures", *args]) == 2
    assert re.search(match, capsys.readouterr().err)


def test_options_replace_the_seam_files_weave(tmp_path):
    out = tmp_path / "still"
    assert main(["weld", "ttr", "--seam", str(EXAMPLES / "paper.toml"), "--out", str(out), "--no-figures",
                 "--weave", "none"]) == 0
    _, joints = table(out / "joints.csv")
    assert np.all(joints[:, 3] == 0.0), "no weave: phi32 stays at 0"
    out = tmp_path / "ramped"
    assert main(["weld", "ttr", "--seam", str(EXAMPLES / "paper.toml"), "--out", str(out), "--no-figures",
                 "--ramp-in", "2"]) == 0
    summary = (out / "summary.md").read_text()
    assert "start (from rest) | weave" not in summary and "start (from rest) | tool point: rate" in summary


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.toml")), ids=lambda p: p.name)
def test_every_example_seam_file_is_valid(path):
    spec = load_weld(path)
    assert spec.seam.length > 0 and spec.law.duration > 0


@pytest.mark.parametrize("name", ["corner", "arc_circular", "spline_sine"])
def test_the_arm_examples_run_and_follow_their_targets(tmp_path, monkeypatch, name):
    monkeypatch.setitem(BUILTIN, "ur5_like", ur5_like)
    out = tmp_path / name
    assert main(["weld", "ur5_like", "--seam", str(EXAMPLES / f"{name}.toml"), "--out", str(out),
                 "--no-figures"]) == 0
    header, path = table(out / "path.csv")
    target = np.column_stack([column(header, path, f"target_{c} [m]") for c in "xyz"])
    torch = np.column_stack([column(header, path, f"TCP_{c} [m]") for c in "xyz"])
    assert np.abs(torch - target).max() <= 1e-12


def test_the_ur5_from_its_urdf_welds_as_the_arm_built_by_hand(tmp_path, monkeypatch):
    """The same seam with example-robot-data's UR5 and with the UR5 built from its DH table: the TCP
    follows the target, the first five joints agree (the flange frames differ only by a turn about
    the last axis), and the forces agree with Pinocchio's on the URDF."""
    import pinocchio as pin

    from serialdyn.motion import Motion

    monkeypatch.setitem(BUILTIN, "ur5_like", ur5_like)
    seam = EXAMPLES / "line_zigzag.toml"
    urdf = robot_data(UR5)
    runs = {}
    for name, robot in (("urdf", str(urdf)), ("hand", "ur5_like")):
        out = tmp_path / name
        assert main(["weld", robot, "--seam", str(seam), "--out", str(out), "--no-figures", "--rate", "50"]) == 0
        runs[name] = (table(out / "joints.csv")[1], table(out / "path.csv"), table(out / "forces.csv")[1])
    (header, path) = runs["urdf"][1]
    target = np.column_stack([column(header, path, f"target_{c} [m]") for c in "xyz"])
    tcp = np.column_stack([column(header, path, f"TCP_{c} [m]") for c in "xyz"])
    assert np.abs(tcp - target).max() <= 1e-12
    joints, hand = runs["urdf"][0], runs["hand"][0]
    assert_rel_close(joints[:, 1:6], hand[:, 1:6], 1e-9, "q1..q5, URDF vs DH by hand")
    t, q, dq, ddq = joints[:, 0], joints[:, 1:7], joints[:, 7:13], joints[:, 13:19]
    expected = pinocchio_forces(pin.buildModelFromUrdf(str(urdf)), Motion(t, q, dq, ddq))
    assert_rel_close(runs["urdf"][2][:, 1:7], expected, RTOL_METHODS, "UR5 weld forces vs Pinocchio")


def test_parquet_tables_hold_the_csv_values(tmp_path):
    from serialdyn.io.tables import read_table

    base = ["weld", "ttr", "--seam", str(EXAMPLES / "paper.toml"), "--no-figures"]
    assert main([*base, "--out", str(tmp_path / "csv")]) == 0
    assert main([*base, "--out", str(tmp_path / "pq"), "--format", "parquet"]) == 0
    for name in ("joints", "path", "forces", "diagnostics"):
        header, data = table(tmp_path / "csv" / f"{name}.csv")
        got = read_table(tmp_path / "pq" / f"{name}.parquet")
        assert list(got) == header, name
        np.testing.assert_array_equal(np.column_stack(list(got.values())), data, err_msg=name)


def test_a_figure_that_fails_leaves_the_previous_output_whole(tmp_path, capsys, monkeypatch):
    # The figures are drawn in forked processes while the tables are written: a figure's error
    # reaches the command, which writes nothing over the previous result.
    out = tmp_path / "line"
    args = ["weld", "ttr", "--seam", str(EXAMPLES / "ttr_line.toml"), "--out", str(out), "--rate", "10"]
    assert main(args) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    import serialdyn.figures.weld as weld_figures

    def broken(run):
        raise RuntimeError("the power figure cannot be drawn")

    monkeypatch.setattr(weld_figures, "power_figure", broken)
    capsys.readouterr()
    assert main([*args, "--rate", "20"]) == 1
    assert "RuntimeError: the power figure cannot be drawn" in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".") and "lock" not in p.name]
