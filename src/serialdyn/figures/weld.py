"""Figures of a weld (``serialdyn weld``, :func:`serialdyn.weld.weld`): joint motion, actuator
forces and powers, the torch tip's path over the seam (3D and in the seam's plane), and the
manipulability with the singularities. Each builder takes the weld's result object."""

from __future__ import annotations

from functools import partial

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle
from matplotlib.ticker import MaxNLocator

from serialdyn.figures.core import (
    DETAIL_CYCLES,
    DETAIL_SHOWN,
    FigureJob,
    case_title,
    color,
    detail_window,
    largest,
    legend_outside,
    new_figure,
    series,
    shown_note,
    time_axis,
    unit_label,
    window,
)
from serialdyn.figures.reduce import decimate_path
from serialdyn.model import joint_units
from serialdyn.motion.seams import plane_of

SEAM_SAMPLES = 400
"""Points of the programmed seam drawn (it is smooth between breakpoints)."""


# -- the case -------------------------------------------------------------------------------------

def weave_cycle(run) -> float | None:
    """Period of the weave, s, or None without one.

    Examples
    --------
    >>> from serialdyn.weld import weld
    >>> run = weld("ttr", "ttr_line", time={"sample_rate": 10})
    >>> weave_cycle(run)  # s: the seam file's 0.5 Hz
    2.0
    """
    weave = run.spec.weave
    if weave is None:
        return None
    law, seam = run.spec.law, run.spec.seam
    speed = getattr(law, "speed", seam.length / law.duration)
    f = weave.weave.nominal_frequency(speed)
    return 1.0 / f if f > 0 else None


def case_text(run) -> str:
    """Robot, seam, weave on or off, samples: the line under every weld figure's title.

    Examples
    --------
    >>> from serialdyn.weld import weld
    >>> run = weld("ttr", "ttr_line", time={"sample_rate": 10})
    >>> print(case_text(run).split("; ")[1])
    robot ttr, seam line, length 0.180278 m, weave on: raised-cosine on joint phi32, 101 samples over 10.0139 s
    """
    spec, robot = run.spec, run.robot
    weave = spec.weave
    if weave is None:
        w = "weave off"
    else:
        where = f" on joint {robot.joint_names[run.weave_joint]}" if run.weave_joint is not None else ""
        w = f"weave on: {weave.weave.pattern.value}{where}"
    title = f"{spec.title}; " if spec.title else ""
    return (f"{title}robot {robot.name}, seam {spec.seam.describe()}, {w}, {run.motion.samples} samples "
            f"over {run.motion.t[-1]:g} s")


def torch_points(run) -> list[tuple[str, np.ndarray]]:
    """The traced points, labelled by role: the torch tip first (the tool point when the seam file
    gives a tool offset, else the robot's own tip), then the tracked point and the flange where
    they differ from it. Positions (N, 3), m, T0.

    Examples
    --------
    >>> from serialdyn.weld import weld
    >>> run = weld("ttr", "ttr_line", time={"sample_rate": 10})
    >>> [(label, points.shape) for label, points in torch_points(run)]  # m, T0
    [('torch tip G', (101, 3)), ('tracked point O3', (101, 3))]
    """
    tracked, tip = run.ik.point.name, run.robot.tip_point.name
    has_tool = bool(np.any(run.spec.tool.offset))
    if has_tool or tracked == tip:
        out = [(f"torch tip {tracked}", run.tracked.position_0)]
        if tip != tracked:
            out.append((f"flange {tip}", run.tip.position_0))
    else:
        out = [(f"torch tip {tip}", run.tip.position_0), (f"tracked point {tracked}", run.tracked.position_0)]
    return out


def _break_times(run) -> list[float]:
    return [e.t for e in run.continuity.events if e.kind != "weave"]


def _detail_of(run, y: np.ndarray):
    return detail_window(run.motion.t, weave_cycle(run), y)


# -- over time ------------------------------------------------------------------------------------

def _event_lines(ax, times, **style) -> None:
    """Thin vertical lines at ``times`` (breakpoints, steps) from the bottom of ``ax`` to its top, drawn
    as one line broken between them: a line per instant costs a drawing each (a weld has dozens)."""
    if not len(times):
        return
    x = np.repeat(np.asarray(times, dtype=float), 3)
    y = np.tile([0.0, 1.0, np.nan], len(times))
    ax.plot(x, y, transform=ax.get_xaxis_transform(), scalex=False, scaley=False,
            **{"color": "0.6", "linewidth": 0.6, "linestyle": ":", **style})


def _panel_grid(fig: Figure, rows: int, detail: bool) -> np.ndarray:
    """``rows`` panels over time, with a narrower detail column when ``detail``: axes (rows, 1 or 2).

    The panels of a column are given the same limits rather than shared axes: matplotlib places the
    label of a shared axis from the tick labels of every axis it is shared with, each time, which
    costs as much as the rest of a panel in a column of six.
    """
    if not detail:
        return fig.subplots(rows, 1, squeeze=False)
    return fig.subplots(rows, 2, squeeze=False, gridspec_kw={"width_ratios": (3, 1)})


def _time_panels(run, shown: list[int], data, labels, title: str, note: str = "", width: float = 6.4,
                 row_height: float = 1.6, zero: bool = True) -> Figure:
    """Panels of ``data[:, j]`` over time for ``j`` in ``shown``, with a detail column where the
    weave merges; ``note`` is added to the case line of the title."""
    t = run.motion.t
    rows = len(shown)
    win = _detail_of(run, data[:, int(np.argmax(np.abs(data).max(axis=0)))])
    fig = new_figure(width, row_height * rows + 1.3)
    axes = _panel_grid(fig, rows, win is not None)
    times = _break_times(run)
    for row, j in enumerate(shown):
        ax = axes[row, 0]
        series(ax, t, data[:, j], color=color(j), linewidth=1.2)
        if zero:
            ax.axhline(0.0, color="0.5", linewidth=0.6)
        _event_lines(ax, times)
        time_axis(ax, t, row == rows - 1)
        if row < rows - 1:
            ax.tick_params(labelbottom=False)
        ax.set_ylabel(labels[j], fontsize="small")
        if win is not None:
            _detail(ax, axes[row, 1], t, win, [(data[:, j], color(j))], row, rows, 1.2)
    case_title(fig, title, _case(run, note))
    return fig


def _detail(ax, d, t: np.ndarray, win: tuple[float, float], lines, row: int, rows: int, linewidth: float,
            y_ticks: int | None = None) -> None:
    """The detail panel ``d`` of row ``row`` beside ``ax``: ``win`` shaded on ``ax``, and each
    ``(y, colour)`` of ``lines`` drawn over ``win`` on ``d``."""
    ax.axvspan(*win, color="0.85", zorder=0)
    s = window(t, *win)
    for y, c in lines:
        d.plot(t[s], y[s], color=c, linewidth=linewidth)
    d.set_xlim(*win)
    d.grid(True, alpha=0.3)
    d.xaxis.set_major_locator(MaxNLocator(3))
    if y_ticks is not None:
        d.yaxis.set_major_locator(MaxNLocator(y_ticks))
    if row == 0:
        d.set_title(f"detail: {DETAIL_SHOWN:g} weave cycles", fontsize="small")
    if row < rows - 1:
        d.tick_params(labelbottom=False)
    else:
        d.set_xlabel("t [s]")


def _case(run, note: str) -> str:
    """The case line of a figure's title, with ``note`` (which columns it draws) where there is one."""
    return "; ".join(x for x in (case_text(run), note) if x)


def _unit_groups(units: tuple[str, ...]) -> list[tuple[str, list[int]]]:
    """The joints grouped by unit (``m``, ``rad``) in the robot's order: the joints one panel overlays."""
    groups: dict[str, list[int]] = {}
    for j, u in enumerate(units):
        groups.setdefault(u, []).append(j)
    return list(groups.items())


def joints_figure(run) -> Figure:
    """Joint values, rates and accelerations over time: one panel per order and joint unit (m, rad),
    the joints of that unit overlaid in their colours, with a detail of a few weave cycles beside
    each where the weave merges into a band (mid-weld). Values are drawn as the change from the start,
    ``q - q(0)``, and the legend gives each joint's ``q(0)``: joints far apart in value share a panel
    and keep their motion readable. Of more than :data:`~serialdyn.figures.core.MOST_JOINTS` joints,
    those that move most, and the title says so.

    Examples
    --------
    >>> from serialdyn.weld import weld
    >>> run = weld("ttr", "ttr_line", time={"sample_rate": 10})
    >>> fig = joints_figure(run)
    >>> [ax.get_ylabel() for ax in fig.axes]  # (q, dq, ddq) x (the slides in m, the swing in rad)
    ['q - q(0) [m]', 'q - q(0) [rad]', 'dq [m/s]', 'dq [rad/s]', 'ddq [m/s^2]', 'ddq [rad/s^2]']
    >>> [text.get_text() for text in fig.legends[0].get_texts()]  # the weld starts at q = 0
    ['lambda10, q(0) = 0 m', 'lambda21, q(0) = 0 m', 'phi32, q(0) = 0 rad']
    """
    m, robot = run.motion, run.robot
    units = joint_units(robot).position
    shown = largest(m.q - m.q[0])
    groups = [(unit, [j for j in joints if j in shown]) for unit, joints in _unit_groups(units)]
    groups = [(unit, joints) for unit, joints in groups if joints]
    orders = ((m.q - m.q[0], "q - q(0)", ""), (m.dq, "dq", "/s"), (m.ddq, "ddq", "/s^2"))
    rows = len(orders) * len(groups)
    t = m.t
    # The detail sits mid-weld, where the weave runs steadily (the ramps are in the overview).
    middle = np.exp(-(((t - 0.5 * (t[0] + t[-1])) / max(float(t[-1] - t[0]), 1e-300)) ** 2))
    win = _detail_of(run, middle)
    fig = new_figure(9.6 if win is not None else 7.6, 1.55 * rows + 1.9)
    axes = _panel_grid(fig, rows, win is not None)
    times = _break_times(run)
    handles = {}
    r = 0
    for data, head, suffix in orders:
        for unit, joints in groups:
            ax = axes[r, 0]
            for j in joints:
                handles[j] = series(ax, t, data[:, j], color=color(j), linewidth=1.0)
            _event_lines(ax, times)
            time_axis(ax, t, r == rows - 1)
            ax.yaxis.set_major_locator(MaxNLocator(4))
            if r < rows - 1:
                ax.tick_params(labelbottom=False)
            ax.set_ylabel(f"{head} [{unit}{suffix}]", fontsize="small")
            if win is not None:
                _detail(ax, axes[r, 1], t, win, [(data[:, j], color(j)) for j in joints], r, rows, 1.0, y_ticks=4)
            r += 1
    # Rounding leaves values of order 1e-17 where a joint starts at 0: they would print as noise.
    q0 = np.where(np.abs(m.q[0]) < 1e-12, 0.0, m.q[0])
    labels = [f"{robot.joint_names[j]}, q(0) = {q0[j]:.4g} {units[j]}" for j in shown]
    fig.legend([handles[j] for j in shown], labels, loc="outside lower center", ncols=min(3, len(shown)),
               fontsize="small")
    note = shown_note(shown, robot.n, "largest motions", "joints.csv")
    case_title(fig, "Joint motion along the weld", _case(run, note))
    return fig


def forces_figure(run) -> Figure:
    """Actuator forces and torques over time, one panel each, labelled by actuator and unit; of more
    than :data:`~serialdyn.figures.core.MOST_JOINTS` actuators, those of the largest peaks, and the
    title says so.

    Examples
    --------
    >>> from serialdyn.weld import weld
    >>> run = weld("ttr", "ttr_line", time={"sample_rate": 10})
    >>> [ax.get_ylabel() for ax in forces_figure(run).axes]
    ['f10 [N]', 'f21 [N]', 'm32 [N m]']
    """
    robot = run.robot
    names, units = robot.actuator_names, joint_units(robot).force
    labels = [unit_label(a, u) for a, u in zip(names, units, strict=True)]
    shown = largest(run.forces.Q)
    return _time_panels(run, shown, run.forces.Q, labels, "Actuator forces and torques along the weld",
                        shown_note(shown, robot.n, "largest peaks", "forces.csv"))


def power_figure(run) -> Figure:
    """Actuator powers ``Q dq`` and their sum over time; the legend beside the axes. Of more than
    :data:`~serialdyn.figures.core.MOST_JOINTS` actuators, those of the largest peaks (the sum is of
    them all), and the title says so.

    Examples
    --------
    >>> from serialdyn.weld import weld
    >>> run = weld("ttr", "ttr_line", time={"sample_rate": 10})
    >>> fig = power_figure(run)
    >>> fig.axes[0].get_ylabel(), fig.get_suptitle().splitlines()[0]
    ('power Q dq [W]', 'Actuator powers along the weld')
    """
    t, power = run.motion.t, run.sizing.power
    shown = largest(power)
    fig = new_figure(7.4, 4.2)
    ax = fig.subplots()
    for j in shown:
        series(ax, t, power[:, j], color=color(j), linewidth=1.0, label=run.robot.actuator_names[j])
    series(ax, t, power.sum(axis=1), color="k", linewidth=1.3, linestyle="--", label="total")
    ax.axhline(0.0, color="0.5", linewidth=0.6)
    ax.set_ylabel("power Q dq [W]")
    time_axis(ax, t, True)
    legend_outside(ax)
    note = shown_note(shown, run.robot.n, "largest peaks", "forces.csv")
    case_title(fig, "Actuator powers along the weld", _case(run, note))
    return fig


def diagnostics_figure(run) -> Figure:
    """Manipulability and ``sigma_min / sigma_max`` of the task Jacobian and of the tip's, with the
    singularity threshold and the instants where something steps.

    Examples
    --------
    >>> from serialdyn.weld import weld
    >>> run = weld("ttr", "ttr_line", time={"sample_rate": 10})
    >>> [ax.get_ylabel() for ax in diagnostics_figure(run).axes]
    ['manipulability', 'sigma_min / sigma_max']
    """
    t = run.motion.t
    tip = run.robot.tip_point.name
    traces = [(f"task ({run.ik.point.name})", run.task), (f"{tip} (all joints)", run.tip_jacobian)]
    fig = new_figure(7.4, 5.4)
    axes = fig.subplots(2, 1, sharex=True)
    for k, (label, man) in enumerate(traces):
        series(axes[0], t, man.value, color=color(k), linewidth=1.2, label=label)
        series(axes[1], t, np.maximum(man.singular.ratio, 1e-17), color=color(k), linewidth=1.2, label=label)
    axes[1].set_yscale("log")
    rtol = run.task.singular.rtol
    axes[1].axhline(rtol, color=color(3), linewidth=0.8, linestyle="--", label=f"singular ({rtol:g})")
    steps = sorted({x.t for x in run.continuity.steps if x.kind != "weave"})
    for ax in axes:
        _event_lines(ax, steps, color=color(3), linewidth=0.7)
    axes[0].set_ylabel("manipulability")
    axes[1].set_ylabel("sigma_min / sigma_max")
    for i, ax in enumerate(axes):
        time_axis(ax, t, i == 1)
        legend_outside(ax)
    axes[0].tick_params(labelbottom=False)
    case_title(fig, "Manipulability and singularities along the weld", case_text(run))
    return fig


# -- in space -------------------------------------------------------------------------------------

def _curves(run) -> list[tuple[str, np.ndarray]]:
    seam = run.spec.seam
    seam_pts = seam.at_arc_length(np.linspace(0.0, seam.length, SEAM_SAMPLES)).position
    return [("seam (programmed)", seam_pts), ("target (with the weave)", run.path.tool.position),
            *torch_points(run)]


def _style(k: int) -> dict:
    """Line style of the k-th curve in space: the seam black and thick, then the cycle's colours."""
    if k == 0:
        return {"color": "k", "linewidth": 1.6}
    i = (k - 1) % 4
    return {"color": color((1, 0, 2, 4)[i]), "linewidth": 0.9, "linestyle": ("-", "-", "--", ":")[i]}


def _axis_label(e: np.ndarray) -> str:
    for k, name in enumerate(("x0", "y0", "z0")):
        if abs(e[k]) == 1.0:
            return f"{name} [m]"
    # Rounding leaves components of order 1e-17 on a unit vector; they would print as noise.
    clean = np.where(np.abs(e) < 1e-12, 0.0, e)
    return f"along [{', '.join(f'{x:.3g}' for x in clean)}] from the seam's centre [m]"


def path_3d_figure(run) -> Figure:
    """The programmed seam, the target and the traced points in 3D (T0), equal scales.

    Examples
    --------
    >>> from serialdyn.weld import weld
    >>> run = weld("ttr", "ttr_line", time={"sample_rate": 10})
    >>> fig = path_3d_figure(run)
    >>> fig.axes[0].name, fig.get_suptitle().splitlines()[0]
    ('3d', 'Torch tip over the seam (T0)')
    """
    curves = _curves(run)
    fig = new_figure(7.6, 5.6)
    ax = fig.add_subplot(projection="3d")
    every = np.concatenate([pts for _, pts in curves])
    for k, (label, pts) in enumerate(curves):
        p = decimate_path(pts)
        ax.plot(p[:, 0], p[:, 1], p[:, 2], label=label, **_style(k))
    lo, hi = every.min(axis=0), every.max(axis=0)
    half = max(float((hi - lo).max()) / 2, 1e-6)
    mid = (lo + hi) / 2
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(4))
    ax.tick_params(labelsize="x-small")
    # The axis labels of a 3D view reach past its box, which the layout does not see: shrink the view.
    ax.set_box_aspect(None, zoom=0.8)
    ax.set_xlabel("x0 [m]", labelpad=16)
    ax.set_ylabel("y0 [m]", labelpad=16)
    ax.set_zlabel("z0 [m]", labelpad=16)
    fig.legend(loc="outside lower center", ncols=3, fontsize="small")
    case_title(fig, "Torch tip over the seam (T0)", case_text(run))
    return fig


def plane_of_seam(run):
    """``(origin, e1, e2)`` of a planar seam, or None.

    Examples
    --------
    >>> from serialdyn.weld import weld
    >>> run = weld("ttr", "ttr_line", time={"sample_rate": 10})
    >>> origin, e1, e2 = plane_of_seam(run)  # the straight seam lies in the horizontal plane z0 = 1 m
    >>> origin.round(3), e1, e2
    (array([0.05 , 0.175, 1.   ]), array([1., 0., 0.]), array([0., 1., 0.]))
    """
    seam = run.spec.seam
    return plane_of(seam.at_arc_length(np.linspace(0.0, seam.length, SEAM_SAMPLES)).position)


def path_plane_figure(run) -> Figure:
    """The curves projected on the seam's plane, equal scales, with a detail of a few weave cycles
    when the weave merges into a band at the seam's scale.

    Examples
    --------
    >>> from serialdyn.weld import weld
    >>> run = weld("ttr", "ttr_line", time={"sample_rate": 10})
    >>> fig = path_plane_figure(run)
    >>> fig.axes[0].get_xlabel(), fig.axes[0].get_ylabel()
    ('x0 [m]', 'y0 [m]')
    """
    origin, e1, e2 = plane_of_seam(run)
    aligned = np.abs(e1).max() == 1.0 and np.abs(e2).max() == 1.0
    ref = np.zeros(3) if aligned else origin
    curves = _curves(run)
    t = run.motion.t
    cycle = weave_cycle(run)
    detail = cycle is not None and t[-1] - t[0] > DETAIL_CYCLES * cycle
    fig = new_figure(9.6 if detail else 7.4, 5.2)
    if detail:
        ax, dax = fig.subplots(1, 2, gridspec_kw={"width_ratios": (3, 2)})
    else:
        ax, dax = fig.subplots(), None
    for k, (label, pts) in enumerate(curves):
        rel = decimate_path(pts) - ref
        ax.plot(rel @ e1, rel @ e2, label=label, **_style(k))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(_axis_label(e1))
    ax.set_ylabel(_axis_label(e2))
    ax.grid(True, alpha=0.3)
    if dax is not None:
        mid = 0.5 * (t[0] + t[-1])
        s = window(t, mid - DETAIL_SHOWN * cycle / 2, mid + DETAIL_SHOWN * cycle / 2)
        box = []
        for k, (_, pts) in enumerate(curves[1:], start=1):
            rel = pts[s] - ref
            x, y = rel @ e1, rel @ e2
            dax.plot(x, y, **_style(k))
            box.append((x.min(), x.max(), y.min(), y.max()))
        x0, x1 = min(b[0] for b in box), max(b[1] for b in box)
        y0, y1 = min(b[2] for b in box), max(b[3] for b in box)
        rel = curves[0][1] - ref
        dax.plot(rel @ e1, rel @ e2, **_style(0))
        pad = 0.1 * max(x1 - x0, y1 - y0)
        dax.set_xlim(x0 - pad, x1 + pad)
        dax.set_ylim(y0 - pad, y1 + pad)
        dax.set_aspect("equal", adjustable="box")
        dax.grid(True, alpha=0.3)
        dax.set_title(f"detail: {DETAIL_SHOWN:g} weave cycles", fontsize="small")
        dax.xaxis.set_major_locator(MaxNLocator(3))
        ax.add_patch(Rectangle((x0 - pad, y0 - pad), x1 - x0 + 2 * pad, y1 - y0 + 2 * pad, fill=False,
                               edgecolor=color(3), linewidth=0.8))
    fig.legend(loc="outside lower center", ncols=3, fontsize="small")
    case_title(fig, "Torch tip over the seam (the seam's plane)", case_text(run))
    return fig


def weld_figures(run) -> dict[str, FigureJob]:
    """The figures of a weld, to draw with :func:`serialdyn.figures.render`: ``joints``, ``forces``,
    ``power``, ``tip_path_3d``, ``diagnostics``, ``tip_path_plane`` for a planar seam, and ``process``
    and ``deposit_map``.

    They come the slowest to draw first, so that the processes that draw them side by side finish
    together (the last figure taken is a short one).

    Examples
    --------
    >>> from serialdyn.weld import weld
    >>> run = weld("ttr", "ttr_line", time={"sample_rate": 10})
    >>> from serialdyn.figures import render
    >>> jobs = weld_figures(run)
    >>> list(jobs)
    ['joints', 'forces', 'deposit_map', 'diagnostics', 'tip_path_plane', 'power', 'tip_path_3d', 'process']
    >>> sorted(render({"forces": jobs["forces"]}, ["png"]))
    ['forces.png']
    """
    process = getattr(run, "process", None) is not None
    jobs: dict[str, FigureJob] = {"joints": partial(joints_figure, run), "forces": partial(forces_figure, run)}
    if process:
        jobs["deposit_map"] = partial(deposit_map_figure, run)
    jobs["diagnostics"] = partial(diagnostics_figure, run)
    if plane_of_seam(run) is not None:
        jobs["tip_path_plane"] = partial(path_plane_figure, run)
    jobs["power"] = partial(power_figure, run)
    jobs["tip_path_3d"] = partial(path_3d_figure, run)
    if process:
        jobs["process"] = partial(process_figure, run)
    return jobs


def process_figure(run) -> Figure:
    """Travel speed, heat input and deposit per length along the seam (:mod:`serialdyn.weld.process`).

    Examples
    --------
    >>> from serialdyn.weld import weld
    >>> run = weld("ttr", "ttr_line", time={"sample_rate": 10})
    >>> process_figure(run).axes[0].get_ylabel()  # no [process] table: the travel speed alone
    'travel speed [mm/s]'
    """
    return run.process.metrics.plot("travel speed, heat input and deposit along the seam", case_text(run))


def deposit_map_figure(run) -> Figure:
    """The time density of the torch tip over the bead, as a heat map (:mod:`serialdyn.weld.process`).

    Examples
    --------
    >>> from serialdyn.weld import weld
    >>> run = weld("ttr", "ttr_line", time={"sample_rate": 10})
    >>> fig = deposit_map_figure(run)
    >>> fig.get_suptitle().splitlines()[0], fig.axes[0].get_ylabel()
    ('deposit map of G over the bead', 'across the seam w [mm]')
    """
    return run.process.deposit.plot(f"deposit map of {run.process.bead_point} over the bead", case_text(run))
