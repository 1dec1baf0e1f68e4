"""Parameters of the TTR robot and of the paper's weld, with their units, meanings and notation.

All values are in SI units; the defaults are the numerical application of the seed paper
(section 2).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from enum import StrEnum
from typing import ClassVar

from serialdyn.model import STANDARD_GRAVITY


class Span(StrEnum):
    """How much of the elliptic seam is welded: the paper's figures show a quarter (0..T/4);
    eq. (8) describes a half ellipse (0..T/2).

    Examples
    --------
    >>> Span("half"), [span.value for span in Span]
    (<Span.HALF: 'half'>, ['quarter', 'half'])
    """

    QUARTER = "quarter"
    HALF = "half"

    @property
    def fraction(self) -> float:
        return 0.25 if self is Span.QUARTER else 0.5


class ParameterError(ValueError):
    """An unknown parameter name or an invalid value; the message lists what is valid.

    Examples
    --------
    >>> try:
    ...     TTRParameters().replace(mass=2.0)
    ... except ParameterError as exc:
    ...     print(str(exc).split(";")[0])
    unknown parameter mass
    """


@dataclass(frozen=True)
class ParameterInfo:
    """Unit, meaning and LaTeX of one parameter."""

    unit: str
    meaning: str
    latex: str


PARAMETERS: dict[str, ParameterInfo] = {
    "l1": ParameterInfo("m", "height of the bent bar (body 1)", "l_{1}"),
    "l2": ParameterInfo("m", "length O2 O3 of the slide (body 2)", "l_{2}"),
    "l3": ParameterInfo("m", "length O3 G of the electrode arm (body 3)", "l_{3}"),
    "m1": ParameterInfo("kg", "mass of the bent bar (body 1)", "m_{1}"),
    "m2": ParameterInfo("kg", "mass of the slide (body 2)", "m_{2}"),
    "m3": ParameterInfo("kg", "mass of the electrode arm (body 3)", "m_{3}"),
    "J3": ParameterInfo("kg m^2", "inertia of the arm about its joint axis O3 z3", "J_{3}"),
    "g": ParameterInfo("m/s^2", "acceleration of gravity", "g"),
    "r": ParameterInfo("m", "semi-axis of the elliptic seam along x0 (2r along y0)", "r"),
    "T": ParameterInfo("s", "time of a full ellipse", "T"),
    "nu": ParameterInfo("1/s", "weaving frequency", r"\nu"),
    "phi_star": ParameterInfo("rad", "weaving amplitude phi32*", r"\varphi_{32}^{*}"),
}
"""Every parameter of :class:`TTRParameters`, by name."""

DYNAMIC = ("l1", "l2", "l3", "m1", "m2", "m3", "J3", "g")
"""Parameters that enter the robot's body table, hence its dynamics."""

MOTION = ("r", "T", "nu", "phi_star")
"""Parameters of the paper's weld motion (eq. 8-9 and the weaving law)."""


@dataclass(frozen=True)
class TTRParameters:
    """Parameters of the TTR robot and of its weld, SI units (paper, section 2).

    Attributes
    ----------
    l1 : float
        Height of the bent bar (body 1), m.
    l2 : float
        Length O2 O3 of the slide (body 2), m.
    l3 : float
        Length O3 G of the electrode arm (body 3), m.
    r : float
        Semi-axis of the elliptic seam along x0 (2r along y0), m.
    m1, m2, m3 : float
        Masses of the three bodies, kg.
    J3 : float or None
        Inertia of the arm about the joint axis O3 z3, kg m^2; None gives the paper's
        thin rod about its end, ``m3 l3^2 / 3``.
    T : float
        Time of a full ellipse, s.
    nu : float
        Weaving frequency, 1/s.
    phi_star : float
        Weaving amplitude phi32*, rad.
    g : float
        Acceleration of gravity, m/s^2.

    Examples
    --------
    >>> params = TTRParameters()  # the paper's numerical application
    >>> params.l1, params.m3, params.T
    (1.0, 1.5, 32.0)
    >>> params.replace(m3=3.0).m3
    3.0
    """

    l1: float = 1.0
    l2: float = 0.1
    l3: float = 0.15
    r: float = 0.1
    m1: float = 3.5
    m2: float = 2.5
    m3: float = 1.5
    J3: float | None = None
    T: float = 32.0
    nu: float = 0.5
    phi_star: float = 0.02
    g: float = STANDARD_GRAVITY

    _POSITIVE = ("l3", "T")
    _NON_NEGATIVE = ("l1", "l2", "r", "m1", "m2", "m3", "nu", "g")
    _RANGES: ClassVar[dict[str, tuple[float, float, str]]] = {
        "l1": (0.0, 1e3, "m"), "l2": (0.0, 1e3, "m"), "l3": (1e-6, 1e3, "m"), "r": (0.0, 1e3, "m"),
        "m1": (0.0, 1e6, "kg"), "m2": (0.0, 1e6, "kg"), "m3": (0.0, 1e6, "kg"), "J3": (0.0, 1e12, "kg m^2"),
        "T": (1e-3, 1e7, "s"), "nu": (0.0, 1e4, "1/s"), "phi_star": (-math.pi, math.pi, "rad"),
        "g": (0.0, 1e3, "m/s^2")}
    """Valid ranges: beyond them no robot is meant, and products such as l3^2 m3 nu^2 overflow."""

    def __post_init__(self) -> None:
        for name, (low, high, unit) in self._RANGES.items():
            value = getattr(self, name)
            # Signs and non-finite values get the checks below; this catches what overflows later.
            if (isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
                    and value > 0 and not low <= value <= high):
                raise ParameterError(f"parameter {name}: {value:g} {unit} is out of the valid range "
                                     f"[{low:g}, {high:g}] {unit}")
        if self.J3 is None:
            object.__setattr__(self, "J3", self.m3 * self.l3**2 / 3.0)
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, (int, float)) or isinstance(value, bool):
                raise ParameterError(f"parameter {f.name}: expected a number, got {value!r}")
            object.__setattr__(self, f.name, float(value))
        for name in self._POSITIVE:
            if not getattr(self, name) > 0:
                raise ParameterError(f"parameter {name}: expected a finite value > 0, got {getattr(self, name)}")
        for name in self._NON_NEGATIVE:
            if not getattr(self, name) >= 0:
                raise ParameterError(f"parameter {name}: expected a finite value >= 0, got {getattr(self, name)}")
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if not math.isfinite(value):
                raise ParameterError(f"parameter {f.name}: expected a finite number, got {value}")
        minimum = self.m3 * self.l3**2 / 4.0
        if self.J3 < minimum * (1.0 - 1e-12):
            raise ParameterError(
                f"parameter J3: {self.J3} kg m^2 is below m3 l3^2 / 4 = {minimum} kg m^2, the inertia "
                f"about O3 of the mass m3 at the centre C = O3 + r3G / 2; no body is lighter in rotation"
            )

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(cls))

    def replace(self, **overrides: float) -> TTRParameters:
        """A copy with some parameters changed by name; ``J3`` follows ``m3`` and ``l3`` unless given."""
        unknown = sorted(set(overrides) - set(self.names()))
        if unknown:
            raise ParameterError(f"unknown parameter {', '.join(unknown)}; valid names: {', '.join(self.names())}")
        values = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        if "J3" not in overrides and ({"m3", "l3"} & set(overrides)):
            values["J3"] = None
        values.update(overrides)
        return TTRParameters(**values)
