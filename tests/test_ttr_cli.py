"""``serialdyn ttr`` end to end, and each of its bad inputs (a clear error, nothing written)."""

import csv

import numpy as np
import pytest

from serialdyn.cli import main
from serialdyn.robots.ttr import TTRParameters, ttr_closed_form_forces, ttr_motion
from serialdyn.robots.ttr.case import TTRCase, paper_case
from tests.helpers import RTOL_ROUNDING, assert_rel_close

REQUIRED = ("t, lambda10, lambda21, phi32, dlambda10, dlambda21, dphi32, ddlambda10, ddlambda21, ddphi32, "
            "xG, yG, zG, f10, f21, m32, p10, p21, p32").split(", ")
FILES = {"ttr.csv", "summary.md", *(f"{n}.{x}" for n in ("f10", "f21", "m32", "forces") for x in ("png", "svg"))}


def read_table(path):
    """The header's names without their units, and the rows."""
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return [c.split(" [")[0] for c in rows[0]], np.array(rows[1:], dtype=float)


def test_default_case_writes_table_figures_and_summary(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["ttr", "--out", str(out), "--samples", "41"]) == 0
    assert {p.name for p in out.iterdir()} == FILES
    header, data = read_table(out / "ttr.csv")
    assert header[: len(REQUIRED)] == REQUIRED
    assert (out / "ttr.csv").read_text().splitlines()[0] == ",".join(paper_case(samples=2).columns())
    t = data[:, 0]
    assert t[0] == 0 and t[-1] == 8.0 and np.allclose(np.diff(t), 0.2, rtol=1e-12)
    motion = ttr_motion(TTRParameters(), samples=41)
    expected = ttr_closed_form_forces(TTRParameters(), motion).Q
    col = {name: i for i, name in enumerate(header)}
    got = data[:, [col["f10"], col["f21"], col["m32"]]]
    assert_rel_close(got, expected, RTOL_ROUNDING, "forces in ttr.csv")
    power = data[:, [col["p10"], col["p21"], col["p32"]]]
    assert_rel_close(power, expected * motion.dq, RTOL_ROUNDING, "powers in ttr.csv")
    for name in ("f10", "f21", "m32", "forces"):
        assert (out / f"{name}.png").read_bytes().startswith(b"\x89PNG")
        assert b"<svg" in (out / f"{name}.svg").read_bytes()[:2000]
    summary = (out / "summary.md").read_text()
    for needle in ("peak abs", "RMS", "peak power", "net energy", "Singular instants", "t = 0 s", "t = 8 s",
                   "closed form"):
        assert needle in summary
    assert "wrote 10 files" in capsys.readouterr().out


def test_half_span_without_weaving_and_overrides(tmp_path):
    out = tmp_path / "half"
    assert main(["ttr", "--out", str(out), "--span", "half", "--no-weaving", "--samples", "17",
                 "--set", "m3=2.5", "--set", "T=16"]) == 0
    header, data = read_table(out / "ttr.csv")
    col = {name: i for i, name in enumerate(header)}
    assert data[-1, 0] == 8.0 and np.all(data[:, col["phi32"]] == 0)
    params = TTRParameters(m3=2.5, T=16.0)
    expected = ttr_closed_form_forces(params, ttr_motion(params, "half", 17, weaving=False)).Q
    assert_rel_close(data[:, [col["f10"], col["f21"], col["m32"]]], expected, RTOL_ROUNDING, "forces")
    assert "singular" in (out / "summary.md").read_text()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--set", "mass=3"], "unknown parameter 'mass'; valid names: l1, l2, l3, r, m1"),
        (["--set", "m1"], "expected NAME=VALUE"),
        (["--set", "m1=heavy"], "'heavy' is not a number"),
        (["--set", "m1=-2"], "m1: expected a finite value >= 0"),
        (["--set", "l3=nan"], "l3: expected a finite value > 0"),
        (["--samples", "0"], "--samples: expected a whole number >= 1, got 0"),
        (["--samples", "-5"], "--samples: expected a whole number >= 1"),
    ],
)
def test_bad_input_is_a_clear_error_and_writes_nothing(tmp_path, capsys, args, message):
    out = tmp_path / "never"
    assert main(["ttr", "--out", str(out), *args]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_unwritable_folder_is_a_clear_error(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main(["ttr", "--out", str(blocker / "sub"), "--samples", "5"]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_failed_write_leaves_the_folder_as_it_was(tmp_path, monkeypatch):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("old")

    def broken(case, figures=True, formats=(), table_format="csv"):
        files = {"ttr.csv": b"x"}
        files["sub/none.png"] = b"y"
        return files

    monkeypatch.setattr(TTRCase, "files", broken)
    assert main(["ttr", "--out", str(out), "--samples", "5"]) == 2
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_python_module_entry_point(tmp_path):
    import subprocess
    import sys

    res = subprocess.run([sys.executable, "-m", "serialdyn", "ttr", "--out", str(tmp_path / "o"), "--samples", "3"],
                         capture_output=True, text=True, check=False)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "o" / "ttr.csv").exists()


def test_figures_are_the_same_drawn_in_parallel_or_not(monkeypatch):
    from serialdyn import parallel
    from serialdyn.robots.ttr import Span

    case = paper_case(TTRParameters(), Span.QUARTER, True, 41)
    forked = case.files()
    monkeypatch.setattr(parallel, "cpu_count", lambda: 1)
    assert case.files() == forked


@pytest.mark.parametrize("fmt", ["parquet", "npz"])
def test_table_formats_hold_the_csv_values(tmp_path, fmt):
    from serialdyn.io.tables import read_table as read_any

    assert main(["ttr", "--out", str(tmp_path / "csv"), "--samples", "21"]) == 0
    assert main(["ttr", "--out", str(tmp_path / fmt), "--samples", "21", "--format", fmt]) == 0
    assert not (tmp_path / fmt / "ttr.csv").exists()
    header, data = read_table(tmp_path / "csv" / "ttr.csv")
    table = read_any(tmp_path / fmt / f"ttr.{fmt}")
    assert [c.split(" [")[0] for c in table] == header
    np.testing.assert_array_equal(np.column_stack(list(table.values())), data)
