"""Every figure of serialdyn, drawn with matplotlib from result objects.

The figure builders (:mod:`serialdyn.figures.ttr`, :mod:`serialdyn.figures.weld`) return
``matplotlib.figure.Figure`` objects made under the current rcParams, so a style sheet restyles
them (``with matplotlib.style.context("seaborn-v0_8-paper"): ...``); :func:`render` writes them
as PNG, SVG, PDF or EPS, in forked processes where there are several CPUs.

Long series are reduced for drawing to a min/max envelope per pixel column
(:func:`serialdyn.figures.reduce.envelope`), so peaks survive and files stay small whatever the
number of samples. The names below are imported on first use: importing this package does not
import matplotlib.
"""

from __future__ import annotations

import importlib

_LAZY = {
    "PNG_DPI": "serialdyn.figures.core",
    "FORMATS": "serialdyn.figures.core",
    "DEFAULT_FORMATS": "serialdyn.figures.core",
    "parse_formats": "serialdyn.figures.formats",
    "figure_bytes": "serialdyn.figures.core",
    "render": "serialdyn.figures.core",
    "envelope": "serialdyn.figures.reduce",
    "ttr_figures": "serialdyn.figures.ttr",
    "weld_figures": "serialdyn.figures.weld",
    "sweep_figures": "serialdyn.figures.sweep",
    "track_figures": "serialdyn.figures.track",
    "overlapping_texts": "serialdyn.figures.check",
    "legends_over_data": "serialdyn.figures.check",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'serialdyn.figures' has no attribute {name!r}")
