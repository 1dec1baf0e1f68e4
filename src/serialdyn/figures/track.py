"""Figures of a weld tracked in closed loop (``serialdyn track``, :func:`serialdyn.control.track`):
the tool's deviation from the real seam with the shifts marked and the designed response, the
commanded against the ideal actuator forces, and the tool path against the real and the
programmed seam. Each builder takes the :class:`serialdyn.control.TrackResult`."""

from __future__ import annotations

from functools import partial

import numpy as np
from matplotlib.figure import Figure

from serialdyn.figures.core import (
    MOST_JOINTS,
    FigureJob,
    case_title,
    color,
    columns,
    events,
    legend_outside,
    new_figure,
    series,
    time_axis,
    unit_label,
    window,
)
from serialdyn.figures.reduce import envelope, envelope_path
from serialdyn.model import joint_units

ZOOM_TIME_CONSTANTS = 8.0
"""The panel around the first shift spans this many correction time constants (plus the sensor's
latency) after it."""


def case_text(r) -> str:
    """The case in words: robot, controller, tracked point, scenario."""
    c = r.scenario.controller
    return (f"robot {r.robot.name}, {c.kind.value} at {c.rate:g} Hz (wn {c.wn:g} rad/s, zeta {c.zeta:g}), "
            f"tracked point {r.point}; {r.scenario.title}")


def deviation_figure(r) -> Figure:
    """The offset of the tracked point from the real seam (mm) along the normal and the binormal,
    the seam's deviations marked, and the designed response of the correction loop; a second panel
    around the first shift."""
    design = r.designed_deviation
    zoom = bool(r.shift_times) and design is not None
    fig = new_figure(7.5, 6.0 if zoom else 3.4)
    axes = fig.subplots(2 if zoom else 1, 1, squeeze=False)[:, 0]
    t = r.t
    sc = r.scenario
    spans = [slice(None)]
    if zoom:
        t0 = r.shift_times[0]
        length = ZOOM_TIME_CONSTANTS * sc.correction.time_constant + sc.seam_sensor.latency
        spans.append(window(t, t0 - 0.1 * length, t0 + length))
    for ax, part in zip(axes, spans, strict=True):
        tt = t[part]
        series(ax, tt, r.deviation[part, 0] * 1e3, color=color(0), linewidth=1.2, label="along the seam normal")
        series(ax, tt, r.deviation[part, 1] * 1e3, color=color(1), linewidth=1.0, label="along the binormal")
        if design is not None:
            series(ax, tt, design[part, 0] * 1e3, color="k", linewidth=0.9, linestyle="--",
                   label=f"design (tau_c {sc.correction.time_constant:g} s,\nsensor lag and filter)")
        events(ax, [x for x in r.shift_times if tt[0] <= x <= tt[-1]], color="0.3", linewidth=1.0)
        ax.axhline(0.0, color="0.7", linewidth=0.6)
        time_axis(ax, tt, True)
        ax.set_ylabel("deviation [mm]", fontsize="small")
    axes[0].plot([], [], color="0.3", linestyle=":", linewidth=1.0, label="seam deviates")
    legend_outside(axes[0])
    if zoom:
        axes[1].set_title("around the first deviation", fontsize="small")
    case_title(fig, "Tool offset from the real seam", case_text(r))
    return fig


FORCE_PANELS = MOST_JOINTS
"""Most actuators drawn in the forces figure, one panel each (the figures' one rule): beyond it the
panels would be too flat to read (and the figure costs its drawing time per panel). The others are
in track.csv."""


def shown_actuators(r, panels: int = FORCE_PANELS) -> list[int]:
    """The actuators (0-based, in chain order) of the forces figure: all of them up to ``panels``,
    else the ``panels`` that the loop drove hardest: longest at their limit first, then largest
    peak gap between commanded and ideal force, relative to the ideal's peak."""
    n = r.robot.n
    if n <= panels:
        return list(range(n))
    gap = np.abs(r.command - r.ideal).max(axis=0)
    scale = np.maximum(np.abs(r.ideal).max(axis=0), np.finfo(float).tiny)
    order = np.lexsort((-gap / scale, -r.saturated.sum(axis=0)))
    return sorted(int(j) for j in order[:panels])


def forces_figure(r) -> Figure:
    """Each actuator's commanded force against the ideal (the model's inverse dynamics of the
    corrected reference), saturation shaded; for more than :data:`FORCE_PANELS` actuators, those
    of :func:`shown_actuators`, and the title says so."""
    shown = shown_actuators(r)
    n = len(shown)
    units = joint_units(r.robot).force
    fig = new_figure(7.5, 1.6 * n + 1.3)
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    for row, (j, ax) in enumerate(zip(shown, axes, strict=True)):
        series(ax, r.t, r.command[:, j], color=color(0), linewidth=1.0, label="commanded")
        series(ax, r.t, r.ideal[:, j], color=color(3), linewidth=1.0, linestyle="--", label="ideal (inverse model)")
        if r.saturated[:, j].any():
            # Reduced as the lines are: a pixel column with a saturated tick keeps one.
            ts, sat = envelope(r.t, r.saturated[:, j].astype(float), columns(ax))
            ax.fill_between(ts, 0, 1, where=sat > 0.5, color=color(1), alpha=0.25,
                            transform=ax.get_xaxis_transform(), label="saturated")
        events(ax, r.shift_times)
        time_axis(ax, r.t, row == n - 1)
        if row < n - 1:
            ax.tick_params(labelbottom=False)
        ax.set_ylabel(unit_label(r.robot.actuator_names[j], units[j]), fontsize="small")
    legend_outside(axes[0])
    case = case_text(r)
    if n < r.robot.n:
        case += (f"; the {n} of {r.robot.n} actuators longest at their limit or furthest from the ideal "
                 "(all in track.csv)")
    case_title(fig, "Actuator forces: commanded against ideal", case)
    return fig


def path_figure(r) -> Figure:
    """The tool path against the real and the programmed seam, in the two axes of T0 along which
    the seam spreads most, and the same as offsets along the seam normal (mm) over time."""
    fig = new_figure(7.5, 6.4)
    ax1, ax2 = fig.subplots(2, 1, height_ratios=[1.4, 1.0])
    prog, real, tool = r.seam_programmed, r.seam_real, r.tool
    spread = np.ptp(np.vstack([prog, real, tool]), axis=0)
    i1, i2 = sorted(int(k) for k in np.argsort(spread)[-2:])
    curves = ((prog, dict(color="0.5", linestyle="--"), "programmed seam"),
              (real, dict(color=color(2)), "real seam"),
              (tool, dict(color=color(0), linewidth=0.9), f"tool ({r.point})"))
    # Half as many chunks as pixel columns: each keeps four extremes, two points per column.
    chunks = max(1, columns(ax1) // 2)
    for pts, style, label in curves:
        plan = envelope_path(pts[:, [i1, i2]], chunks) * 1e3
        ax1.plot(plan[:, 0], plan[:, 1], label=label, **style)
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
    ax2.set_ylabel(unit_label("along the normal", "mm"), fontsize="small")
    legend_outside(ax2)
    case_title(fig, "Tool path against the real and the programmed seam", case_text(r))
    return fig


def track_figures(r) -> dict[str, FigureJob]:
    """The figures of a tracked weld, to draw with :func:`serialdyn.figures.render`:
    ``deviation``, ``forces``, ``path``.

    Examples
    --------
    >>> from serialdyn.control import track
    >>> from serialdyn.motion.seamfile import parse_weld
    >>> seam = parse_weld('''
    ... [seam]
    ... type = "line"
    ... start = [0.0, 0.1, 1.0]
    ... end = [0.02, 0.1, 1.0]
    ... [time]
    ... law = "travel"
    ... speed = 0.04
    ... ramp_time = 0.1
    ... [weave]
    ... pattern = "sine"
    ... amplitude = 0.002
    ... frequency = 2.0
    ... ''', "short.toml")
    >>> result = track("ttr", seam)  # the default scenario: a 2 mm seam shift at mid-weld
    >>> result
    TrackResult(ttr, 601 ticks at 1000 Hz, computed-torque: rms 0.671 mm, peak 2.01 mm, settles in 0.203 s)
    >>> from serialdyn.figures import render
    >>> jobs = track_figures(result)
    >>> list(jobs)
    ['deviation', 'forces', 'path']
    >>> jobs["deviation"]().get_suptitle().splitlines()[0]
    'Tool offset from the real seam'
    >>> sorted(render({"deviation": jobs["deviation"]}, ["svg"]))
    ['deviation.svg']
    """
    return {"deviation": partial(deviation_figure, r), "forces": partial(forces_figure, r),
            "path": partial(path_figure, r)}
