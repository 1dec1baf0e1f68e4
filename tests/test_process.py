"""Process metrics along a seam: heat and wire balances, the paper's travel speed, the uniform-filling
law, the deposit map against the weave's analytic time distribution, and the TTR swing on the bead."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from serialdyn.cli import main
from serialdyn.motion.seamfile import SeamFileError, load_weld, parse_weld
from serialdyn.motion.seams import ArcSeam, EllipseSeam, LineSeam
from serialdyn.motion.timelaws import PaperLaw, TravelLaw, sample_times
from serialdyn.motion.weaving import Pattern, Weave, weld_path
from serialdyn.robots.ttr import TTRParameters
from serialdyn.weld.process import (
    Process,
    deposit_map,
    hermite_quintic,
    process_metrics,
    seam_coordinates,
    uniform_filling_law,
)
from tests.helpers import RTOL_ROUNDING, assert_rel_close

EXAMPLES = Path(__file__).parents[1] / "examples" / "seams"

RTOL_UNIFORM = 1e-6
"""The uniform-filling law's deposit per length is constant to this (the issue's requirement; the
cell times come from bisection on s(t) to rounding error, so it holds with a wide margin)."""

RTOL_COUNT = 0.02
"""A deposit map counts each crossing of a cell to about 1/64 of its time (SUBSTEPS_PER_CELL): an
across profile made of many crossings matches its analytic distribution to about 2 %."""

MAG = Process.from_arc(20.0, 150.0, 0.8, wire_feed=5.0 / 60.0, wire_diameter=1e-3)


def paper_ellipse() -> tuple[EllipseSeam, PaperLaw]:
    p = TTRParameters()
    seam = EllipseSeam([0.0, p.l2 + 2 * p.r, p.l1], [0.0, -2 * p.r, 0.0], [p.r, 0.0, 0.0], 0.0, math.pi / 2)
    return seam, PaperLaw(p.T, 0.0, math.pi / 2)


def test_heat_and_wire_balance_over_the_seam_with_ramps_and_dwells():
    seam = LineSeam([0.0, 0.0, 0.0], [0.2, 0.0, 0.0])
    law = TravelLaw(seam.length, 0.01, 1.0, "quintic", dwell_start=0.5, dwell_end=0.3)
    m = process_metrics(seam, law, MAG, cells=100)
    ds = np.diff(m.s_edges)
    assert_rel_close(m.time.sum(), law.duration, RTOL_ROUNDING, "every second of the weld is in some cell")
    assert_rel_close((m.heat_input * ds).sum(), MAG.net_power * law.duration, RTOL_ROUNDING, "energy balance")
    assert_rel_close((m.deposit * ds).sum(), MAG.deposit_rate * law.duration, RTOL_ROUNDING, "wire balance")
    cruise = (m.s_edges[:-1] >= 0.005) & (m.s_edges[1:] <= seam.length - 0.005)
    assert_rel_close(m.travel_speed[cruise], np.full(cruise.sum(), 0.01), RTOL_ROUNDING, "cruise speed")
    assert_rel_close(m.heat_input[cruise], np.full(cruise.sum(), 2400.0 / 0.01), RTOL_ROUNDING, "eta U I / v")
    assert m.time[0] > 0.5 and m.time[-1] > 0.3, "the dwells go to the end cells"
    assert m.heat_uniformity.ratio > 5, "ramps and dwells load the ends"


def test_the_papers_law_changes_the_travel_speed_by_two_along_the_quarter_ellipse():
    seam, law = paper_ellipse()
    m = process_metrics(seam, law, MAG, cells=400)
    # ds/dt = |p'(theta)| 2 pi / T with |p'| from r (theta = 0) to 2r (theta = pi/2)
    w = 2 * math.pi / law.period
    theta = seam.parameter_of(m.s)
    exact = w * np.hypot(0.1 * np.cos(theta), 0.2 * np.sin(theta))
    assert_rel_close(m.travel_speed, exact, 1e-4, "cell means of the speed, second order in the cell size")
    assert m.speed_uniformity.ratio == pytest.approx(2.0, rel=2e-3)
    assert m.heat_uniformity.ratio == pytest.approx(2.0, rel=2e-3)
    assert m.deposit_uniformity.cv > 0.2


def test_the_uniform_filling_law_gives_constant_deposit_per_length():
    seam, law = paper_ellipse()
    weave = Weave(Pattern.RAISED_COSINE, 0.02, frequency=0.5)
    filling = uniform_filling_law(seam, law, weave)
    assert filling.law.duration == pytest.approx(law.duration, rel=RTOL_ROUNDING)
    m = process_metrics(seam, filling.law, MAG, cells=300)
    assert m.deposit_uniformity.ratio - 1.0 <= RTOL_UNIFORM
    assert_rel_close(m.deposit, np.full(300, m.deposit.mean()), RTOL_UNIFORM, "deposit per length")
    assert_rel_close(m.heat_input, np.full(300, m.heat_input.mean()), RTOL_UNIFORM, "heat input")
    # the weave keeps its 4 cycles over the seam, laid by length
    assert filling.weave.cycle * 4 == pytest.approx(seam.length, rel=RTOL_ROUNDING)
    assert filling.cycles_per_metre == pytest.approx(4 / seam.length, rel=RTOL_ROUNDING)


def test_hermite_quintic_reproduces_a_quintic_and_seam_coordinates_invert_offsets():
    c = np.random.default_rng(1).normal(size=(6, 3))
    def p(t, d=0):
        powers = np.arange(6)
        coef = np.array([math.perm(k, d) for k in powers]) if d else np.ones(6)
        exps = np.clip(powers - d, 0, None)
        return (coef * np.where(powers >= d, t[:, None] ** exps, 0.0)) @ c
    t = np.array([0.0, 0.4, 1.1])
    fine = np.linspace(0.0, 1.1, 57)
    assert_rel_close(hermite_quintic(t, p(t), p(t, 1), p(t, 2), fine), p(fine), 1e-13, "quintic")
    seam, _ = paper_ellipse()
    s = np.linspace(0.0, seam.length, 301)
    g = seam.at_arc_length(s)
    y = np.cross(g.tangent, [0.0, 0.0, -1.0])
    w = 0.004 * np.sin(60 * s)
    pts = g.position + w[:, None] * y + np.array([0.0, 0.0, -0.15])
    s_found, w_found = seam_coordinates(seam, pts, s + 0.002)
    assert np.abs(s_found - s).max() <= 1e-12 and np.abs(w_found - w).max() <= 1e-15


@pytest.mark.parametrize("pattern", [Pattern.SINE, Pattern.RAISED_COSINE, Pattern.ZIGZAG])
def test_the_deposit_map_across_a_line_is_the_weaves_time_distribution(pattern):
    """The fraction of time a weave spends at offsets below w: for A sin(2 pi p) it is
    1/2 + asin(w / A) / pi (the raised cosine is the same shifted by A), for a zigzag (w + A) / 2A."""
    seam = LineSeam([0.0, 0.0, 0.0], [0.1, 0.0, 0.0])
    law = TravelLaw(seam.length, 0.01)
    weave = Weave(pattern, 0.002, frequency=2.0)
    t = sample_times(law.duration, 100)
    path = weld_path(seam, law, t, weave)
    dm = deposit_map(seam, t, path.tool, path.travel.value, cells=50, cells_across=20,
                     position_at=lambda times: weld_path(seam, law, times, weave).tool.position)
    assert_rel_close(dm.time.sum(), law.duration, RTOL_ROUNDING, "time balance")
    assert dm.width == pytest.approx(0.004, rel=1e-6)
    shift = 0.002 if pattern is Pattern.RAISED_COSINE else 0.0
    w = dm.w_edges - shift
    if pattern is Pattern.ZIGZAG:
        cdf = (w + 0.002) / 0.004
    else:
        cdf = 0.5 + np.arcsin(np.clip(w / 0.002, -1, 1)) / np.pi
    expected = np.diff(cdf)
    measured = dm.time.sum(axis=0) / dm.time.sum()
    assert_rel_close(measured, expected, RTOL_COUNT, f"{pattern.value} across profile")
    if pattern is Pattern.ZIGZAG:
        assert dm.across_uniformity.cv < RTOL_COUNT
    else:
        assert dm.across_uniformity.ratio > 3, "a cosine weave dwells at its edges"
    assert dm.along_uniformity.cv < RTOL_COUNT, "constant speed, weave across only"


def test_the_ttr_swing_maps_to_l3_sin_phi_times_the_seams_turn_on_the_bead():
    """G = O3 + l3 (-sin phi32, 0, -cos phi32) (eq. 10): the swing moves G along -x0, which is across
    the ellipse by the factor 2 sin(theta) / sqrt(cos^2 + 4 sin^2) (0 at the start, 1 at pi/2) in the
    weave frame of the instant; on the bead (foot-point coordinates) the part along the seam shifts
    the offset by about kappa d^2 / 2, d the part along, kappa the seam's curvature."""
    from serialdyn.weld import weld

    spec = load_weld(EXAMPLES / "paper.toml")
    run = weld("ttr", spec)
    p = TTRParameters()
    assert run.process.bead_point == "G"
    theta = 2 * math.pi * run.motion.t / p.T
    root = np.sqrt(np.cos(theta) ** 2 + 4 * np.sin(theta) ** 2)
    swing = p.l3 * np.sin(run.motion.q[:, 2])
    d = run.tip.position_0 - run.path.seam.position
    y = np.cross(run.path.x_axis, [0.0, 0.0, -1.0])
    assert np.abs(np.einsum("ij,ij->i", d, y) - swing * 2 * np.sin(theta) / root).max() <= 1e-15
    assert np.abs(np.einsum("ij,ij->i", d, run.path.x_axis) + swing * np.cos(theta) / root).max() <= 1e-15
    _, w = seam_coordinates(spec.seam, run.tip.position_0, run.path.travel.value)
    kappa = p.r * 2 * p.r / (p.r * root) ** 3
    along = swing * np.cos(theta) / root
    # kappa d^2 / 2 to second order; the offset across and the change of curvature add under 10 % here
    assert np.all(np.abs(w - swing * 2 * np.sin(theta) / root) <= 1.1 * 0.5 * kappa * along**2 + 1e-15)
    assert run.process.deposit.width == pytest.approx(p.l3 * np.sin(2 * p.phi_star), rel=0.01)


def test_weld_reports_the_papers_process_and_the_uniform_law_fills_evenly(tmp_path, capsys):
    out = tmp_path / "paper"
    assert main(["weld", "ttr", "--seam", str(EXAMPLES / "paper.toml"), "--out", str(out), "--no-figures"]) == 0
    printed = capsys.readouterr().out
    assert re.search(r"travel speed 19\.64\.\.39\.27 mm/s \(max/min 2, CV", printed)
    summary = (out / "summary.md").read_text()
    assert "## Process along the seam" in summary and "Heat input eta U I / v: 0.06112 .. 0.1222 kJ/mm" in summary
    assert "Deposit map uniformity across the bead" in summary
    header = (out / "process.csv").read_text().splitlines()[0].split(",")
    assert header == ["s_start [m]", "s_end [m]", "time [s]", "travel_speed [m/s]", "heat_input [kJ/mm]",
                      "deposit [mm^2]"]
    out_u = tmp_path / "uniform"
    assert main(["weld", "ttr", "--seam", str(EXAMPLES / "paper.toml"), "--out", str(out_u), "--no-figures",
                 "--law", "uniform"]) == 0
    data = np.loadtxt(out_u / "process.csv", delimiter=",", skiprows=1)
    assert_rel_close(data[:, 5], np.full(data.shape[0], data[:, 5].mean()), RTOL_UNIFORM, "deposit, uniform law")
    assert_rel_close(data[:, 4], np.full(data.shape[0], data[:, 4].mean()), RTOL_UNIFORM, "heat, uniform law")
    assert "one cycle per 0.0605528 m of seam" in (out_u / "summary.md").read_text()


def test_the_uniform_law_in_a_seam_file_equals_the_option():
    text = (EXAMPLES / "paper.toml").read_text().replace('law = "paper"', 'law = "uniform"')
    spec = parse_weld(text, "paper_uniform.toml")
    assert isinstance(spec.law, TravelLaw) and spec.law.ramp_time == 0
    assert spec.law.duration == pytest.approx(8.0, rel=RTOL_ROUNDING)
    arc = ArcSeam([0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.0, 1.0], 1.0)
    assert uniform_filling_law(arc, speed=0.02).law.speed == 0.02


BAD_PROCESS = [
    ("efficiency = 1.5\nvoltage = 20\ncurrent = 150\n", 8,
     r"\[process\] efficiency: expected the arc's thermal efficiency, 0 to 1, got 1\.5"),
    ("voltage = 20\nefficiency = 0.8\n", 7, r"\[process\]: missing key 'current'"),
    ("arc_power = 3000\nvoltage = 20\ncurrent = 150\nefficiency = 0.8\n", 8,
     r"\[process\] arc_power: give either voltage and current or arc_power"),
    ("arc_power = 3000\nefficiency = 0.8\nwire_feed = 0.1\n", 10, r"\[process\] wire_feed: expected both wire_feed"),
    ("arc_power = -3\nefficiency = 0.8\n", 8,
     r"\[process\] arc_power: expected the arc power U I, W: a finite number > 0, got -3"),
    ("arc_power = 3000\nefficency = 0.8\n", 9, r"\[process\] efficency: unknown key"),
]


@pytest.mark.parametrize(("body", "line", "match"), BAD_PROCESS)
def test_bad_process_tables_name_the_line_and_what_was_expected(body, line, match):
    head = '[seam]\ntype = "line"\nstart = [0.0, 0.1, 1.0]\nend = [0.1, 0.1, 1.0]\n[time]\nspeed = 0.01\n[process]\n'
    with pytest.raises(SeamFileError, match=match) as info:
        parse_weld(head + body, "bad.toml")
    assert str(info.value).startswith(f"bad.toml:{line}: "), str(info.value)
