"""track at the edges: welds that are not a whole number of control periods long, closed loops
that diverge, and chains of 100 joints."""

from __future__ import annotations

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
