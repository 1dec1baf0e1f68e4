"""Figures of a study (matplotlib, imported only when a figure is drawn): the Pareto front of two
objectives and maps of metrics over two variables. Each function returns a ``matplotlib.figure.Figure``."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure

from serialdyn.studies.analysis import Map


def _label(name: str, unit: str) -> str:
    return f"{name} [{unit}]" if unit and unit != "1" else name


def pareto_figure(x: np.ndarray, y: np.ndarray, labels: tuple[str, str], reachable: np.ndarray,
                  feasible: np.ndarray, front: np.ndarray, best: Sequence[tuple[int, str]], title: str) -> Figure:
    """Every reachable variant in the plane of two objectives, the feasible ones filled, the Pareto front
    joined, the best of each objective marked."""
    fig = Figure(figsize=(6.4, 4.8))
    fig.subplots_adjust(left=0.15, right=0.97, bottom=0.12, top=0.9)
    ax = fig.subplots()
    other = reachable & ~feasible
    if other.any():
        ax.scatter(x[other], y[other], s=14, facecolors="none", edgecolors="0.6",
                   label="reachable, a constraint fails")
    ax.scatter(x[feasible], y[feasible], s=14, color="C0", label="feasible")
    if front.size:
        ax.plot(x[front], y[front], "-o", color="C3", markersize=5, linewidth=1.2, label="Pareto front")
    for k, (row, name) in enumerate(best):
        ax.scatter([x[row]], [y[row]], marker="*", s=180, color=f"C{k + 1}", edgecolors="k", zorder=5,
                   label=f"best {name} (variant {row})")
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=11)
    return fig


def map_figure(maps: Sequence[Map], units: dict[str, str], bounds: dict[str, tuple[float, float]],
               best: tuple[float, float] | None, title: str) -> Figure:
    """One panel per metric over the two variables; ``bounds`` fixes the colour range of a metric (reached:
    0 to 1), the others span their values. A cross where no variant qualifies (out of reach, or a
    constraint fails), a star on the best variant."""
    n = len(maps)
    fig = Figure(figsize=(4.6 * n + 0.6, 4.8))
    fig.subplots_adjust(left=0.1 if n > 1 else 0.16, right=0.97, bottom=0.2, top=0.86, wspace=0.35)
    axes = fig.subplots(1, n, squeeze=False)[0]
    for ax, m in zip(axes, maps, strict=True):
        label = _label(m.metric, units.get(m.metric, ""))
        lo, hi = bounds.get(m.metric, (-np.inf, np.inf))
        norm = {"vmin": lo, "vmax": hi} if np.isfinite(lo) and np.isfinite(hi) else {}
        if m.gridded:
            data = np.ma.masked_invalid(m.value)
            cmap = _cmap()
            if m.x.size > 1 and m.y.size > 1:
                mesh = ax.pcolormesh(_edges(m.x), _edges(m.y), data, cmap=cmap, shading="flat", **norm)
            else:
                mesh = ax.scatter(np.repeat(m.x[None, :], m.y.size, 0), np.repeat(m.y[:, None], m.x.size, 1),
                                  c=data, cmap=cmap, s=120, marker="s", **norm)
            iy, ix = np.nonzero(~np.isfinite(m.value))
            xs, ys = m.x[ix], m.y[iy]
        else:
            ok = np.isfinite(m.value)
            mesh = ax.scatter(m.x[ok], m.y[ok], c=m.value[ok], cmap=_cmap(), s=30, **norm)
            xs, ys = m.x[~ok], m.y[~ok]
        if xs.size:
            ax.scatter(xs, ys, marker="x", color="0.35", s=25, label="no variant qualifies")
        fig.colorbar(mesh, ax=ax, label=label)
        if best is not None:
            ax.scatter([best[0]], [best[1]], marker="*", s=220, color="w", edgecolors="k", zorder=5,
                       label="best variant")
        ax.set_xlabel(_label(m.x_name, units.get(m.x_name, "")))
        ax.set_ylabel(_label(m.y_name, units.get(m.y_name, "")))
        ax.set_title(label, fontsize=10)
        ax.set_aspect("equal" if units.get(m.x_name) == units.get(m.y_name) == "m" else "auto")
    handles, labels = axes[0].get_legend_handles_labels()
    for ax in axes[1:]:
        for h, label in zip(*ax.get_legend_handles_labels(), strict=True):
            if label not in labels:
                handles.append(h)
                labels.append(label)
    if handles:
        fig.legend(handles, labels, loc="lower center", ncol=len(handles), fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=11)
    return fig


def _cmap():
    import matplotlib

    return matplotlib.colormaps["viridis"].with_extremes(bad="0.9")


def _edges(c: np.ndarray) -> np.ndarray:
    """Cell edges around sorted centres."""
    mid = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[c[0] - (mid[0] - c[0])], mid, [c[-1] + (c[-1] - mid[-1])]])
