"""track at the edges: welds that are not a whole number of control periods long, closed loops
that diverge, and chains of 100 joints."""

from __future__ import annotations

import io
import subprocess
import sys

import numpy as np
import pytest

from serialdyn.control import DEFAULT, Actuators, Controller, Encoders, Mismatch, SeamSensor, TrackError, track
from serialdyn.motion.seamfile import parse_weld

HANG_GUARD_S = 300
"""Timeout of each command run below: not a timing assertion, only a guard against a hang."""

SHORT_LINE = '''
[seam]
type = "line"
start = [0.0, 0.1, 1.0]
end = [{length!r}, 0.1, 1.0]
[time]
law = "travel"
speed = 0.04
ramp_time = 0.1
'''

DESIGN_SETTLING_RTOL = 0.05
"""The settling time of the run against the designed one (the loop's 5 % band, as in test_control)."""


def _line(length: float) -> object:
    return parse_weld(SHORT_LINE.format(length=length), "short.toml")


def test_a_weld_of_no_whole_number_of_periods_gets_its_designed_response():
    """20.1 mm at 40 mm/s: 602 periods of 1.0008 ms, not 1 ms; the sensor still reads every 5th tick."""
    result = track("ttr", _line(0.0201))
    assert result.t.size == 603 and abs(result.dt - 1e-3) > 1e-7
    design = result.designed_settling_time
    assert abs(result.settling_time() - design) <= DESIGN_SETTLING_RTOL * design
    assert "designed settling time" in result._repr_markdown_()


STABLE_JOINT_ERROR = 1e-6
"""m or rad: joint error of a stable exact-model loop on the short line (rounding and the
plant's motion within a period, far below the 20 mm it travels)."""

EXACT = DEFAULT.replace(mismatch=Mismatch(), deviations=(), encoders=Encoders(), seam_sensor=SeamSensor(noise=0.0),
                        title="exact")


def _gains(wn: float, kind: str = "computed-torque"):
    return EXACT.replace(controller=Controller(kind, wn=wn), actuators=Actuators.ideal(3))


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning",
                            "ignore:invalid value encountered:RuntimeWarning")
def test_absurd_gains_end_in_the_divergence_message_with_the_cause_and_the_cure():
    with pytest.raises(TrackError) as info:
        track("ttr", _line(0.02), _gains(1e5))
    message = str(info.value)
    assert message.startswith("the closed loop diverged at t = ")
    assert "the joint loop as designed is unstable at this control rate: wn = 100000 rad/s, zeta = 1 at 1000 Hz " \
           "(wn T = 100)" in message
    assert "lower --wn below 1000 rad/s or raise --rate above 1e+05 Hz; no result was kept" in message
    assert "nan" not in message and "inf" not in message


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning",
                            "ignore:invalid value encountered:RuntimeWarning")
def test_the_loop_diverges_just_above_the_sampled_stability_limit_and_not_just_below():
    """Computed torque with an exact model: each joint error is the sampled double integrator of
    Controller.sampled_radius, so the simulated loop keeps its joints on the reference at 0.8 of
    Controller.largest_stable_wn and diverges, with the reason, at 1.25 of it."""
    limit = Controller().largest_stable_wn()
    result = track("ttr", _line(0.02), _gains(0.8 * limit))
    assert np.isfinite(result.q).all() and np.isfinite(result.command).all()
    assert np.abs(result.q - result.q_ref).max() < STABLE_JOINT_ERROR
    assert result.unstable_design == ""
    with pytest.raises(TrackError, match="unstable at this control rate"):
        track("ttr", _line(0.02), _gains(1.25 * limit))


def _track(tmp_path, *options) -> subprocess.CompletedProcess:
    seam = tmp_path / "short.toml"
    seam.write_text(SHORT_LINE.format(length=0.02))
    return subprocess.run([sys.executable, "-m", "serialdyn", "track", "ttr", "--seam", str(seam), *map(str, options)],
                          capture_output=True, text=True, timeout=HANG_GUARD_S)


def test_the_command_prints_the_divergence_and_writes_nothing(tmp_path):
    (tmp_path / "ideal.toml").write_text('[actuators]\nassumption = "ideal: no limit, no lag"\n')
    out = tmp_path / "out"
    proc = _track(tmp_path, "--wn", "1e5", "--scenario", tmp_path / "ideal.toml", "--out", out)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr and "Warning" not in proc.stderr
    (line,) = proc.stderr.strip().splitlines()
    assert line.startswith("serialdyn track: error: the closed loop diverged at t = ")
    assert "wn = 100000 rad/s" in line and f"Nothing was written to {out}" in line
    assert not out.exists()


def test_an_unstable_design_kept_bounded_by_saturation_finishes_with_a_warning(tmp_path):
    """The TTR robot's actuator limits (80 N, 200 N, 0.5 N m) clip the commands of wn = 1e5 rad/s:
    the run ends with finite values, and the command and the summary say the design is unstable."""
    out = tmp_path / "out"
    proc = _track(tmp_path, "--wn", "1e5", "--out", out, "--no-figures")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("warning: the joint loop as designed is unstable at this control rate: wn = 100000")
    assert "- Warning: the joint loop as designed is unstable" in (out / "summary.md").read_text()
    table = np.loadtxt(out / "track.csv", delimiter=",", skiprows=1)
    assert np.isfinite(table).all()


LONG_CHAIN_TIMEOUT_S = 600
"""pytest-timeout of a run on a long chain: a guard against a hang on a loaded machine, not a
timing assertion."""


def chain_seam(robot, seconds_of_travel: float = 0.5) -> str:
    """A short straight seam from the tip of ``robot`` at a gently bent configuration (every joint
    at 0.3 / sqrt(n) rad), which the seam file gives as the IK's start."""
    from serialdyn.dynamics.kernel import Kernel

    q0 = np.full(robot.n, 0.3 / np.sqrt(robot.n))
    tip = robot.tip_point
    start = np.asarray(Kernel(robot).point_and_jacobian(q0, tip.body, tip.position)[0])
    speed = 0.01
    end = start + speed * seconds_of_travel * np.array([0.6, 0.8, 0.0])
    return (f'title = "{robot.n}-joint chain"\n[seam]\ntype = "line"\nstart = {start.tolist()}\n'
            f'end = {end.tolist()}\n[time]\nlaw = "travel"\nspeed = {speed}\nramp = "quintic"\nramp_time = 0.1\n'
            f'[tool]\ninitial = {q0.tolist()}\n')


@pytest.fixture(scope="module")
def chain100(tmp_path_factory):
    from serialdyn.io import load_robot
    from tests.test_bad_inputs import chain_urdf

    folder = tmp_path_factory.mktemp("chain100")
    (folder / "c100.urdf").write_text(chain_urdf(100))
    (folder / "seam.toml").write_text(chain_seam(load_robot(folder / "c100.urdf")))
    return folder


@pytest.mark.timeout(LONG_CHAIN_TIMEOUT_S)
def test_track_on_a_100_joint_chain_finishes_with_its_table_summary_and_figures(chain100, tmp_path):
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "serialdyn", "track", chain100 / "c100.urdf", "--seam",
                           chain100 / "seam.toml", "--formats", "png", "--out", out], capture_output=True, text=True,
                          timeout=LONG_CHAIN_TIMEOUT_S)
    assert "Traceback" not in proc.stderr and "internal error" not in proc.stderr, proc.stderr
    assert proc.returncode == 0, proc.stderr
    written = sorted(p.name for p in out.iterdir() if not p.name.startswith("."))
    assert written == ["deviation.png", "forces.png", "path.png", "summary.md", "track.csv"]
    assert "- Robot: `c100` (100 joints: j1, j2," in (out / "summary.md").read_text()
    header = (out / "track.csv").read_text().split("\n", 1)[0].split(",")
    assert len(header) == 1 + 9 * 100 + 2 + 12
    assert "s of weld simulated in" in proc.stdout


def test_the_forces_figure_of_a_long_chain_draws_the_actuators_the_loop_drove_hardest(tmp_path):
    """20 joints: 12 panels, the actuators longest at their limit first, and the title says so."""
    from serialdyn.figures.track import FORCE_PANELS, forces_figure, shown_actuators
    from serialdyn.io import load_robot
    from tests.test_bad_inputs import chain_urdf

    (tmp_path / "c20.urdf").write_text(chain_urdf(20))
    robot = load_robot(tmp_path / "c20.urdf")
    result = track(robot, parse_weld(chain_seam(robot, 0.1), "seam.toml"), EXACT)
    shown = shown_actuators(result)
    assert len(shown) == FORCE_PANELS and shown == sorted(shown)
    at_limit = result.saturated.sum(axis=0)
    assert at_limit[shown].min() >= np.delete(at_limit, shown).max()
    fig = forces_figure(result)
    assert len(fig.axes) == FORCE_PANELS
    assert [ax.get_ylabel().split(" ")[0] for ax in fig.axes] == [robot.actuator_names[j] for j in shown]
    assert "the 12 of 20 actuators longest at their limit or furthest from the ideal (all in track.csv)" in \
        fig.get_suptitle().replace("\n", " ")


def test_the_report_of_a_chain_without_named_points_follows_its_tip(tmp_path):
    """A URDF chain with no tool link: track follows the last body's origin, named "tip", and the
    HTML report's scene finds that point again by its name."""
    from serialdyn.io import load_robot
    from tests.test_bad_inputs import chain_urdf

    (tmp_path / "c8.urdf").write_text(chain_urdf(8))
    robot = load_robot(tmp_path / "c8.urdf")
    assert robot.points == () and not robot.tip
    result = track(robot, parse_weld(chain_seam(robot, 0.1), "seam.toml"), EXACT)
    assert result.point == "tip"
    files = result.files(figures=False, html=True)
    assert {"report.html", "scene.json", "track.csv", "summary.md"} <= set(files)


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_on_a_terminal_the_loop_shows_its_ticks_and_the_weld_s_programming(monkeypatch):
    from serialdyn import progress

    err = _Terminal()
    monkeypatch.setattr(progress, "DELAY", 0.0)
    monkeypatch.setattr(progress, "_quiet", False)
    monkeypatch.delenv("SERIALDYN_QUIET", raising=False)
    monkeypatch.setattr("sys.stderr", err)
    track("ttr", _line(0.0201))
    text = err.getvalue()
    assert "closed loop:" in text and "/603 [" in text and "tick/s" in text
    assert "serialdyn: programming the weld at 1000 Hz (inverse kinematics of every tick) ..." in text


JACOBIAN_RTOL = 1e-5
"""The plant's Jacobian (forward differences of the equation of motion, then one solve) against
central differences of the right-hand side, relative to its largest entry: the forward
differences' truncation and rounding at a step of 1.5e-8."""


def test_the_plant_jacobian_is_the_derivative_of_its_right_hand_side():
    """A random 7-joint chain with viscous and Coulomb friction, a lagging actuator and a tool force."""
    from serialdyn.control.plant import Scratch, plant_jacobian, plant_rhs
    from serialdyn.dynamics.kernel import robot_tables
    from serialdyn.robots.random import random_chain

    rng = np.random.default_rng(11)
    robot = random_chain(rng, 7)
    n = robot.n
    plant = (robot_tables(robot), rng.uniform(0, 2, n), rng.uniform(0, 1, n), 1e-1, np.full(n, 1e-3))
    force, body, point = np.array([3.0, -1.0, 2.0]), n - 1, np.array([0.1, 0.0, 0.05])
    command, u0 = rng.normal(size=n), rng.normal(size=n)
    scratch = Scratch(n).arrays

    def rhs(y):
        dy = np.empty(2 * n)
        assert plant_rhs(*plant, command, u0, 2e-4, force, body, point, y, dy, *scratch)
        return dy

    y = rng.normal(size=2 * n)
    jac = plant_jacobian(plant, force, body, point, y, rhs(y)[n:], Scratch.jacobian(n))
    central = np.column_stack([(rhs(y + e) - rhs(y - e)) / 2e-6 for e in np.eye(2 * n) * 1e-6])
    assert np.abs(jac - central).max() <= JACOBIAN_RTOL * np.abs(central).max()


TRACK_INTEGRATORS_ATOL = 1e-7
"""m or rad: joint values of one closed loop integrated by Radau (with the plant's Jacobian) and by
the compiled RK4, each to its own error (rtol 1e-9 against fourth order at 1 ms)."""


def test_radau_with_the_plant_jacobian_gives_the_rk4_closed_loop():
    rk4 = track("ttr", _line(0.02))
    radau = track("ttr", _line(0.02), DEFAULT.replace(integrator="Radau"))
    assert np.abs(radau.q - rk4.q).max() <= TRACK_INTEGRATORS_ATOL


@pytest.mark.timeout(LONG_CHAIN_TIMEOUT_S)
@pytest.mark.parametrize(("options", "expected"), [
    (("--integrator", "Radau"), "integrator Radau: robot 'c100' has 100 joints; the implicit methods (Radau, BDF, "
                                "LSODA) are limited to 32 joints"),
    (("--scenario", "ttr_disturbed"), "actuator limit: expected one number or 100 (one per joint), got [80.0, "
                                      "200.0, 0.5]"),
], ids=["implicit-integrator", "three-joint-scenario"])
def test_what_a_100_joint_chain_cannot_take_is_refused_before_the_inverse_kinematics(chain100, tmp_path, options,
                                                                                    expected):
    """A clean refusal, nothing written (that it comes before the weld: the test below)."""
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "serialdyn", "track", chain100 / "c100.urdf", "--seam",
                           chain100 / "seam.toml", *options, "--out", out], capture_output=True, text=True,
                          timeout=LONG_CHAIN_TIMEOUT_S)
    assert proc.returncode == 2, proc.stderr
    (line,) = proc.stderr.strip().splitlines()
    assert expected in line and f"Nothing was written to {out}" in line
    assert not out.exists()


def test_prepare_refuses_by_the_robot_s_size_without_running_the_weld(monkeypatch):
    import serialdyn.control.tracking as tracking
    from serialdyn.robots.random import random_chain

    def no_weld(*_args, **_kwargs):
        raise AssertionError("the weld ran before the refusal")

    monkeypatch.setattr(tracking, "_weld", no_weld)
    robot = random_chain(np.random.default_rng(0), 40)
    with pytest.raises(TrackError, match=r"the implicit methods .* are limited to 32 joints"):
        tracking.prepare(robot, _line(0.02), DEFAULT.replace(integrator="BDF"))
