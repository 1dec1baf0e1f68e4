"""Checks of a figure's layout through matplotlib's renderer: text boxes that overlap or leave the
figure, and legends drawn over data."""

from __future__ import annotations

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.text import Text
from matplotlib.transforms import Bbox

from serialdyn.figures.core import PNG_DPI

TOUCH = 0.5
"""Pixels two boxes may share (anti-aliased edges of adjacent glyph boxes) before they overlap."""


def drawn_texts(fig: Figure) -> list[tuple[str, Bbox]]:
    """Every non-empty text the renderer draws, with its box in pixels at the PNG resolution.

    The texts are those whose ``draw`` the figure's draw calls (tick labels outside the view are
    not drawn), recorded during one draw of the whole figure.

    Examples
    --------
    >>> from serialdyn.figures.core import new_figure
    >>> fig = new_figure(3.0, 2.0)
    >>> _ = fig.subplots().set_title("forces")
    >>> [text for text, box in drawn_texts(fig) if text == "forces"]
    ['forces']
    """
    canvas = FigureCanvasAgg(fig)
    fig.set_dpi(PNG_DPI)
    renderer = canvas.get_renderer()
    drawn: list[Text] = []
    draw = Text.draw

    def record(self, renderer):
        if self.get_visible() and self.get_text().strip():
            drawn.append(self)
        return draw(self, renderer)

    Text.draw = record
    try:
        fig.draw(renderer)
    finally:
        Text.draw = draw
    seen, out = set(), []
    for text in drawn:
        if id(text) not in seen:
            seen.add(id(text))
            out.append((text.get_text(), text.get_window_extent(renderer)))
    return out


def overlapping_texts(fig: Figure) -> list[tuple[str, str]]:
    """Pairs of drawn texts whose boxes overlap, and texts that stick out of the figure (paired
    with ``"<figure edge>"``); empty for a clean layout.

    Examples
    --------
    >>> from serialdyn.figures.core import new_figure
    >>> fig = new_figure(3.0, 2.0)
    >>> ax = fig.subplots()
    >>> _ = ax.text(0.5, 0.5, "one"), ax.text(0.5, 0.5, "two")  # drawn on top of each other
    >>> overlapping_texts(fig)
    [('one', 'two')]
    """
    boxes = drawn_texts(fig)
    w, h = fig.get_figwidth() * PNG_DPI, fig.get_figheight() * PNG_DPI
    bad = []
    for i, (a, ba) in enumerate(boxes):
        if ba.x0 < -TOUCH or ba.y0 < -TOUCH or ba.x1 > w + TOUCH or ba.y1 > h + TOUCH:
            bad.append((a, "<figure edge>"))
        for b, bb in boxes[i + 1:]:
            dx = min(ba.x1, bb.x1) - max(ba.x0, bb.x0)
            dy = min(ba.y1, bb.y1) - max(ba.y0, bb.y0)
            if dx > TOUCH and dy > TOUCH:
                bad.append((a, b))
    return bad


def legends_over_data(fig: Figure) -> list[str]:
    """Labels of the lines that have a drawn point under a legend box of their own axes.

    Examples
    --------
    >>> from serialdyn.figures.core import legend_outside, new_figure
    >>> fig = new_figure(4.0, 2.0)
    >>> ax = fig.subplots()
    >>> import numpy as np
    >>> x = np.linspace(0.0, 1.0, 101)
    >>> _ = ax.plot(x, 1.0 - x**8, label="f10")  # high along the whole top left
    >>> _ = ax.legend(loc="upper left")  # on the line
    >>> legends_over_data(fig)
    ['f10']
    >>> _ = legend_outside(ax)
    >>> legends_over_data(fig)
    []
    """
    fig.set_dpi(PNG_DPI)
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    hidden = []
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is None or ax.name == "3d":
            continue
        box = legend.get_window_extent(renderer)
        for line in ax.get_lines():
            xy = line.get_transform().transform(line.get_xydata())
            inside = ((xy[:, 0] > box.x0) & (xy[:, 0] < box.x1) & (xy[:, 1] > box.y0) & (xy[:, 1] < box.y1))
            if inside.any():
                hidden.append(line.get_label())
    return hidden
