"""``serialdyn track`` end to end, scenario files, and bad inputs with clear errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from serialdyn.cli import main
from serialdyn.control import DEFAULT, Integrator, load_scenario
from serialdyn.io.errors import DescriptionError
from serialdyn.io.output import MARKER

ROOT = Path(__file__).parents[1]
PAPER = ROOT / "examples" / "seams" / "paper.toml"
SCENARIOS = ROOT / "examples" / "scenarios"


def _table(path: Path):
    with path.open() as f:
        header = f.readline().strip().split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def test_track_the_papers_weld_writes_table_summary_and_figures(tmp_path, capsys):
    out = tmp_path / "track"
    assert main(["track", "ttr", "--seam", str(PAPER), "--out", str(out)]) == 0
    said = capsys.readouterr().out
    assert "settles in" in said and "wrote 8 files" in said
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "deviation.png", "deviation.svg", "forces.png",
                                                     "forces.svg", "path.png", "path.svg", "summary.md", "track.csv"]
    header, data = _table(out / "track.csv")
    for name in ("t [s]", "q_ref_lambda10 [m]", "q_meas_phi32 [rad]", "q_true_lambda21 [m]", "u_cmd_m32 [N m]",
                 "u_ideal_f10 [N]", "saturated_f10 [0/1]", "deviation_normal [mm]",
                 "deviation_binormal [mm]"):
        assert name in header
    assert data.shape == (8001, len(header))
    dev = data[:, header.index("deviation_normal [mm]")]
    t = data[:, 0]
    # the error jumps by the 2 mm shift at mid-weld and is gone a second later
    assert dev[np.searchsorted(t, 4.0)] == pytest.approx(-2.0, rel=0.02)
    assert np.abs(dev[t > 5.0]).max() < 0.05
    summary = (out / "summary.md").read_text()
    for text in ("RMS deviation", "peak deviation", "settling time", "time at the limit", "Energy used"):
        assert text in summary
    for png in out.glob("*.png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_options_and_scenario_file_choose_the_loop(tmp_path, capsys):
    out = tmp_path / "pid"
    args = ["track", "ttr", "--seam", str(PAPER), "--scenario", str(SCENARIOS / "ttr_disturbed.toml"),
            "--controller", "pid", "--rate", "500", "--shift", "1", "--shift-at", "3", "--mass-mismatch", "0.2",
            "--integrator", "rk4", "--substeps", "3", "--no-figures", "--out", str(out)]
    assert main(args) == 0
    summary = (out / "summary.md").read_text()
    assert "pid at 500 Hz" in summary
    assert "steps by 1 mm along its normal from t = 3 s" in summary
    assert "mass +20%" in summary
    assert "rk4, 3 steps per period" in summary
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "summary.md", "track.csv"]
    _, data = _table(out / "track.csv")
    assert data.shape[0] == 4001


def test_the_example_scenario_reads_every_key():
    sc = load_scenario(SCENARIOS / "ttr_disturbed.toml")
    assert sc.integrator is Integrator.RK4 and sc.substeps == 2
    assert sc.payload == 0.5
    assert [d.kind.value for d in sc.deviations] == ["step", "sine"]
    assert sc.tool_force.along_seam == -2.0
    assert np.allclose(sc.friction.viscous, [5.0, 5.0, 0.01])
    assert sc.encoders.resolution == 1e-6
    assert sc.seam_sensor.latency == 0.02
    assert sc.correction.time_constant == 0.15


BAD_SCENARIOS = [
    ("[controller]\ntype = \"lqr\"\n", 2, "[controller]: type: expected one of 'computed-torque', 'pd-gravity', 'pid'"),
    ("seed = 1\n[mismatch]\nmass = -2\n", 2, "[mismatch]: mismatch mass: expected a fraction > -1, got -2.0"),
    ("[seam_sensor]\nrate = 200\nlatency = \"long\"\n", 3, "[seam_sensor]: latency: expected a number"),
    ("[[deviation]]\nkind = \"step\"\n", 1, "[[deviation]] 1: missing key 'amplitude'"),
    ("[plant]\nsubsteps = 0\n", 2, "[plant]: substeps: expected a whole number >= 1"),
    ("[plant]\nintegrator = \"euler\"\n", 2, "[plant]: integrator: expected one of 'rk4'"),
    ("[friction]\nviscose = 1\n", 2, "[friction]: viscose: unknown key; expected one of: viscous, coulomb"),
    ("colour = 3\n", 1, "colour: unknown key"),
    ("[controller\n", 1, "invalid TOML"),
]


@pytest.mark.parametrize(("text", "line", "message"), BAD_SCENARIOS)
def test_bad_scenarios_are_located(tmp_path, capsys, text, line, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(DescriptionError) as info:
        load_scenario(path)
    assert str(info.value).startswith(f"{path}:{line}: ")
    assert message in str(info.value)
    out = tmp_path / "out"
    assert main(["track", "ttr", "--seam", str(PAPER), "--scenario", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"serialdyn track: error: {path}:{line}: ") and "Traceback" not in err
    assert not out.exists()


@pytest.mark.parametrize(("args", "message"), [
    (["--seam", "missing.toml"], "missing.toml"),
    (["--seam", str(PAPER), "--rate", "0"], "controller rate: expected a number > 0"),
    (["--seam", str(PAPER), "--rate", "300"], "seam sensor rate 200 Hz: expected the control rate (300 Hz) divided"),
    (["--seam", str(PAPER), "--wn", "-1"], "controller wn: expected a number > 0"),
    (["--seam", str(PAPER), "--substeps", "0"], "substeps: expected a whole number >= 1"),
    (["--seam", str(PAPER), "--point", "Z9"], "Z9"),
])
def test_bad_options_fail_clearly_and_write_nothing(tmp_path, capsys, args, message):
    out = tmp_path / "out"
    assert main(["track", "ttr", *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("serialdyn track: error: ") and message in err and "Traceback" not in err
    assert not out.exists()


def test_the_default_scenario_is_the_documented_one():
    assert DEFAULT.controller.rate == 1000.0
    assert DEFAULT.mismatch.mass == 0.1
    (shift,) = DEFAULT.deviations
    assert (shift.kind.value, shift.amplitude, shift.start, shift.direction.value) == ("step", 0.002, None, "normal")
