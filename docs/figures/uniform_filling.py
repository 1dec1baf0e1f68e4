"""The tables and figures of the "Filling the bead" section of docs/welding.md.

    .venv/bin/python docs/figures/uniform_filling.py

prints the two tables and writes ``uniform_filling.png``, ``deposit_paper.png``,
``deposit_uniform.png`` and ``deposit_patterns.png`` next to this file; ``tests/test_process_docs.py``
checks that the tables in the guide are the ones this computes.
"""

from __future__ import annotations

from pathlib import Path

from serialdyn.motion.seamfile import load_weld
from serialdyn.motion.seams import LineSeam
from serialdyn.motion.timelaws import TravelLaw, sample_times
from serialdyn.motion.weaving import Pattern, Weave, weld_path
from serialdyn.weld import weld
from serialdyn.weld.process import deposit_map, uniform_spec

HERE = Path(__file__).resolve().parent
PAPER = HERE.parents[1] / "examples" / "seams" / "paper.toml"

PATTERNS = (
    ("raised-cosine (the paper's)", Weave(Pattern.RAISED_COSINE, 0.003, frequency=1.0)),
    ("sine", Weave(Pattern.SINE, 0.003, frequency=1.0)),
    ("sine, dwell 0.1 s", Weave(Pattern.SINE, 0.003, frequency=1.0, dwell=0.1)),
    ("zigzag, no smoothing", Weave(Pattern.ZIGZAG, 0.003, frequency=1.0)),
    ("zigzag, smoothing 0.2", Weave(Pattern.ZIGZAG, 0.003, frequency=1.0, smoothing=0.2)),
    ("trapezoidal, dwell 0.1 s, smoothing 0.2", Weave(Pattern.TRAPEZOIDAL, 0.003, frequency=1.0, dwell=0.1,
                                                       smoothing=0.2)),
    ("trapezoidal, dwell 0.2 s, smoothing 0.2", Weave(Pattern.TRAPEZOIDAL, 0.003, frequency=1.0, dwell=0.2,
                                                       smoothing=0.2)),
    ("circular", Weave(Pattern.CIRCULAR, 0.003, frequency=1.0)),
)
"""Weaves 6 mm wide at 1 cycle per second on a straight seam at 4 mm/s (one cycle per 4 mm)."""

LINE_SPEED = 0.004
LINE_SPOT = 0.001


def _pct(cv: float) -> str:
    """A coefficient of variation in percent; below 1e-6 it is rounding error, shown as such."""
    return "< 1e-4 %" if cv < 1e-6 else f"{100 * cv:.3g} %"


def paper_runs():
    """The paper's weld (examples/seams/paper.toml) with its law theta = 2 pi t / T and with the
    uniform-filling law of the same duration."""
    spec = load_weld(PAPER)
    return {"paper": weld("ttr", spec), "uniform": weld("ttr", uniform_spec(spec))}


def law_table(runs) -> str:
    rows = ["| law | travel speed [mm/s] | heat input [kJ/mm] | heat input max/min, CV | deposit map across: "
            "max/min, CV | along: max/min, CV | peak f10 [N] | peak f21 [N] | peak m32 [N m] | RMS f10, f21, "
            "m32 |", "|---|---|---|---|---|---|---|---|---|---|"]
    names = {"paper": "paper, theta = 2 pi t / T", "uniform": "uniform filling"}
    for key, run in runs.items():
        m, d, sz = run.process.metrics, run.process.deposit, run.sizing
        q = m.heat_input_kj_per_mm
        rows.append(
            f"| {names[key]} | {1e3 * m.travel_speed.min():.4g} .. {1e3 * m.travel_speed.max():.4g} "
            f"| {q.min():.4g} .. {q.max():.4g} | {m.heat_uniformity.ratio:.4g}, {_pct(m.heat_uniformity.cv)} "
            f"| {d.across_uniformity.ratio:.4g}, {_pct(d.across_uniformity.cv)} "
            f"| {d.along_uniformity.ratio:.4g}, {_pct(d.along_uniformity.cv)} "
            f"| {sz.peak[0]:.4g} | {sz.peak[1]:.4g} | {sz.peak[2]:.4g} "
            f"| {sz.rms[0]:.4g}, {sz.rms[1]:.4g}, {sz.rms[2]:.4g} |")
    return "\n".join(rows)


def pattern_maps(spot: float):
    """Deposit maps of :data:`PATTERNS` with an arc footprint of standard deviation ``spot`` (m)."""
    seam = LineSeam([0.0, 0.0, 0.0], [0.06, 0.0, 0.0])
    law = TravelLaw(seam.length, LINE_SPEED)
    t = sample_times(law.duration, 100)
    out = {}
    for name, weave in PATTERNS:
        path = weld_path(seam, law, t, weave)
        out[name] = deposit_map(seam, t, path.tool, path.travel.value, cells=120, cells_across=30, spot=spot,
                                position_at=lambda times, w=weave: weld_path(seam, law, times, w).tool.position)
    return out


def pattern_table(point, spread) -> str:
    rows = ["| weave (6 mm, 1 cycle/s, 4 mm/s) | width on the bead [mm] | across, point arc: max/min, CV "
            f"| across, footprint sigma {1e3 * LINE_SPOT:g} mm: max/min, CV | along: CV |", "|---|---|---|---|---|"]
    for name, d in point.items():
        f = spread[name]
        rows.append(f"| {name} | {1e3 * d.width:.4g} | {d.across_uniformity.ratio:.4g}, "
                    f"{_pct(d.across_uniformity.cv)} | {f.across_uniformity.ratio:.4g}, "
                    f"{_pct(f.across_uniformity.cv)} | {_pct(d.along_uniformity.cv)} |")
    return "\n".join(rows)


def comparison_figure(runs):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9.0, 7.0))
    fig.subplots_adjust(left=0.09, right=0.98, top=0.93, bottom=0.08, hspace=0.45, wspace=0.28)
    axes = fig.subplots(3, 2)
    labels = {"paper": "paper's law", "uniform": "uniform filling"}
    for key, run in runs.items():
        m = run.process.metrics
        s_mm = 1e3 * m.s_edges
        axes[0, 0].stairs(1e3 * m.travel_speed, s_mm, baseline=None, label=labels[key])
        axes[1, 0].stairs(m.heat_input_kj_per_mm, s_mm, baseline=None, label=labels[key])
        axes[2, 0].stairs(1e6 * m.deposit, s_mm, baseline=None, label=labels[key])
        for j, ax in enumerate(axes[:, 1]):
            ax.plot(run.motion.t, run.forces.Q[:, j], label=labels[key], linewidth=1.0)
    for ax, label in zip(axes[:, 0], ("travel speed [mm/s]", "heat input [kJ/mm]", "deposit [mm$^2$]"),
                         strict=True):
        ax.set_ylabel(label, fontsize=8)
        ax.set_ylim(bottom=0.0)
        ax.grid(True, alpha=0.3)
    axes[2, 0].set_xlabel("arc length s [mm]")
    for ax, label in zip(axes[:, 1], ("f10 [N]", "f21 [N]", "m32 [N m]"), strict=True):
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[2, 1].set_xlabel("t [s]")
    axes[0, 0].legend(fontsize=8, loc="lower right")
    fig.suptitle("the paper's quarter ellipse: its law theta = 2 pi t / T against the uniform-filling law",
                 fontsize=10)
    return fig


def patterns_figure(maps):
    from matplotlib.figure import Figure

    height = 1.5 * len(maps) + 1.0
    fig = Figure(figsize=(9.0, height))
    fig.subplots_adjust(left=0.08, right=0.9, top=1 - 0.8 / height, bottom=0.5 / height, hspace=0.7)
    axes = fig.subplots(len(maps), 1, sharex=True)
    top = max(float(d.density.max()) for d in maps.values()) * 1e-6
    for ax, (name, d) in zip(axes, maps.items(), strict=True):
        mesh = ax.pcolormesh(1e3 * d.s_edges, 1e3 * d.w_edges, d.density.T * 1e-6, cmap="inferno", shading="flat",
                             rasterized=True, vmin=0.0, vmax=top)
        ax.set_title(f"{name}: across {d.across_uniformity.describe()}", fontsize=8)
        ax.set_ylabel("w [mm]", fontsize=8)
    axes[-1].set_xlabel("arc length s [mm]")
    fig.colorbar(mesh, ax=list(axes), pad=0.02, fraction=0.03).set_label("time density [s/mm$^2$]", fontsize=8)
    fig.suptitle("time density over the bead (arc footprint sigma 1 mm), one colour scale", fontsize=10)
    return fig


def main() -> None:
    from serialdyn.figures import figure_bytes

    runs = paper_runs()
    point, maps = pattern_maps(0.0), pattern_maps(LINE_SPOT)
    print(law_table(runs))
    print()
    print(pattern_table(point, maps))
    figures = {
        "uniform_filling": comparison_figure(runs),
        "deposit_paper": runs["paper"].process.deposit.plot("deposit map of G, the paper's law"),
        "deposit_uniform": runs["uniform"].process.deposit.plot("deposit map of G, the uniform-filling law"),
        "deposit_patterns": patterns_figure(maps),
    }
    for name, fig in figures.items():
        (HERE / f"{name}.png").write_bytes(figure_bytes(fig, "png"))


if __name__ == "__main__":
    main()
