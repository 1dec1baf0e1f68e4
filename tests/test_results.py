"""The library calls behind the commands and their result objects: a few lines of repr, Markdown
for notebooks, the files the commands write, figures, and the same numbers as the commands."""

from __future__ import annotations

import csv
import dataclasses
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

from serialdyn import cli
from serialdyn.checks import CHECK_RTOL, CheckReport, check
from serialdyn.closed_form import SymbolicResult, symbolic
from serialdyn.dynamics import JointForces, inverse_dynamics
from serialdyn.figures.check import overlapping_texts
from serialdyn.io.motion_csv import read_motion_csv
from serialdyn.io.output import MARKER
from serialdyn.model import PointError
from serialdyn.motion import Motion
from serialdyn.motion.seamfile import SeamFileError, load_weld
from serialdyn.opcounts import OpCountReport, opcount
from serialdyn.robots.random import random_chain
from serialdyn.robots.ttr import TTRParameters, ttr_closed_form_forces, ttr_motion, ttr_robot
from serialdyn.robots.ttr.case import TTRCase, paper_case
from serialdyn.weld import WeldError, WeldResult, weld
from tests.helpers import RTOL_ROUNDING, assert_rel_close

ROOT = Path(__file__).resolve().parents[1]
LINE = ROOT / "examples" / "seams" / "ttr_line.toml"
PAPER = ROOT / "examples" / "seams" / "paper.toml"

REPR_LINES = 5
"""A result shows in a notebook in a few lines."""

REPR_CHARS = 500


def read_csv(data: bytes) -> tuple[list[str], np.ndarray]:
    rows = list(csv.reader(data.decode().splitlines()))
    return rows[0], np.array(rows[1:], dtype=float)


def assert_short(obj) -> None:
    text = repr(obj)
    assert len(text.splitlines()) <= REPR_LINES and len(text) <= REPR_CHARS, text


@pytest.fixture(scope="module")
def line_weld() -> WeldResult:
    return weld("ttr", LINE)


def test_weld_result_shows_in_a_few_lines_with_the_actuator_names(line_weld):
    for part in (line_weld, line_weld.sizing, line_weld.continuity, line_weld.task, line_weld.forces):
        assert_short(part)
    assert "f10" in repr(line_weld) and "m32" in repr(line_weld)
    md = line_weld._repr_markdown_()
    assert "| actuator | unit |" in md and "| m32 | N m |" in md


def test_weld_result_writes_what_the_command_writes(line_weld, tmp_path):
    assert cli.main(["weld", "ttr", "--seam", str(LINE), "--out", str(tmp_path / "cmd"), "--no-figures"]) == 0
    written = line_weld.write(tmp_path / "lib", figures=False)
    assert sorted(p.name for p in written) == sorted(p.name for p in (tmp_path / "cmd").iterdir() if p.name != MARKER)
    for name in ("joints.csv", "forces.csv", "path.csv", "diagnostics.csv", "summary.md"):
        assert (tmp_path / "lib" / name).read_bytes() == (tmp_path / "cmd" / name).read_bytes(), name
    header, forces = read_csv((tmp_path / "lib" / "forces.csv").read_bytes())
    assert header[:4] == ["t [s]", "f10 [N]", "f21 [N]", "m32 [N m]"]
    assert_rel_close(forces[:, 1:4], line_weld.forces.Q, RTOL_ROUNDING, "forces.csv round trip")
    motion = read_motion_csv(tmp_path / "lib" / "joints.csv", line_weld.robot)
    assert_rel_close(motion.q, line_weld.motion.q, RTOL_ROUNDING, "joints.csv round trip")


def test_weld_result_writes_its_figures_beside_the_tables_drawn_while_they_are_written(tmp_path):
    short = weld("ttr", LINE, time={"sample_rate": 20.0})
    written = short.write(tmp_path / "lib", formats=("png",))
    assert {p.name for p in written} == set(short.files(formats=("png",)))
    assert {"joints.png", "forces.png", "joints.csv", "summary.md"} <= {p.name for p in written}
    assert (tmp_path / "lib" / "forces.csv").read_bytes() == short.tables()["forces.csv"]
    assert (tmp_path / "lib" / "forces.png").read_bytes()[1:4] == b"PNG"


def test_weld_result_plots_matplotlib_figures(line_weld):
    figures = line_weld.plot()
    assert {"joints", "forces", "power", "tip_path_3d", "diagnostics"} <= set(figures)
    assert all(isinstance(f, Figure) for f in figures.values())


def test_weld_forces_are_the_closed_form_along_the_paper_seam():
    result = weld(ttr_robot(), PAPER)
    closed = ttr_closed_form_forces(TTRParameters(), result.motion)
    assert_rel_close(result.forces.Q, closed.Q, RTOL_ROUNDING, "weld() vs eq. (20)-(21) by hand")


def test_weld_takes_overrides_by_the_seam_files_names(line_weld):
    slow = weld("ttr", LINE, time={"speed": 0.01}, weave={"pattern": "zigzag", "width": 0.004, "frequency": 1.0})
    assert slow.motion.t[-1] > line_weld.motion.t[-1]
    assert slow.spec.weave is not None
    with pytest.raises(SeamFileError, match=r"time\['speed'\]"):
        weld("ttr", LINE, time={"speed": -1.0})
    with pytest.raises(WeldError, match=r"dataclasses\.replace"):
        weld("ttr", load_weld(LINE), time={"speed": 0.01})
    faster = weld("ttr", dataclasses.replace(load_weld(LINE), sample_rate=20.0))
    assert faster.motion.samples < line_weld.motion.samples


def test_weld_errors_are_library_errors_with_clear_messages():
    with pytest.raises(PointError, match="robot 'ttr' has no point 'Z'"):
        weld("ttr", LINE, point="Z")
    with pytest.raises(WeldError, match="ik='closed-form': the closed form"):
        weld("ttr", LINE, point="G", ik="closed-form")
    with pytest.raises(WeldError, match="ik='magic'"):
        weld("ttr", LINE, ik="magic")


def test_paper_case_is_the_commands_table(tmp_path):
    case = paper_case(samples=41)
    assert_short(case)
    assert "| f10 | N |" in case._repr_markdown_()
    assert cli.main(["ttr", "--out", str(tmp_path / "cmd"), "--samples", "41"]) == 0
    files = case.files(figures=False)
    assert files["ttr.csv"] == (tmp_path / "cmd" / "ttr.csv").read_bytes()
    case.write(tmp_path / "lib", figures=False)
    header, table = read_csv((tmp_path / "lib" / "ttr.csv").read_bytes())
    assert header == case.columns() and "f10 [N]" in header and "phi32 [rad]" in header
    assert_rel_close(table, case.table(), RTOL_ROUNDING, "ttr.csv round trip")
    assert isinstance(case.plot()["forces"], Figure)


def test_set_m3_reaches_the_f10_column_and_the_closed_form(tmp_path):
    params = TTRParameters().replace(m3=2.0)
    case = paper_case(params, samples=21)
    expected = ttr_closed_form_forces(params, ttr_motion(params, samples=21)).Q
    assert_rel_close(case.forces.Q, expected, RTOL_ROUNDING, "m3 = 2 forces")
    assert cli.main(["ttr", "--out", str(tmp_path / "o"), "--samples", "21", "--set", "m3=2"]) == 0
    header, table = read_csv((tmp_path / "o" / "ttr.csv").read_bytes())
    assert_rel_close(table[:, header.index("f10 [N]")], expected[:, 0], RTOL_ROUNDING, "f10 column")
    assert "m3=2" in repr(case)


def test_joint_forces_repr_is_short_and_its_file_reads_back(tmp_path):
    robot, motion = ttr_robot(), ttr_motion()
    forces = inverse_dynamics(robot, motion)
    assert_short(forces)
    assert forces.actuator_names == ("f10", "f21", "m32") and forces.units == ("N", "N", "N m")
    assert "| m32 | N m |" in forces._repr_markdown_()
    forces.write(tmp_path / "f.csv")
    header, table = read_csv((tmp_path / "f.csv").read_bytes())
    assert header == ["t [s]", "f10 [N]", "f21 [N]", "m32 [N m]"]
    assert_rel_close(table[:, 1:], forces.Q, RTOL_ROUNDING, "forces round trip")
    assert isinstance(forces.plot()["forces"], Figure)
    plain = JointForces(motion.t, forces.Q, "given", robot.joint_names)
    assert plain.actuator_names == robot.joint_names and plain.columns()[1] == "lambda10"


def test_a_urdf_like_robot_names_its_actuators_by_its_joints():
    robot = random_chain(np.random.default_rng(2), 3)
    forces = inverse_dynamics(robot, Motion(np.arange(3.0), np.zeros((3, 3)), np.zeros((3, 3)), np.zeros((3, 3))))
    assert forces.actuator_names == robot.joint_names == robot.actuator_names


def test_check_report(tmp_path):
    report = check(ttr_robot(), samples=10, seed=2)
    assert isinstance(report, CheckReport) and report.ok
    assert_short(report)
    assert "virtual-powers" in report.sources and "pinocchio" in report.sources
    assert "| Q | virtual-powers | newton-euler |" in report._repr_markdown_()
    assert f"all {len(report.comparisons)} pairs agree within their tolerance" in report.text()
    assert all(c.tolerance >= CHECK_RTOL * c.floor > 0 for c in report.comparisons)
    report.write(tmp_path / "c")
    rows = (tmp_path / "c" / "check.csv").read_text().splitlines()
    assert rows[0] == "quantity,first,second,abs_err,rel_err,ok" and len(rows) == len(report.comparisons) + 1
    assert isinstance(report.plot()["disagreement"], Figure)
    with pytest.raises(ValueError, match="samples must be at least 1"):
        check(ttr_robot(), samples=0)


def test_symbolic_result_has_every_format(tmp_path):
    result = symbolic("ttr", symbols=["none"])
    assert isinstance(result, SymbolicResult)
    assert_short(result)
    assert result.equations[:3] == ("f10", "f21", "m32")
    assert result._repr_markdown_() == result.markdown and "\\begin{align" in result.latex
    result.write(tmp_path / "s")
    assert (tmp_path / "s" / "symbolic.txt").read_text() == result.python
    chain = random_chain(np.random.default_rng(5), 2)
    general = symbolic(chain)
    assert set(chain.actuator_names) <= set(general.equations)


def test_opcount_report(tmp_path):
    report = opcount(ttr_robot())
    assert isinstance(report, OpCountReport)
    assert_short(report)
    assert report.text().startswith("Operations per sample: ttr (3 joints")
    assert "| generated kernel (CSE) |" in report._repr_markdown_()
    report.write(tmp_path / "o")
    assert (tmp_path / "o" / "opcount.txt").read_text() == report.text()


def test_opcount_report_plot_draws_each_count():
    for robot in (ttr_robot(), random_chain(np.random.default_rng(2), 2)):
        report = opcount(robot)
        fig = report.plot()["operations"]
        assert isinstance(fig, Figure) and overlapping_texts(fig) == []
        bars = {c.get_label(): [int(b.get_width()) for b in c] for c in fig.axes[0].containers}
        kinds = ("additions", "multiplications", "divisions", "negations", "trig")
        assert bars["raw recursion"] == [getattr(report.recursion, k) for k in kinds]
        assert bars["generated kernel (CSE)"] == [getattr(report.generated, k) for k in kinds]
        # The published table has multiplications and additions only: two bars, add then mul.
        mul, add = report.published
        assert bars[f"published RNE, n = {robot.n}"] == [add, mul]
        assert robot.name in fig.get_suptitle()


def test_symbolic_result_plot_sizes_each_force():
    ttr = symbolic("ttr", symbols=["none"])
    ax = ttr.plot()["sizes"].axes[0]
    labels = [t.get_text() for t in ax.get_yticklabels()]
    widths = dict(zip(labels, (int(b.get_width()) for b in ax.patches), strict=True))
    assert labels == ["f10", "f21", "m32", "f10_t", "f21_t", "m32_t"]
    # f21 = (m2 + m3) ddlambda21 with numbers: one multiplication.
    assert widths["f21"] == 1 and widths["f10"] > widths["f21"]
    chain = random_chain(np.random.default_rng(3), 3)
    general = symbolic(chain)
    fig = general.plot()["sizes"]
    labels = [t.get_text() for t in fig.axes[0].get_yticklabels()]
    intermediates = sum(name.startswith("x_") for name in general.equations)
    assert intermediates > 0 and labels == [*chain.actuator_names, f"{intermediates} intermediates"]
    assert overlapping_texts(fig) == []


def test_results_are_frozen(line_weld):
    for obj in (line_weld, paper_case(samples=3)):
        with pytest.raises(dataclasses.FrozenInstanceError):
            obj.motion = None
    assert isinstance(paper_case(samples=3), TTRCase)
