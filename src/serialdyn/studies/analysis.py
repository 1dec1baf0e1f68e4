"""What a study's table says: feasible variants, the best for each objective, the Pareto front of two
objectives, and maps of a metric over two variables. Plain NumPy on the table's columns."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from serialdyn.studies.study import Goal, Study


def columns(table) -> dict[str, np.ndarray]:
    """The columns of a ``pyarrow.Table`` as NumPy arrays (strings as object arrays)."""
    out = {}
    for name in table.column_names:
        col = table.column(name)
        out[name] = np.array(col.to_pylist(), dtype=object) if str(col.type) == "string" else col.to_numpy()
    return out


def feasible(cols: dict[str, np.ndarray], study: Study) -> np.ndarray:
    """Rows of variants that follow the whole seam and meet every constraint, shape (V,) bool."""
    ok = cols["reachable"].astype(bool).copy()
    for c in study.constraints:
        values = cols[c.metric]
        ok &= np.array([c.holds(float(x)) for x in values], dtype=bool)
    return ok


def best(cols: dict[str, np.ndarray], study: Study) -> dict[str, int | None]:
    """For each objective, the row of the best feasible variant (the lowest id among equals), or None."""
    ok = feasible(cols, study)
    out: dict[str, int | None] = {}
    for o in study.objectives:
        values = cols[o.metric].astype(float)
        rows = np.flatnonzero(ok & np.isfinite(values))
        if not rows.size:
            out[o.metric] = None
            continue
        key = values[rows] if o.goal is Goal.MIN else -values[rows]
        out[o.metric] = int(rows[np.argmin(key)])
    return out


def pareto_front(x: np.ndarray, y: np.ndarray, goals: tuple[Goal, Goal], mask: np.ndarray) -> np.ndarray:
    """Rows (among ``mask``) that no other row beats on both objectives, sorted along ``x``.

    A row is dominated when another is at least as good on both and better on one.
    """
    sx = np.where(goals[0] is Goal.MIN, 1.0, -1.0)
    sy = np.where(goals[1] is Goal.MIN, 1.0, -1.0)
    rows = np.flatnonzero(mask & np.isfinite(x) & np.isfinite(y))
    a, b = sx * x[rows], sy * y[rows]
    order = np.lexsort((b, a))
    front = []
    best_b = np.inf
    for i in order:
        if b[i] < best_b:
            front.append(rows[i])
            best_b = b[i]
    return np.array(front, dtype=np.int64)


@dataclass(frozen=True)
class Map:
    """A metric over two variables.

    On a grid design ``value`` has shape (len(y), len(x)): at each pair of values, the best over the
    study's other variables (NaN where no variant qualifies). Otherwise ``x``, ``y`` and ``value`` are
    the scattered variants, shape (V,).
    """

    x_name: str
    y_name: str
    metric: str
    x: np.ndarray
    y: np.ndarray
    value: np.ndarray
    gridded: bool


def metric_map(cols: dict[str, np.ndarray], x_name: str, y_name: str, metric: str, better: str,
               mask: np.ndarray, gridded: bool) -> Map:
    """``metric`` over ``x_name`` and ``y_name`` among the rows of ``mask``; ``better`` is ``"min"`` or
    ``"max"``."""
    x, y = cols[x_name].astype(float), cols[y_name].astype(float)
    v = np.where(mask, cols[metric].astype(float), np.nan)
    if not gridded:
        return Map(x_name, y_name, metric, x, y, v, False)
    xs, ys = np.unique(x), np.unique(y)
    grid = np.full((ys.size, xs.size), np.nan)
    ix, iy = np.searchsorted(xs, x), np.searchsorted(ys, y)
    sign = 1.0 if better == "min" else -1.0
    for i, j, val in zip(iy, ix, v, strict=True):
        if np.isfinite(val) and not (sign * val >= sign * grid[i, j]):
            grid[i, j] = val
    return Map(x_name, y_name, metric, xs, ys, grid, True)
