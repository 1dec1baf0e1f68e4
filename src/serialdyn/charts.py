"""Line charts of quantities over time, written as SVG and PNG without matplotlib.

The ``ttr`` command must write its table and figures in well under a second, and importing
matplotlib alone takes about half a second. These charts (one or more panels stacked on a shared
time axis, as the seed paper's Figs. 2-4) are laid out once in points (1/72 in, origin at the top
left, y downwards) as a list of lines and texts; :func:`chart_svg` writes that list as SVG text and
:func:`chart_png` rasterises it with Pillow, supersampled for anti-aliasing. Text uses DejaVu Sans,
matplotlib's default font, so these charts look like the other figures of the package.
"""

from __future__ import annotations

import importlib.util
import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from html import escape
from pathlib import Path

import numpy as np

from serialdyn.dynamics.common import JointForces
from serialdyn.parallel import forked_map

PNG_DPI = 150
"""Resolution of every PNG figure of the package, in pixels per inch."""

COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f")
"""Line colours of successive panels (matplotlib's default cycle)."""

FONT_FAMILY = "DejaVu Sans, Bitstream Vera Sans, Arial, Helvetica, sans-serif"
# Sizes in points, matplotlib's defaults where it has one.
LABEL_SIZE = 10.0
TITLE_SIZE = 12.0
LINE_WIDTH = 1.4
FRAME_WIDTH = 0.8
TICK_LENGTH = 3.5
TICK_PAD = 3.5
Y_TICK_SPACING = 28.0
X_TICK_SPACING = 50.0
"""Least room between tick labels, in points; the tick count follows the size of the axes."""
GRID_COLOR = "#e7e7e7"
ZERO_COLOR = "#808080"
DOT = 3.0
"""Diameter of the dot that shows a single sample, in line widths."""
MARGIN = 0.05
"""Fraction of the data's span left free above and below it."""

_SUPERSAMPLE = 3
# Advance widths of DejaVu Sans in em, to leave room for the widest tick label without measuring
# text; other characters are taken as 0.65 em.
_ADVANCE = {**dict.fromkeys("0123456789", 0.636), ".": 0.318, "\u2212": 0.838}


@dataclass(frozen=True)
class Panel:
    """One curve ``y(x)`` in its own axes.

    Attributes
    ----------
    y : ndarray, shape (N,)
        Values, finite, in ``unit``.
    name, unit : str
        The quantity and its unit, labelled ``"name [unit]"`` (e.g. ``"f10 [N]"``), or
        ``"name [×10ᵉ unit]"`` when the values are written in units of a power of ten.
    color : str
        Line colour, ``#rrggbb``.
    """

    y: np.ndarray
    name: str
    unit: str
    color: str = COLORS[0]


@dataclass(frozen=True)
class Chart:
    """Panels stacked vertically over one x axis (time, as a rule).

    Attributes
    ----------
    x : ndarray, shape (N,)
        Abscissae, increasing, shared by every panel.
    panels : tuple of Panel
        From top to bottom.
    x_name, x_unit : str
        The abscissa and its unit, labelled under the bottom panel.
    title : str
        Over the top panel.
    width, panel_height : float
        Size in inches: the whole width, and the height of each panel's axes.
    """

    x: np.ndarray
    panels: tuple[Panel, ...]
    x_name: str = "t"
    x_unit: str = "s"
    title: str = ""
    width: float = 6.4
    panel_height: float = 2.8

    def __post_init__(self) -> None:
        x = np.asarray(self.x, dtype=float)
        if x.ndim != 1 or x.size == 0:
            raise ValueError(f"Chart: x must be a non-empty 1-D array, got shape {x.shape}")
        if not np.all(np.isfinite(x)) or np.any(np.diff(x) < 0):
            raise ValueError("Chart: x must be finite and non-decreasing")
        if not self.panels:
            raise ValueError("Chart: at least one panel is needed")
        for k, p in enumerate(self.panels):
            y = np.asarray(p.y, dtype=float)
            if y.shape != x.shape:
                raise ValueError(f"Chart: panel {k} ({p.name!r}) has shape {y.shape}, x has {x.shape}")
            bad = np.flatnonzero(~np.isfinite(y))
            if bad.size:
                raise ValueError(f"Chart: panel {k} ({p.name!r}) is not finite at x = {x[bad[0]]:g}")


@dataclass(frozen=True)
class Line:
    """A polyline in points, ``xy`` of shape (K, 2); a single point is drawn as a dot of diameter
    ``DOT * width``."""

    xy: np.ndarray
    color: str
    width: float


@dataclass(frozen=True)
class Text:
    """A text whose baseline passes through ``(x, y)``; ``anchor`` is where ``x`` falls along it
    (``"start"``, ``"middle"``, ``"end"``); ``vertical`` turns it 90 degrees anticlockwise about
    ``(x, y)``."""

    x: float
    y: float
    text: str
    size: float
    anchor: str = "middle"
    vertical: bool = False


@dataclass(frozen=True)
class Axis:
    """The map from data to points of one axis: ``lo`` to ``p0`` and ``hi`` to ``p1``."""

    lo: float
    hi: float
    p0: float
    p1: float

    def __call__(self, v: np.ndarray | float) -> np.ndarray:
        return self.p0 + (np.asarray(v, dtype=float) - self.lo) * ((self.p1 - self.p0) / (self.hi - self.lo))


@dataclass(frozen=True)
class Layout:
    """A chart laid out in points: its size, the axes of each panel, the power of ten its y tick
    labels are written in units of, and what to draw, in order."""

    width: float
    height: float
    x_axes: tuple[Axis, ...]
    y_axes: tuple[Axis, ...]
    y_exponents: tuple[int, ...]
    items: tuple[Line | Text, ...]


def nice_ticks(lo: float, hi: float, max_ticks: int) -> np.ndarray:
    """Round tick values in ``[lo, hi]``: multiples of 1, 2, 2.5 or 5 times a power of ten, at
    most ``max_ticks`` of them and at least two when ``max_ticks >= 4``."""
    if not hi > lo:
        raise ValueError(f"nice_ticks: need lo < hi, got {lo!r}, {hi!r}")
    raw = (hi - lo) / max(max_ticks - 1, 1)
    mag = 10.0 ** math.floor(math.log10(raw))
    for m in (1.0, 2.0, 2.5, 5.0, 10.0):
        step = m * mag
        first, last = math.ceil(lo / step - 1e-9), math.floor(hi / step + 1e-9)
        if last - first + 1 <= max_ticks:
            break
    return np.arange(first, last + 1) * step


def tick_labels(ticks: np.ndarray) -> tuple[list[str], int]:
    """Labels of evenly spaced ``ticks`` with as many decimals as their step needs, and the power
    of ten ``e`` they are written in units of (0 unless the values are below 1e-3 or above 1e4,
    when the labels read ``value / 10**e``)."""
    step = float(ticks[1] - ticks[0]) if ticks.size > 1 else abs(float(ticks[0])) or 1.0
    big = float(np.abs(ticks).max())
    e = math.floor(math.log10(big)) if big > 0 and not 1e-3 <= big < 1e4 else 0
    scaled = ticks / 10.0**e
    step /= 10.0**e
    decimals = max(0, -math.floor(math.log10(step) + 1e-9))
    while decimals < 12 and abs(round(step, decimals) - step) > 1e-9 * step:
        decimals += 1
    labels = []
    for v in scaled:
        s = f"{0.0 if abs(v) < 1e-9 * step else v:.{decimals}f}"
        labels.append(s.replace("-", "\u2212"))
    return labels, e


def _text_width(s: str, size: float) -> float:
    return size * sum(_ADVANCE.get(c, 0.65) for c in s)


def _y_limits(y: np.ndarray) -> tuple[float, float]:
    # Zero is always shown: the sign of a force matters.
    lo, hi = min(float(y.min()), 0.0), max(float(y.max()), 0.0)
    if hi == lo:
        return -1.0, 1.0
    pad = MARGIN * (hi - lo)
    return lo - pad, hi + pad


def _x_limits(x: np.ndarray) -> tuple[float, float]:
    lo, hi = float(x[0]), float(x[-1])
    if hi > lo:
        return lo, hi
    half = max(abs(lo), 1.0) * 0.5
    return lo - half, hi + half


def layout(chart: Chart) -> Layout:
    """Place the frames, ticks, grid, zero lines, curves and texts of ``chart``, in points."""
    x = np.asarray(chart.x, dtype=float)
    ys = [np.asarray(p.y, dtype=float) for p in chart.panels]
    ylims = [_y_limits(y) for y in ys]
    panel_h = chart.panel_height * 72.0
    yticks = [nice_ticks(lo, hi, max(2, int(panel_h // Y_TICK_SPACING) + 1)) for lo, hi in ylims]
    ylabels = [tick_labels(t) for t in yticks]
    widest = max(_text_width(s, LABEL_SIZE) for labels, _ in ylabels for s in labels)
    left = 8.0 + 1.2 * LABEL_SIZE + 6.0 + widest + TICK_PAD + TICK_LENGTH
    right = 16.0
    top = 10.0 + (1.6 * TITLE_SIZE if chart.title else 0.0)
    gap = 12.0
    bottom = TICK_LENGTH + TICK_PAD + 1.2 * LABEL_SIZE + 6.0 + 1.2 * LABEL_SIZE + 8.0
    width = chart.width * 72.0
    n = len(chart.panels)
    height = top + n * panel_h + (n - 1) * gap + bottom
    x0, x1 = left, width - right

    xlo, xhi = _x_limits(x)
    xticks = nice_ticks(xlo, xhi, max(2, int((x1 - x0) // X_TICK_SPACING) + 1))
    xlabels, xe = tick_labels(xticks)

    items: list[Line | Text] = []
    x_axes, y_axes = [], []
    for k, (panel, y) in enumerate(zip(chart.panels, ys, strict=True)):
        py0 = top + k * (panel_h + gap)
        py1 = py0 + panel_h
        ax, ay = Axis(xlo, xhi, x0, x1), Axis(*ylims[k], py1, py0)
        x_axes.append(ax)
        y_axes.append(ay)
        for tx in ax(xticks):
            items.append(Line(np.array([[tx, py0], [tx, py1]]), GRID_COLOR, 0.8))
        for ty in ay(yticks[k]):
            items.append(Line(np.array([[x0, ty], [x1, ty]]), GRID_COLOR, 0.8))
        zero = float(ay(0.0))
        items.append(Line(np.array([[x0, zero], [x1, zero]]), ZERO_COLOR, 0.6))
        items.append(Line(np.column_stack([ax(x), ay(y)]), panel.color, LINE_WIDTH))
        items.append(Line(np.array([[x0, py0], [x1, py0], [x1, py1], [x0, py1], [x0, py0]]), "#000000",
                          FRAME_WIDTH))
        labels, e = ylabels[k]
        for ty, s in zip(ay(yticks[k]), labels, strict=True):
            items.append(Line(np.array([[x0 - TICK_LENGTH, ty], [x0, ty]]), "#000000", FRAME_WIDTH))
            items.append(Text(x0 - TICK_LENGTH - TICK_PAD, ty + 0.35 * LABEL_SIZE, s, LABEL_SIZE, "end"))
        items.append(Text(8.0 + LABEL_SIZE, (py0 + py1) / 2, axis_label(panel.name, panel.unit, e), LABEL_SIZE,
                          vertical=True))
        for tx in ax(xticks):
            items.append(Line(np.array([[tx, py1], [tx, py1 + TICK_LENGTH]]), "#000000", FRAME_WIDTH))
        if k == n - 1:
            base = py1 + TICK_LENGTH + TICK_PAD + LABEL_SIZE
            for tx, s in zip(ax(xticks), xlabels, strict=True):
                items.append(Text(tx, base, s, LABEL_SIZE))
            items.append(Text((x0 + x1) / 2, base + 6.0 + 1.2 * LABEL_SIZE, axis_label(chart.x_name, chart.x_unit, xe),
                              LABEL_SIZE))
    if chart.title:
        items.append(Text((x0 + x1) / 2, top - 0.6 * TITLE_SIZE, chart.title, TITLE_SIZE))
    return Layout(width, height, tuple(x_axes), tuple(y_axes), tuple(e for _, e in ylabels), tuple(items))


def axis_label(name: str, unit: str, e: int = 0) -> str:
    """``"name [unit]"``, or ``"name [×10ᵉ unit]"`` for tick labels written in units of ``10**e``."""
    scale = f"\u00d710{_superscript(e)}" if e else ""
    return f"{name} [{scale}{' ' if scale and unit else ''}{unit}]" if scale or unit else name


_SUPERSCRIPTS = str.maketrans("-0123456789", "\u207b\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076\u2077\u2078\u2079")


def _superscript(e: int) -> str:
    return str(e).translate(_SUPERSCRIPTS)


def chart_svg(chart: Chart) -> bytes:
    """``chart`` as an SVG document (sizes in points, texts as text); the same chart gives the
    same bytes."""
    lay = layout(chart)
    out = [
        '<?xml version="1.0" encoding="utf-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{lay.width:.1f}pt" height="{lay.height:.1f}pt" '
        f'viewBox="0 0 {lay.width:.1f} {lay.height:.1f}">',
        f'<rect width="{lay.width:.1f}" height="{lay.height:.1f}" fill="#ffffff"/>',
        f'<g font-family="{FONT_FAMILY}" fill="#000000">',
    ]
    for item in lay.items:
        if isinstance(item, Line) and len(item.xy) == 1:
            out.append(f'<circle cx="{item.xy[0, 0]:.2f}" cy="{item.xy[0, 1]:.2f}" r="{DOT * item.width / 2:g}" '
                       f'fill="{item.color}"/>')
        elif isinstance(item, Line):
            pts = " ".join(f"{px:.2f},{py:.2f}" for px, py in item.xy)
            out.append(f'<polyline points="{pts}" fill="none" stroke="{item.color}" '
                       f'stroke-width="{item.width:g}" stroke-linejoin="round" stroke-linecap="butt"/>')
        else:
            turn = f' transform="rotate(-90 {item.x:.2f} {item.y:.2f})"' if item.vertical else ""
            out.append(f'<text x="{item.x:.2f}" y="{item.y:.2f}" font-size="{item.size:g}" '
                       f'text-anchor="{item.anchor}"{turn}>{escape(item.text)}</text>')
    out += ["</g>", "</svg>", ""]
    return "\n".join(out).encode()


@cache
def _font_file() -> Path | None:
    # matplotlib ships DejaVu Sans; its location is found without importing matplotlib.
    spec = importlib.util.find_spec("matplotlib")
    for root in (spec.submodule_search_locations or []) if spec else []:
        path = Path(root) / "mpl-data" / "fonts" / "ttf" / "DejaVuSans.ttf"
        if path.is_file():
            return path
    return None


@cache
def _font(px: int):
    from PIL import ImageFont

    path = _font_file()
    return ImageFont.truetype(str(path), px) if path else ImageFont.load_default(px)


def _rgb(color: str) -> tuple[int, int, int]:
    return int(color[1:3], 16), int(color[3:5], 16), int(color[5:7], 16)


def _sharp_turns(xy: np.ndarray) -> np.ndarray:
    """Indices of the inner vertices of a polyline where it turns by more than 0.2 rad."""
    d = np.diff(xy, axis=0)
    heading = np.arctan2(d[:, 1], d[:, 0])
    turn = np.angle(np.exp(1j * np.diff(heading)))
    return np.flatnonzero(np.abs(turn) > 0.2) + 1


def chart_png(chart: Chart, dpi: float = PNG_DPI) -> bytes:
    """``chart`` as a PNG image at ``dpi`` pixels per inch; the same chart gives the same bytes."""
    from PIL import Image, ImageDraw

    lay = layout(chart)
    px = dpi / 72.0
    size = (round(lay.width * px), round(lay.height * px))
    s = px * _SUPERSAMPLE
    img = Image.new("RGB", (size[0] * _SUPERSAMPLE, size[1] * _SUPERSAMPLE), "#ffffff")
    draw = ImageDraw.Draw(img)
    for item in lay.items:
        if isinstance(item, Line):
            xy = item.xy * s
            width = max(1, round(item.width * s))
            if len(xy) == 1:
                (a, b), r = xy[0], DOT * width / 2
                draw.ellipse((a - r, b - r, a + r, b + r), fill=_rgb(item.color))
                continue
            draw.line([(float(a), float(b)) for a, b in xy], fill=_rgb(item.color), width=width)
            # Pillow leaves a notch where thick segments meet at an angle; a disc fills it.
            for a, b in xy[_sharp_turns(xy)]:
                r = width / 2
                draw.ellipse((a - r, b - r, a + r, b + r), fill=_rgb(item.color))
            continue
        font = _font(round(item.size * s))
        anchor = {"start": "ls", "middle": "ms", "end": "rs"}[item.anchor]
        if not item.vertical:
            draw.text((item.x * s, item.y * s), item.text, font=font, fill="#000000", anchor=anchor)
            continue
        # Drawn level about the centre of a square mask, turned about that centre, then stamped.
        side = 2 * math.ceil(font.getlength(item.text) + item.size * s)
        mask = Image.new("L", (side, side), 0)
        ImageDraw.Draw(mask).text((side / 2, side / 2), item.text, font=font, fill=255, anchor=anchor)
        mask = mask.rotate(90)
        img.paste((0, 0, 0), (round(item.x * s - side / 2), round(item.y * s - side / 2)), mask)
    buf = io.BytesIO()
    img.reduce(_SUPERSAMPLE).save(buf, format="png", compress_level=3, dpi=(dpi, dpi))
    return buf.getvalue()


def chart_files(item: tuple[str, Chart]) -> dict[str, bytes]:
    """``{"name.png": ..., "name.svg": ...}`` for one named chart."""
    name, chart = item
    return {f"{name}.png": chart_png(chart), f"{name}.svg": chart_svg(chart)}


def render_charts(charts: Mapping[str, Chart]) -> dict[str, bytes]:
    """Every chart as PNG and SVG, ``{"name.fmt": bytes}``, drawn on all CPUs."""
    out: dict[str, bytes] = {}
    for files in forked_map(chart_files, charts.items()):
        out.update(files)
    return out


def joint_force_chart(forces: JointForces, j: int, label: str, unit: str, title: str = "") -> Chart:
    """One actuator force or torque over time (the seed paper's Figs. 2-4)."""
    return Chart(forces.t, (Panel(forces.Q[:, j], label, unit),), title=title or f"{label}(t)")


def joint_forces_chart(forces: JointForces, labels: Sequence[str], units: Sequence[str], title: str = "") -> Chart:
    """All actuator forces and torques over time, one panel each, sharing the time axis."""
    panels = tuple(Panel(forces.Q[:, j], labels[j], units[j], COLORS[j % len(COLORS)])
                   for j in range(forces.Q.shape[1]))
    return Chart(forces.t, panels, title=title, panel_height=1.9)
