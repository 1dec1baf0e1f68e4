"""The line charts read back as the data they were drawn from: tick labels name the values at their
positions, the SVG curve maps back to the samples, and the PNG has the curve's colour there."""

import io
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from PIL import Image

from serialdyn import charts, parallel
from serialdyn.charts import Chart, Panel, axis_label, chart_png, chart_svg, layout, nice_ticks, tick_labels

SVG = "{http://www.w3.org/2000/svg}"
POINT_TOL = 0.006
"""SVG coordinates are written to 0.01 pt: half of that, and a little for rounding."""
SPAN_MIN = 1e-6
"""Smallest span of an axis relative to its values tested: the y axes always include zero, and a
time axis narrower than this would need an offset, which these charts do not draw."""
PIXEL_TOL = 3.0
"""How far, in pixels, the PNG curve's colour may lie from a sample's exact place: half the line
width (1.4 pt at 150 dpi is 2.9 px) and anti-aliasing."""


def sample_chart(n=201, title="a title"):
    t = np.linspace(0.0, 8.0, n)
    return Chart(t, (Panel(0.03 * np.sin(t) - 0.01, "f10", "N"),
                     Panel(2e-7 * np.cos(3 * t), "m32", "N m", charts.COLORS[1])), title=title)


def ticks_value(text):
    return float(text.replace("\u2212", "-"))


@given(lo=st.floats(-1e9, 1e9), span=st.floats(1e-9, 1e9), max_ticks=st.integers(4, 12))
def test_nice_ticks_are_round_inside_and_few(lo, span, max_ticks):
    hi = lo + span
    if span < SPAN_MIN * max(abs(lo), 1.0):
        return
    ticks = nice_ticks(lo, hi, max_ticks)
    assert 2 <= ticks.size <= max_ticks
    step = ticks[1] - ticks[0]
    assert np.allclose(np.diff(ticks), step, rtol=1e-6, atol=0)
    assert ticks[0] >= lo - 1e-6 * step and ticks[-1] <= hi + 1e-6 * step
    mantissa = step / 10.0 ** math.floor(math.log10(step) + 1e-9)
    assert any(abs(mantissa - m) < 1e-6 for m in (1.0, 2.0, 2.5, 5.0, 10.0))


@pytest.mark.parametrize(("ticks", "labels", "e"), [
    ([0.0, 0.01, 0.02, 0.03], ["0.00", "0.01", "0.02", "0.03"], 0),
    ([-0.04, -0.02, 0.0], ["\u22120.04", "\u22120.02", "0.00"], 0),
    ([0.0, 2.5, 5.0], ["0.0", "2.5", "5.0"], 0),
    ([0.0, 2.0, 4.0, 6.0, 8.0], ["0", "2", "4", "6", "8"], 0),
    ([-1e-6, -5e-7, 0.0], ["\u22121.0", "\u22120.5", "0.0"], -6),
    ([0.0, 25000.0, 50000.0], ["0.0", "2.5", "5.0"], 4),
])
def test_tick_labels(ticks, labels, e):
    assert tick_labels(np.array(ticks)) == (labels, e)


@given(lo=st.floats(-1e6, 1e6), span=st.floats(1e-8, 1e8))
def test_tick_labels_read_back_as_the_ticks(lo, span):
    if span < SPAN_MIN * max(abs(lo), 1.0):
        return
    ticks = nice_ticks(lo, lo + span, 6)
    labels, e = tick_labels(ticks)
    step = ticks[1] - ticks[0]
    values = np.array([ticks_value(s) for s in labels]) * 10.0**e
    assert np.allclose(values, ticks, rtol=0, atol=1e-6 * step)
    assert len(set(labels)) == len(labels)


def test_axis_labels():
    assert axis_label("f10", "N") == "f10 [N]"
    assert axis_label("m32", "N m", -7) == "m32 [\u00d710\u207b\u2077 N m]"
    assert axis_label("ratio", "", 3) == "ratio [\u00d710\u00b3]"
    assert axis_label("ratio", "") == "ratio"


def test_svg_curve_and_tick_labels_map_back_to_the_data():
    chart = sample_chart()
    lay = layout(chart)
    root = ET.fromstring(chart_svg(chart))
    assert float(root.get("width").removesuffix("pt")) == pytest.approx(lay.width)
    lines = list(root.iter(f"{SVG}polyline"))
    texts = [(float(el.get("x")), float(el.get("y")), el.text, el.get("transform")) for el in root.iter(f"{SVG}text")]
    for k, panel in enumerate(chart.panels):
        curve = [el for el in lines if el.get("stroke") == panel.color]
        assert len(curve) == 1
        xy = np.array([p.split(",") for p in curve[0].get("points").split()], dtype=float)
        ax, ay = lay.x_axes[k], lay.y_axes[k]
        assert np.allclose(xy[:, 0], ax(chart.x), rtol=0, atol=POINT_TOL)
        assert np.allclose(xy[:, 1], ay(panel.y), rtol=0, atol=POINT_TOL)
        # Every y tick label left of the panel lies at the height of its value.
        e = lay.y_exponents[k]
        on_panel = [(y, s) for x, y, s, turn in texts
                    if turn is None and x < ax.p0 and ay.p1 - 10 < y < ay.p0 + 10]
        assert len(on_panel) >= 2
        for y, s in on_panel:
            assert float(ay(ticks_value(s) * 10.0**e)) == pytest.approx(y - 0.35 * charts.LABEL_SIZE, abs=POINT_TOL)
        assert axis_label(panel.name, panel.unit, e) in [s for *_, s, turn in texts if turn]
    assert "a title" in [s for *_, s, _ in texts]
    # The second panel's values are of order 1e-7: its labels are written in units of 1e-7.
    assert "m32 [\u00d710\u207b\u2077 N m]" in [s for *_, s, _ in texts]


def test_png_has_the_curve_where_the_samples_are():
    chart = sample_chart()
    lay = layout(chart)
    img = np.asarray(Image.open(io.BytesIO(chart_png(chart))).convert("RGB")).astype(float)
    px = charts.PNG_DPI / 72.0
    assert img.shape[:2] == (round(lay.height * px), round(lay.width * px))
    assert np.all(img[0, 0] == 255) and np.all(img[-1, -1] == 255)
    r = math.ceil(PIXEL_TOL)
    for k, panel in enumerate(chart.panels):
        color = np.array(charts._rgb(panel.color), dtype=float)
        cols, rows = lay.x_axes[k](chart.x) * px, lay.y_axes[k](panel.y) * px
        for c, row in zip(cols[5:-5:10], rows[5:-5:10], strict=True):
            i, j = round(row - 0.5), round(c - 0.5)
            window = img[i - r: i + r + 1, j - r: j + r + 1].reshape(-1, 3)
            assert np.abs(window - color).max(axis=1).min() < 40, f"panel {k}: no curve near pixel {(i, j)}"


def test_png_draws_the_rotated_axis_label():
    chart = sample_chart()
    lay = layout(chart)
    img = np.asarray(Image.open(io.BytesIO(chart_png(chart))).convert("L"))
    px = charts.PNG_DPI / 72.0
    ay = lay.y_axes[0]
    band = img[round(ay.p1 * px): round(ay.p0 * px), : round(8.0 * px + 1.5 * charts.LABEL_SIZE * px)]
    dark_rows = np.flatnonzero((band < 128).any(axis=1))
    # "f10 [N]" reads upwards along the panel's middle: its ink is taller than wide.
    assert dark_rows.size > 0 and np.ptp(dark_rows) > 3 * charts.LABEL_SIZE * px


def test_same_chart_same_bytes():
    assert chart_png(sample_chart()) == chart_png(sample_chart())
    assert chart_svg(sample_chart()) == chart_svg(sample_chart())


def test_single_sample_is_a_dot():
    chart = sample_chart(n=1)
    root = ET.fromstring(chart_svg(chart))
    assert {el.get("fill") for el in root.iter(f"{SVG}circle")} == {p.color for p in chart.panels}
    img = np.asarray(Image.open(io.BytesIO(chart_png(chart))).convert("RGB")).astype(float)
    color = np.array(charts._rgb(chart.panels[0].color), dtype=float)
    assert (np.abs(img - color).max(axis=2) < 10).sum() > 10


def test_constant_and_zero_series_have_a_range():
    t = np.linspace(0.0, 1.0, 5)
    for y in (np.zeros(5), np.full(5, 3.0), np.full(5, -2e-9)):
        lay = layout(Chart(t, (Panel(y, "f", "N"),)))
        ay = lay.y_axes[0]
        assert ay.lo < min(y.min(), 0.0) and ay.hi > max(y.max(), 0.0)
        assert np.all(np.isfinite(ay(y)))


def test_bad_data_is_an_error_naming_the_panel():
    t = np.linspace(0.0, 1.0, 5)
    y = np.array([0.0, 1.0, np.nan, 1.0, 0.0])
    with pytest.raises(ValueError, match=r"panel 0 \('f21'\) is not finite at x = 0.5"):
        Chart(t, (Panel(y, "f21", "N"),))
    with pytest.raises(ValueError, match=r"panel 0 \('f21'\) has shape \(4,\), x has \(5,\)"):
        Chart(t, (Panel(y[:4], "f21", "N"),))
    with pytest.raises(ValueError, match="non-decreasing"):
        Chart(t[::-1], (Panel(y, "f21", "N"),))
    with pytest.raises(ValueError, match="at least one panel"):
        Chart(t, ())


def test_without_dejavu_the_png_uses_pillows_font(monkeypatch):
    with_dejavu = chart_png(sample_chart())
    monkeypatch.setattr(charts, "_font_file", lambda: None)
    charts._font.cache_clear()
    try:
        png = chart_png(sample_chart())
    finally:
        charts._font.cache_clear()
    assert png.startswith(b"\x89PNG") and png != with_dejavu


def test_charts_are_the_same_drawn_in_forked_processes_or_not(monkeypatch):
    named = {"a": sample_chart(), "b": sample_chart(n=50, title="")}
    forked = charts.render_charts(named)
    monkeypatch.setattr(parallel, "cpu_count", lambda: 1)
    assert charts.render_charts(named) == forked
    assert set(forked) == {"a.png", "a.svg", "b.png", "b.svg"}
