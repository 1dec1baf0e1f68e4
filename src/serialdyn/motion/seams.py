"""Weld seams: curves in T0 parametrised by arc length, with exact derivatives.

A seam is a curve ``p(s)`` in T0, ``0 <= s <= length`` (m). Each seam gives its position, its unit
tangent ``dp/ds``, its curvature vector ``d2p/ds2`` and ``d3p/ds3`` (the last is what the
acceleration of a weave frame that turns with the seam needs), all from closed forms or from
analytic derivatives in a native parameter ``u`` with the arc-length map ``s(u)``; nothing is
differentiated numerically.

Seams: :class:`LineSeam`, :class:`ArcSeam`, :class:`EllipseSeam` (the seed paper's seam of
eq. 8), :class:`SplineSeam` (a cubic spline through given points) and :class:`ChainSeam` (segments
joined end to start; :func:`rounded_polyline` builds line-arc-line chains, tangent continuous).

At a join between segments ``side="left"`` evaluates the segment that ends there and
``side="right"`` (the default) the one that starts there, so that diagnostics can compare the two
one-sided limits exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

Side = Literal["left", "right"]

GAUSS_NODES, GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(16)
"""16-point Gauss-Legendre rule on [-1, 1]: exact for polynomials of degree 31."""

ARC_LENGTH_RTOL = 1e-14
"""Each quadrature panel is accepted when halving it changes its length by at most this fraction of
the seam length times the panel's share of the parameter range; the arc-length map is then
accurate to about 1e-13 of the seam length (checked against elliptic integrals in the tests)."""

JOIN_RTOL = 1e-9
"""Largest gap between consecutive segments of a chain, relative to the chain's size."""


class SeamError(ValueError):
    """A seam that cannot be built: the message names the segment and what was expected.

    Examples
    --------
    >>> from serialdyn.motion import LineSeam, SeamError
    >>> try:
    ...     LineSeam([0, 0, 0], [0, 0, 0])
    ... except SeamError as exc:
    ...     print(exc)
    line: start and end are the same point [0.0, 0.0, 0.0]
    """


@dataclass(frozen=True)
class SeamGeometry:
    """A seam at given arc lengths.

    Attributes
    ----------
    s : ndarray, shape (N,)
        Arc length, m.
    position : ndarray, shape (N, 3)
        ``p(s)`` in T0, m.
    tangent : ndarray, shape (N, 3)
        ``dp/ds``, the unit tangent.
    curvature : ndarray, shape (N, 3)
        ``d2p/ds2``, the curvature vector ``kappa n``, 1/m.
    d3 : ndarray, shape (N, 3)
        ``d3p/ds3``, 1/m^2.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import ArcSeam
    >>> arc = ArcSeam(center=[0, 0, 0], start=[0.1, 0, 0], normal=[0, 0, 1], sweep=np.pi / 2)
    >>> g = arc.at_arc_length(np.array([0.0, arc.length]))
    >>> print(np.round(g.position, 6))  # m
    [[0.1 0.  0. ]
     [0.  0.1 0. ]]
    >>> print(np.round(g.curvature[0], 6) + 0.0)  # kappa n, 1/m: 1/R towards the centre
    [-10.   0.   0.]
    """

    s: np.ndarray
    position: np.ndarray
    tangent: np.ndarray
    curvature: np.ndarray
    d3: np.ndarray


@dataclass(frozen=True)
class Join:
    """Where two segments of a seam meet: arc length ``s`` (m) and a label for reports.

    Examples
    --------
    >>> from serialdyn.motion import rounded_polyline
    >>> seam = rounded_polyline([[0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0]], radius=0.0)
    >>> seam.joins
    (Join(s=0.1, label='line 1 -> line 2'),)
    """

    s: float
    label: str


LOCATE_RTOL = 1e-12
"""A value within this fraction of the range of a piecewise description from a breakpoint counts as
on it, so that one-sided evaluation at a breakpoint found numerically picks the intended piece."""


def locate(edges: np.ndarray, x: np.ndarray, side: Side = "right") -> np.ndarray:
    """Index of the piece ``edges[k] <= x < edges[k + 1]`` for each ``x`` (clipped to the pieces).

    ``side="right"`` takes the piece that starts at a breakpoint, ``"left"`` the one that ends there;
    values within :data:`LOCATE_RTOL` of a breakpoint count as on it.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion.seams import locate
    >>> edges = np.array([0.0, 1.0, 2.0])
    >>> locate(edges, np.array([0.5, 1.0, 2.0])), locate(edges, np.array([0.5, 1.0, 2.0]), side="left")
    (array([0, 1, 1]), array([0, 0, 1]))
    """
    edges = np.asarray(edges, dtype=float)
    tol = LOCATE_RTOL * max(abs(float(edges[0])), abs(float(edges[-1])), float(edges[-1] - edges[0]))
    if side == "right":
        k = np.searchsorted(edges - tol, x, side="right") - 1
    elif side == "left":
        k = np.searchsorted(edges + tol, x, side="left") - 1
    else:
        raise ValueError(f"side: expected 'left' or 'right', got {side!r}")
    return np.clip(k, 0, edges.size - 2)


def _vec3(value, what: str) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise SeamError(f"{what}: expected 3 numbers (x, y, z in m, T0), got {value!r}") from None
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise SeamError(f"{what}: expected 3 finite numbers (x, y, z in m, T0), got {value!r}")
    arr.flags.writeable = False
    return arr


def _positive(value, what: str) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise SeamError(f"{what}: expected a number > 0, got {value!r}") from None
    if not (math.isfinite(x) and x > 0):
        raise SeamError(f"{what}: expected a finite number > 0, got {value!r}")
    return x


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", a, b)


def unit_derivatives(c: np.ndarray, c1: np.ndarray, c2: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``u = c / |c|`` and its first two derivatives from those of ``c`` (any parameter), shape (N, 3).

    With ``n = |c|``: ``n' = u . c'``, ``u' = (c' - n' u) / n``, ``n'' = u' . c' + u . c''``,
    ``u'' = (c'' - n'' u - 2 n' u') / n``.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion.seams import unit_derivatives
    >>> c = np.array([[2.0, 0.0, 0.0]])  # c(u) = [2, u, 0] at u = 0
    >>> u, u1, u2 = unit_derivatives(c, np.array([[0.0, 1.0, 0.0]]), np.zeros((1, 3)))
    >>> print(u, u1, u2)
    [[1. 0. 0.]] [[0.  0.5 0. ]] [[-0.25  0.    0.  ]]
    """
    n = np.linalg.norm(c, axis=-1)
    u = c / n[:, None]
    n1 = _dot(u, c1)
    u1 = (c1 - n1[:, None] * u) / n[:, None]
    n2 = _dot(u1, c1) + _dot(u, c2)
    u2 = (c2 - n2[:, None] * u - 2.0 * n1[:, None] * u1) / n[:, None]
    return u, u1, u2


class _ArcLengthMap:
    """``s(u) = integral |p'(u)| du`` by adaptive composite Gauss-Legendre quadrature, and its
    inverse by Newton's method (the derivative ``ds/du = |p'(u)|`` is exact)."""

    def __init__(self, speed, breaks: np.ndarray):
        self._speed = speed
        edges = np.asarray(breaks, dtype=float)
        a, b = edges[:-1], edges[1:]
        span = edges[-1] - edges[0]
        for _ in range(40):
            whole = self._panel(a, b)
            mid = 0.5 * (a + b)
            halves = self._panel(a, mid) + self._panel(mid, b)
            total = max(float(halves.sum()), 1e-300)
            bad = np.abs(whole - halves) > ARC_LENGTH_RTOL * total * (b - a) / span
            if not bad.any():
                break
            a = np.sort(np.concatenate([a, mid[bad]]))
            b = np.concatenate([a[1:], [edges[-1]]])
        else:
            raise SeamError("arc length: the quadrature did not converge (is the curve degenerate?)")
        self.u_edges = np.concatenate([a, [edges[-1]]])
        self.s_edges = np.concatenate([[0.0], np.cumsum(self._panel(a, b))])
        self.length = float(self.s_edges[-1])

    def _panel(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        half = 0.5 * (b - a)
        x = (0.5 * (a + b))[:, None] + half[:, None] * GAUSS_NODES
        return half * (self._speed(x.ravel()).reshape(x.shape) @ GAUSS_WEIGHTS)

    def s_of_u(self, u: np.ndarray) -> np.ndarray:
        k = np.clip(np.searchsorted(self.u_edges, u, side="right") - 1, 0, self.u_edges.size - 2)
        return self.s_edges[k] + self._panel(self.u_edges[k], u)

    def u_of_s(self, s: np.ndarray) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        k = np.clip(np.searchsorted(self.s_edges, s, side="right") - 1, 0, self.s_edges.size - 2)
        lo, hi = self.u_edges[k], self.u_edges[k + 1]
        u = np.interp(s, self.s_edges, self.u_edges)
        scale = max(abs(self.u_edges[0]), abs(self.u_edges[-1]), self.u_edges[-1] - self.u_edges[0])
        for _ in range(30):
            step = (self.s_of_u(u) - s) / self._speed(u)
            u = np.clip(u - step, lo, hi)
            if np.all(np.abs(step) <= 4 * np.finfo(float).eps * scale):
                break
        return u


class Seam:
    """Base class of seams. Subclasses give :attr:`length` and :meth:`at_arc_length`.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import LineSeam, Seam
    >>> seam = LineSeam([0, 0, 0], [0.3, 0.4, 0])
    >>> isinstance(seam, Seam), seam.describe()
    (True, 'line, length 0.5 m')
    >>> print(seam.at_arc_length(np.array([0.25])).position)
    [[0.15 0.2  0.  ]]
    """

    length: float
    kind: str = "seam"

    def at_arc_length(self, s, side: Side = "right") -> SeamGeometry:
        """Position and derivatives at arc lengths ``s`` (m, shape (N,), within ``0..length``)."""
        raise NotImplementedError

    @property
    def joins(self) -> tuple[Join, ...]:
        """Interior points where the seam's description changes (none for a single segment)."""
        return ()

    @property
    def start_point(self) -> np.ndarray:
        return self.at_arc_length(np.array([0.0])).position[0]

    @property
    def end_point(self) -> np.ndarray:
        return self.at_arc_length(np.array([self.length])).position[0]

    def describe(self) -> str:
        return f"{self.kind}, length {self.length:.6g} m"

    def _clip(self, s) -> np.ndarray:
        s = np.atleast_1d(np.asarray(s, dtype=float))
        slack = 1e-9 * max(self.length, 1e-300)
        if s.size and (s.min() < -slack or s.max() > self.length + slack):
            raise SeamError(f"{self.kind}: arc length outside 0..{self.length:.9g} m: "
                            f"{s.min():.9g}..{s.max():.9g} m")
        return np.clip(s, 0.0, self.length)


class _NativeSeam(Seam):
    """A seam given in a native parameter ``u`` (an angle, a chord length) with the map ``s(u)``."""

    def native(self, u: np.ndarray, side: Side = "right") -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``p(u)``, ``p'(u)``, ``p''(u)``, ``p'''(u)``, each of shape (N, 3)."""
        raise NotImplementedError

    def _speed(self, u: np.ndarray) -> np.ndarray:
        return np.linalg.norm(self.native(u)[1], axis=-1)

    def parameter_of(self, s) -> np.ndarray:
        """The native parameter at arc lengths ``s``."""
        return self._map.u_of_s(self._clip(s))

    def arc_length_of(self, u) -> np.ndarray:
        """Arc length (m) from the start at native parameters ``u``."""
        return self._map.s_of_u(np.atleast_1d(np.asarray(u, dtype=float)))

    def at_arc_length(self, s, side: Side = "right") -> SeamGeometry:
        s = self._clip(s)
        u = self._map.u_of_s(s)
        p, p1, p2, p3 = self.native(u, side)
        # p_u = p_s s_u, p_uu = p_ss s_u^2 + p_s s_uu, p_uuu = p_sss s_u^3 + 3 p_ss s_u s_uu + p_s s_uuu
        x, x1, _ = unit_derivatives(p1, p2, p3)
        su = np.linalg.norm(p1, axis=-1)
        suu = _dot(x, p2)
        suuu = _dot(x1, p2) + _dot(x, p3)
        ps = p1 / su[:, None]
        pss = (p2 - ps * suu[:, None]) / (su**2)[:, None]
        psss = (p3 - 3.0 * pss * (su * suu)[:, None] - ps * suuu[:, None]) / (su**3)[:, None]
        return SeamGeometry(s, p, ps, pss, psss)


class LineSeam(Seam):
    """A straight seam from ``start`` to ``end`` (m, T0).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import LineSeam
    >>> seam = LineSeam([0.4, -0.1, 0.2], [0.4, 0.1, 0.2])
    >>> seam.length
    0.2
    >>> g = seam.at_arc_length(np.array([0.0, 0.1, 0.2]))
    >>> print(g.position[:, 1], g.tangent[0])
    [-0.1  0.   0.1] [0. 1. 0.]
    """

    kind = "line"

    def __init__(self, start, end):
        self.start = _vec3(start, "line start")
        self.end = _vec3(end, "line end")
        d = self.end - self.start
        self.length = float(np.linalg.norm(d))
        if not self.length > 0:
            raise SeamError(f"line: start and end are the same point {self.start.tolist()}")
        self.direction = d / self.length

    def at_arc_length(self, s, side: Side = "right") -> SeamGeometry:
        s = self._clip(s)
        n = s.shape[0]
        zero = np.zeros((n, 3))
        return SeamGeometry(s, self.start + s[:, None] * self.direction, np.tile(self.direction, (n, 1)), zero,
                            zero.copy())


class ArcSeam(Seam):
    """A circular arc about ``center`` (m, T0) from ``start``, turning by ``sweep`` (rad, > 0) in the
    right-hand sense about ``normal``.

    ``p(s) = c + R (cos(s/R) e1 + sin(s/R) e2)`` with ``e1`` from the centre to the start and
    ``e2 = n x e1``.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import ArcSeam
    >>> arc = ArcSeam.through([0.1, 0, 0], [0, 0.1, 0], [-0.1, 0, 0])
    >>> round(arc.radius, 9), round(arc.sweep, 9), round(arc.length, 9)
    (0.1, 3.141592654, 0.314159265)
    >>> print(np.round(arc.center, 9) + 0.0)
    [0. 0. 0.]
    """

    kind = "arc"

    def __init__(self, center, start, normal, sweep: float):
        self.center = _vec3(center, "arc center")
        start = _vec3(start, "arc start")
        n = _vec3(normal, "arc normal")
        if not np.linalg.norm(n) > 0:
            raise SeamError("arc normal: expected a non-zero vector")
        n = n / np.linalg.norm(n)
        r = start - self.center
        radius = float(np.linalg.norm(r))
        if not radius > 0:
            raise SeamError("arc: start is at the centre; expected a radius > 0")
        off_plane = abs(float(r @ n))
        if off_plane > 1e-9 * radius:
            raise SeamError(f"arc: start is {off_plane:.3g} m out of the plane through the centre normal to "
                            f"{n.tolist()}; expected the start in that plane")
        self.sweep = _positive(sweep, "arc sweep")
        if self.sweep > 2 * math.pi * (1 + 1e-12):
            raise SeamError(f"arc sweep: expected at most 2 pi rad (one turn), got {sweep!r}")
        self.radius = radius
        self.normal = n
        self.e1 = (r - (r @ n) * n) / radius
        self.e2 = np.cross(n, self.e1)
        self.length = radius * self.sweep

    @classmethod
    def through(cls, start, via, end) -> ArcSeam:
        """The arc from ``start`` through ``via`` to ``end``."""
        a, b, c = _vec3(start, "arc start"), _vec3(via, "arc via"), _vec3(end, "arc end")
        ab, ac = b - a, c - a
        n = np.cross(ab, ac)
        nn = float(n @ n)
        scale = max(float(ab @ ab), float(ac @ ac))
        if nn <= (1e-9 * scale) ** 2 or scale == 0:
            raise SeamError("arc: start, via and end are on one line; expected three points of a circle")
        center = a + (np.cross(n, ab) * (ac @ ac) + np.cross(ac, n) * (ab @ ab)) / (2.0 * nn)
        normal = n / math.sqrt(nn)
        e1 = (a - center) / np.linalg.norm(a - center)
        e2 = np.cross(normal, e1)
        v = c - center
        sweep = math.atan2(float(v @ e2), float(v @ e1)) % (2 * math.pi)
        return cls(center, a, normal, sweep)

    @property
    def plane_normal(self) -> np.ndarray:
        return self.normal

    def at_arc_length(self, s, side: Side = "right") -> SeamGeometry:
        s = self._clip(s)
        r = self.radius
        phi = s / r
        c, si = np.cos(phi)[:, None], np.sin(phi)[:, None]
        e1, e2 = self.e1, self.e2
        position = self.center + r * (c * e1 + si * e2)
        return SeamGeometry(s, position, -si * e1 + c * e2, -(c * e1 + si * e2) / r, (si * e1 - c * e2) / r**2)


class EllipseSeam(_NativeSeam):
    """An ellipse arc ``p(theta) = c + a cos(theta) + b sin(theta)``, ``theta0 <= theta <= theta1``.

    ``a`` and ``b`` are conjugate semi-diameters (vectors, m; the semi-axes when perpendicular).
    The seed paper's seam (eq. 8, with erratum 1), the path of O3, is ``c = [0, l2 + 2r, l1]``,
    ``a = [0, -2r, 0]``, ``b = [r, 0, 0]`` with ``theta = 2 pi t / T``: a quarter ellipse for
    ``0 <= theta <= pi/2``.

    An ellipse's arc length has no closed form: ``s(theta)`` is integrated by adaptive
    Gauss-Legendre quadrature (:data:`ARC_LENGTH_RTOL`) and inverted by Newton's method.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import EllipseSeam
    >>> seam = EllipseSeam([0, 0.3, 1.0], [0, -0.2, 0], [0.1, 0, 0], 0.0, np.pi / 2)  # the paper's, eq. 8
    >>> round(seam.length, 9)  # m, by quadrature
    0.242211206
    >>> print(np.round(seam.at_arc_length(np.array([seam.length])).position, 6))
    [[0.1 0.3 1. ]]
    """

    kind = "ellipse"

    def __init__(self, center, a, b, theta0: float, theta1: float):
        self.center = _vec3(center, "ellipse center")
        self.a = _vec3(a, "ellipse axis_a")
        self.b = _vec3(b, "ellipse axis_b")
        n = np.cross(self.a, self.b)
        size = max(float(np.linalg.norm(self.a)), float(np.linalg.norm(self.b)))
        if not size > 0 or np.linalg.norm(n) <= 1e-9 * size**2:
            raise SeamError("ellipse: axis_a and axis_b must be non-zero and not parallel")
        self.plane_normal = n / np.linalg.norm(n)
        try:
            self.theta0, self.theta1 = float(theta0), float(theta1)
        except (TypeError, ValueError):
            raise SeamError(f"ellipse: start and end parameters must be numbers, got {theta0!r}, {theta1!r}") from None
        if not (math.isfinite(self.theta0) and math.isfinite(self.theta1)):
            raise SeamError("ellipse: start and end parameters must be finite")
        if not self.theta1 > self.theta0:
            raise SeamError(f"ellipse: end parameter {theta1!r} rad must exceed start {theta0!r} rad")
        if self.theta1 - self.theta0 > 2 * math.pi * (1 + 1e-12):
            raise SeamError("ellipse: end - start must be at most 2 pi rad (one turn)")
        pieces = max(4, math.ceil(16 * (self.theta1 - self.theta0) / math.pi))
        self._map = _ArcLengthMap(self._speed, np.linspace(self.theta0, self.theta1, pieces + 1))
        self.length = self._map.length

    def native(self, u, side: Side = "right"):
        u = np.atleast_1d(np.asarray(u, dtype=float))
        c, s = np.cos(u)[:, None], np.sin(u)[:, None]
        a, b = self.a, self.b
        return self.center + c * a + s * b, -s * a + c * b, -c * a - s * b, s * a - c * b

    def _speed(self, u):
        c, s = np.cos(u)[..., None], np.sin(u)[..., None]
        return np.linalg.norm(-s * self.a + c * self.b, axis=-1)


class SplineSeam(_NativeSeam):
    """A cubic spline through ``points`` (at least 3, m, T0) in the chord-length parameter,
    reparametrised by arc length numerically (the derivatives in arc length stay analytic).

    ``bc_type`` is scipy's end condition: ``"not-a-knot"`` (default) or ``"natural"``. The spline is
    twice continuously differentiable: position, tangent and curvature are continuous at the knots;
    ``d3p/ds3`` steps there, and one-sided evaluation returns the exact limits.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import SplineSeam
    >>> seam = SplineSeam([[0, 0, 0], [0.1, 0.02, 0], [0.2, 0, 0]])
    >>> round(seam.length, 6), len(seam.joins)
    (0.205212, 1)
    >>> print(np.round(seam.at_arc_length(np.array([seam.length])).position, 9) + 0.0)
    [[0.2 0.  0. ]]
    """

    kind = "spline"

    def __init__(self, points, bc_type: str = "not-a-knot"):
        try:
            pts = np.array(points, dtype=float)
        except (TypeError, ValueError):
            raise SeamError(f"spline points: expected a list of [x, y, z] in m, got {points!r}") from None
        if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] < 3 or not np.all(np.isfinite(pts)):
            raise SeamError(f"spline points: expected at least 3 points of 3 finite numbers, got shape {pts.shape}")
        chords = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        scale = float(chords.sum())
        if chords.min() <= 1e-12 * scale:
            i = int(np.argmin(chords))
            raise SeamError(f"spline points: points {i + 1} and {i + 2} coincide; expected distinct consecutive points")
        if bc_type not in ("not-a-knot", "natural"):
            raise SeamError(f"spline bc: expected 'not-a-knot' or 'natural', got {bc_type!r}")
        self.points = pts
        self.knots = np.concatenate([[0.0], np.cumsum(chords)])
        from scipy.interpolate import CubicSpline

        spline = CubicSpline(self.knots, pts, bc_type=bc_type)
        # spline.c has shape (4, pieces, 3): highest power first, in (u - knot_k)
        self._coef = np.array(spline.c)
        pieces = np.linspace(0.0, 1.0, 5)[:-1]
        breaks = np.concatenate([k0 + pieces * (k1 - k0) for k0, k1 in zip(self.knots[:-1], self.knots[1:],
                                                                             strict=True)] + [[self.knots[-1]]])
        self._map = _ArcLengthMap(self._speed, breaks)
        self.length = self._map.length
        self._knot_s = self._map.s_of_u(self.knots[1:-1])

    def native(self, u, side: Side = "right"):
        u = np.atleast_1d(np.asarray(u, dtype=float))
        k = locate(self.knots, u, side)
        x = (u - self.knots[k])[:, None]
        c3, c2, c1, c0 = (self._coef[i, k] for i in range(4))
        p = ((c3 * x + c2) * x + c1) * x + c0
        p1 = (3.0 * c3 * x + 2.0 * c2) * x + c1
        p2 = 6.0 * c3 * x + 2.0 * c2
        return p, p1, p2, 6.0 * c3

    def _speed(self, u):
        shape = np.shape(u)
        return np.linalg.norm(self.native(np.ravel(u))[1], axis=-1).reshape(shape)

    @property
    def joins(self) -> tuple[Join, ...]:
        return tuple(Join(float(s), f"spline knot {i + 2}") for i, s in enumerate(self._knot_s))


class ChainSeam(Seam):
    """Segments joined end to start into one seam; ``s`` runs over the whole chain.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import ArcSeam, ChainSeam, LineSeam
    >>> line = LineSeam([0, 0, 0], [0.1, 0, 0])
    >>> arc = ArcSeam([0.1, 0.05, 0], [0.1, 0, 0], [0, 0, 1], np.pi / 2)
    >>> chain = ChainSeam([line, arc])
    >>> round(chain.length, 6), [j.label for j in chain.joins]
    (0.17854, ['segment 1 (line) -> segment 2 (arc)'])
    """

    kind = "chain"

    def __init__(self, segments, labels=None):
        segs = tuple(segments)
        if not segs:
            raise SeamError("chain: expected at least one segment")
        for i, seg in enumerate(segs):
            if not isinstance(seg, Seam):
                raise SeamError(f"chain segment {i + 1}: expected a seam, got {type(seg).__name__}")
        self.segments = segs
        self.labels = tuple(labels) if labels is not None else tuple(f"segment {i + 1} ({s.kind})"
                                                                      for i, s in enumerate(segs))
        size = max(max(float(np.abs(s.start_point).max()), float(np.abs(s.end_point).max()), s.length)
                   for s in segs)
        for i in range(len(segs) - 1):
            gap = float(np.linalg.norm(segs[i].end_point - segs[i + 1].start_point))
            if gap > JOIN_RTOL * size:
                raise SeamError(
                    f"chain: {self.labels[i]} ends at {segs[i].end_point.tolist()} but {self.labels[i + 1]} "
                    f"starts at {segs[i + 1].start_point.tolist()} ({gap:.3g} m apart); expected each segment "
                    f"to start where the previous one ends"
                )
        self.offsets = np.concatenate([[0.0], np.cumsum([s.length for s in segs])])
        self.length = float(self.offsets[-1])

    @property
    def joins(self) -> tuple[Join, ...]:
        out = []
        for i, seg in enumerate(self.segments):
            if i > 0:
                out.append(Join(float(self.offsets[i]), f"{self.labels[i - 1]} -> {self.labels[i]}"))
            out += [Join(float(self.offsets[i] + j.s), f"{self.labels[i]}: {j.label}") for j in seg.joins]
        return tuple(out)

    def describe(self) -> str:
        kinds = ", ".join(s.kind for s in self.segments)
        return f"chain of {len(self.segments)} segments ({kinds}), length {self.length:.6g} m"

    def at_arc_length(self, s, side: Side = "right") -> SeamGeometry:
        s = self._clip(s)
        k = locate(self.offsets, s, side)
        n = s.shape[0]
        out = [np.empty((n, 3)) for _ in range(4)]
        for i, seg in enumerate(self.segments):
            mask = k == i
            if mask.any():
                g = seg.at_arc_length(np.clip(s[mask] - self.offsets[i], 0.0, seg.length), side)
                for arr, val in zip(out, (g.position, g.tangent, g.curvature, g.d3), strict=True):
                    arr[mask] = val
        return SeamGeometry(s, *out)


def rounded_polyline(points, radius: float) -> Seam:
    """Straight segments through ``points`` (m, T0) with each corner rounded by a circular arc of
    ``radius`` (m) tangent to both segments: line-arc-line, tangent continuous. ``radius = 0``
    leaves sharp corners, where the direction of travel steps.

    Examples
    --------
    >>> from serialdyn.motion import rounded_polyline
    >>> seam = rounded_polyline([[0, 0, 0], [0.2, 0, 0], [0.2, 0.2, 0]], radius=0.05)
    >>> seam.describe()
    'chain of 3 segments (line, arc, line), length 0.37854 m'
    """
    try:
        pts = np.array(points, dtype=float)
    except (TypeError, ValueError):
        raise SeamError(f"polyline points: expected a list of [x, y, z] in m, got {points!r}") from None
    if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] < 2 or not np.all(np.isfinite(pts)):
        raise SeamError(f"polyline points: expected at least 2 points of 3 finite numbers, got shape {pts.shape}")
    try:
        radius = float(radius)
    except (TypeError, ValueError):
        raise SeamError(f"polyline radius: expected a number >= 0 (m), got {radius!r}") from None
    if not (math.isfinite(radius) and radius >= 0):
        raise SeamError(f"polyline radius: expected a finite number >= 0 (m), got {radius!r}")
    legs = np.diff(pts, axis=0)
    lengths = np.linalg.norm(legs, axis=1)
    if lengths.min() <= 0:
        i = int(np.argmin(lengths))
        raise SeamError(f"polyline points: points {i + 1} and {i + 2} coincide")
    dirs = legs / lengths[:, None]
    trims = np.zeros(len(pts))
    corners: dict[int, tuple[np.ndarray, np.ndarray, float]] = {}
    for i in range(1, len(pts) - 1):
        d0, d1 = dirs[i - 1], dirs[i]
        angle = math.acos(float(np.clip(d0 @ d1, -1.0, 1.0)))
        if angle <= 1e-12:
            continue
        if angle >= math.pi - 1e-9:
            raise SeamError(f"polyline: the seam turns back on itself at point {i + 1}; expected a turn below 180 deg")
        if radius == 0:
            continue
        trims[i] = radius * math.tan(angle / 2)
        normal = np.cross(d0, d1)
        normal /= np.linalg.norm(normal)
        center = pts[i] - trims[i] * d0 + radius * np.cross(normal, d0)
        corners[i] = (center, normal, angle)
    for i in range(len(legs)):
        if trims[i] + trims[i + 1] > lengths[i] * (1 + 1e-12):
            raise SeamError(
                f"polyline: radius {radius:g} m does not fit between points {i + 1} and {i + 2} "
                f"({lengths[i]:.6g} m long, the roundings need {trims[i] + trims[i + 1]:.6g} m); "
                f"expected a smaller radius"
            )
    segments: list[Seam] = []
    labels: list[str] = []
    for i in range(len(legs)):
        a = pts[i] + trims[i] * dirs[i]
        b = pts[i + 1] - trims[i + 1] * dirs[i]
        if np.linalg.norm(b - a) > 1e-12 * lengths[i]:
            segments.append(LineSeam(a, b))
            labels.append(f"line {i + 1}")
        if i + 1 in corners:
            center, normal, angle = corners[i + 1]
            segments.append(ArcSeam(center, b, normal, angle))
            labels.append(f"corner {i + 2}")
    return ChainSeam(segments, labels) if len(segments) > 1 else segments[0]


def plane_of(points: np.ndarray, rtol: float = 1e-9) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The plane through ``points`` (N, 3) as ``(origin, e1, e2)`` if they lie in one, else None.

    ``e1``, ``e2`` are orthonormal axes of the plane, two axes of T0 where the plane is normal to the
    third (``x0, y0`` for a horizontal plane); points on a line span a plane with ``e2`` chosen
    perpendicular to it.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion.seams import plane_of
    >>> origin, e1, e2 = plane_of(np.array([[0, 0, 1.0], [1, 0, 1.0], [0, 1, 1.0]]))
    >>> print(origin.round(6), e1, e2)  # a horizontal plane: the axes x0 and y0
    [0.333333 0.333333 1.      ] [1. 0. 0.] [0. 1. 0.]
    >>> plane_of(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]])) is None  # a tetrahedron's corners
    True
    """
    pts = np.asarray(points, dtype=float)
    origin = pts.mean(axis=0)
    _, sv, vt = np.linalg.svd(pts - origin, full_matrices=False)
    size = float(sv[0]) if sv.size else 0.0
    if size == 0 or (sv.size == 3 and sv[2] > rtol * size):
        return None
    normal = vt[2] if vt.shape[0] == 3 else np.cross(vt[0], vt[1])
    axis = int(np.argmax(np.abs(normal)))
    if abs(normal[axis]) >= 1 - 1e-9:
        eye = np.eye(3)
        return origin, eye[(axis + 1) % 3], eye[(axis + 2) % 3]
    return origin, vt[0], vt[1]
