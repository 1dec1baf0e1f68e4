"""Figures of a closed-loop seam tracking run (``serialdyn track``, :func:`serialdyn.control.track`):
the tool's deviation from the real seam against the design, the commanded against the ideal
actuator forces, and the tool path against the real and the programmed seam."""

from __future__ import annotations

from functools import partial

import numpy as np
from matplotlib.figure import Figure

from serialdyn.figures.core import (
    FigureJob,
    case_title,
    color,
    events,
    legend_outside,
    new_figure,
    series,
    time_axis,
    unit_label,
    window,
)
from serialdyn.figures.reduce import decimate_path
from serialdyn.model import joint_units


def case_text(r) -> str:
    sc = r.scenario
    shifts = ", ".join(f"{x:g} s" for x in r.shift_times) or "none"
    return (f"{r.seam_title + '; ' if r.seam_title else ''}robot {r.robot.name}, {sc.controller.kind.value} at "
            f"{sc.controller.rate:g} Hz, seam shifts at {shifts}, {r.t.size} ticks over {r.t[-1]:g} s")


def deviation_figure(r) -> Figure:
    """The tracked point's offset from the real seam (normal and binormal, mm) with the designed
    response; the second panel zooms on the first shift."""
    t, sc = r.t, r.scenario
    design = r.designed_deviation
    zoom = design is not None and bool(r.shift_times)
    fig = new_figure(8.4, 6.4 if zoom else 3.8)
    axes = fig.subplots(2 if zoom else 1, 1, squeeze=False)[:, 0]
    for k, ax in enumerate(axes):
        s = slice(None)
        if k == 1:
            t0 = r.shift_times[0]
            span = 8 * sc.correction.time_constant + sc.seam_sensor.latency
            s = window(t, t0 - 0.1 * span, t0 + span)
        plot = series if k == 0 else (lambda a, x, y, **kw: a.plot(x, y, **kw))
        plot(ax, t[s], r.deviation[s, 0] * 1e3, color=color(0), linewidth=1.2, label="along the seam normal")
        plot(ax, t[s], r.deviation[s, 1] * 1e3, color=color(1), linewidth=1.0, label="along the binormal")
        if design is not None:
            plot(ax, t[s], design[s, 0] * 1e3, color="k", linestyle="--", linewidth=0.9,
                 label=f"design (τc = {sc.correction.time_constant:g} s, sensor lag, filter)")
        events(ax, r.shift_times, color="0.4", linewidth=1.0)
        ax.axhline(0.0, color="0.7", linewidth=0.6)
        time_axis(ax, t[s], True)
        ax.set_ylabel("deviation [mm]")
        if k == 1:
            ax.set_title("around the first shift", fontsize="small")
    legend_outside(axes[0])
    case_title(fig, "Tool offset from the real seam", case_text(r))
    return fig


def forces_figure(r) -> Figure:
    """Commanded against ideal (model inverse dynamics) forces of each actuator, saturation shaded."""
    n = r.robot.n
    fu = joint_units(r.robot).force
    fig = new_figure(8.4, 1.7 * n + 1.3)
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    for j, ax in enumerate(axes):
        series(ax, r.t, r.command[:, j], color=color(0), linewidth=1.0, label="commanded")
        series(ax, r.t, r.ideal[:, j], color=color(3), linewidth=1.0, linestyle="--",
               label="ideal (model inverse dynamics)")
        if r.saturated[:, j].any():
            ax.fill_between(r.t, 0, 1, where=r.saturated[:, j], color=color(1), alpha=0.25,
                            transform=ax.get_xaxis_transform(), label="saturated")
        events(ax, r.shift_times, color="0.4", linewidth=1.0)
        time_axis(ax, r.t, j == n - 1)
        if j < n - 1:
            ax.tick_params(labelbottom=False)
        ax.set_ylabel(unit_label(r.robot.actuator_names[j], fu[j]), fontsize="small")
    legend_outside(axes[0])
    case_title(fig, "Actuator forces: commanded against ideal", case_text(r))
    return fig


def path_figure(r) -> Figure:
    """The tool path against the real and the programmed seam in the plane where they spread most,
    and the same as offsets along the seam normal over time (mm)."""
    prog, real, tool = r.seam_programmed, r.seam_real, r.tool
    spread = np.ptp(np.vstack([prog, real, tool]), axis=0)
    i1, i2 = sorted(np.argsort(spread)[-2:])
    fig = new_figure(8.4, 7.0)
    ax1, ax2 = fig.subplots(2, 1, gridspec_kw={"height_ratios": [1.4, 1]})
    curves = ((prog, {"color": "0.5", "linestyle": "--"}, "programmed seam"),
              (real, {"color": color(2)}, "real seam"),
              (tool, {"color": color(0), "linewidth": 0.9}, f"tool ({r.point})"))
    for pts, style, label in curves:
        p = decimate_path(pts)
        ax1.plot(p[:, i1] * 1e3, p[:, i2] * 1e3, label=label, **style)
    ax1.set_aspect("equal", adjustable="datalim")
    ax1.set_xlabel(f"{'xyz'[i1]}0 [mm]")
    ax1.set_ylabel(f"{'xyz'[i2]}0 [mm]")
    ax1.grid(True, alpha=0.3)
    legend_outside(ax1)
    normal = r.seam_normal
    series(ax2, r.t, np.zeros_like(r.t), color="0.5", linestyle="--", label="programmed seam")
    series(ax2, r.t, np.einsum("ij,ij->i", real - prog, normal) * 1e3, color=color(2), label="real seam")
    series(ax2, r.t, np.einsum("ij,ij->i", tool - prog, normal) * 1e3, color=color(0), linewidth=0.9,
           label=f"tool ({r.point})")
    time_axis(ax2, r.t, True)
    ax2.set_ylabel("along the seam normal [mm]")
    legend_outside(ax2)
    case_title(fig, "Tool path against the real and the programmed seam", case_text(r))
    return fig


def track_figures(r) -> dict[str, FigureJob]:
    """The figures of a tracked weld, to draw with :func:`serialdyn.figures.render`: ``deviation``,
    ``forces``, ``path``."""
    return {"deviation": partial(deviation_figure, r), "forces": partial(forces_figure, r),
            "path": partial(path_figure, r)}
