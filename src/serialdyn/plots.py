"""Figures of results (matplotlib, imported here only). Each function takes result objects and
returns a ``matplotlib.figure.Figure``; :func:`figure_bytes` renders one to PNG or SVG.

Margins are fixed rather than computed by a layout engine, which would double the rendering time
of the command's figures."""

from __future__ import annotations

import io
from collections.abc import Callable, Mapping, Sequence
from functools import partial

import matplotlib
from matplotlib.figure import Figure

from serialdyn.charts import PNG_DPI
from serialdyn.parallel import forked_map


def figure_bytes(fig: Figure, fmt: str) -> bytes:
    """The figure rendered as ``fmt`` (``"png"`` or ``"svg"``); the same figure gives the same bytes."""
    buf = io.BytesIO()
    # A fixed salt and no date make SVG element ids and content reproducible from run to run.
    with matplotlib.rc_context({"svg.hashsalt": "serialdyn"}):
        fig.savefig(buf, format=fmt, dpi=PNG_DPI, metadata={"Date": None} if fmt == "svg" else None)
    return buf.getvalue()


FigureJob = tuple[Callable[..., Figure], tuple]
"""A figure to draw: a module-level function returning a Figure, and its arguments."""


def _draw(item: tuple[str, FigureJob], formats: Sequence[str]) -> dict[str, bytes]:
    name, (build, args) = item
    fig = build(*args)
    return {f"{name}.{fmt}": figure_bytes(fig, fmt) for fmt in formats}


def render_figures(jobs: Mapping[str, FigureJob], formats: Sequence[str] = ("png", "svg")) -> dict[str, bytes]:
    """Draw every figure in every format: ``{"name.fmt": bytes}``.

    Drawing takes most of a command's run time, so on several CPUs the figures are drawn in forked
    processes; the files are the same either way.
    """
    out: dict[str, bytes] = {}
    for files in forked_map(partial(_draw, formats=formats), jobs.items()):
        out.update(files)
    return out
