"""Study files, designs and the evaluation of one variant (serialdyn.studies), in this process."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

from serialdyn.dynamics import inverse_dynamics
from serialdyn.kinematics import point_kinematics
from serialdyn.motion import Motion
from serialdyn.robots.ttr import TTRParameters, ttr_robot
from serialdyn.studies import StudyError, parse_study, sweep, variant_values
from serialdyn.studies.design import count
from serialdyn.studies.variant import add_point_mass, base_rotation, place, scale_body
from tests.helpers import RTOL_ROUNDING, assert_rel_close

EXAMPLES = Path(__file__).parents[1] / "examples"
TTR_LINE = EXAMPLES / "seams" / "ttr_line.toml"

RTOL_IK = 1e-9
"""Numerical inverse kinematics (Newton to 1e-12 of the problem's size) against the closed form (eq. 9):
forces through ddq = J^+ (a - dJ dq) agree to a few hundred times that."""


def write(tmp_path: Path, text: str, name: str = "study.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def random_motion(robot, samples: int = 7, seed: int = 3) -> Motion:
    rng = np.random.default_rng(seed)
    shape = (samples, robot.n)
    return Motion(np.linspace(0.0, 1.0, samples), rng.uniform(-1, 1, shape), rng.uniform(-1, 1, shape),
                  rng.uniform(-1, 1, shape))


# -- study files --------------------------------------------------------------------------------------

BAD_STUDIES = [
    ("[variables]\nbase.q = [1.0]\n", 2, "variables.base.q: unknown variable; the base placement is base.x"),
    ("[variables]\nspeed = [1.0]\n", 2, "variables.speed: unknown variable; expected one of base.x"),
    ("[variables]\nweave.colour = [1.0]\n", 2, "variables.weave.colour: unknown variable; expected one of "
                                               "weave.amplitude"),
    ("[variables]\nbase.x = { min = 0.1, max = 0.1, num = 3 }\n", 2,
     "variables.base.x: empty range: min = 0.1 is not below max = 0.1"),
    ("[variables]\nbase.x = { min = 0.2, max = 0.1, num = 3 }\n", 2,
     "variables.base.x: empty range: min = 0.2 is not below max = 0.1"),
    ("\n[variables]\nbase.y = []\n", 3, "variables.base.y: empty list of values"),
    ("[variables]\nbase.x = { min = 0.0, max = 0.1 }\n", 2, "variables.base.x: a range on a grid design needs 'num'"),
    ("[variables]\nbase.x = { min = 0.0, max = 0.1, num = 1 }\n", 2, "variables.base.x.num: expected a whole "
                                                                     "number >= 2, got 1"),
    ("[design]\ntype = \"lhs\"\nsamples = 4\n[variables]\nbase.x = { min = 0.0, max = 0.1, num = 3 }\n", 5,
     "variables.base.x.num: 'num' applies to grid designs"),
    ("[design]\ntype = \"sobol\"\n[variables]\nbase.x = [0.0]\n", 2, "design.type: expected one of grid, random, lhs"),
    ("[design]\ntype = \"random\"\n[variables]\nbase.x = [0.0]\n", 1, "design: a random design needs 'samples'"),
    ("[variables]\nweave.pattern = [\"zigzag\", \"wobble\"]\n", 2, "variables.weave.pattern: expected values among"),
    ("[variables]\nmass_scale.arm = [1.0, 0.0]\n", 2, "variables.mass_scale.arm: expected values > 0, got 0"),
    ("[variables]\nbase.x = [0.0, 0.0]\n", 2, "variables.base.x: a value is listed twice"),
    ("[variables]\nweave.frequency = [1.0]\nweave.cycle = [0.01]\n", 3,
     "variables.weave.cycle: weave.frequency and weave.cycle set the same thing"),
    ("[variables]\nbase.x = [0.0]\n[constraints]\nreached = { min = 1.0, max = 0.5 }\n", 4,
     "constraints.reached: infeasible constraint: min = 1 is above max = 0.5"),
    ("[variables]\nbase.x = [0.0]\n[constraints]\nreached = { at_least = 1.0 }\n", 4,
     "constraints.reached.at_least: unknown key; a constraint has min, max or both"),
    ("[variables]\nbase.x = [0.0]\n[objectives]\nenergy = \"least\"\n", 4,
     "objectives.energy: expected \"min\" or \"max\", got the string 'least'"),
    ("[variables]\nbase.x = [0.0]\n[figures]\nmap = [\"base.x\", \"base.z\"]\n", 4,
     "figures.map: 'base.z' is not a numeric variable of the study"),
    ("[variables]\nbase.x = [0.0]\nbogus = 1\n", 3, "variables.bogus: unknown variable"),
    ("title = \"t\"\nvariable = 1\n", 2, "variable: unknown key; expected one of title, design, variables"),
    ("title = \"t\"\n", None, "missing [variables]"),
    ("[variables\n", 1, "invalid TOML"),
]


@pytest.mark.parametrize(("text", "line", "message"), BAD_STUDIES, ids=[m[:40] for _, _, m in BAD_STUDIES])
def test_bad_study_files_name_the_file_the_line_and_the_key(tmp_path, text, line, message):
    path = write(tmp_path, text)
    where = re.escape(f"{path}:{line}: " if line is not None else f"{path}: ")
    with pytest.raises(StudyError, match=where + ".*" + re.escape(message)):
        sweep("ttr", TTR_LINE, path, workers=0)


BAD_FOR_THE_ROBOT = [
    ("[variables]\nmass_scale.forearm = [1.0]\n", 2, "variables.mass_scale.forearm: robot 'ttr' has no body "
                                                     "'forearm'; its bodies: bar, slide, arm"),
    ("[variables]\nttr.l9 = [1.0]\n", 2, "variables.ttr.l9: unknown TTR parameter 'l9'"),
    ("[variables]\nbase.x = [0.0]\n[objectives]\npeak.q2 = \"min\"\n", 4,
     "objectives.peak.q2: unknown metric; expected one of reached"),
    ("[variables]\nbase.x = [0.0]\n[constraints]\nreached = { min = 1.5 }\n", 4,
     "constraints.reached: min = 1.5 can never hold: reached lies in [0, 1]"),
    ("[variables]\nbase.x = [0.0]\n[constraints]\nenergy = { max = -1 }\n", 4,
     "constraints.energy: max = -1 can never hold: energy lies in [0, inf]"),
    ("[variables]\nbase.x = [0.0]\n[payload]\npoint = \"torch\"\n", 4,
     "payload.point: robot 'ttr' has no point 'torch'"),
    ("[variables]\nttr.l3 = [0.15, -0.1]\n", None,
     "variables ttr.l3 = -0.1: parameter l3: expected a finite value > 0"),
]


@pytest.mark.parametrize(("text", "line", "message"), BAD_FOR_THE_ROBOT, ids=[m[:40] for _, _, m in BAD_FOR_THE_ROBOT])
def test_names_the_robot_lacks_are_errors_at_the_study_files_key(tmp_path, text, line, message):
    path = write(tmp_path, text)
    where = re.escape(f"{path}:{line}: " if line is not None else f"{path}: ")
    with pytest.raises(StudyError, match=where + re.escape(message)):
        sweep("ttr", TTR_LINE, path, workers=0)


def test_ttr_parameters_need_the_ttr_robot(tmp_path):
    path = write(tmp_path, "[variables]\nttr.m3 = [1.0]\n")
    with pytest.raises(StudyError, match=re.escape(f"{path}:2: variables.ttr.m3: ttr.* variables rebuild the "
                                                   "built-in TTR robot; the robot is 'puma560'")):
        sweep(str(EXAMPLES / "robots" / "puma560.toml"), TTR_LINE, path, workers=0)


def test_a_seam_value_the_seam_file_refuses_names_the_study_key(tmp_path):
    path = write(tmp_path, "[variables]\nweave.pattern = [\"sine\", \"circular\"]\n")
    with pytest.raises(StudyError, match=re.escape(f"{path}:2: variables.weave.pattern = 'circular'")):
        sweep("ttr", TTR_LINE, path, workers=0)


# -- designs --------------------------------------------------------------------------------------------

def test_a_grid_takes_every_combination_the_last_variable_fastest():
    study = parse_study("[variables]\nbase.x = { min = 0.0, max = 0.1, num = 3 }\nweave.pattern = [\"sine\", "
                        "\"zigzag\"]\n")
    values = variant_values(study)
    assert count(study) == len(values) == 6
    assert [v["base.x"] for v in values] == [0.0, 0.0, 0.05, 0.05, 0.1, 0.1]
    assert [v["weave.pattern"] for v in values] == ["sine", "zigzag"] * 3


@pytest.mark.parametrize("kind", ["random", "lhs"])
def test_seeded_designs_repeat_and_stay_in_range(kind):
    text = (f"[design]\ntype = \"{kind}\"\nsamples = 40\nseed = 7\n[variables]\nbase.x = {{ min = -0.1, max = 0.3 }}"
            "\nweave.pattern = [\"sine\", \"zigzag\", \"triangular\"]\n")
    a, b = variant_values(parse_study(text)), variant_values(parse_study(text))
    assert a == b
    other = variant_values(parse_study(text.replace("seed = 7", "seed = 8")))
    assert a != other
    x = np.array([v["base.x"] for v in a])
    assert x.min() >= -0.1 and x.max() < 0.3
    assert {v["weave.pattern"] for v in a} == {"sine", "zigzag", "triangular"}


def test_a_latin_hypercube_puts_one_variant_in_each_slice_of_every_range():
    n = 25
    study = parse_study(f"[design]\ntype = \"lhs\"\nsamples = {n}\nseed = 1\n[variables]\n"
                        "base.x = { min = -0.1, max = 0.4 }\nbase.y = { min = 2.0, max = 3.0 }\n")
    values = variant_values(study)
    for name, lo, hi in (("base.x", -0.1, 0.4), ("base.y", 2.0, 3.0)):
        u = (np.array([v[name] for v in values]) - lo) / (hi - lo)
        assert sorted(np.floor(u * n).astype(int)) == list(range(n))


# -- one variant ------------------------------------------------------------------------------------------

def test_placing_the_base_moves_and_turns_every_point_of_the_robot():
    robot = ttr_robot()
    motion = random_motion(robot)
    t, yaw = np.array([0.3, -0.2, 0.1]), 0.7
    placed = place(robot, t, yaw)
    rot = base_rotation(yaw)
    for name in ("G", "C"):
        a = point_kinematics(robot, motion, name)
        b = point_kinematics(placed, motion, name)
        assert_rel_close(b.position_0, a.position_0 @ rot.T + t, RTOL_ROUNDING, f"{name}: position")
        assert_rel_close(b.acceleration_0, a.acceleration_0 @ rot.T, RTOL_ROUNDING, f"{name}: acceleration")
    # Turned about the vertical, gravity is the same: so are the forces.
    assert_rel_close(inverse_dynamics(placed, motion).Q, inverse_dynamics(robot, motion).Q, RTOL_ROUNDING,
                     "forces of the placed robot")


def test_a_payload_adds_the_forces_of_its_point_mass_alone():
    """The forces are linear in the inertial parameters: Q(robot + payload) = Q(robot) + Q(payload only)."""
    robot = ttr_robot()
    motion = random_motion(robot)
    p, m = np.array([0.01, -0.15, 0.02]), 1.7
    bodies = list(robot.bodies)
    bodies[2] = add_point_mass(bodies[2], m, p)
    loaded = dataclasses.replace(robot, bodies=tuple(bodies))
    massless = [dataclasses.replace(b, mass=0.0, com=np.zeros(3), inertia=np.zeros((3, 3))) for b in robot.bodies]
    massless[2] = add_point_mass(massless[2], m, p)
    alone = dataclasses.replace(robot, bodies=tuple(massless))
    expected = inverse_dynamics(robot, motion).Q + inverse_dynamics(alone, motion).Q
    assert_rel_close(inverse_dynamics(loaded, motion).Q, expected, RTOL_ROUNDING, "forces with the payload")


def test_scaling_every_body_scales_every_force():
    robot = ttr_robot()
    motion = random_motion(robot)
    heavy = dataclasses.replace(robot, bodies=tuple(scale_body(b, mass=2.5) for b in robot.bodies))
    assert_rel_close(inverse_dynamics(heavy, motion).Q, 2.5 * inverse_dynamics(robot, motion).Q, RTOL_ROUNDING,
                     "forces of the bodies 2.5 times as dense")
    arm = scale_body(robot.bodies[2], inertia=3.0)
    assert arm.mass == robot.bodies[2].mass
    assert_rel_close(arm.inertia_com, 3.0 * robot.bodies[2].inertia_com, RTOL_ROUNDING, "inertia about C")


def test_study_values_reach_the_weld(tmp_path):
    """A heavier arm scales the weave's torque m32 (inertia and gravity of the arm alone); a shifted base
    changes no force of the prismatic TTR robot; a base out of the seam's height cannot follow it."""
    path = write(tmp_path, "[variables]\nttr.m3 = [1.5, 3.0]\nbase.x = [0.0, 0.05]\n[weld]\nsample_rate = 10\n")
    result = sweep("ttr", TTR_LINE, path, workers=0)
    c = result.columns
    assert c["variant"].tolist() == [0, 1, 2, 3]
    assert c["reachable"].all()
    assert_rel_close(c["peak.m32"][2], 2 * c["peak.m32"][0], RTOL_ROUNDING, "m32 of an arm twice as heavy")
    assert_rel_close(c["peak.f10"][1], c["peak.f10"][0], RTOL_IK, "f10 with the base moved along x0")
    assert_rel_close(c["rms.m32"][1], c["rms.m32"][0], RTOL_IK, "m32 with the base moved along x0")

    low = write(tmp_path, "[variables]\nbase.z = [0.0, 0.3]\n[weld]\nsample_rate = 10\n", "low.toml")
    c = sweep("ttr", TTR_LINE, low, workers=0).columns
    assert c["reachable"].tolist() == [True, False]
    assert c["failure"].tolist() == ["", "unreachable"]
    assert c["reached"].tolist() == [1.0, 0.0]
    assert np.isnan(c["peak.m32"][1]) and np.isfinite(c["peak.m32"][0])


def test_the_weave_frequency_of_the_study_replaces_the_seam_files(tmp_path):
    """The paper's closed form (eq. 20-21) of m32 along the seam file's weld with the study's frequency."""
    from serialdyn.robots.ttr import ttr_closed_form_forces
    from serialdyn.weld import weld

    path = write(tmp_path, "[variables]\nweave.frequency = [0.5, 1.25]\n[weld]\nsample_rate = 10\n")
    c = sweep(TTRParameters(m3=2.0), TTR_LINE, path, workers=0).columns
    for row, nu in enumerate((0.5, 1.25)):
        run = weld(ttr_robot(TTRParameters(m3=2.0)), TTR_LINE, weave={"frequency": nu, "cycle": None},
                   time={"sample_rate": 10})
        m32 = ttr_closed_form_forces(TTRParameters(m3=2.0), run.motion).Q[:, 2]
        assert_rel_close(c["peak.m32"][row], np.abs(m32).max(), RTOL_ROUNDING, f"peak m32 at {nu} Hz")


def test_progress_shows_on_a_terminal_only(tmp_path, capsys):
    path = write(tmp_path, "[variables]\nttr.m3 = [1.5, 2.0, 2.5]\n[weld]\nsample_rate = 5\n")
    sweep("ttr", TTR_LINE, path, workers=0, progress=True)
    err = capsys.readouterr().err
    assert "3/3" in err and "variant" in err
    sweep("ttr", TTR_LINE, path, workers=0)
    assert capsys.readouterr().err == "", "stderr is not a terminal under pytest: no bar"


@pytest.mark.parametrize("path", sorted((EXAMPLES / "studies").glob("*.toml")), ids=lambda p: p.name)
def test_every_example_study_file_is_valid(path):
    from serialdyn.studies import load_study

    study = load_study(path)
    assert study.variables and study.objectives


def test_the_ttr_example_study_finds_the_weave_frequency_of_least_torque(tmp_path):
    """At the weave's edge (phi32 = 2 phi*) the arm's inertial torque J3 ddphi32 = -J3 phi* w^2 opposes
    gravity's m3 g l3/2 sin(phi32); at its middle it adds to nothing: so the peak of m32 first falls with
    the frequency, then grows (eq. 21)."""
    result = sweep("ttr", TTR_LINE, EXAMPLES / "studies" / "ttr_weave_frequency.toml", workers=0)
    c = result.columns
    assert result.variants == 24 and c["reachable"].all()
    row = result.best()["peak.m32"]
    assert c["ttr.m3"][row] == 1.5, "the lighter arm needs less torque"
    peak = c["peak.m32"][c["ttr.m3"] == 1.5]
    assert 0 < np.argmin(peak) < peak.size - 1, "m32 has a minimum inside the frequency range"
    assert "SweepResult('TTR weave frequency and arm mass': 24 variants, 24 reachable, 24 feasible" in repr(result)
    assert result._repr_markdown_().startswith("# Sweep: TTR weave frequency and arm mass")
    assert set(result.plot()) == {"pareto", "map"}
    written = result.write(tmp_path / "out", weld_figures=False)
    names = {p.name for p in written}
    assert {"results.parquet", "results.csv", "best.csv", "summary.md", "pareto.png", "map.svg", "forces.csv",
            "variant.json"} <= names
    header = (tmp_path / "out" / "results.csv").read_text().splitlines()[0]
    assert '"weave.frequency [1/s]","ttr.m3 [kg]","reachable","failure","samples","reached"' in header
    assert '"peak.m32 [N m]"' in header


def test_the_command_weld_confirms_the_best_variant_from_its_exported_files(tmp_path, capsys):
    """The best pose, payload and heavier forearm written as a robot and a seam file: ``serialdyn weld``
    on them gives the forces of the variant's row bit for bit (repr round-trips every float)."""
    from serialdyn.cli import main
    from tests.test_sweep_dask import SHORT_SEAM
    from tests.weld_robots import ur5_like

    seam = write(tmp_path, SHORT_SEAM, "seam.toml")
    study = write(tmp_path, "[variables]\nbase.x = [0.0, 0.1]\nbase.yaw = [0.0, 0.3]\npayload.mass = [1.5]\n"
                            "mass_scale.link3 = [1.2]\n[objectives]\npeak.q2 = \"min\"\n[constraints]\n"
                            "reached = { min = 1.0 }\n")
    result = sweep(ur5_like(), seam, study, workers=0)
    result.write(tmp_path / "out", weld_figures=False)
    row = result.best_row()
    best = tmp_path / "out" / "best"
    assert (best / "robot.toml").exists() and (best / "seam.toml").exists()
    assert main(["weld", str(best / "robot.toml"), "--seam", str(best / "seam.toml"), "--out", str(tmp_path / "w"),
                 "--no-figures"]) == 0
    header = (tmp_path / "w" / "forces.csv").read_text().splitlines()[0].split(",")
    forces = np.loadtxt(tmp_path / "w" / "forces.csv", delimiter=",", skiprows=1)
    c = result.columns
    for j in range(6):
        assert header[1 + j] == f"q{j + 1} [N m]"
        assert np.abs(forces[:, 1 + j]).max() == c[f"peak.q{j + 1}"][row], f"peak of q{j + 1}, bit for bit"
    summary = (tmp_path / "out" / "summary.md").read_text()
    assert "gives its row of the table bit for bit" in summary
    assert f"serialdyn weld {Path('best') / 'robot.toml'} --seam {Path('best') / 'seam.toml'}" in summary
    assert result.values(row)["base.yaw"] in (0.0, 0.3)


def test_a_latin_hypercube_study_maps_its_scattered_variants(tmp_path):
    path = write(tmp_path, "[design]\ntype = \"lhs\"\nsamples = 6\nseed = 2\n[variables]\n"
                           "base.x = { min = -0.05, max = 0.05 }\nbase.y = { min = -0.05, max = 0.05 }\n"
                           "[weld]\nsample_rate = 5\n[objectives]\npeak.f10 = \"min\"\n")
    result = sweep("ttr", TTR_LINE, path, workers=0)
    c = result.columns
    assert c["reachable"].all(), "the prismatic joints follow the seam from anywhere in the plane"
    reach, peak = result.maps()
    assert not reach.gridded and np.array_equal(reach.x, c["base.x"]) and np.array_equal(reach.y, c["base.y"])
    assert np.array_equal(peak.value, c["peak.f10"])
    assert set(result.plot()) == {"map"}, "one objective: no Pareto front"


def test_the_guides_study_file_and_python_run_as_written(monkeypatch):
    text = (EXAMPLES.parent / "docs" / "sweeps.md").read_text()
    toml = re.search(r"## The study file\n\n```toml\n(.*?)```", text, re.S).group(1)
    study = parse_study(toml, "docs/sweeps.md")
    assert study.names == ("base.x", "base.y", "weave.pattern") and count(study) == 54
    monkeypatch.chdir(EXAMPLES.parent)
    for code in re.findall(r"```python\n(.*?)```", text, re.S):
        if "dask_jobqueue" not in code:
            exec(compile(code, "docs/sweeps.md", "exec"), {})


def test_the_study_figures_keep_their_texts_apart_and_their_legends_off_the_data():
    from serialdyn.figures.check import legends_over_data, overlapping_texts

    result = sweep("ttr", TTR_LINE, EXAMPLES / "studies" / "ttr_weave_frequency.toml", workers=0)
    figures = result.plot()
    assert set(figures) == {"pareto", "map"}
    for name, fig in figures.items():
        assert overlapping_texts(fig) == [], name
        assert legends_over_data(fig) == [], name
