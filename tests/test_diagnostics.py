"""Diagnostics: seeded discontinuities are found with their size; limits; manipulability."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from serialdyn.diagnostics import (
    Channel,
    Event,
    continuity,
    joint_limits,
    manipulability,
    weld_events,
)
from serialdyn.model import Body, JointType, Robot
from serialdyn.motion import Motion
from serialdyn.motion.seamfile import load_weld, parse_weld
from serialdyn.robots.ttr import TTRParameters
from serialdyn.weld import weld
from tests.helpers import RTOL_ROUNDING

PAPER = TTRParameters()

TTR_TIME = """
[time]
law = "travel"
speed = 0.02
ramp = "{ramp}"
ramp_time = {ramp_time}
"""


def ttr_run(seam: str, ramp: str = "quintic", ramp_time: float = 1.0, weave: str = "", rate: float = 50):
    text = seam + TTR_TIME.format(ramp=ramp, ramp_time=ramp_time) + f"sample_rate = {rate}\n" + weave
    return weld("ttr", parse_weld(text, "test.toml"))


def steps_at(run, kind: str, channel: str, order: int):
    return {s.component: s for s in run.continuity.of(channel, order, kind)}


def test_the_papers_weave_steps_m32_at_the_start():
    from pathlib import Path

    text = (Path(__file__).parents[1] / "examples" / "seams" / "paper.toml").read_text()
    run = weld("ttr", parse_weld(text, "paper.toml"))
    start = run.continuity.of(kind="start")
    assert start, "the paper's motion starts on the move"
    w = 2 * math.pi * PAPER.nu
    ddphi0 = PAPER.phi_star * w**2
    weave = steps_at(run, "start", "weave", 2)["weave"]
    assert weave.size == pytest.approx(ddphi0, rel=RTOL_ROUNDING)
    assert steps_at(run, "start", "joints", 2)["phi32"].size == pytest.approx(ddphi0, rel=RTOL_ROUNDING)
    forces = steps_at(run, "start", "forces", 0)
    half = 0.5 * PAPER.m3 * PAPER.l3
    # at t = 0: phi32 = dphi32 = 0, d2lambda10 = 0, d2lambda21 = 2 r (2 pi / T)^2 (eq. 8)
    assert forces["m32"].size == pytest.approx(PAPER.J3 * ddphi0, rel=1e-12)
    assert forces["f10"].size == pytest.approx(half * ddphi0, rel=1e-12)
    ddl21 = 2 * PAPER.r * (2 * math.pi / PAPER.T) ** 2
    assert forces["f21"].size == pytest.approx((PAPER.m2 + PAPER.m3) * ddl21, rel=1e-12)
    assert steps_at(run, "start", "tool point", 1)["x"].size == pytest.approx(PAPER.r * 2 * math.pi / PAPER.T)
    assert "ramp_in" in " ".join(run.advice())


def test_a_ramped_in_weave_on_a_smooth_travel_law_has_no_step_anywhere():
    weave = """
[weave]
pattern = "raised-cosine"
joint = "phi32"
amplitude = 0.02
frequency = 0.5
ramp_in = 2.0
ramp_out = 2.0
"""
    run = ttr_run('[seam]\ntype = "line"\nstart = [0.0, 0.1, 1.0]\nend = [0.1, 0.25, 1.0]\n', weave=weave)
    assert run.continuity.smooth, [s.what for s in run.continuity.steps]
    kinds = {e.kind for e in run.continuity.events}
    assert {"start", "end", "time law", "weave ramp"} <= kinds


def test_a_sharp_corner_steps_the_joint_rates_by_the_change_of_direction():
    seam = '[seam]\ntype = "polyline"\npoints = [[0.0, 0.1, 1.0], [0.05, 0.1, 1.0], [0.05, 0.15, 1.0]]\nradius = 0\n'
    run = ttr_run(seam)
    (join,) = [e for e in run.continuity.events if e.kind == "seam join"]
    # the 1 s quintic ramp covers v t / 2 = 0.01 m, the remaining 0.04 m to the corner take 2 s
    assert join.t == pytest.approx(3.0, rel=1e-12)
    rates = steps_at(run, "seam join", "joints", 1)
    # from +x0 to +y0 at 0.02 m/s: dlambda10 drops by v, dlambda21 rises by v (eq. 9)
    assert rates["lambda10"].left == pytest.approx(0.02, rel=1e-12) and rates["lambda10"].right == pytest.approx(0.0)
    assert rates["lambda21"].size == pytest.approx(0.02, rel=1e-12)
    assert steps_at(run, "seam join", "seam point", 1)["x"].size == pytest.approx(0.02, rel=1e-12)
    assert any("sharp corners" in a for a in run.advice())


def test_a_line_to_arc_join_steps_the_acceleration_by_v2_over_r():
    radius = 0.02
    seam = ('[seam]\ntype = "polyline"\npoints = [[0.0, 0.1, 1.0], [0.06, 0.1, 1.0], [0.06, 0.16, 1.0]]\n'
            f"radius = {radius}\n")
    run = ttr_run(seam)
    joins = [e for e in run.continuity.events if e.kind == "seam join"]
    assert len(joins) == 2
    for step in run.continuity.of("seam point", 2, "seam join"):
        assert step.size == pytest.approx(0.02**2 / radius, rel=1e-9)
    assert not run.continuity.of("seam point", 1, "seam join"), "the rounded corner is tangent continuous"


def test_linear_ramps_step_the_acceleration_at_their_ends():
    seam = '[seam]\ntype = "line"\nstart = [0.0, 0.1, 1.0]\nend = [0.1, 0.1, 1.0]\n'
    run = ttr_run(seam, ramp="linear", ramp_time=0.8)
    law_steps = run.continuity.of("joints", 2, "time law")
    assert len(law_steps) == 2
    for s in law_steps:
        assert s.component == "lambda10" and s.size == pytest.approx(0.02 / 0.8, rel=1e-12)
    assert steps_at(run, "start", "joints", 2)["lambda10"].size == pytest.approx(0.02 / 0.8, rel=1e-12)
    quintic = ttr_run(seam, ramp="quintic", ramp_time=0.8)
    assert quintic.continuity.smooth


def test_continuity_finds_a_seeded_step_and_ignores_rounding():
    events = (Event(0.0, "start", "start"), Event(1.0, "join", "seam join"), Event(2.0, "end", "end"))
    rng = np.random.default_rng(0)
    left = rng.normal(size=(3, 2))
    right = left * (1 + 1e-15 * rng.normal(size=(3, 2)))
    right[1, 1] += 1e-3
    ch = Channel("q", ("a", "b"), (("m", "m"),), (left,), (right,), (np.array([1.0, 1.0]),))
    report = continuity(events, [ch])
    assert len(report.steps) == 1
    (s,) = report.steps
    assert (s.event, s.component, s.order) == ("join", "b", 0)
    assert s.size == pytest.approx(1e-3, rel=1e-9)


def test_manipulability_is_the_product_of_singular_values():
    rng = np.random.default_rng(1)
    wide = rng.normal(size=(5, 3, 6))
    m = manipulability(wide, np.arange(5.0))
    assert np.allclose(m.value, np.sqrt(np.linalg.det(wide @ np.swapaxes(wide, 1, 2))), rtol=1e-12)
    tall = rng.normal(size=(5, 3, 2))
    m = manipulability(tall, np.arange(5.0))
    assert np.allclose(m.value, np.sqrt(np.linalg.det(np.swapaxes(tall, 1, 2) @ tall)), rtol=1e-12)


def test_the_ttr_tip_is_singular_whenever_the_arm_hangs_vertically():
    from pathlib import Path

    text = (Path(__file__).parents[1] / "examples" / "seams" / "paper.toml").read_text()
    run = weld("ttr", parse_weld(text, "paper.toml"))
    runs = run.tip_jacobian.singular.intervals
    # phi32 = phi* (1 - cos 2 pi nu t) = 0 at t = 0, 2, 4, 6, 8 s (erratum 4: det J = -l3 sin phi32)
    assert [a for a, _, _ in runs] == pytest.approx([0.0, 2.0, 4.0, 6.0, 8.0])
    assert not run.task.singular.singular.any(), "the closed form follows O3, never singular"


def test_joint_limits_report_the_first_violation():
    robot = Robot("r", (Body("b", JointType.PRISMATIC, mass=1.0, q_min=-1.0, q_max=0.5, dq_max=2.0,
                             effort_max=100.0),))
    t = np.linspace(0.0, 1.0, 11)
    q = t[:, None] * 0.8
    report = joint_limits(robot, Motion(t, q, np.full_like(q, 0.8), np.zeros_like(q)), np.full_like(q, 5.0))
    (lim,) = report.joints
    assert not report.ok and lim.first_violation == pytest.approx(0.7)
    assert lim.stroke == pytest.approx(0.8) and lim.dq_peak == pytest.approx(0.8) and lim.effort_peak == 5.0


def test_results_are_frozen():
    report = continuity((Event(0.0, "start", "start"),), [])
    with pytest.raises(dataclasses.FrozenInstanceError):
        report.rtol = 1.0


@pytest.mark.parametrize("name", ["line_zigzag", "corner", "paper"])
def test_weld_events_take_the_weave_of_a_seam_file_as_loaded(name):
    spec = load_weld(name)
    from_spec = weld_events(spec.seam, spec.law, spec.weave)
    assert from_spec == weld_events(spec.seam, spec.law, spec.weave.weave)
    times = [e.t for e in from_spec]
    assert times == sorted(times) and times[0] == 0.0 and times[-1] == pytest.approx(spec.law.duration)
    if spec.weave.weave.pattern.value != "raised-cosine":
        assert any(e.kind == "weave" for e in from_spec), "a zigzag or trapezoid has edges"
