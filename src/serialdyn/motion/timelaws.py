"""Time laws: how far along a seam the tool is at time t.

A time law gives ``s(t)``, ``ds/dt`` and ``d2s/dt2`` in closed form over ``0 <= t <= duration``.
:class:`TravelLaw` runs at a constant travel speed with a smooth start and stop and optional
dwells; :class:`PaperLaw` is the seed paper's eq. (8), which is not in arc length but in the
ellipse parameter ``theta = 2 pi t / T``.

At a breakpoint (end of a dwell or of a ramp) ``side="left"`` evaluates the piece that ends there
and ``side="right"`` (the default) the piece that starts there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from serialdyn.motion.paper import ScalarLaw
from serialdyn.motion.seams import Side, locate
from serialdyn.resources import check_memory


class TimeLawError(ValueError):
    """A time law that cannot be built; the message says which value and what was expected.

    Examples
    --------
    >>> from serialdyn.motion import TimeLawError, TravelLaw
    >>> try:
    ...     TravelLaw(length=0.01, speed=0.1, ramp_time=0.5)
    ... except TimeLawError as exc:
    ...     print(exc)  # doctest: +ELLIPSIS
    the seam is 0.01 m long, but speeding up ... needs 0.05 m; expected a lower speed or a shorter ramp
    """


class Ramp(StrEnum):
    """Shape of the speed ramp at start and stop, ``ds/dt = V h(x)`` with ``x`` in 0..1.

    ``linear``: ``h = x`` (trapezoidal speed; the acceleration steps at the ramp ends);
    ``cubic``: ``h = 3x^2 - 2x^3`` (S-curve; acceleration continuous, jerk steps);
    ``quintic``: ``h = 10x^3 - 15x^4 + 6x^5`` (acceleration and jerk continuous).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import Ramp
    >>> Ramp("cubic").peak_factor
    1.5
    >>> big_h, h, dh = Ramp.QUINTIC.shape(np.array([0.0, 0.5, 1.0]))
    >>> print(h, big_h[-1])
    [0.  0.5 1. ] 0.5
    """

    LINEAR = "linear"
    CUBIC = "cubic"
    QUINTIC = "quintic"

    @property
    def peak_factor(self) -> float:
        """Largest ``dh/dx``: the peak acceleration is ``peak_factor V / ramp_time``."""
        return {"linear": 1.0, "cubic": 1.5, "quintic": 1.875}[self.value]

    def shape(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``H(x) = integral_0^x h``, ``h(x)``, ``h'(x)``; every shape has ``H(1) = 1/2``."""
        if self is Ramp.LINEAR:
            return 0.5 * x**2, x, np.ones_like(x)
        if self is Ramp.CUBIC:
            return x**3 - 0.5 * x**4, 3 * x**2 - 2 * x**3, 6 * x - 6 * x**2
        return 2.5 * x**4 - 3 * x**5 + x**6, 10 * x**3 - 15 * x**4 + 6 * x**5, 30 * x**2 - 60 * x**3 + 30 * x**4


class Variable(StrEnum):
    """What a time law drives: arc length along the seam, or a seam's own parameter.

    Examples
    --------
    >>> from serialdyn.motion import PaperLaw, TravelLaw
    >>> TravelLaw(0.1, 0.01).variable.value, PaperLaw(32.0).variable.value
    ('arc length', 'parameter')
    """

    ARC_LENGTH = "arc length"
    PARAMETER = "parameter"


def _number(value, what: str, minimum: float = 0.0, strict: bool = False) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise TimeLawError(f"{what}: expected a number, got {value!r}") from None
    ok = x > minimum if strict else x >= minimum
    if not (math.isfinite(x) and ok):
        raise TimeLawError(f"{what}: expected a finite number {'>' if strict else '>='} {minimum:g}, got {value!r}")
    return x


@dataclass(frozen=True)
class TravelLaw:
    """Constant travel speed along a seam of ``length`` (m), with ramps and dwells.

    The tool waits ``dwell_start`` s at ``s = 0``, speeds up to ``speed`` (m/s) in ``ramp_time`` s,
    travels at that speed, slows down to rest in ``ramp_time`` s and waits ``dwell_end`` s at the
    end. Each ramp covers ``speed * ramp_time / 2`` m, whatever its :class:`Ramp` shape.
    ``ramp_time = 0`` starts and stops at full speed (the speed steps).

    Attributes
    ----------
    length, speed, ramp_time, dwell_start, dwell_end : float
        m, m/s, s, s, s.
    ramp : Ramp

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import TravelLaw
    >>> law = TravelLaw(length=0.2, speed=0.01, ramp_time=1.0)
    >>> law.duration, law.cruise_time
    (21.0, 19.0)
    >>> print(np.round(law.evaluate([0.0, 0.5, 10.0, 21.0]).rate, 6))  # m/s
    [0.    0.005 0.01  0.   ]
    >>> law.describe()
    'travel at 0.01 m/s over 0.2 m, quintic ramps of 1 s (peak acceleration 0.01875 m/s^2); 21 s in all'
    """

    length: float
    speed: float
    ramp_time: float = 0.0
    ramp: Ramp = Ramp.QUINTIC
    dwell_start: float = 0.0
    dwell_end: float = 0.0

    variable = Variable.ARC_LENGTH

    def __post_init__(self) -> None:
        object.__setattr__(self, "length", _number(self.length, "seam length", strict=True))
        object.__setattr__(self, "speed", _number(self.speed, "speed", strict=True))
        object.__setattr__(self, "ramp_time", _number(self.ramp_time, "ramp_time"))
        object.__setattr__(self, "dwell_start", _number(self.dwell_start, "dwell_start"))
        object.__setattr__(self, "dwell_end", _number(self.dwell_end, "dwell_end"))
        try:
            object.__setattr__(self, "ramp", Ramp(self.ramp))
        except ValueError:
            raise TimeLawError(f"ramp: expected one of {', '.join(r.value for r in Ramp)}, got {self.ramp!r}") from None
        needed = self.speed * self.ramp_time
        if needed > self.length * (1 + 1e-12):
            raise TimeLawError(
                f"the seam is {self.length:.6g} m long, but speeding up to {self.speed:g} m/s and stopping in "
                f"{self.ramp_time:g} s each needs {needed:.6g} m; expected a lower speed or a shorter ramp"
            )

    @classmethod
    def with_acceleration(cls, length: float, speed: float, acceleration: float, ramp: Ramp | str = Ramp.QUINTIC,
                          dwell_start: float = 0.0, dwell_end: float = 0.0) -> TravelLaw:
        """The law whose ramps reach a peak ``acceleration`` (m/s^2)."""
        ramp = Ramp(ramp)
        a = _number(acceleration, "acceleration", strict=True)
        speed = _number(speed, "speed", strict=True)
        return cls(length, speed, ramp.peak_factor * speed / a, ramp, dwell_start, dwell_end)

    @property
    def cruise_time(self) -> float:
        return max(self.length / self.speed - self.ramp_time, 0.0)

    @property
    def breakpoints(self) -> np.ndarray:
        """Times where one piece ends and the next begins (0 and the duration excluded), s."""
        d0, tr, tc = self.dwell_start, self.ramp_time, self.cruise_time
        times = np.cumsum([d0, tr, tc, tr])
        return np.unique(times[(times > 0) & (times < self.duration)])

    @property
    def duration(self) -> float:
        return self.dwell_start + 2 * self.ramp_time + self.cruise_time + self.dwell_end

    def describe(self) -> str:
        parts = [f"travel at {self.speed:g} m/s over {self.length:.6g} m"]
        if self.ramp_time > 0:
            parts.append(f"{self.ramp.value} ramps of {self.ramp_time:g} s "
                         f"(peak acceleration {self.ramp.peak_factor * self.speed / self.ramp_time:.4g} m/s^2)")
        else:
            parts.append("no ramps (the speed steps at start and stop)")
        if self.dwell_start or self.dwell_end:
            parts.append(f"dwell {self.dwell_start:g} s at the start and {self.dwell_end:g} s at the end")
        return ", ".join(parts) + f"; {self.duration:.6g} s in all"

    def evaluate(self, t, side: Side = "right") -> ScalarLaw:
        """``s`` (m), ``ds/dt`` (m/s), ``d2s/dt2`` (m/s^2) at times ``t`` (s), each of shape (N,)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        v, tr, tc, length = self.speed, self.ramp_time, self.cruise_time, self.length
        edges = np.cumsum([0.0, self.dwell_start, tr, tc, tr, self.dwell_end])
        piece = locate(edges, t, side)
        s, ds, dds = np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)
        s[piece == 4] = length
        if tr > 0:
            for k, down in ((1, False), (3, True)):
                m = piece == k
                x = np.clip((t[m] - edges[k]) / tr, 0.0, 1.0)
                big_h, h, dh = self.ramp.shape(1.0 - x if down else x)
                if down:
                    s[m] = length - v * tr * big_h
                    ds[m] = v * h
                    dds[m] = -v / tr * dh
                else:
                    s[m] = v * tr * big_h
                    ds[m] = v * h
                    dds[m] = v / tr * dh
        m = piece == 2
        s[m] = 0.5 * v * tr + v * (t[m] - edges[2])
        ds[m] = v
        return ScalarLaw(s, ds, dds)


@dataclass(frozen=True)
class PaperLaw:
    """The seed paper's law in t (eq. 8): the ellipse parameter ``theta = theta0 + 2 pi t / T``.

    It drives an :class:`~serialdyn.motion.seams.EllipseSeam`'s parameter, not its arc length, so
    that the paper's seam is reproduced exactly (a constant rate of ``theta`` is not a constant
    travel speed). ``duration`` is the time to run from ``theta0`` to ``theta1``.

    Examples
    --------
    >>> from serialdyn.motion import PaperLaw
    >>> law = PaperLaw(period=32.0)
    >>> law.duration, round(law.rate, 6)  # s, rad/s
    (8.0, 0.19635)
    >>> print(law.evaluate([0.0, 8.0]).value.round(6))  # theta, rad
    [0.       1.570796]
    """

    period: float
    theta0: float = 0.0
    theta1: float = math.pi / 2

    variable = Variable.PARAMETER

    def __post_init__(self) -> None:
        object.__setattr__(self, "period", _number(self.period, "period", strict=True))
        if not self.theta1 > self.theta0:
            raise TimeLawError(f"paper law: end parameter {self.theta1!r} must exceed start {self.theta0!r}")

    @property
    def rate(self) -> float:
        """``2 pi / T``, rad/s."""
        return 2.0 * math.pi / self.period

    @property
    def duration(self) -> float:
        return (self.theta1 - self.theta0) * self.period / (2.0 * math.pi)

    @property
    def breakpoints(self) -> np.ndarray:
        return np.empty(0)

    def describe(self) -> str:
        return (f"the paper's law (eq. 8): theta = {self.theta0:g} + 2 pi t / T with T = {self.period:g} s, "
                f"{self.duration:.6g} s")

    def evaluate(self, t, side: Side = "right") -> ScalarLaw:
        """``theta`` (rad), ``dtheta/dt`` (rad/s), ``d2theta/dt2`` (0) at times ``t`` (s)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        w = self.rate
        return ScalarLaw(self.theta0 + w * t, np.full_like(t, w), np.zeros_like(t))


def sample_times(duration: float, rate: float, joints: int | None = None) -> np.ndarray:
    """``round(duration * rate) + 1`` evenly spaced times over ``0..duration``, both ends included, s.

    ``rate`` is in samples per second; the seed paper's quarter ellipse (8 s) at 100 per second gives
    the same 801 samples as ``serialdyn ttr``. With ``joints``, a run of that many joints over these
    samples that cannot fit in memory raises :class:`serialdyn.resources.ResourceError` first.

    Examples
    --------
    >>> from serialdyn.motion import sample_times
    >>> t = sample_times(8.0, 100.0)
    >>> t.shape, float(t[1]), float(t[-1])
    ((801,), 0.01, 8.0)
    """
    rate = _number(rate, "sample_rate", strict=True)
    n = round(duration * rate) + 1
    if joints is not None:
        check_memory(n, joints, f"the samples: a lower sample rate (--rate, [time] sample_rate), a higher "
                                f"speed or a shorter seam (the motion lasts {duration:.6g} s)")
    return np.linspace(0.0, duration, max(n, 2))
