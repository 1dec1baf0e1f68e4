"""Drawing helpers shared by every figure, and the writer of figure files.

Figures are ``matplotlib.figure.Figure`` objects (no pyplot state) laid out by matplotlib's
constrained layout, so that titles, labels, tick labels and legends never overlap
(``tests/test_figures.py`` checks it through the renderer); legends sit outside the axes, where
they cannot hide data.
"""

from __future__ import annotations

import io
import textwrap
from collections.abc import Callable, Mapping, Sequence

import matplotlib
import matplotlib.colors
import numpy as np
from matplotlib.figure import Figure

from serialdyn.figures.formats import DEFAULT_FORMATS, FORMATS
from serialdyn.figures.reduce import envelope
from serialdyn.parallel import forked_map

PNG_DPI = 150
"""Resolution of every PNG figure, pixels per inch."""

COLUMNS_PER_PIXEL = 1
"""Envelope columns per PNG pixel of an axes' width: one keeps each pixel column's extremes."""

_METADATA = {"svg": {"Date": None}, "pdf": {"CreationDate": None, "ModDate": None}, "eps": None, "png": None}
"""No dates in the files: the same figure gives the same bytes (but in EPS, which has its own)."""


def figure_bytes(fig: Figure, fmt: str) -> bytes:
    """``fig`` written as ``fmt`` (one of :data:`FORMATS`)."""
    if fmt not in FORMATS:
        raise ValueError(f"figure format {fmt!r}: expected one of {', '.join(FORMATS)}")
    buf = io.BytesIO()
    # A fixed salt makes SVG element ids the same from run to run.
    with matplotlib.rc_context({"svg.hashsalt": "serialdyn"}):
        fig.savefig(buf, format=fmt, dpi=PNG_DPI, metadata=_METADATA[fmt])
    return buf.getvalue()


FigureJob = Callable[[], Figure]
"""A figure to draw: a callable without arguments (``functools.partial(builder, result)``)."""

_JOBS: list[tuple[str, FigureJob]] = []
# Forked workers read the jobs from this list, inherited at the fork: the result objects they
# close over need not pickle.


def _draw(k: int, formats: Sequence[str]) -> dict[str, bytes]:
    name, job = _JOBS[k]
    fig = job()
    out = {}
    for fmt in formats:
        out[f"{name}.{fmt}"] = figure_bytes(fig, fmt)
        # The layout found for the first format holds for the others: laying it out again would
        # take a third of the figure's time and give the same positions.
        fig.set_layout_engine("none")
    return out


def _draw_all(k_formats: tuple[int, tuple[str, ...]]) -> dict[str, bytes]:
    return _draw(*k_formats)


def render(jobs: Mapping[str, FigureJob], formats: Sequence[str] = DEFAULT_FORMATS) -> dict[str, bytes]:
    """Draw every figure in every format: ``{"name.fmt": bytes}``.

    Drawing takes most of a command's run time, so on several CPUs the figures are drawn in forked
    processes (which inherit the rcParams and style in force); the files are the same either way.
    """
    formats = tuple(formats)
    for fmt in formats:
        if fmt not in FORMATS:
            raise ValueError(f"figure format {fmt!r}: expected one of {', '.join(FORMATS)}")
    _JOBS[:] = list(jobs.items())
    try:
        out: dict[str, bytes] = {}
        for files in forked_map(_draw_all, [(k, formats) for k in range(len(_JOBS))]):
            out.update(files)
        return out
    finally:
        _JOBS.clear()


# -- building blocks ------------------------------------------------------------------------------

def new_figure(width: float, height: float) -> Figure:
    """A figure of ``width`` x ``height`` inches, laid out by constrained layout."""
    return Figure(figsize=(width, height), layout="constrained")


def case_title(fig: Figure, title: str, case: str = "") -> None:
    """The figure's title over a smaller line (wrapped to the figure's width) that states the case."""
    chars = max(40, int(fig.get_figwidth() * 11))
    text = textwrap.fill(title, chars)
    if case:
        text += "\n" + textwrap.fill(case, chars)
    fig.suptitle(text, fontsize="medium")


def columns(ax) -> int:
    """Pixel columns of ``ax`` in the PNG (at least 100): the envelope's resolution."""
    fig = ax.get_figure()
    width = ax.get_position().width * fig.get_figwidth() * PNG_DPI
    return max(100, int(width * COLUMNS_PER_PIXEL))


def series(ax, t: np.ndarray, y: np.ndarray, **style):
    """Plot ``y(t)`` reduced to its envelope over the axes' pixel columns; returns the line."""
    tr, yr = envelope(t, y, columns(ax))
    (line,) = ax.plot(tr, yr, **style)
    return line


def time_axis(ax, t: np.ndarray, label: bool) -> None:
    ax.grid(True, alpha=0.3)
    if t[-1] > t[0]:
        ax.set_xlim(t[0], t[-1])
    if label:
        ax.set_xlabel("t [s]")


def events(ax, times: Sequence[float], **style) -> None:
    """Thin vertical lines at the given instants (breakpoints, steps)."""
    kw = {"color": "0.6", "linewidth": 0.6, "linestyle": ":", **style}
    for x in times:
        ax.axvline(x, **kw)


def legend_outside(ax, **kw):
    """The axes' legend to its right, outside the data area."""
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize="small",
                     **kw)


DETAIL_CYCLES = 20
"""More weave cycles than this in a panel and they merge into a band: a detail panel shows a few."""

DETAIL_SHOWN = 3.0
"""Weave cycles shown in a detail panel."""


def detail_window(t: np.ndarray, cycle: float | None, y: np.ndarray) -> tuple[float, float] | None:
    """The time window of a detail panel: ``DETAIL_SHOWN`` weave cycles (``cycle``, s) around the
    largest ``|y|``, or None when the panel shows few enough cycles to read them."""
    span = float(t[-1] - t[0])
    if not cycle or cycle <= 0 or span <= DETAIL_CYCLES * cycle:
        return None
    k = int(np.argmax(np.abs(y)))
    half = DETAIL_SHOWN * cycle / 2
    lo = min(max(float(t[k]) - half, float(t[0])), float(t[-1]) - 2 * half)
    return lo, lo + 2 * half


def window(t: np.ndarray, lo: float, hi: float) -> slice:
    """The samples of ``t`` in ``[lo, hi]``, one more on each side, as a slice."""
    a = max(int(np.searchsorted(t, lo, "left")) - 1, 0)
    b = min(int(np.searchsorted(t, hi, "right")) + 1, len(t))
    return slice(a, b)


LABEL_WRAP = 16
"""Longer axis labels put their unit on a second line: a URDF joint name and its unit
(``shoulder_lift_joint [rad/s^2]``) would run past a panel's height."""


def unit_label(name: str, unit: str) -> str:
    """``"name [unit]"``, on two lines when longer than :data:`LABEL_WRAP` characters."""
    if not unit:
        return name
    sep = "\n" if len(name) + len(unit) + 3 > LABEL_WRAP else " "
    return f"{name}{sep}[{unit}]"


def color(k: int) -> str:
    """The ``k``-th colour of the cycle in force now (``axes.prop_cycle``), fixed at build time so
    that a style applied around the builder holds when the figure is written later."""
    colors = matplotlib.rcParams["axes.prop_cycle"].by_key().get("color") or ["k"]
    return matplotlib.colors.to_hex(colors[k % len(colors)])
