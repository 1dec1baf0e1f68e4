"""The figures read at any length and never overlap their own text: envelopes keep every column's
extremes, files stay small at N = 5e6, titles state the case, axes name the actuators and units,
legends sit beside the data, and a style restyles them."""

from __future__ import annotations

from dataclasses import replace
from functools import cache
from pathlib import Path
from types import SimpleNamespace

import matplotlib
import numpy as np
import pytest
from cycler import cycler
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from serialdyn.cli import main
from serialdyn.control import DEFAULT, track
from serialdyn.dynamics import JointForces
from serialdyn.figures import figure_bytes, render, track_figures, ttr_figures, weld_figures
from serialdyn.figures.check import drawn_texts, legends_over_data, overlapping_texts
from serialdyn.figures.core import PNG_DPI, columns, window
from serialdyn.figures.reduce import envelope
from serialdyn.motion.seamfile import load_weld
from serialdyn.robots import BUILTIN
from serialdyn.robots.ttr import Span, TTRParameters, ttr_robot
from serialdyn.robots.ttr.case import paper_case
from serialdyn.weld import weld
from tests.test_io_urdf import UR5, robot_data
from tests.weld_robots import ur5_like

EXAMPLES = Path(__file__).parents[1] / "examples" / "seams"
MAX_FILE_BYTES = 2 * 1024 * 1024
"""No figure file of any command may exceed 2 MB (issue 14)."""


# -- the envelope ---------------------------------------------------------------------------------

def column_extremes(x, y, cols):
    col = np.minimum(((x - x[0]) * (cols / (x[-1] - x[0]))).astype(np.int64), cols - 1)
    lo = np.full(cols, np.inf)
    hi = np.full(cols, -np.inf)
    np.minimum.at(lo, col, y)
    np.maximum.at(hi, col, y)
    return col, lo, hi


@settings(deadline=None, max_examples=60)
@given(y=arrays(np.float64, st.integers(3, 3000), elements=st.floats(-1e6, 1e6)), cols=st.integers(1, 200),
       jitter=st.booleans())
def test_the_envelope_holds_every_columns_extremes(y, cols, jitter):
    n = y.size
    x = np.sort(np.random.default_rng(n).uniform(0, 5, n)) if jitter else np.linspace(0.0, 5.0, n)
    if x[-1] <= x[0]:
        return
    xr, yr = envelope(x, y, cols)
    # Every kept point is a sample, in time order, ends included.
    assert xr[0] == x[0] and xr[-1] == x[-1] and yr[0] == y[0] and yr[-1] == y[-1]
    assert np.all(np.diff(xr) >= 0)
    if xr.size == n:
        assert np.array_equal(yr, y)
        return
    assert xr.size <= 2 * cols + 2
    col, lo, hi = column_extremes(x, y, cols)
    _, lo_r, hi_r = column_extremes(xr, yr, cols)
    present = np.isfinite(lo)
    # The drawn line reaches the smallest and the largest sample of every pixel column.
    assert np.array_equal(lo_r[present], lo[present]) and np.array_equal(hi_r[present], hi[present])
    assert np.all(y >= lo_r[col]) and np.all(y <= hi_r[col])


def test_a_single_spike_among_millions_survives():
    n = 5_000_000
    t = np.linspace(0.0, 200.0, n)
    y = np.sin(t)
    y[3_141_592] = 40.0
    y[2_718_281] = -30.0
    tr, yr = envelope(t, y, 800)
    assert yr.max() == 40.0 and yr.min() == -30.0 and tr.size <= 1602


# -- TTR ------------------------------------------------------------------------------------------

@cache
def ttr_case(span="quarter", weaving=True, samples=201, **params):
    return paper_case(TTRParameters(**params), Span(span), weaving, samples)


def synthetic_ttr_case(n: int):
    """A TTR-shaped case of ``n`` samples: noise on the weave, as a 200 s weld shows it."""
    rng = np.random.default_rng(1)
    t = np.linspace(0.0, 200.0, n)
    Q = np.column_stack([0.03 * np.sin(2 * np.pi * 0.5 * t), 0.02 * np.cos(t / 50), 0.04 * np.sin(np.pi * t) ** 2])
    Q += 1e-3 * rng.standard_normal(Q.shape)
    forces = JointForces(t, Q, "synthetic", ("lambda10", "lambda21", "phi32"))
    motion = SimpleNamespace(t=t, samples=n)

    def window_forces(lo, hi):
        s = window(t, lo, hi)
        return JointForces(t[s], Q[s], "synthetic", forces.joint_names)

    return SimpleNamespace(params=TTRParameters(), span=Span.HALF, weaving=True, motion=motion, forces=forces,
                           robot=ttr_robot(), curves=forces, samples=n, duration=float(t[-1]),
                           window_forces=window_forces)


def test_files_stay_under_2_mb_at_five_million_samples():
    case = synthetic_ttr_case(5_000_000)
    files = render(ttr_figures(case), ("png", "svg", "pdf"))
    assert len(files) == 12
    sizes = {name: len(data) for name, data in files.items()}
    assert max(sizes.values()) < MAX_FILE_BYTES, sizes


def every_line_is_reduced(fig):
    """No 2-D line of the figure holds more points than two per pixel column of the figure's width
    (the envelope is taken over the axes' width before the layout narrows it): bounded whatever N."""
    width = fig.get_figwidth() * PNG_DPI
    for ax in fig.axes:
        if ax.name == "3d":
            continue
        assert columns(ax) <= width
        for line in ax.get_lines():
            assert len(line.get_xdata()) <= 2 * width + 2, (ax.get_ylabel(), line.get_label())


@pytest.mark.parametrize("case", [
    dict(),
    dict(span="half", weaving=False),
    dict(span="half", nu=4.0, samples=4001),
], ids=["paper", "half-no-weave", "fast-weave"])
def test_ttr_figures_state_the_case_and_do_not_overlap(case):
    c = ttr_case(**case)
    figs = {name: job() for name, job in ttr_figures(c).items()}
    assert set(figs) == {"forces", "f10", "f21", "m32"}
    paper = not case
    for name, fig in figs.items():
        title = " ".join(fig.get_suptitle().split())
        assert ("Fig." in title) == (paper and name != "forces"), title
        assert f"{c.span.value} ellipse" in title and ("weaving on" if c.weaving else "weaving off") in title
        assert overlapping_texts(fig) == [], name
        assert legends_over_data(fig) == []
        every_line_is_reduced(fig)
    labels = [ax.get_ylabel() for ax in figs["forces"].axes if ax.get_ylabel()]
    assert labels == ["f10 [N]", "f21 [N]", "m32 [N m]"]
    assert "Fig. 2" in figs["f10"].get_suptitle() if paper else True
    # A weave of 4 cycles/s over 16 s merges into a band: each panel gets a detail beside it.
    assert len(figs["forces"].axes) == (6 if case.get("nu") else 3)


def test_ttr_figures_follow_the_style_in_force():
    c = ttr_case()
    with matplotlib.rc_context({"axes.prop_cycle": cycler(color=["#123456", "#654321", "#abcdef"]),
                                "font.size": 7.0}):
        fig = ttr_figures(c)["forces"]()
    assert fig.axes[0].get_lines()[0].get_color() == "#123456"
    assert fig.axes[0].yaxis.label.get_fontsize() == 7.0


def test_every_format_is_written_and_reproducible():
    fig = ttr_figures(ttr_case())["f10"]()
    for fmt, magic in (("png", b"\x89PNG"), ("svg", b"<?xml"), ("pdf", b"%PDF"), ("eps", b"%!PS")):
        data = figure_bytes(fig, fmt)
        assert data.startswith(magic)
        # PostScript files carry the time they were written.
        assert fmt == "eps" or figure_bytes(fig, fmt) == data
    with pytest.raises(ValueError, match="expected one of png, svg, pdf, eps"):
        figure_bytes(fig, "jpg")


def test_ttr_command_writes_the_formats_asked(tmp_path, capsys):
    out = tmp_path / "pdf"
    assert main(["ttr", "--out", str(out), "--samples", "41", "--formats", "png,pdf"]) == 0
    names = {p.name for p in out.iterdir()}
    assert {"f10.pdf", "f10.png", "forces.pdf"} <= names and not any(n.endswith(".svg") for n in names)
    with pytest.raises(SystemExit) as exc:
        main(["ttr", "--out", str(tmp_path / "never"), "--formats", "png,jpg"])
    assert exc.value.code == 2
    assert "'jpg' is not a figure format; expected a comma-separated list of png, svg, pdf, eps" in \
        capsys.readouterr().err
    assert not (tmp_path / "never").exists()


# -- weld -----------------------------------------------------------------------------------------

@cache
def weld_run(robot: str, seam: str, **time):
    spec = load_weld(EXAMPLES / f"{seam}.toml", {"time": {k: (v, f"--{k}") for k, v in time.items()}})
    with pytest.MonkeyPatch.context() as mp:
        mp.setitem(BUILTIN, "ur5_like", ur5_like)
        return weld(robot, spec)


WELD_FIGURES = {"joints", "forces", "power", "tip_path_3d", "diagnostics", "tip_path_plane", "process",
                "deposit_map"}
"""The weld figures: the time series, the path, and the process along the seam (its metrics and the
deposit map, from :mod:`serialdyn.weld.process`)."""

WELDS = [("ttr", "ttr_line", {}), ("ttr", "paper", {}), ("ur5_like", "line_zigzag", {"sample_rate": 50.0}),
         (str(robot_data(UR5)), "line_zigzag", {"sample_rate": 20.0})]


@pytest.mark.parametrize(("robot", "seam", "time"), WELDS, ids=["ttr-line", "ttr-paper", "ur5_like", "ur5-urdf"])
def test_weld_figures_state_the_case_name_the_actuators_and_do_not_overlap(robot, seam, time):
    run = weld_run(robot, seam, **time)
    figs = {name: job() for name, job in weld_figures(run).items() if name in WELD_FIGURES}
    assert {"joints", "forces", "power", "tip_path_3d", "diagnostics", "process", "deposit_map"} <= set(figs)
    for name, fig in figs.items():
        title = " ".join(fig.get_suptitle().split())
        assert f"robot {run.robot.name}" in title and ("weave on" if run.spec.weave else "weave off") in title
        assert "Fig." not in title
        assert overlapping_texts(fig) == [], name
        assert legends_over_data(fig) == [], name
        every_line_is_reduced(fig)
    units = {"prismatic": "N", "revolute": "N m"}
    expected = [f"{name} [{units[b.joint.value]}]" for name, b in
                zip(run.robot.actuator_names, run.robot.bodies, strict=True)]
    assert [" ".join(ax.get_ylabel().split()) for ax in figs["forces"].axes if ax.get_ylabel()] == expected


def test_the_ur5_tip_curve_is_the_torch_tip():
    run = weld_run("ur5_like", "line_zigzag", sample_rate=50.0)
    fig = weld_figures(run)["tip_path_3d"]()
    lines = {line.get_label(): line for line in fig.axes[0].get_lines()}
    torch = lines["torch tip TCP"]
    x, y, z = torch.get_data_3d()
    assert np.allclose(np.column_stack([x, y, z]), run.tracked.position_0, atol=0)
    assert "flange tool0" in lines
    # The torch tip is 0.1 m below the flange all along (the tool points down).
    fz = lines["flange tool0"].get_data_3d()[2]
    assert np.allclose(np.asarray(fz) - np.asarray(z), 0.1, atol=1e-9)


def test_a_long_weave_gets_a_detail_panel():
    run = weld_run("ur5_like", "line_zigzag", sample_rate=50.0)
    # 16 s of seam at 1.5 cycles/s: 24 cycles, more than a panel shows readably.
    figs = weld_figures(run)
    assert len(figs["forces"]().axes) == 12
    plane = figs["tip_path_plane"]()
    assert any("detail" in ax.get_title() for ax in plane.axes)


def test_weld_command_files_are_small_and_in_the_formats_asked(tmp_path, monkeypatch):
    monkeypatch.setitem(BUILTIN, "ur5_like", ur5_like)
    out = tmp_path / "ur5"
    assert main(["weld", "ur5_like", "--seam", str(EXAMPLES / "line_zigzag.toml"), "--out", str(out),
                 "--rate", "50", "--formats", "svg,pdf"]) == 0
    figures = [p for p in out.iterdir() if p.suffix in (".svg", ".pdf", ".png")]
    assert {p.suffix for p in figures} == {".svg", ".pdf"} and len(figures) == 16
    assert max(p.stat().st_size for p in figures) < MAX_FILE_BYTES


def test_weld_process_figures_stay_small_on_a_long_weld():
    # The paper's 8 s seam at 5 kHz: 40,001 samples; the process figures are drawn over cells.
    run = weld_run("ttr", "paper", sample_rate=5000.0)
    assert run.motion.samples == 40_001
    jobs = {k: v for k, v in weld_figures(run).items() if k in ("process", "deposit_map")}
    sizes = {name: len(data) for name, data in render(jobs, ("png", "svg", "pdf")).items()}
    assert len(sizes) == 6 and max(sizes.values()) < MAX_FILE_BYTES, sizes


# -- track ----------------------------------------------------------------------------------------

@cache
def track_run():
    return track("ttr", EXAMPLES / "paper.toml", DEFAULT.replace(controller=replace(DEFAULT.controller, rate=400.0)))


def synthetic_track(n: int):
    """A tracked weld of ``n`` ticks: the seam an arc of 0.3 m, the tool off it by a noisy weave of
    0.5 mm, saturation chattering on one actuator, as a long run at a high rate shows them."""
    rng = np.random.default_rng(2)
    t = np.linspace(0.0, n / 1000.0, n)
    s = np.linspace(0.0, np.pi / 2, n)
    prog = np.column_stack([0.3 * np.cos(s), 0.3 * np.sin(s), np.zeros(n)])
    normal = np.column_stack([np.cos(s), np.sin(s), np.zeros(n)])
    off = 5e-4 * np.sin(2 * np.pi * 1.5 * t) + 5e-5 * rng.standard_normal(n)
    deviation = np.column_stack([off, 1e-5 * rng.standard_normal(n)])
    command = np.column_stack([np.sin(t / 30), np.cos(t / 20), 0.1 * np.sin(t)]) + 1e-3 * rng.standard_normal((n, 3))
    saturated = np.zeros((n, 3), dtype=bool)
    saturated[:, 1] = rng.random(n) < 0.01
    return SimpleNamespace(robot=ttr_robot(), scenario=DEFAULT, point="O3", t=t, deviation=deviation,
                           designed_deviation=deviation * 0.9, shift_times=(t[-1] / 2,), command=command,
                           ideal=command * 0.98, saturated=saturated, seam_programmed=prog,
                           seam_real=prog + 2e-3 * normal, tool=prog + off[:, None] * normal, seam_normal=normal)


def every_collection_is_reduced(fig):
    """Filled areas (saturation shading) hold no more vertices than four per pixel column."""
    width = fig.get_figwidth() * PNG_DPI
    for ax in fig.axes:
        for coll in ax.collections:
            assert sum(len(p.vertices) for p in coll.get_paths()) <= 4 * width + 8, ax.get_ylabel()


def test_track_files_stay_under_2_mb_at_a_million_ticks():
    r = synthetic_track(1_000_000)
    jobs = track_figures(r)
    for name, job in jobs.items():
        fig = job()
        every_line_is_reduced(fig)
        every_collection_is_reduced(fig)
        assert overlapping_texts(fig) == [], name
    sizes = {name: len(data) for name, data in render(jobs, ("png", "svg", "pdf")).items()}
    assert len(sizes) == 9 and max(sizes.values()) < MAX_FILE_BYTES, sizes


def test_the_track_plan_keeps_the_tools_reach():
    # The plan view's tool line is reduced to each chunk's extremes: its farthest excursion from
    # the seam, along x and y, is the full series' (the sub-millimetre weave survives).
    r = synthetic_track(200_000)
    fig = track_figures(r)["path"]()
    tool = next(line for line in fig.axes[0].get_lines() if line.get_label().startswith("tool"))
    x, y = np.asarray(tool.get_xdata()), np.asarray(tool.get_ydata())
    assert x.size < 2 * fig.get_figwidth() * PNG_DPI
    assert x.max() == r.tool[:, 0].max() * 1e3 and y.min() == r.tool[:, 1].min() * 1e3


def test_track_figures_state_the_case_and_do_not_overlap():
    r = track_run()
    figs = {name: job() for name, job in track_figures(r).items()}
    assert set(figs) == {"deviation", "forces", "path"}
    for name, fig in figs.items():
        title = " ".join(fig.get_suptitle().split())
        assert "robot ttr" in title and "computed" in title and "tracked point O3" in title, title
        assert overlapping_texts(fig) == [], name
        assert legends_over_data(fig) == [], name
        every_line_is_reduced(fig)
    labels = [" ".join(ax.get_ylabel().split()) for ax in figs["forces"].axes if ax.get_ylabel()]
    assert labels == ["f10 [N]", "f21 [N]", "m32 [N m]"]


def test_drawn_texts_are_what_the_renderer_draws():
    fig = ttr_figures(ttr_case())["f10"]()
    texts = [t for t, _ in drawn_texts(fig)]
    assert "f10 [N]" in texts and "t [s]" in texts and any("Fig. 2" in t for t in texts)
    # An overlap is found: a second title on the first.
    fig.text(0.5, 0.97, fig.get_suptitle(), ha="center", va="top")
    assert overlapping_texts(fig)


def test_joint_forces_plot_names_the_actuators():
    fig = ttr_case().forces.plot()["forces"]
    assert [ax.get_ylabel() for ax in fig.axes] == ["f10 [N]", "f21 [N]", "m32 [N m]"]
    assert overlapping_texts(fig) == []
    assert set(ttr_case().plot()) == {"forces", "f10", "f21", "m32"}



def test_weld_figures_of_a_long_chain_draw_the_twelve_joints_that_matter_and_say_so(tmp_path):
    """A 20-joint chain: the forces figure has MOST_JOINTS panels (the largest peaks), the joints
    figure's legend and the powers' name as many (the largest motions and peaks), each title says
    which; laid out without a warning (warnings are errors here)."""
    from serialdyn.figures.core import MOST_JOINTS
    from serialdyn.figures.weld import forces_figure, joints_figure, power_figure
    from serialdyn.io import load_robot
    from serialdyn.weld import weld
    from tests.test_bad_inputs import chain_urdf
    from tests.test_track_robust import chain_seam

    (tmp_path / "c20.urdf").write_text(chain_urdf(20))
    robot = load_robot(tmp_path / "c20.urdf")
    (tmp_path / "seam.toml").write_text(chain_seam(robot, 0.3))
    run = weld(robot, tmp_path / "seam.toml")
    peaks = np.abs(run.forces.Q).max(axis=0)
    fig = forces_figure(run)
    drawn = [ax.get_ylabel().split(" ")[0] for ax in fig.axes if ax.get_ylabel()]
    assert len(drawn) == MOST_JOINTS
    assert min(peaks[robot.actuator_names.index(a)] for a in drawn) >= np.sort(peaks)[-MOST_JOINTS]
    assert "the 12 of 20 with the largest peaks (all in forces.csv)" in fig.get_suptitle().replace("\n", " ")
    joints = joints_figure(run)
    assert len(joints.legends[0].get_texts()) == MOST_JOINTS
    assert "the 12 of 20 with the largest motions (all in joints.csv)" in joints.get_suptitle().replace("\n", " ")
    power = power_figure(run)
    assert [t.get_text() for t in power.axes[0].get_legend().get_texts()][-1] == "total"
    assert len(power.axes[0].get_legend().get_texts()) == MOST_JOINTS + 1
    for f in (fig, joints, power):
        figure_bytes(f, "png")
        assert overlapping_texts(f) == [] and legends_over_data(f) == []
