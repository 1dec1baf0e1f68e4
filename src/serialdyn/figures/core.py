"""Drawing helpers shared by every figure, and the writer of figure files.

Figures are ``matplotlib.figure.Figure`` objects (no pyplot state) laid out by matplotlib's
constrained layout, so that titles, labels, tick labels and legends never overlap
(``tests/test_figures.py`` checks it through the renderer); legends sit outside the axes, where
they cannot hide data.
"""

from __future__ import annotations

import io
import textwrap
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager

import matplotlib
import matplotlib.colors
import numpy as np
from matplotlib.figure import Figure
from matplotlib.layout_engine import PlaceHolderLayoutEngine

from serialdyn.figures.formats import DEFAULT_FORMATS, FORMATS
from serialdyn.figures.reduce import envelope
from serialdyn.parallel import forked_started

PNG_DPI = 150
"""Resolution of every PNG figure, pixels per inch."""

COLUMNS_PER_PIXEL = 1
"""Envelope columns per PNG pixel of an axes' width: one keeps each pixel column's extremes."""

PNG_COMPRESSION = 1
"""zlib level of the PNG files: line figures compress nearly as well at 1 as at the default 6 (the
eight of a 50k-sample weld: 1.64 MB against 1.41 MB), and are written in 15 % less time (0.86 s
against 1.01 s)."""

_OPTIONS = {"png": {"pil_kwargs": {"compress_level": PNG_COMPRESSION}}}

_METADATA = {"svg": {"Date": None}, "pdf": {"CreationDate": None, "ModDate": None}, "eps": None, "png": None}
"""No dates in the files: the same figure gives the same bytes (but in EPS, which has its own)."""


def figure_bytes(fig: Figure, fmt: str) -> bytes:
    """``fig`` written as ``fmt`` (one of :data:`FORMATS`).

    Examples
    --------
    >>> fig = new_figure(3.0, 2.0)
    >>> _ = fig.subplots().plot([0.0, 1.0], [0.0, 1.0])
    >>> figure_bytes(fig, "png")[1:4]
    b'PNG'
    >>> figure_bytes(fig, "svg") == figure_bytes(fig, "svg")  # no dates: the same bytes each time
    True
    """
    if fmt not in FORMATS:
        raise ValueError(f"figure format {fmt!r}: expected one of {', '.join(FORMATS)}")
    buf = io.BytesIO()
    # A fixed salt makes SVG element ids the same from run to run.
    with matplotlib.rc_context({"svg.hashsalt": "serialdyn"}):
        fig.savefig(buf, format=fmt, dpi=PNG_DPI, metadata=_METADATA[fmt], **_OPTIONS.get(fmt, {}))
    return buf.getvalue()


FigureJob = Callable[[], Figure]
"""A figure to draw: a callable without arguments (``functools.partial(builder, result)``)."""

_JOBS: list[tuple[str, FigureJob]] = []
# Forked workers read the jobs from this list, inherited at the fork: the result objects they
# close over need not pickle.


def freeze_layout(fig: Figure) -> None:
    """Lay ``fig`` out once, at the PNG resolution, and keep that layout for every file written
    from it. Matplotlib would lay it out, and draw it without output to do so, before each file
    (a figure whose engine is only switched off keeps a placeholder engine that still asks for that
    draw): a quarter to a third of a figure's time, for the same positions and the same bytes.

    Examples
    --------
    >>> fig = new_figure(3.0, 2.0)
    >>> _ = fig.subplots().plot([0.0, 1.0], [0.0, 1.0])
    >>> png = figure_bytes(fig, "png")
    >>> fig = new_figure(3.0, 2.0)
    >>> _ = fig.subplots().plot([0.0, 1.0], [0.0, 1.0])
    >>> freeze_layout(fig)
    >>> fig.get_layout_engine() is None, figure_bytes(fig, "png") == png
    (True, True)
    """
    engine = fig.get_layout_engine()
    if engine is None:
        return
    if not isinstance(engine, PlaceHolderLayoutEngine):
        dpi = fig.get_dpi()
        fig.set_dpi(PNG_DPI)
        try:
            engine.execute(fig)
        finally:
            fig.set_dpi(dpi)
    # Without a layout named, set_layout_engine takes the rcParams' choice: none asked here.
    with matplotlib.rc_context({"figure.autolayout": False, "figure.constrained_layout.use": False}):
        fig.set_layout_engine(None)


def _draw(k: int, formats: Sequence[str]) -> dict[str, bytes]:
    name, job = _JOBS[k]
    fig = job()
    freeze_layout(fig)
    return {f"{name}.{fmt}": figure_bytes(fig, fmt) for fmt in formats}


def _draw_all(k_formats: tuple[int, tuple[str, ...]]) -> dict[str, bytes]:
    return _draw(*k_formats)


def render(jobs: Mapping[str, FigureJob], formats: Sequence[str] = DEFAULT_FORMATS) -> dict[str, bytes]:
    """Draw every figure in every format: ``{"name.fmt": bytes}``.

    Drawing takes most of a command's run time, so on several CPUs the figures are drawn in forked
    processes (which inherit the rcParams and style in force); the files are the same either way.

    Examples
    --------
    >>> def line():
    ...     fig = new_figure(3.0, 2.0)
    ...     fig.subplots().plot([0.0, 1.0], [1.0, 0.0])
    ...     return fig
    >>> sorted(render({"line": line}, ["png", "svg"]))
    ['line.png', 'line.svg']
    """
    with rendering(jobs, formats) as files:
        return files()


@contextmanager
def rendering(jobs: Mapping[str, FigureJob], formats: Sequence[str] = DEFAULT_FORMATS
              ) -> Iterator[Callable[[], dict[str, bytes]]]:
    """:func:`render` started at once (in forked processes on several CPUs), so that the caller
    can write its tables meanwhile: yields a function that waits for the files (and raises what a
    figure raised). Leaving the context stops the figures not yet started.

    Examples
    --------
    >>> def line():
    ...     fig = new_figure(3.0, 2.0)
    ...     fig.subplots().plot([0.0, 1.0], [1.0, 0.0])
    ...     return fig
    >>> with rendering({"line": line}, ["png"]) as files:
    ...     table = b"t [s]\\n0\\n"  # written while the figures are drawn
    ...     sorted(files())
    ['line.png']
    """
    formats = tuple(formats)
    for fmt in formats:
        if fmt not in FORMATS:
            raise ValueError(f"figure format {fmt!r}: expected one of {', '.join(FORMATS)}")
    _JOBS[:] = list(jobs.items())
    try:
        with forked_started(_draw_all, [(k, formats) for k in range(len(_JOBS))]) as results:
            def files() -> dict[str, bytes]:
                out: dict[str, bytes] = {}
                for part in results():
                    out.update(part)
                return out

            yield files
    finally:
        _JOBS.clear()


# -- building blocks ------------------------------------------------------------------------------

def new_figure(width: float, height: float) -> Figure:
    """A figure of ``width`` x ``height`` inches, laid out by constrained layout.

    Examples
    --------
    >>> fig = new_figure(6.4, 3.0)
    >>> fig.get_size_inches().tolist(), type(fig.get_layout_engine()).__name__
    ([6.4, 3.0], 'ConstrainedLayoutEngine')
    """
    return Figure(figsize=(width, height), layout="constrained")


def case_title(fig: Figure, title: str, case: str = "") -> None:
    """The figure's title over a smaller line (wrapped to the figure's width) that states the case.

    Examples
    --------
    >>> fig = new_figure(6.4, 3.0)
    >>> case_title(fig, "actuator forces", "TTR robot, quarter ellipse, 801 samples")
    >>> fig.get_suptitle().splitlines()
    ['actuator forces', 'TTR robot, quarter ellipse, 801 samples']
    """
    chars = max(40, int(fig.get_figwidth() * 11))
    text = textwrap.fill(title, chars)
    if case:
        text += "\n" + textwrap.fill(case, chars)
    fig.suptitle(text, fontsize="medium")


def columns(ax) -> int:
    """Pixel columns of ``ax`` in the PNG (at least 100): the envelope's resolution.

    Examples
    --------
    >>> ax = new_figure(6.4, 3.0).subplots()
    >>> columns(ax) > 100  # about the axes' width in PNG pixels
    True
    """
    fig = ax.get_figure()
    width = ax.get_position().width * fig.get_figwidth() * PNG_DPI
    return max(100, int(width * COLUMNS_PER_PIXEL))


def series(ax, t: np.ndarray, y: np.ndarray, **style):
    """Plot ``y(t)`` reduced to its envelope over the axes' pixel columns; returns the line.

    Examples
    --------
    >>> import numpy as np
    >>> ax = new_figure(6.4, 3.0).subplots()
    >>> t = np.linspace(0.0, 8.0, 100_001)
    >>> line = series(ax, t, np.sin(40 * t))
    >>> line.get_xdata().size < t.size  # reduced to its envelope, extremes kept
    True
    >>> float(line.get_ydata().max()) == float(np.sin(40 * t).max())
    True
    """
    tr, yr = envelope(t, y, columns(ax))
    (line,) = ax.plot(tr, yr, **style)
    return line


def time_axis(ax, t: np.ndarray, label: bool) -> None:
    """A time axis over ``t`` (s) with a light grid; labelled ``t [s]`` when ``label`` (the bottom panel).

    Examples
    --------
    >>> import numpy as np
    >>> ax = new_figure(6.4, 3.0).subplots()
    >>> time_axis(ax, np.linspace(0.0, 8.0, 9), label=True)
    >>> [float(x) for x in ax.get_xlim()], ax.get_xlabel()
    ([0.0, 8.0], 't [s]')
    """
    ax.grid(True, alpha=0.3)
    if t[-1] > t[0]:
        ax.set_xlim(t[0], t[-1])
    if label:
        ax.set_xlabel("t [s]")


def events(ax, times: Sequence[float], **style) -> None:
    """Thin vertical lines at the given instants (breakpoints, steps).

    Examples
    --------
    >>> ax = new_figure(6.4, 3.0).subplots()
    >>> events(ax, [1.0, 7.0])
    >>> [line.get_xdata()[0] for line in ax.get_lines()]
    [1.0, 7.0]
    """
    kw = {"color": "0.6", "linewidth": 0.6, "linestyle": ":", **style}
    for x in times:
        ax.axvline(x, **kw)


def legend_outside(ax, **kw):
    """The axes' legend to its right, outside the data area.

    Examples
    --------
    >>> ax = new_figure(6.4, 3.0).subplots()
    >>> _ = ax.plot([0.0, 1.0], [0.0, 1.0], label="f10")
    >>> [text.get_text() for text in legend_outside(ax).get_texts()]
    ['f10']
    """
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize="small",
                     **kw)


DETAIL_CYCLES = 20
"""More weave cycles than this in a panel and they merge into a band: a detail panel shows a few."""

DETAIL_SHOWN = 3.0
"""Weave cycles shown in a detail panel."""

MOST_JOINTS = 12
"""Most joints or actuators a figure draws one by one (a panel or a legend entry each): beyond it
panels would be too flat and legends too long to read. The tables hold them all."""


def largest(values: np.ndarray, most: int = MOST_JOINTS) -> list[int]:
    """The columns of ``values`` (N, n) a figure draws: all of them up to ``most``, else the
    ``most`` of largest magnitude at any sample, in column order.

    Examples
    --------
    >>> import numpy as np
    >>> largest(np.array([[1.0, -5.0, 2.0, 0.5]]), most=2)
    [1, 2]
    """
    n = values.shape[1]
    if n <= most:
        return list(range(n))
    peak = np.abs(values).max(axis=0, initial=0.0)
    return sorted(int(j) for j in np.argsort(-peak, kind="stable")[:most])


def shown_note(shown: list[int], n: int, what: str, table: str) -> str:
    """The title's note on a figure that draws ``shown`` of ``n`` columns, or ``""``.

    Examples
    --------
    >>> shown_note([0, 4], 9, "largest peaks", "forces.csv")
    'the 2 of 9 with the largest peaks (all in forces.csv)'
    """
    return "" if len(shown) == n else f"the {len(shown)} of {n} with the {what} (all in {table})"


def detail_window(t: np.ndarray, cycle: float | None, y: np.ndarray) -> tuple[float, float] | None:
    """The time window of a detail panel: ``DETAIL_SHOWN`` weave cycles (``cycle``, s) around the
    largest ``|y|``, or None when the panel shows few enough cycles to read them.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 100.0, 10_001)
    >>> y = np.sin(2 * np.pi * t) * np.exp(-((t - 30.0) / 10.0) ** 2)
    >>> lo, hi = detail_window(t, 1.0, y)  # 100 cycles of 1 s: 3 of them around the peak
    >>> round(hi - lo, 6), bool(lo < 30.0 < hi)
    (3.0, True)
    >>> detail_window(t, 10.0, y) is None  # 10 cycles can be read whole
    True
    """
    span = float(t[-1] - t[0])
    if not cycle or cycle <= 0 or span <= DETAIL_CYCLES * cycle:
        return None
    k = int(np.argmax(np.abs(y)))
    half = DETAIL_SHOWN * cycle / 2
    lo = min(max(float(t[k]) - half, float(t[0])), float(t[-1]) - 2 * half)
    return lo, lo + 2 * half


def window(t: np.ndarray, lo: float, hi: float) -> slice:
    """The samples of ``t`` in ``[lo, hi]``, one more on each side, as a slice.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> t[window(t, 0.3, 0.5)]
    array([0.2, 0.3, 0.4, 0.5, 0.6])
    """
    a = max(int(np.searchsorted(t, lo, "left")) - 1, 0)
    b = min(int(np.searchsorted(t, hi, "right")) + 1, len(t))
    return slice(a, b)


LABEL_WRAP = 16
"""Longer axis labels put their unit on a second line: a URDF joint name and its unit
(``shoulder_lift_joint [rad/s^2]``) would run past a panel's height."""


def unit_label(name: str, unit: str) -> str:
    """``"name [unit]"``, on two lines when longer than :data:`LABEL_WRAP` characters.

    Examples
    --------
    >>> unit_label("f10", "N")
    'f10 [N]'
    >>> unit_label("shoulder_lift_joint", "rad/s^2").splitlines()
    ['shoulder_lift_joint', '[rad/s^2]']
    """
    if not unit:
        return name
    sep = "\n" if len(name) + len(unit) + 3 > LABEL_WRAP else " "
    return f"{name}{sep}[{unit}]"


def color(k: int) -> str:
    """The ``k``-th colour of the cycle in force now (``axes.prop_cycle``), fixed at build time so
    that a style applied around the builder holds when the figure is written later.

    Examples
    --------
    >>> color(0), color(1)  # matplotlib's default cycle
    ('#1f77b4', '#ff7f0e')
    """
    colors = matplotlib.rcParams["axes.prop_cycle"].by_key().get("color") or ["k"]
    return matplotlib.colors.to_hex(colors[k % len(colors)])
