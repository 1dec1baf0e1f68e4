"""The package outside the repository: shipped seams and robots by name, example-robot-data robots
by name, and a wheel that installs into a fresh virtual environment and runs from any directory."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from serialdyn import data
from serialdyn.cli import main
from serialdyn.io import DescriptionError, load_robot
from serialdyn.motion.seamfile import SeamFileError, load_weld
from serialdyn.robots import EXAMPLE_ROBOT_DATA, robot_names

ROOT = Path(__file__).resolve().parents[1]
PAPER_F10_PEAK = "f10: peak 0.05112 N"
"""The paper's case, as `make run` prints it (tests/test_docs.py)."""


def test_shipped_files_are_the_examples():
    """examples/ points at the package's data: one copy of each file."""
    for kind in data.KINDS:
        for name in data.names(kind):
            shipped = data.path(kind, name)
            assert shipped is not None and shipped.suffix == ".toml"
    assert (ROOT / "examples" / "seams").resolve() == data.path("seams", "paper").parent.resolve()
    assert (ROOT / "examples" / "robots").resolve() == data.path("robots", "puma560").parent.resolve()
    assert (ROOT / "examples" / "ttr.toml").resolve() == data.path("robots", "ttr").resolve()
    assert {"paper", "ttr_line", "line_zigzag", "corner", "arc_circular", "spline_sine"} <= set(data.names("seams"))
    for kind in ("scenarios", "studies"):
        assert (ROOT / "examples" / kind).resolve() == data.path(kind, data.names(kind)[0]).parent.resolve()
    assert data.names("scenarios") == ("ttr_disturbed",)
    assert data.names("studies") == ("ttr_weave_frequency", "ur5_placement")


def test_scenarios_and_studies_load_by_name_from_any_directory(tmp_path, monkeypatch):
    from serialdyn.control import load_scenario
    from serialdyn.studies import StudyError, load_study
    from serialdyn.studies.run import make_context

    shipped = data.path("scenarios", "ttr_disturbed")
    monkeypatch.chdir(tmp_path)
    (tmp_path / "ttr_disturbed").mkdir()  # an output folder of that name does not hide the scenario
    scenario = load_scenario("ttr_disturbed")
    assert repr(scenario) == repr(load_scenario(shipped)) == repr(load_scenario("ttr_disturbed.toml"))
    assert scenario.seed == 7 and scenario.payload == 0.5, "the values of the shipped file"
    with pytest.raises(DescriptionError) as info:
        load_scenario("no_such")
    assert str(info.value) == "no_such: no such file and no scenario of that name; scenarios: ttr_disturbed"

    study = load_study("ttr_weave_frequency")
    assert study.source == load_study(data.path("studies", "ttr_weave_frequency")).source
    assert [v.name for v in study.variables] == ["weave.frequency", "ttr.m3"]
    with pytest.raises(StudyError, match="no study of that name; studies: ttr_weave_frequency, ur5_placement"):
        load_study("no_such")
    by_name = make_context("ttr", "ttr_line", "ttr_weave_frequency")
    by_path = make_context("ttr", data.path("seams", "ttr_line"), data.path("studies", "ttr_weave_frequency"))
    assert by_name.seam_text == by_path.seam_text and by_name.study.source == by_path.study.source


def test_track_and_sweep_take_the_shipped_names_on_the_command_line(tmp_path, monkeypatch):
    from serialdyn.cli import build_parser
    from serialdyn.commands.track import scenario_from_args

    monkeypatch.chdir(tmp_path)
    args = build_parser().parse_args(["track", "ttr", "--seam", "paper", "--scenario", "ttr_disturbed"])
    assert scenario_from_args(args).title.startswith("TTR: torch payload")


def test_seams_load_by_name_from_any_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    by_name = load_weld("paper")
    assert by_name.source == str(data.path("seams", "paper"))
    assert load_weld("paper.toml").source == by_name.source
    with pytest.raises(SeamFileError) as info:
        load_weld("no_such_seam")
    message = str(info.value)
    assert message.startswith("no_such_seam: no such file and no seam of that name; seams: ")
    assert "paper" in message and "ttr_line" in message


def test_robots_load_by_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    puma = load_robot("puma560")
    assert puma.n == 6
    assert load_robot("ttr").name == "ttr"
    names = robot_names()
    assert names[:2] == ("ttr", "puma560") and "ur5" in names and "panda" in names
    with pytest.raises(DescriptionError, match="not a file and not a robot name; robot names: ttr, puma560, "):
        load_robot("no_such_robot")


def test_example_robot_data_robots_load_by_name_with_their_default_tip():
    ur5 = load_robot("ur5")
    assert ur5.n == 6 and ur5.tip == "tool0"
    panda = load_robot("panda")
    assert panda.n == 7 and panda.tip == "panda_hand_tcp", "the fingers are locked by default"
    arm_only = load_robot("panda", tip="panda_link8")
    assert arm_only.n == 7 and arm_only.tip == "panda_link8"
    assert set(EXAMPLE_ROBOT_DATA) >= {"ur5", "panda"}


def test_check_runs_robots_by_name_and_names_its_oracles(capsys):
    assert main(["check", "puma560", "--samples", "10"]) == 0
    out = capsys.readouterr().out
    assert "oracles run: pinocchio" in out, out
    assert main(["check", "ur5", "--samples", "10"]) == 0
    out = capsys.readouterr().out
    assert "oracles run: pinocchio, mujoco" in out and "ok: all" in out


def _run(cmd: list[str], cwd: Path, env: dict[str, str] | None = None, timeout: float = 900) -> str:
    res = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env, check=False)
    assert res.returncode == 0, f"{' '.join(map(str, cmd))}\n{res.stdout}\n{res.stderr}"
    return res.stdout


@pytest.mark.slow
def test_the_wheel_installs_into_a_fresh_venv_and_runs_from_another_directory(tmp_path):
    dist = tmp_path / "dist"
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "-w", str(dist), str(ROOT)], tmp_path)
    (wheel,) = dist.glob("serialdyn-*.whl")
    with zipfile.ZipFile(wheel) as zf:
        files = set(zf.namelist())
        metadata = next(zf.read(n).decode() for n in files if n.endswith(".dist-info/METADATA"))
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in files), sorted(files)
    for name in ("serialdyn/data/seams/paper.toml", "serialdyn/data/robots/puma560.toml",
                 "serialdyn/data/robots/ttr.toml", "serialdyn/data/scenarios/ttr_disturbed.toml",
                 "serialdyn/data/studies/ttr_weave_frequency.toml", "serialdyn/data/studies/ur5_placement.toml"):
        assert name in files, name
    assert any(n.startswith("serialdyn/_onestate.") and n.endswith((".so", ".pyd")) for n in files), \
        "the one-state extension is built into the wheel"
    for line in ("License-Expression: BSD-3-Clause", "Classifier: Programming Language :: Python :: 3",
                 "Provides-Extra: oracles", "Requires-Dist: pin>=3.0; extra == \"oracles\""):
        assert line in metadata, line

    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", str(venv)], tmp_path)
    python = venv / "bin" / "python"
    _run([str(python), "-m", "pip", "install", "--quiet", str(wheel)], tmp_path)
    serialdyn = str(venv / "bin" / "serialdyn")
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["MPLBACKEND"] = "Agg"

    out = _run([serialdyn, "ttr", "--out", "paper"], work, env)
    assert PAPER_F10_PEAK in out
    assert (work / "paper" / "ttr.csv").is_file() and (work / "paper" / "forces.png").is_file()

    _run([serialdyn, "weld", "ttr", "--seam", "paper", "--out", "weld"], work, env)
    summary = (work / "weld" / "summary.md").read_text()
    assert "closed form (eq. 9)" in summary
    assert (work / "weld" / "forces.csv").is_file()

    out = _run([serialdyn, "check", "puma560", "--samples", "20"], work, env)
    assert "ok: all" in out
    assert "oracles run: none" in out and "pip install 'serialdyn[oracles]'" in out, out
    assert sorted(p.name for p in work.iterdir()) == ["paper", "weld"]

    # Without numba (no jit extra) one state goes through the NumPy recursion; the extension loads.
    out = _run([str(python), "-c", "import numpy as np, serialdyn._onestate; "
                "from serialdyn.dynamics import inverse_dynamics; from serialdyn.robots import ttr_robot; "
                "print(inverse_dynamics(ttr_robot(), np.array([0.1, 0.2, 0.3]), np.zeros(3), "
                "np.array([1.0, 0.0, 0.0])).round(4))"], work, env)
    assert out.strip() == "[7.5    0.     0.2187]", out
