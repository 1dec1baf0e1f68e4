"""Figures of a design study (``serialdyn sweep``, :func:`serialdyn.studies.sweep`): the Pareto front
of two objectives, and maps of metrics over two variables (for a placement, over the base's x and y).
Each builder takes the sweep's result object."""

from __future__ import annotations

from functools import partial
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from serialdyn.figures.core import FigureJob, case_title, color, new_figure, unit_label

FIXED_RANGES = {"reached": (0.0, 1.0)}
"""Colour ranges fixed by the metric's meaning; the other maps span their values."""


def _unit(unit: str) -> str:
    return "" if unit in ("", "1") else unit


def case_text(result) -> str:
    """Study, robot, seam and counts: the line under every study figure's title."""
    s, ctx = result.study, result.context
    title = s.title or Path(s.source).stem
    cols = result.columns
    return (f"{title}; robot {ctx.robot.name}, seam {Path(ctx.seam_source).name}, {s.design.value} design: "
            f"{result.variants} variants, {int(cols['reachable'].sum())} reachable, "
            f"{int(result.feasible.sum())} feasible")


def pareto_figure(result) -> Figure:
    """Every reachable variant in the plane of the two chosen objectives, the feasible ones filled, the
    Pareto front joined, the best of each objective starred."""
    a, b = result.study.pareto
    cols, ok = result.columns, result.feasible
    x, y = cols[a].astype(float), cols[b].astype(float)
    reach = cols["reachable"].astype(bool)
    fig = new_figure(7.2, 4.8)
    ax = fig.subplots()
    other = reach & ~ok
    if other.any():
        ax.scatter(x[other], y[other], s=14, facecolors="none", edgecolors="0.6",
                   label="reachable, a constraint fails")
    ax.scatter(x[ok], y[ok], s=14, color=color(0), label="feasible")
    front = result.pareto()
    if front.size:
        ax.plot(x[front], y[front], "-o", color=color(3), markersize=5, linewidth=1.2, label="Pareto front")
    for k, (metric, row) in enumerate(result.best().items()):
        if row is not None:
            ax.scatter([x[row]], [y[row]], marker="*", s=180, color=color(k + 1), edgecolors="k", zorder=5,
                       label=f"best {metric} (variant {int(cols['variant'][row])})")
    ax.set_xlabel(unit_label(a, _unit(result.metrics[a].unit)))
    ax.set_ylabel(unit_label(b, _unit(result.metrics[b].unit)))
    ax.grid(True, alpha=0.3)
    fig.legend(loc="outside lower center", ncols=2, fontsize="small")
    case_title(fig, f"Pareto front of {a} and {b}", case_text(result))
    return fig


def map_figure(result) -> Figure:
    """One panel per map metric over the two map variables. On a grid, each cell shows the best over
    the study's other variables; a cross marks where no variant qualifies (out of reach, or a
    constraint fails), a star the best variant of the first objective."""
    from serialdyn.studies.study import variable_unit

    maps = result.maps()
    xn, yn = result.study.map
    cols = result.columns
    row = result.best_row()
    n = len(maps)
    fig = new_figure(4.4 * n + 0.4, 4.8)
    axes = fig.subplots(1, n, squeeze=False)[0]
    import matplotlib

    cmap = matplotlib.colormaps["viridis"].with_extremes(bad="0.9")
    crossed = False
    for ax, m in zip(axes, maps, strict=True):
        label = unit_label(m.metric, _unit(result.metrics[m.metric].unit))
        lo, hi = FIXED_RANGES.get(m.metric, (None, None))
        if m.gridded:
            data = np.ma.masked_invalid(m.value)
            if m.x.size > 1 and m.y.size > 1:
                mesh = ax.pcolormesh(_edges(m.x), _edges(m.y), data, cmap=cmap, shading="flat", vmin=lo, vmax=hi)
            else:
                gx, gy = np.meshgrid(m.x, m.y)
                mesh = ax.scatter(gx, gy, c=data, cmap=cmap, s=120, marker="s", vmin=lo, vmax=hi)
            iy, ix = np.nonzero(~np.isfinite(m.value))
            xs, ys = m.x[ix], m.y[iy]
        else:
            good = np.isfinite(m.value)
            mesh = ax.scatter(m.x[good], m.y[good], c=m.value[good], cmap=cmap, s=30, vmin=lo, vmax=hi)
            xs, ys = m.x[~good], m.y[~good]
        if xs.size:
            ax.scatter(xs, ys, marker="x", color="0.35", s=25, label=None if crossed else "no variant qualifies")
            crossed = True
        fig.colorbar(mesh, ax=ax, label=label)
        if row is not None:
            ax.scatter([float(cols[xn][row])], [float(cols[yn][row])], marker="*", s=220, color="w",
                       edgecolors="k", zorder=5, label="best variant" if ax is axes[0] else None)
        ax.set_xlabel(unit_label(xn, _unit(variable_unit(xn))))
        ax.set_ylabel(unit_label(yn, _unit(variable_unit(yn))))
        ax.set_title(m.metric, fontsize="medium")
        if variable_unit(xn) == variable_unit(yn) == "m":
            ax.set_aspect("equal")
    if crossed or row is not None:
        fig.legend(loc="outside lower center", ncols=2, fontsize="small")
    case_title(fig, f"Maps over {xn} and {yn}", case_text(result))
    return fig


def _edges(c: np.ndarray) -> np.ndarray:
    """Cell edges around sorted centres."""
    mid = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[c[0] - (mid[0] - c[0])], mid, [c[-1] + (c[-1] - mid[-1])]])


def sweep_figures(result) -> dict[str, FigureJob]:
    """The figures of a study, to draw with :func:`serialdyn.figures.render`: ``pareto`` where it has two
    objectives, ``map`` where it has two numeric variables.

    Examples
    --------
    >>> from serialdyn.studies import parse_study, sweep
    >>> study = parse_study('[variables]\\nweave.frequency = [0.5, 1.0]\\n[weld]\\nsample_rate = 10\\n'
    ...                     '[objectives]\\npeak.m32 = "min"\\nenergy = "min"\\n')
    >>> jobs = sweep_figures(sweep("ttr", "ttr_line", study, workers=0))
    >>> list(jobs)  # two objectives: their Pareto front; one variable: no map
    ['pareto']
    >>> jobs["pareto"]().axes[0].get_xlabel()
    'peak.m32 [N m]'
    """
    jobs: dict[str, FigureJob] = {}
    if len(result.study.pareto) == 2:
        jobs["pareto"] = partial(pareto_figure, result)
    if result.maps():
        jobs["map"] = partial(map_figure, result)
    return jobs
