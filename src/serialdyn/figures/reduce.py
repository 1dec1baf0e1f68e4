"""Long series reduced for drawing: a min/max envelope per pixel column.

A line of N samples drawn over C pixel columns (N >> C) shows, in each column, a vertical stroke
from the smallest to the largest sample that falls in it. :func:`envelope` keeps exactly those two
samples per column, in time order, so the drawn line is the same to the pixel, peaks included,
and the figure's size grows with its width rather than with N.
"""

from __future__ import annotations

import numpy as np


def envelope(x: np.ndarray, y: np.ndarray, columns: int) -> tuple[np.ndarray, np.ndarray]:
    """The samples of ``y(x)`` that a line drawn over ``columns`` pixel columns shows.

    Parameters
    ----------
    x : ndarray, shape (N,)
        Abscissae, non-decreasing (time, s).
    y : ndarray, shape (N,)
        Values.
    columns : int
        Columns of equal width in ``[x[0], x[-1]]`` (the axes' width in pixels, or more).

    Returns
    -------
    xr, yr : ndarray, shape (K,)
        The first and last sample, and in each column the samples where ``y`` is smallest and
        largest, in time order; ``K <= 2 columns + 2``. The series itself when it is short enough
        (``N <= 2 columns + 2``).

    Examples
    --------
    >>> import numpy as np
    >>> x = np.linspace(0.0, 1.0, 10001)
    >>> y = np.sin(2 * np.pi * x)
    >>> xs, ys = envelope(x, y, 100)
    >>> len(xs) < len(x), bool(ys.max() == y.max()), bool(ys.min() == y.min())
    (True, True, True)

    The drawn line keeps every extreme with a fiftieth of the samples.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    n = x.size
    if n <= 2 * columns + 2 or x[-1] <= x[0]:
        return x, y
    col = np.minimum(((x - x[0]) * (columns / (x[-1] - x[0]))).astype(np.int64), columns - 1)
    starts = np.flatnonzero(np.r_[True, col[1:] != col[:-1]])
    # Index of the extreme inside each column: argmin/argmax per segment from reduceat.
    lo = np.minimum.reduceat(y, starts)
    hi = np.maximum.reduceat(y, starts)
    seg = np.repeat(np.arange(starts.size), np.diff(np.r_[starts, n]))
    first_lo = _first_where(y == lo[seg], seg)
    first_hi = _first_where(y == hi[seg], seg)
    keep = np.unique(np.concatenate([[0, n - 1], first_lo, first_hi]))
    return x[keep], y[keep]


def _first_where(mask: np.ndarray, seg: np.ndarray) -> np.ndarray:
    """Per segment, the first index where ``mask`` holds (every segment has one)."""
    idx = np.flatnonzero(mask)
    s = seg[idx]
    first = np.r_[True, s[1:] != s[:-1]]
    return idx[first]


def envelope_path(points: np.ndarray, chunks: int) -> np.ndarray:
    """The points of a path (N, d) that keep, in each of ``chunks`` runs of consecutive samples,
    the extremes of every coordinate, in sample order: the envelope of a curve that is not a
    function of one axis (a tool path in a plane), so that a wiggle narrower than a pixel keeps
    its reach. At most ``2 d chunks + 2`` points, the ends included.

    Examples
    --------
    >>> import numpy as np
    >>> s = np.linspace(0.0, 1.0, 100001)
    >>> path = np.column_stack([s, 1e-3 * np.sin(2000 * np.pi * s)])
    >>> path[61234, 1] = 0.05
    >>> kept = envelope_path(path, 200)
    >>> len(kept) <= 802, bool(kept[:, 1].max() == 0.05), bool((kept[[0, -1]] == path[[0, -1]]).all())
    (True, True, True)
    """
    points = np.asarray(points, dtype=float)
    n, d = points.shape
    if n <= 2 * d * chunks + 2:
        return points
    starts = np.linspace(0, n, chunks + 1).astype(np.int64)[:-1]
    seg = np.repeat(np.arange(chunks), np.diff(np.r_[starts, n]))
    keep = [np.array([0, n - 1])]
    for k in range(d):
        y = points[:, k]
        keep.append(_first_where(y == np.minimum.reduceat(y, starts)[seg], seg))
        keep.append(_first_where(y == np.maximum.reduceat(y, starts)[seg], seg))
    return points[np.unique(np.concatenate(keep))]


def decimate_path(points: np.ndarray, limit: int = 8000) -> np.ndarray:
    """At most about ``limit`` of the points of a path (N, 3), evenly in sample order, ends kept:
    enough for a 3D view or a plan of a seam, where a pixel holds many samples.

    Examples
    --------
    >>> import numpy as np
    >>> points = np.random.default_rng(0).random((20000, 3))
    >>> kept = decimate_path(points, 1000)
    >>> kept.shape, bool((kept[[0, -1]] == points[[0, -1]]).all())
    ((1000, 3), True)
    """
    n = len(points)
    if n <= limit:
        return points
    keep = np.unique(np.r_[np.linspace(0, n - 1, limit).round().astype(np.int64), n - 1])
    return points[keep]
