"""Weaving patterns and the weld path: a seam, a time law and a weave, with exact derivatives.

A weave is a scalar law of a phase ``p`` (in cycles): ``p = nu t`` for a weave given by its
frequency ``nu`` (1/s), or ``p = s(t) / lambda`` for a weave given by its cycle length ``lambda``
(m of seam per cycle, so that the pattern is laid evenly along the seam whatever the speed).
Every pattern has an amplitude ``A`` (half its width ``2A``) and may dwell at its edges; the
derivatives follow by the chain rule from the pattern's own, which are analytic.

Patterns (:class:`Pattern`):

- ``raised-cosine``: the seed paper's one-sided ``A (1 - cos 2 pi p)``, from 0 to ``2A``
  (``A`` is the paper's ``phi32*``);
- ``sine``: ``A sin 2 pi p``;
- ``zigzag`` (also ``triangular``): straight transfers between the edges; the rate reverses at
  once at each edge (infinite acceleration) unless ``smoothing > 0`` blends each transfer's ends
  with constant accelerations over that fraction of it;
- ``trapezoidal``: straight transfers and a dwell at each edge (``dwell > 0``);
- ``circular``: ``A (cos 2 pi p, sin 2 pi p)`` along and across the seam (geometric only).

A weave is applied either to one joint (added to its value, the paper's swinging electrode) or as
a geometric offset of the tool point in the weave frame: ``x`` along the seam's tangent,
``y = x cross z_tool`` (normalised), where ``z_tool`` is the tool's axis in T0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from serialdyn.motion.paper import PointPath, ScalarLaw
from serialdyn.motion.seams import EllipseSeam, Seam, Side, locate, unit_derivatives
from serialdyn.motion.timelaws import PaperLaw, TravelLaw, Variable


class WeaveError(ValueError):
    """A weave that cannot be built or applied; the message says which value and what was expected.

    Examples
    --------
    >>> from serialdyn.motion import Weave, WeaveError
    >>> try:
    ...     Weave("sine", 0.002)
    ... except WeaveError as exc:
    ...     print(exc)
    expected exactly one of frequency (1/s) and cycle (m of seam per cycle)
    """


class Pattern(StrEnum):
    """The weaving patterns (see the module's description); ``triangular`` is another name for ``zigzag``.

    Examples
    --------
    >>> from serialdyn.motion import Pattern
    >>> Pattern("raised-cosine") is Pattern.RAISED_COSINE, [p.value for p in Pattern][:3]
    (True, ['raised-cosine', 'sine', 'zigzag'])
    """

    RAISED_COSINE = "raised-cosine"
    SINE = "sine"
    ZIGZAG = "zigzag"
    TRIANGULAR = "triangular"
    TRAPEZOIDAL = "trapezoidal"
    CIRCULAR = "circular"


class WeaveMode(StrEnum):
    """How a weave is applied: added to one joint (``joint``, the paper's swinging electrode) or as an
    offset of the tool point in the weave frame (``geometric``).

    Examples
    --------
    >>> from serialdyn.motion import WeaveMode
    >>> WeaveMode("joint"), WeaveMode.GEOMETRIC.value
    (<WeaveMode.JOINT: 'joint'>, 'geometric')
    """

    JOINT = "joint"
    GEOMETRIC = "geometric"


def _number(value, what: str, minimum: float = 0.0, strict: bool = False, maximum: float = math.inf) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise WeaveError(f"{what}: expected a number, got {value!r}") from None
    ok = (x > minimum if strict else x >= minimum) and x <= maximum
    if not (math.isfinite(x) and ok):
        bound = f"{'>' if strict else '>='} {minimum:g}" + (f" and <= {maximum:g}" if maximum < math.inf else "")
        raise WeaveError(f"{what}: expected a finite number {bound}, got {value!r}")
    return x


def _transfer(x: np.ndarray, cosine: bool, blend: float, side: Side) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An edge-to-edge transfer ``g(x)`` from 0 to 1 over ``0 <= x <= 1`` with ``g'``, ``g''``.

    Cosine: ``(1 - cos pi x) / 2``. Straight: ``x``, or with blends of fraction ``blend`` at both
    ends, constant acceleration ``V / blend`` there and the constant rate ``V = 1 / (1 - blend)``
    between.
    """
    if cosine:
        return 0.5 * (1.0 - np.cos(np.pi * x)), 0.5 * np.pi * np.sin(np.pi * x), 0.5 * np.pi**2 * np.cos(np.pi * x)
    if blend == 0:
        return x.copy(), np.ones_like(x), np.zeros_like(x)
    v = 1.0 / (1.0 - blend)
    acc = v / blend
    piece = locate(np.array([0.0, blend, 1.0 - blend, 1.0]), x, side)
    g, g1, g2 = np.empty_like(x), np.empty_like(x), np.zeros_like(x)
    m = piece == 0
    g[m], g1[m], g2[m] = 0.5 * acc * x[m] ** 2, acc * x[m], acc
    m = piece == 1
    g[m], g1[m] = 0.5 * acc * blend**2 + v * (x[m] - blend), v
    m = piece == 2
    r = 1.0 - x[m]
    g[m], g1[m], g2[m] = 1.0 - 0.5 * acc * r**2, acc * r, -acc
    return g, g1, g2


@dataclass(frozen=True)
class Weave:
    """A weaving pattern.

    Attributes
    ----------
    pattern : Pattern
    amplitude : float
        ``A``, half the width: m (geometric), m or rad (on a joint). For ``raised-cosine`` the swing
        goes from 0 to ``2A``.
    frequency : float or None
        Cycles per second; exactly one of ``frequency`` and ``cycle`` is given.
    cycle : float or None
        Length of seam per cycle, m.
    dwell : float
        Time spent at each edge, s (for a weave given by cycle length, at the nominal travel speed).
    smoothing : float
        ``zigzag``/``trapezoidal``: fraction (0 to 0.5) of each transfer spent accelerating and
        decelerating, so that accelerations stay finite.
    ramp_in, ramp_out : float
        Time over which the amplitude grows from 0 at the start and falls to 0 at the end, s. The
        envelope ``10x^3 - 15x^4 + 6x^5`` has zero value, rate and acceleration at ``t = 0``, so the
        weave starts from rest (the paper's weave starts with ``d2phi/dt2 = phi* (2 pi nu)^2``).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import ScalarLaw, Weave
    >>> weave = Weave("zigzag", amplitude=0.002, cycle=0.004, smoothing=0.2)
    >>> weave.width, weave.nominal_frequency(0.01)  # m, cycles/s at 10 mm/s
    (0.004, 2.5)
    >>> t = np.array([0.0, 0.1, 0.2])
    >>> travel = ScalarLaw(0.01 * t, np.full(3, 0.01), np.zeros(3))
    >>> along, across = weave.evaluate(t, travel, duration=1.0, speed=0.01)
    >>> print(np.round(across.value * 1e3, 6))  # mm: centre, edge, centre
    [0. 2. 0.]
    """

    pattern: Pattern
    amplitude: float
    frequency: float | None = None
    cycle: float | None = None
    dwell: float = 0.0
    smoothing: float = 0.0
    ramp_in: float = 0.0
    ramp_out: float = 0.0

    def __post_init__(self) -> None:
        try:
            pattern = Pattern(self.pattern)
        except ValueError:
            raise WeaveError(f"pattern: expected one of {', '.join(p.value for p in Pattern)}, "
                             f"got {self.pattern!r}") from None
        object.__setattr__(self, "pattern", pattern)
        object.__setattr__(self, "amplitude", _number(self.amplitude, "amplitude", strict=True))
        if (self.frequency is None) == (self.cycle is None):
            raise WeaveError("expected exactly one of frequency (1/s) and cycle (m of seam per cycle)")
        if self.frequency is not None:
            object.__setattr__(self, "frequency", _number(self.frequency, "frequency", strict=True))
        if self.cycle is not None:
            object.__setattr__(self, "cycle", _number(self.cycle, "cycle", strict=True))
        object.__setattr__(self, "dwell", _number(self.dwell, "dwell"))
        object.__setattr__(self, "smoothing", _number(self.smoothing, "smoothing", maximum=0.5))
        object.__setattr__(self, "ramp_in", _number(self.ramp_in, "ramp_in"))
        object.__setattr__(self, "ramp_out", _number(self.ramp_out, "ramp_out"))
        if pattern is Pattern.CIRCULAR and self.dwell > 0:
            raise WeaveError("dwell: a circular weave has no edges to dwell at; expected dwell = 0")
        if self.smoothing > 0 and not self.straight:
            raise WeaveError(f"smoothing: only zigzag, triangular and trapezoidal weaves are smoothed, "
                             f"not {pattern.value}")
        if pattern is Pattern.TRAPEZOIDAL and self.dwell == 0:
            raise WeaveError("dwell: a trapezoidal weave dwells at its edges; expected dwell > 0 "
                             "(or pattern = zigzag)")

    @property
    def width(self) -> float:
        """Edge-to-edge width ``2A``."""
        return 2.0 * self.amplitude

    @property
    def straight(self) -> bool:
        return self.pattern in (Pattern.ZIGZAG, Pattern.TRIANGULAR, Pattern.TRAPEZOIDAL)

    def nominal_frequency(self, speed: float) -> float:
        """Cycles per second; ``speed`` (m/s) converts a cycle length."""
        return self.frequency if self.frequency is not None else speed / self.cycle

    def dwell_fraction(self, speed: float) -> float:
        """Fraction of a cycle spent at each edge."""
        d = self.dwell * self.nominal_frequency(speed)
        if d >= 0.5:
            raise WeaveError(
                f"dwell: {self.dwell:g} s at each edge leaves no time to move in a cycle of "
                f"{1 / self.nominal_frequency(speed):.6g} s; expected dwell < half a cycle"
            )
        return d

    def describe(self, unit: str = "m") -> str:
        rate = (f"{self.frequency:g} cycles/s" if self.frequency is not None
                else f"one cycle per {self.cycle:g} m of seam")
        parts = [f"{self.pattern.value}, width {self.width:g} {unit} (amplitude {self.amplitude:g} {unit}), {rate}"]
        if self.dwell:
            parts.append(f"dwell {self.dwell:g} s at each edge")
        if self.smoothing:
            parts.append(f"smoothing {self.smoothing:g}")
        if self.ramp_in or self.ramp_out:
            parts.append(f"amplitude ramps of {self.ramp_in:g} s in and {self.ramp_out:g} s out")
        return ", ".join(parts)

    def _cycle_edges(self, d: float) -> tuple[float, np.ndarray]:
        """Shift of the phase and the breakpoints of one cycle, in cycles."""
        m = 0.5 - d
        shift = 0.0 if self.pattern is Pattern.RAISED_COSINE else 0.5 * m
        b = self.smoothing
        inner = [0.0, m * b, m * (1 - b), m, m + d, m + d + m * b, m + d + m * (1 - b), 2 * m + d, 1.0]
        return shift, np.unique(inner)

    def shape(self, p: np.ndarray, d: float, side: Side = "right") -> tuple[tuple[np.ndarray, ...], ...]:
        """Normalised pattern (amplitude 1) at phases ``p`` (cycles) with edge dwell fraction ``d``:
        ``((along, d/dp, d2/dp2), (across, d/dp, d2/dp2))``."""
        p = np.atleast_1d(np.asarray(p, dtype=float))
        zero = np.zeros_like(p)
        if self.pattern is Pattern.CIRCULAR:
            w = 2.0 * np.pi
            c, s = np.cos(w * p), np.sin(w * p)
            return (c, -w * s, -w * w * c), (s, w * c, -w * w * s)
        m = 0.5 - d
        shift, _ = self._cycle_edges(d)
        q = p + shift
        tol = 1e-12 * max(1.0, float(np.abs(q).max()) if q.size else 1.0)
        cyc = np.floor(q + tol) if side == "right" else np.ceil(q - tol) - 1.0
        u = q - cyc
        piece = locate(np.array([0.0, m, m + d, 2 * m + d, 1.0]), u, side)
        cosine = self.pattern in (Pattern.RAISED_COSINE, Pattern.SINE)
        f, f1, f2 = -np.ones_like(p), np.zeros_like(p), np.zeros_like(p)
        for k, sign, start in ((0, 1.0, 0.0), (2, -1.0, m + d)):
            mask = piece == k
            x = (u[mask] - start) / m
            g, g1, g2 = _transfer(x, cosine, self.smoothing, side)
            f[mask] = -sign + 2.0 * sign * g
            f1[mask] = 2.0 * sign * g1 / m
            f2[mask] = 2.0 * sign * g2 / m**2
        f[piece == 1] = 1.0
        if self.pattern is Pattern.RAISED_COSINE:
            f = f + 1.0
        return (zero, zero, zero), (f, f1, f2)

    def envelope(self, t: np.ndarray, duration: float, side: Side = "right") -> ScalarLaw:
        """Amplitude envelope: 0 -> 1 over ``ramp_in``, 1 -> 0 over the last ``ramp_out`` s."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if self.ramp_in + self.ramp_out > duration * (1 + 1e-12):
            raise WeaveError(f"ramp_in + ramp_out = {self.ramp_in + self.ramp_out:g} s exceeds the weld's "
                             f"{duration:g} s; expected shorter amplitude ramps")
        e, e1, e2 = np.ones_like(t), np.zeros_like(t), np.zeros_like(t)
        piece = locate(np.array([0.0, self.ramp_in, duration - self.ramp_out, duration]), t, side)
        for k, ramp, start, rising in ((0, self.ramp_in, 0.0, True),
                                       (2, self.ramp_out, duration - self.ramp_out, False)):
            if ramp <= 0:
                continue
            m = piece == k
            x = np.clip((t[m] - start) / ramp, 0.0, 1.0)
            if not rising:
                x = 1.0 - x
            e[m] = x**3 * (10.0 - 15.0 * x + 6.0 * x**2)
            e1[m] = (1.0 if rising else -1.0) * 30.0 * x**2 * (1.0 - x) ** 2 / ramp
            e2[m] = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / ramp**2
        return ScalarLaw(e, e1, e2)

    def evaluate(self, t, travel: ScalarLaw, duration: float, speed: float,
                 side: Side = "right") -> tuple[ScalarLaw, ScalarLaw]:
        """The weave offsets ``(along, across)`` at times ``t`` (s).

        ``travel`` is the arc length ``s(t)`` with its rates (used when the weave is given by cycle
        length), ``duration`` the weld's length in time (for ``ramp_out``) and ``speed`` the nominal
        travel speed (m/s, converts the dwell of a weave given by cycle length).
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        d = self.dwell_fraction(speed)
        if self.frequency is not None:
            p, p1, p2 = self.frequency * t, np.full_like(t, self.frequency), np.zeros_like(t)
        else:
            p, p1, p2 = travel.value / self.cycle, travel.rate / self.cycle, travel.acceleration / self.cycle
        env = self.envelope(t, duration, side)
        out = []
        for f, f_p, f_pp in self.shape(p, d, side):
            w, w1, w2 = self.amplitude * f, self.amplitude * f_p * p1, self.amplitude * (f_pp * p1**2 + f_p * p2)
            out.append(ScalarLaw(env.value * w, env.rate * w + env.value * w1,
                                 env.acceleration * w + 2.0 * env.rate * w1 + env.value * w2))
        return out[0], out[1]

    def phase_breakpoints(self, speed: float, cycles: float) -> np.ndarray:
        """Phases (cycles) in ``0..cycles`` where the pattern's description changes."""
        d = self.dwell_fraction(speed)
        smooth = self.pattern in (Pattern.RAISED_COSINE, Pattern.SINE) and d == 0
        if self.pattern is Pattern.CIRCULAR or smooth:
            return np.empty(0)
        shift, edges = self._cycle_edges(d)
        base = edges[:-1] - shift
        k = np.arange(-1, math.ceil(cycles) + 2)
        p = (k[:, None] + base[None, :]).ravel()
        return np.sort(p[(p > 1e-12 * max(cycles, 1)) & (p < cycles * (1 - 1e-12))])


@dataclass(frozen=True)
class WeldPath:
    """A seam followed by a time law, with the weave applied.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Time, s.
    travel : ScalarLaw
        Arc length ``s`` (m) along the seam and its rates (m/s, m/s^2).
    seam : PointPath
        The point of the seam at ``s(t)``: position, velocity, acceleration in T0.
    x_axis, y_axis : ndarray, shape (N, 3)
        The weave frame: tangent of the seam and ``x cross z_tool`` (normalised); ``y_axis`` is None
        when no geometric weave needs it.
    along, across : ScalarLaw
        Geometric weave offsets along ``x`` and ``y`` (m); zero when the weave is on a joint or absent.
    tool : PointPath
        Where the tracked point must be: the seam point plus the geometric offsets.
    joint_weave : ScalarLaw or None
        The weave to add to a joint (m or rad), or None.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import LineSeam, TravelLaw, Weave, weld_path
    >>> seam = LineSeam([0, 0, 0], [0.1, 0, 0])
    >>> path = weld_path(seam, TravelLaw(seam.length, 0.01), [0.0, 2.5, 5.0], Weave("sine", 0.002, frequency=0.1))
    >>> print(np.round(path.tool.position * 1e3, 6) + 0.0)  # mm: the weave moves the tool along y = x cross z_tool
    [[ 0.  0.  0.]
     [25.  2.  0.]
     [50.  0.  0.]]
    """

    t: np.ndarray
    travel: ScalarLaw
    seam: PointPath
    x_axis: np.ndarray
    y_axis: np.ndarray | None
    along: ScalarLaw
    across: ScalarLaw
    tool: PointPath
    joint_weave: ScalarLaw | None


def weld_path(seam: Seam, law: TravelLaw | PaperLaw, t, weave: Weave | None = None,
              mode: WeaveMode | str = WeaveMode.GEOMETRIC, tool_axis=(0.0, 0.0, -1.0),
              side: Side = "right") -> WeldPath:
    """Follow ``seam`` with ``law`` at times ``t`` (s) and apply ``weave``.

    Positions, velocities and accelerations come by the chain rule from the seam's derivatives in
    its parameter ``w`` (arc length, or the ellipse parameter for the paper's law) and
    ``w(t), dw/dt, d2w/dt2``:

    .. math::
        \\dot p = p_w \\dot w,\\qquad \\ddot p = p_{ww} \\dot w^2 + p_w \\ddot w,

    and likewise for the weave frame, whose axes turn with the seam.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import EllipseSeam, PaperLaw, Weave, weld_path
    >>> seam = EllipseSeam([0, 0.3, 1.0], [0, -0.2, 0], [0.1, 0, 0], 0.0, np.pi / 2)
    >>> weave = Weave("raised-cosine", 0.02, frequency=0.5)
    >>> path = weld_path(seam, PaperLaw(32.0), np.linspace(0.0, 8.0, 9), weave, mode="joint")
    >>> print(np.round(path.seam.position[-1], 6))  # O3 at t = 8 s, m
    [0.1 0.3 1. ]
    >>> print(np.round(path.joint_weave.value[:3], 6))  # phi32 to add to the joint, rad
    [0.   0.04 0.  ]
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    lw, s, p, p1, p2, p3 = _seam_at(seam, law, t, side)
    w1, w2 = lw.rate[:, None], lw.acceleration[:, None]
    seam_path = PointPath(p, p1 * w1, p2 * w1**2 + p1 * w2)
    x, x1, x2 = unit_derivatives(p1, p2, p3)
    s_w = np.linalg.norm(p1, axis=-1)
    s_ww = np.einsum("ij,ij->i", x, p2)
    travel = ScalarLaw(s, s_w * lw.rate, s_ww * lw.rate**2 + s_w * lw.acceleration)
    zeros = ScalarLaw(np.zeros_like(t), np.zeros_like(t), np.zeros_like(t))
    if weave is None:
        return WeldPath(t, travel, seam_path, x, None, zeros, zeros, seam_path, None)
    mode = WeaveMode(mode)
    duration = law.duration
    speed = law.speed if isinstance(law, TravelLaw) else seam.length / duration
    along, across = weave.evaluate(t, travel, duration, speed, side)
    if mode is WeaveMode.JOINT:
        if weave.pattern is Pattern.CIRCULAR:
            raise WeaveError("a circular weave moves the tool along and across the seam; it cannot be on one "
                             "joint (use the geometric mode)")
        return WeldPath(t, travel, seam_path, x, None, zeros, zeros, seam_path, across)
    z, c = _across(x, tool_axis, t)
    y, y1, y2 = unit_derivatives(c, np.cross(x1, z), np.cross(x2, z))
    frame = []
    for e, e1, e2 in ((x, x1, x2), (y, y1, y2)):
        frame.append((e, e1 * w1, e2 * w1**2 + e1 * w2))
    pos, vel, acc = seam_path.position.copy(), seam_path.velocity.copy(), seam_path.acceleration.copy()
    for off, (e, de, dde) in zip((along, across), frame, strict=True):
        a, da, dda = off.value[:, None], off.rate[:, None], off.acceleration[:, None]
        pos += a * e
        vel += da * e + a * de
        acc += dda * e + 2.0 * da * de + a * dde
    return WeldPath(t, travel, seam_path, x, y, along, across, PointPath(pos, vel, acc), None)


def tool_positions(seam: Seam, law: TravelLaw | PaperLaw, t, weave: Weave | None = None,
                   mode: WeaveMode | str = WeaveMode.GEOMETRIC, tool_axis=(0.0, 0.0, -1.0),
                   side: Side = "right") -> np.ndarray:
    """``weld_path(...).tool.position`` alone, (N, 3) in T0, m: the same numbers without the velocities,
    accelerations and the derivatives of the weave frame (a deposit map evaluates the tool path at
    many more instants than the motion has samples).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import LineSeam, TravelLaw, Weave, weld_path
    >>> from serialdyn.motion.weaving import tool_positions
    >>> seam, weave = LineSeam([0, 0, 0], [0.1, 0, 0]), Weave("sine", 0.002, frequency=0.1)
    >>> law, t = TravelLaw(seam.length, 0.01), [0.0, 2.5, 5.0]
    >>> np.array_equal(tool_positions(seam, law, t, weave), weld_path(seam, law, t, weave).tool.position)
    True
    """
    t = np.atleast_1d(np.asarray(t, dtype=float))
    lw, s, p, p1, p2, _ = _seam_at(seam, law, t, side)
    if weave is None or WeaveMode(mode) is WeaveMode.JOINT:
        if weave is not None and weave.pattern is Pattern.CIRCULAR:
            raise WeaveError("a circular weave moves the tool along and across the seam; it cannot be on one "
                             "joint (use the geometric mode)")
        return p
    n = np.linalg.norm(p1, axis=-1)
    x = p1 / n[:, None]
    # The travel's rates only for a weave given by cycle length, whose phase is s / cycle.
    travel = ScalarLaw(s, n * lw.rate, np.einsum("ij,ij->i", x, p2) * lw.rate**2 + n * lw.acceleration)
    duration = law.duration
    speed = law.speed if isinstance(law, TravelLaw) else seam.length / duration
    along, across = weave.evaluate(t, travel, duration, speed, side)
    _, c = _across(x, tool_axis, t)
    y = c / np.linalg.norm(c, axis=-1)[:, None]
    pos = p.copy()
    pos += along.value[:, None] * x
    pos += across.value[:, None] * y
    return pos


def _seam_at(seam: Seam, law: TravelLaw | PaperLaw, t: np.ndarray, side: Side):
    """The law at ``t``, the arc length ``s`` and the seam's point with its first three derivatives in
    the law's variable (arc length, or the ellipse's parameter for the paper's law)."""
    lw = law.evaluate(t, side)
    if law.variable is Variable.PARAMETER:
        if not isinstance(seam, EllipseSeam):
            raise WeaveError(f"the paper's law drives the parameter of an ellipse; this seam is a {seam.kind}")
        lo, hi = seam.theta0, seam.theta1
        slack = 1e-9 * (hi - lo)
        if lw.value.min() < lo - slack or lw.value.max() > hi + slack:
            raise WeaveError(f"the paper's law runs theta over {lw.value.min():.9g}..{lw.value.max():.9g} rad, "
                             f"outside the ellipse's {lo:.9g}..{hi:.9g} rad")
        p, p1, p2, p3 = seam.native(lw.value, side)
        return lw, seam.arc_length_of(lw.value), p, p1, p2, p3
    g = seam.at_arc_length(lw.value, side)
    return lw, g.s, g.position, g.tangent, g.curvature, g.d3


def _across(x: np.ndarray, tool_axis, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The unit tool axis ``z`` and ``x cross z`` (not normalised), refused where it vanishes."""
    z = np.asarray(tool_axis, dtype=float)
    if z.shape != (3,) or not np.linalg.norm(z) > 0:
        raise WeaveError(f"tool axis: expected a non-zero 3-vector in T0, got {tool_axis!r}")
    z = z / np.linalg.norm(z)
    c = np.cross(x, z)
    bad = np.linalg.norm(c, axis=-1) <= 1e-9
    if bad.any():
        i = int(np.argmax(bad))
        raise WeaveError(f"at t = {t[i]:.6g} s the seam runs along the tool axis {z.tolist()}: the weave frame "
                         f"y = x cross z_tool is undefined there; expected a tool axis across the seam")
    return z, c


def travel_times(seam: Seam, law: TravelLaw | PaperLaw, s_values) -> np.ndarray:
    """Times (s) at which the law reaches the arc lengths ``s_values`` (m): the first such time,
    by bisection on the non-decreasing ``s(t)``.

    Examples
    --------
    >>> from serialdyn.motion import LineSeam, TravelLaw
    >>> from serialdyn.motion.weaving import travel_times
    >>> seam = LineSeam([0, 0, 0], [0.1, 0, 0])
    >>> law = TravelLaw(seam.length, 0.01, ramp_time=1.0)
    >>> print(travel_times(seam, law, [0.005, 0.05]).round(6))  # s: the end of the first ramp, then half way
    [1.  5.5]
    """
    s_values = np.atleast_1d(np.asarray(s_values, dtype=float))
    lo = np.zeros_like(s_values)
    hi = np.full_like(s_values, law.duration)

    def s_of(tt: np.ndarray) -> np.ndarray:
        value = law.evaluate(tt).value
        return seam.arc_length_of(value) if law.variable is Variable.PARAMETER else value

    for _ in range(64):
        mid = 0.5 * (lo + hi)
        below = s_of(mid) < s_values
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    return hi


__all__ = ["Pattern", "Weave", "WeaveError", "WeaveMode", "WeldPath", "tool_positions", "travel_times",
           "weld_path"]
