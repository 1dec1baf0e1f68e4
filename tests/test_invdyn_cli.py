"""``serialdyn invdyn`` end to end: the TTR robot against the paper's closed form, UR5 against
Pinocchio, and the errors a user meets, which must leave no output behind."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from serialdyn import cli
from serialdyn.dynamics import METHODS
from serialdyn.io.motion_csv import motion_columns
from serialdyn.motion import Motion
from serialdyn.robots.ttr import JOINT_NAMES, TTRParameters, ttr_closed_form_forces, ttr_motion, ttr_robot
from tests.helpers import RTOL_METHODS, RTOL_ROUNDING, assert_rel_close
from tests.test_io_urdf import UR5, pinocchio_forces, random_motion, robot_data

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def run():
    """The ``serialdyn`` command line, in process."""
    return lambda *argv: cli.main([str(a) for a in argv])


def test_invdyn_is_a_registered_command():
    assert "invdyn" in cli.COMMANDS


def write_motion(path: Path, motion: Motion, header: list[str]) -> Path:
    table = np.column_stack([motion.t, motion.q, motion.dq, motion.ddq])
    np.savetxt(path, table, delimiter=",", fmt="%.17g", header=",".join(header), comments="")
    return path


def read_forces(path: Path) -> tuple[list[str], np.ndarray]:
    lines = path.read_text().splitlines()
    return lines[0].split(","), np.loadtxt(lines[1:], delimiter=",", ndmin=2)


@pytest.mark.parametrize("method", [m.value for m in METHODS])
def test_ttr_forces_match_the_closed_form(run, tmp_path, method):
    motion = ttr_motion()
    motion_csv = write_motion(tmp_path / "motion.csv", motion, motion_columns(ttr_robot()))
    out = tmp_path / "forces.csv"
    assert run("invdyn", "ttr", "--motion", motion_csv, "--method", method, "--out", out) == 0
    header, table = read_forces(out)
    assert header == ["t [s]", "f10 [N]", "f21 [N]", "m32 [N m]"]
    assert np.array_equal(table[:, 0], motion.t)
    assert_rel_close(table[:, 1:], ttr_closed_form_forces(TTRParameters(), motion).Q, RTOL_METHODS, "TTR forces")


def test_toml_file_and_joint_name_header_give_the_same_output(run, tmp_path):
    motion = ttr_motion(samples=50)
    generic = write_motion(tmp_path / "generic.csv", motion, motion_columns(ttr_robot()))
    names = ["t [s]"] + list(JOINT_NAMES) + [f"d{n}" for n in JOINT_NAMES] + [f"dd{n}" for n in JOINT_NAMES]
    named = write_motion(tmp_path / "named.csv", motion, names)
    assert run("invdyn", "ttr", "--motion", generic, "--out", tmp_path / "a.csv") == 0
    assert run("invdyn", ROOT / "examples" / "ttr.toml", "--motion", named, "--out", tmp_path / "b.csv") == 0
    assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()


@pytest.mark.parametrize("method", [m.value for m in METHODS])
def test_ur5_urdf_matches_pinocchio(run, tmp_path, method):
    path = robot_data(UR5)
    motion = random_motion(np.random.default_rng(55), 6, samples=25)
    header = ["t"] + [f"q{j}" for j in range(1, 7)] + [f"dq{j}" for j in range(1, 7)] + [f"ddq{j}" for j in range(1, 7)]
    motion_csv = write_motion(tmp_path / "motion.csv", motion, header)
    out = tmp_path / "forces.csv"
    assert run("invdyn", path, "--motion", motion_csv, "--method", method, "--out", out) == 0
    _, table = read_forces(out)
    assert_rel_close(table[:, 1:], pinocchio_forces(pin.buildModelFromUrdf(str(path)), motion), RTOL_METHODS, "UR5")


def test_lock_option_reaches_the_urdf_loader(run, tmp_path, capsys):
    path = robot_data("panda_description/urdf/panda.urdf")
    motion = random_motion(np.random.default_rng(8), 7, samples=3)
    header = ["t"] + [f"{p}q{j}" for p in ("", "d", "dd") for j in range(1, 8)]
    motion_csv = write_motion(tmp_path / "motion.csv", motion, header)
    out = tmp_path / "forces.csv"
    assert run("invdyn", path, "--motion", motion_csv, "--out", out) == 2
    assert "mimic joints are not supported" in capsys.readouterr().err
    assert run("invdyn", path, "--motion", motion_csv, "--out", out, "--lock", "panda_finger_joint1=0",
               "--lock", "panda_finger_joint2=0") == 0
    assert read_forces(out)[1].shape == (3, 8)
    assert run("invdyn", path, "--motion", motion_csv, "--out", out, "--lock", "panda_finger_joint1") == 2
    assert "expected JOINT=VALUE" in capsys.readouterr().err


GOOD_ROWS = ["t,q1,q2,q3,dq1,dq2,dq3,ddq1,ddq2,ddq3", "0,0,0,0,0,0,0,0,0,0", "0.1,0.01,0,0.02,0.1,0,0.1,1,0,1"]


@pytest.mark.parametrize(("rows", "message"), [
    (["t,q1,q2,dq1,dq2,ddq1,ddq2", "0,0,0,0,0,0,0"],
     "motion.csv:1: 7 columns, but robot 'ttr' has 3 joints and needs 1 + 3 x 3 = 10 columns: t, q1..q3, dq1..dq3"),
    ([GOOD_ROWS[0], GOOD_ROWS[1], "0.1,0.01,0,abc,0.1,0,0.1,1,0,1"],
     "motion.csv:3: column 'q3': expected a number, got 'abc'"),
    ([GOOD_ROWS[0], "0,0,0,0,nan,0,0,0,0,0"], "motion.csv:2: column 'dq1': expected a finite number, got 'nan'"),
    ([GOOD_ROWS[0], GOOD_ROWS[1], "0.1,0.01,0"], "motion.csv:3: 3 cells, expected 10"),
    (["t,q1,q2,q3,v1,v2,v3,ddq1,ddq2,ddq3", GOOD_ROWS[1]], "motion.csv:1: column 5 is 'v1', expected dlambda10 or dq1"),
    ([GOOD_ROWS[0], GOOD_ROWS[2], GOOD_ROWS[1]], "motion.csv:3: column 't': time 0 s does not increase"),
    ([GOOD_ROWS[0]], "motion.csv:1: no samples after the header"),
    ([], "motion.csv: empty file"),
])
def test_bad_motion_file_is_reported_and_writes_nothing(run, tmp_path, capsys, rows, message):
    motion_csv = tmp_path / "motion.csv"
    motion_csv.write_text("\n".join(rows) + "\n")
    out = tmp_path / "out" / "forces.csv"
    out.parent.mkdir()
    assert run("invdyn", "ttr", "--motion", motion_csv, "--out", out) == 2
    err = capsys.readouterr().err
    assert err.startswith("serialdyn invdyn: error: ")
    assert message in err, err
    assert "Traceback" not in err
    assert list(out.parent.iterdir()) == []


def test_bad_robot_and_output_folder(run, tmp_path, capsys):
    motion_csv = tmp_path / "motion.csv"
    motion_csv.write_text("\n".join(GOOD_ROWS) + "\n")
    assert run("invdyn", "scara", "--motion", motion_csv, "--out", tmp_path / "f.csv") == 2
    assert "scara: not a file and not a robot name; robot names: ttr, puma560" in capsys.readouterr().err
    bad = tmp_path / "bad.toml"
    bad.write_text("[[body]]\nname = 1\n")
    assert run("invdyn", bad, "--motion", motion_csv, "--out", tmp_path / "f.csv") == 2
    assert f"{bad}:2: body 1: name: expected a non-empty string, got 1" in capsys.readouterr().err
    assert run("invdyn", "ttr", "--motion", tmp_path / "absent.csv", "--out", tmp_path / "f.csv") == 2
    assert "absent.csv: no such file" in capsys.readouterr().err
    assert run("invdyn", "ttr", "--motion", motion_csv, "--out", tmp_path / "nowhere" / "f.csv") == 2
    assert "does not exist" in capsys.readouterr().err
    assert not (tmp_path / "f.csv").exists()


def test_failure_keeps_the_previous_output(run, tmp_path):
    out = tmp_path / "forces.csv"
    out.write_text("previous\n")
    motion_csv = tmp_path / "motion.csv"
    motion_csv.write_text("\n".join([GOOD_ROWS[0], "0,0,0,0,0,0,0,0,0,x"]) + "\n")
    assert run("invdyn", "ttr", "--motion", motion_csv, "--out", out) == 2
    assert out.read_text() == "previous\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["forces.csv", "motion.csv"]


def test_unknown_method_is_refused_with_the_choices(run, tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        run("invdyn", "ttr", "--motion", tmp_path / "m.csv", "--out", tmp_path / "f.csv", "--method", "magic")
    assert info.value.code == 2
    assert "virtual-powers" in capsys.readouterr().err


@pytest.mark.parametrize("samples", [41, 3])
def test_invdyn_reads_the_table_ttr_writes_and_gives_its_forces(run, tmp_path, samples):
    assert run("ttr", "--out", tmp_path / "ttr", "--samples", samples) == 0
    out = tmp_path / "forces.csv"
    assert run("invdyn", "ttr", "--motion", tmp_path / "ttr" / "ttr.csv", "--out", out) == 0
    header, forces = read_forces(out)
    ttr_header, ttr_table = read_forces(tmp_path / "ttr" / "ttr.csv")
    columns = [ttr_header.index(name) for name in header]
    assert header == ["t [s]", "f10 [N]", "f21 [N]", "m32 [N m]"]
    assert_rel_close(forces, ttr_table[:, columns], RTOL_ROUNDING, "invdyn of ttr.csv vs ttr's forces")


def test_invdyn_reads_the_joints_weld_writes_and_gives_its_forces(run, tmp_path):
    seam = ROOT / "examples" / "seams" / "ttr_line.toml"
    assert run("weld", "ttr", "--seam", seam, "--out", tmp_path / "weld", "--no-figures") == 0
    out = tmp_path / "forces.csv"
    assert run("invdyn", "ttr", "--motion", tmp_path / "weld" / "joints.csv", "--out", out) == 0
    header, forces = read_forces(out)
    weld_header, weld_forces = read_forces(tmp_path / "weld" / "forces.csv")
    assert weld_header[:4] == header
    assert_rel_close(forces, weld_forces[:, :4], RTOL_ROUNDING, "invdyn of joints.csv vs weld's forces")


def test_a_wide_table_without_a_joint_column_names_what_is_missing(run, tmp_path, capsys):
    table = tmp_path / "wide.csv"
    table.write_text("t,lambda10,lambda21,phi32,dlambda10,dlambda21,dphi32,ddlambda10,ddlambda21,x,y\n"
                     + "0,0,0,0,0,0,0,0,0,0,0\n")
    assert run("invdyn", "ttr", "--motion", table, "--out", tmp_path / "f.csv") == 2
    assert "(missing: ddphi32 or ddq3)" in capsys.readouterr().err
    assert not (tmp_path / "f.csv").exists()


def test_auto_method_and_parquet_output(run, tmp_path):
    from serialdyn.io.tables import read_table

    motion = ttr_motion(samples=20)
    motion_csv = write_motion(tmp_path / "motion.csv", motion, motion_columns(ttr_robot()))
    assert run("invdyn", "ttr", "--motion", motion_csv, "--out", tmp_path / "a.csv") == 0
    assert run("invdyn", "ttr", "--motion", motion_csv, "--out", tmp_path / "b.parquet", "--method", "auto",
               "--format", "parquet") == 0
    csv_table = read_table(tmp_path / "a.csv")
    parquet = read_table(tmp_path / "b.parquet")
    assert list(parquet) == list(csv_table) == ["t [s]", "f10 [N]", "f21 [N]", "m32 [N m]"]
    for name in csv_table:
        assert_rel_close(parquet[name], csv_table[name], RTOL_METHODS, name)
