"""Figures of the seed paper's TTR case (``serialdyn ttr``): the actuator forces f10, f21 and the
torque m32 along the weld, as the paper's Figs. 2-4, and the three together."""

from __future__ import annotations

from functools import partial

from matplotlib.figure import Figure

from serialdyn.figures.core import (
    FigureJob,
    case_title,
    color,
    detail_window,
    new_figure,
    series,
    time_axis,
    unit_label,
)
from serialdyn.model import joint_units

ORDINALS = ("first", "second", "third")
PAPER_FIGURES = (2, 3, 4)
"""The seed paper's figures of f10, f21 and m32 (quarter ellipse, weaving, its parameters)."""


def _names(case) -> tuple[tuple[str, ...], tuple[str, ...]]:
    return case.robot.actuator_names, joint_units(case.robot).force


def is_papers_case(case) -> bool:
    """The paper's Figs. 2-4: the quarter ellipse, weaving, the paper's parameters.

    Examples
    --------
    >>> from serialdyn.robots.ttr.case import paper_case
    >>> case = paper_case(samples=201)
    >>> from serialdyn.robots.ttr import TTRParameters
    >>> is_papers_case(case), is_papers_case(paper_case(TTRParameters(m3=3.0), samples=201))
    (True, False)
    """
    return case.span.value == "quarter" and case.weaving and case.params == type(case.params)()


def case_text(case) -> str:
    """The case in words: span, time, weave, samples.

    Examples
    --------
    >>> from serialdyn.robots.ttr.case import paper_case
    >>> case = paper_case(samples=201)
    >>> case_text(case)
    'quarter ellipse, 0 ≤ t ≤ 8 s, weaving on (φ32* = 0.02 rad, ν = 0.5 1/s), 201 samples'
    """
    p = case.params
    weave = (f"weaving on (φ32* = {p.phi_star:g} rad, ν = {p.nu:g} 1/s)" if case.weaving
             else "weaving off (φ32 = 0)")
    return f"{case.span.value} ellipse, 0 ≤ t ≤ {case.duration:g} s, {weave}, {case.samples} samples"


def _weave_cycle(case) -> float | None:
    return 1.0 / case.params.nu if case.weaving and case.params.nu > 0 else None


def _panel(fig: Figure, ax, case, j: int, label: bool, detail_ax=None) -> None:
    names, units = _names(case)
    t, y = case.curves.t, case.curves.Q[:, j]
    series(ax, t, y, color=color(j), linewidth=1.3)
    ax.axhline(0.0, color="0.5", linewidth=0.6)
    time_axis(ax, t, label)
    ax.set_ylabel(unit_label(names[j], units[j]))
    if detail_ax is not None:
        lo, hi = detail_ax
        ax.axvspan(lo, hi, color="0.85", zorder=0)


def detail(case) -> tuple[float, float] | None:
    """The time window of the detail panels, s, or None when the weave cycles can be read whole.

    Examples
    --------
    >>> from serialdyn.robots.ttr.case import paper_case
    >>> case = paper_case(samples=201)
    >>> detail(case) is None  # 4 weave cycles in 8 s: no detail panel needed
    True
    >>> from serialdyn.robots.ttr import TTRParameters
    >>> fast = paper_case(TTRParameters(nu=5.0), samples=2001)  # 40 cycles merge into a band
    >>> lo, hi = detail(fast)
    >>> round(hi - lo, 6)  # s: 3 cycles of 0.2 s
    0.6
    """
    return detail_window(case.curves.t, _weave_cycle(case), case.curves.Q[:, -1])


def _with_details(fig: Figure, case, rows: int, height_ratios=None):
    """Axes for ``rows`` panels over time, with a detail column when the weave merges into a band."""
    win = detail(case)
    if win is None:
        axes = fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]
        return axes, None, None
    grid = fig.subplots(rows, 2, squeeze=False, gridspec_kw={"width_ratios": (3, 1)})
    for ax in grid[1:, 0]:
        ax.sharex(grid[0, 0])
    for ax in grid[1:, 1]:
        ax.sharex(grid[0, 1])
    return grid[:, 0], grid[:, 1], win


def _detail(ax, case, j: int, win: tuple[float, float], label: bool) -> None:
    near = case.window_forces(*win)
    series(ax, near.t, near.Q[:, j], color=color(j), linewidth=1.3)
    ax.set_xlim(*win)
    ax.grid(True, alpha=0.3)
    ax.set_title("detail" if j == 0 or not label else "", fontsize="small")
    if label:
        ax.set_xlabel("t [s]")


def forces_figure(case) -> Figure:
    """f10, f21 and m32 over time, one panel each, sharing the time axis.

    Examples
    --------
    >>> from serialdyn.robots.ttr.case import paper_case
    >>> case = paper_case(samples=201)
    >>> fig = forces_figure(case)
    >>> [ax.get_ylabel() for ax in fig.axes]
    ['f10 [N]', 'f21 [N]', 'm32 [N m]']
    """
    n = case.curves.Q.shape[1]
    fig = new_figure(6.4, 1.9 * n + 1.2)
    main, details, win = _with_details(fig, case, n)
    for j in range(n):
        _panel(fig, main[j], case, j, j == n - 1, win)
        if details is not None:
            _detail(details[j], case, j, win, j == n - 1)
    for ax in main[:-1]:
        ax.tick_params(labelbottom=False)
    case_title(fig, "TTR welding robot: actuator forces along the weld", case_text(case))
    return fig


def force_figure(case, j: int) -> Figure:
    """One actuator's force or torque over time: the paper's Fig. 2, 3 or 4 in its own case.

    Examples
    --------
    >>> from serialdyn.robots.ttr.case import paper_case
    >>> case = paper_case(samples=201)
    >>> fig = force_figure(case, 2)
    >>> fig.get_suptitle().splitlines()[0]
    "TTR robot: torque m32 of the third actuator (the paper's Fig. 4)"
    """
    names, _ = _names(case)
    fig = new_figure(6.4, 4.0)
    main, details, win = _with_details(fig, case, 1)
    _panel(fig, main[0], case, j, True, win)
    if details is not None:
        _detail(details[0], case, j, win, True)
    kind = "torque" if j == 2 else "force"
    paper = f" (the paper's Fig. {PAPER_FIGURES[j]})" if is_papers_case(case) else ""
    case_title(fig, f"TTR robot: {kind} {names[j]} of the {ORDINALS[j]} actuator{paper}", case_text(case))
    return fig


def ttr_figures(case) -> dict[str, FigureJob]:
    """The figures of a TTR case, to draw with :func:`serialdyn.figures.render`: ``forces`` and
    one per actuator, named by it (``f10``, ``f21``, ``m32``).

    Examples
    --------
    >>> from serialdyn.robots.ttr.case import paper_case
    >>> case = paper_case(samples=201)
    >>> from serialdyn.figures import render
    >>> jobs = ttr_figures(case)
    >>> list(jobs)
    ['forces', 'f10', 'f21', 'm32']
    >>> sorted(render({"m32": jobs["m32"]}, ["svg"]))
    ['m32.svg']
    """
    names, _ = _names(case)
    jobs: dict[str, FigureJob] = {"forces": partial(forces_figure, case)}
    jobs.update({name: partial(force_figure, case, j) for j, name in enumerate(names)})
    return jobs


__all__ = ["case_text", "detail", "force_figure", "forces_figure", "is_papers_case", "ttr_figures"]
