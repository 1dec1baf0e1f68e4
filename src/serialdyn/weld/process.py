"""The welding process along a seam: travel speed, heat input, deposit, and how evenly the bead fills.

The arc delivers the net power ``eta U I`` (W) and melts wire at the volume rate
``pi d^2 / 4 * v_wire`` (m^3/s). Where the torch travels along the seam at the speed ``v = ds/dt``,
each metre of seam receives

.. math::
    q = \\frac{\\eta U I}{v} \\quad \\text{(heat input, J/m; } 1\\ \\text{kJ/mm} = 10^6\\ \\text{J/m)},\\qquad
    a = \\frac{\\pi d^2 v_{wire}}{4 v} \\quad \\text{(deposit per length, m}^3\\text{/m = m}^2\\text{)},

the deposit per length being the cross-section of the bead when all the wire is deposited. Both
are computed over cells of arc length ``[s_k, s_k+1]`` from the exact times at which the time law
reaches the cell edges, ``q_k = eta U I (t_k+1 - t_k) / (s_k+1 - s_k)``: finite where the torch
dwells (the dwell's time goes to its cell) and equal to ``eta U I / v`` as the cells shrink.

The *deposit map* spreads the same time over the bead: a grid of arc length (along the seam) times
offset across it, and the time the bead point (the torch tip with its weave) spends over each cell,
a time density in s/m^2. The bead point is placed in seam coordinates by its foot point on the seam
(``(X - p(s)) . x(s) = 0``, Newton's method from the travel ``s(t)``) and its offset across,
``w = (X - p(s)) . y(s)``, with ``x`` the seam's tangent and ``y = x cross z_tool`` (normalised),
the weave frame of :mod:`serialdyn.motion.weaving`. Between the samples of the motion the bead point
is interpolated by quintic Hermite polynomials from its positions, velocities and accelerations
(which the kinematics gives exactly), so the map does not depend on the sampling of the motion.
An optional Gaussian footprint of the arc (standard deviation ``spot``, m) spreads the density as
the arc does on the plate.

:func:`uniform_filling_law` gives the time law that makes the travel speed, and so the heat input and
the deposit per length, constant along any seam, and lays the weave by length (constant cycles per
metre of seam).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from serialdyn.motion.paper import PointPath
from serialdyn.motion.seams import Seam, _NativeSeam
from serialdyn.motion.timelaws import PaperLaw, TravelLaw, Variable
from serialdyn.motion.weaving import Weave, travel_times

J_PER_M_PER_KJ_PER_MM = 1e6
"""1 kJ/mm = 10^6 J/m: heat input is computed in J/m (SI) and reported in kJ/mm, as welders quote it."""

DEFAULT_CELLS = 200
"""Cells of arc length along the seam."""

DEFAULT_CELLS_ACROSS = 40
"""Cells across the bead, over the width the bead point covers."""

SUBSTEPS_PER_CELL = 64
"""The bead point is evaluated at least this many times while it moves by the size of a cell, so that
a crossing of a cell is counted to about 1/64 of its time."""

MAX_FINE_SAMPLES = 2_000_000
"""Bound on the interpolated samples of a deposit map (memory: about 200 bytes each)."""

FINE_CHUNK = 32768
"""Interpolated samples of a deposit map evaluated together: their intermediates stay in the CPU's
cache, which halves the time of the whole map against one pass over all of them."""

FOOT_ITERATIONS = 6
"""Newton steps for the foot point on the seam (quadratic convergence from the travel ``s(t)``)."""

SPOT_WIDTHS = 3.0
"""A Gaussian footprint is truncated at this many standard deviations; the grid extends as far."""


class ProcessError(ValueError):
    """Process values that cannot be used: the message says which one and what was expected.

    Examples
    --------
    >>> Process(2400.0, 1.5)
    Traceback (most recent call last):
        ...
    serialdyn.weld.process.ProcessError: efficiency: expected a finite number > 0 and <= 1, got 1.5
    """


def _positive(value, what: str, maximum: float = math.inf) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ProcessError(f"{what}: expected a number, got {value!r}") from None
    if not (math.isfinite(x) and 0 < x <= maximum):
        bound = f"> 0 and <= {maximum:g}" if maximum < math.inf else "> 0"
        raise ProcessError(f"{what}: expected a finite number {bound}, got {value!r}")
    return x


@dataclass(frozen=True)
class Process:
    """Arc and wire settings of a weld (the seam file's ``[process]`` table).

    Attributes
    ----------
    arc_power : float
        ``U I``, W.
    efficiency : float
        Thermal efficiency ``eta`` of the arc (0 to 1; EN 1011-1 gives 0.8 for MIG/MAG, 0.6 for TIG).
    voltage, current : float or None
        ``U`` (V) and ``I`` (A) when the power was given by them.
    wire_feed : float or None
        Wire feed speed, m/s.
    wire_diameter : float or None
        m.
    spot : float
        Standard deviation of the arc's Gaussian footprint on the plate, m (0: the arc is a point).

    Examples
    --------
    >>> mag = Process.from_arc(24.0, 200.0, 0.8, wire_feed=0.1, wire_diameter=0.001)
    >>> mag.arc_power, mag.net_power, round(mag.deposit_rate * 1e9, 2)  # W, W, mm^3/s
    (4800.0, 3840.0, 78.54)
    >>> mag.describe()
    'U = 24 V, I = 200 A, efficiency 0.8 (net 3840 W), wire 1 mm at 6 m/min (78.54 mm^3/s)'
    """

    arc_power: float
    efficiency: float
    voltage: float | None = None
    current: float | None = None
    wire_feed: float | None = None
    wire_diameter: float | None = None
    spot: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "arc_power", _positive(self.arc_power, "arc_power (W)"))
        object.__setattr__(self, "efficiency", _positive(self.efficiency, "efficiency", maximum=1.0))
        if (self.wire_feed is None) != (self.wire_diameter is None):
            raise ProcessError("wire_feed and wire_diameter: expected both (the deposit rate needs both) or neither")
        if self.wire_feed is not None:
            object.__setattr__(self, "wire_feed", _positive(self.wire_feed, "wire_feed (m/s)"))
            object.__setattr__(self, "wire_diameter", _positive(self.wire_diameter, "wire_diameter (m)"))
        try:
            spot = float(self.spot)
        except (TypeError, ValueError):
            raise ProcessError(f"spot: expected a number >= 0 (m), got {self.spot!r}") from None
        if not (math.isfinite(spot) and spot >= 0):
            raise ProcessError(f"spot: expected a finite number >= 0 (m), got {self.spot!r}")
        object.__setattr__(self, "spot", spot)

    @classmethod
    def from_arc(cls, voltage: float, current: float, efficiency: float, **wire) -> Process:
        """The process of an arc at ``voltage`` (V) and ``current`` (A)."""
        u, i = _positive(voltage, "voltage (V)"), _positive(current, "current (A)")
        return cls(u * i, efficiency, u, i, **wire)

    @property
    def net_power(self) -> float:
        """``eta U I``: the power that enters the workpiece, W."""
        return self.efficiency * self.arc_power

    @property
    def deposit_rate(self) -> float | None:
        """``pi d^2 / 4 * v_wire``: volume of wire melted per second, m^3/s (None without wire values)."""
        if self.wire_feed is None:
            return None
        return math.pi * self.wire_diameter**2 / 4.0 * self.wire_feed

    def describe(self) -> str:
        arc = (f"U = {self.voltage:g} V, I = {self.current:g} A" if self.voltage is not None
               else f"arc power {self.arc_power:g} W")
        parts = [f"{arc}, efficiency {self.efficiency:g} (net {self.net_power:g} W)"]
        if self.wire_feed is not None:
            parts.append(f"wire {self.wire_diameter * 1e3:g} mm at {self.wire_feed * 60:g} m/min "
                         f"({self.deposit_rate * 1e9:.4g} mm^3/s)")
        if self.spot:
            parts.append(f"arc footprint sigma {self.spot * 1e3:g} mm")
        return ", ".join(parts)


PROCESS_KEYS = ("voltage", "current", "arc_power", "efficiency", "wire_feed", "wire_diameter", "spot")


def process_from_table(t) -> Process:
    """A :class:`Process` from a seam file's ``[process]`` table ``t`` (a table of
    :mod:`serialdyn.motion.seamfile`, whose errors name the file and the line).

    Examples
    --------
    >>> from serialdyn.io import parse_toml
    >>> text = "[process]\\nvoltage = 24\\ncurrent = 200\\nefficiency = 0.8\\n"
    >>> table = parse_toml(text, "seam.toml").table("process")
    >>> process_from_table(table).net_power
    3840.0
    """
    t.check_keys(PROCESS_KEYS)
    if t.has("arc_power") and (t.has("voltage") or t.has("current")):
        raise t.error("arc_power", "give either voltage and current or arc_power (W), not both")
    if not t.has("arc_power") and t.has("voltage") != t.has("current"):
        missing = "current" if t.has("voltage") else "voltage"
        raise t.error(None, f"missing key {missing!r}: the arc power U I needs both voltage (V) and current (A)")
    if not t.has("arc_power") and not t.has("voltage"):
        raise t.error(None, "missing keys: expected voltage (V) and current (A), or arc_power (W)")
    eta = t.number("efficiency", "the arc's thermal efficiency, 0 to 1 (0.8 for MIG/MAG, EN 1011-1)",
                   minimum=0.0, strict=True)
    if eta > 1:
        raise t.error("efficiency", f"expected the arc's thermal efficiency, 0 to 1, got {eta:g}")
    if t.has("wire_feed") != t.has("wire_diameter"):
        key = "wire_feed" if t.has("wire_feed") else "wire_diameter"
        raise t.error(key, "expected both wire_feed (m/s) and wire_diameter (m) for the deposit rate, or neither")
    wire = {}
    if t.has("wire_feed"):
        wire = {"wire_feed": t.number("wire_feed", "the wire feed speed, m/s", minimum=0.0, strict=True),
                "wire_diameter": t.number("wire_diameter", "the wire diameter, m", minimum=0.0, strict=True)}
    spot = t.number("spot", "the standard deviation of the arc's footprint, m", default=0.0, minimum=0.0)
    if t.has("arc_power"):
        return Process(t.number("arc_power", "the arc power U I, W", minimum=0.0, strict=True), eta, spot=spot,
                       **wire)
    return Process.from_arc(t.number("voltage", "the arc voltage, V", minimum=0.0, strict=True),
                            t.number("current", "the welding current, A", minimum=0.0, strict=True), eta,
                            spot=spot, **wire)


@dataclass(frozen=True)
class Uniformity:
    """How even a positive quantity is over equal cells.

    Attributes
    ----------
    ratio : float
        Largest over smallest value (``inf`` where some cell gets nothing); 1 when even.
    cv : float
        Coefficient of variation, standard deviation over mean (population, equal weights); 0 when even.

    Examples
    --------
    >>> even, uneven = Uniformity.of([2.0, 2.0, 2.0]), Uniformity.of([1.0, 2.0, 3.0])
    >>> even.ratio, even.cv, uneven.ratio, round(uneven.cv, 3)
    (1.0, 0.0, 3.0, 0.408)
    >>> uneven.describe()
    'max/min 3, CV 40.8 %'
    >>> Uniformity.of([0.0, 2.0, 4.0]).describe()
    'some cells get none, CV 81.6 %'
    """

    ratio: float
    cv: float

    @classmethod
    def of(cls, values: np.ndarray) -> Uniformity:
        v = np.asarray(values, dtype=float).ravel()
        lo, hi, mean = float(v.min()), float(v.max()), float(v.mean())
        ratio = hi / lo if lo > 0 else math.inf
        return cls(ratio, float(v.std()) / mean if mean > 0 else math.inf)

    def describe(self) -> str:
        spread = "some cells get none" if math.isinf(self.ratio) else f"max/min {self.ratio:.4g}"
        return f"{spread}, CV {100 * self.cv:.3g} %"


@dataclass(frozen=True)
class ProcessMetrics:
    """Travel speed, heat input and deposit per length along a seam, over ``M`` cells of arc length.

    Attributes
    ----------
    s_edges : ndarray, shape (M + 1,)
        Cell edges, arc length from the start, m.
    time : ndarray, shape (M,)
        Time the torch spends in each cell, s (dwells included).
    travel_speed : ndarray, shape (M,)
        Mean travel speed in each cell, ``ds / dt``, m/s.
    heat_input : ndarray, shape (M,), or None
        ``eta U I dt / ds``, J/m (:attr:`heat_input_kj_per_mm` in kJ/mm); None without a process.
    deposit : ndarray, shape (M,), or None
        Wire volume deposited per length, m^3/m = m^2 (the bead's cross-section); None without wire
        values.
    process : Process or None
    speed_uniformity, heat_uniformity, deposit_uniformity : Uniformity or None
        Over the cells; heat input and deposit are both ``1 / v`` times a constant, so they share
        their uniformity.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion.seams import LineSeam
    >>> from serialdyn.motion.timelaws import TravelLaw
    >>> from serialdyn.motion.weaving import Pattern, Weave, weld_path
    >>> seam = LineSeam([0.0, 0.0, 0.0], [0.1, 0.0, 0.0])  # 100 mm along x0
    >>> law = TravelLaw(seam.length, 0.01)  # 10 mm/s: 10 s
    >>> metrics = process_metrics(seam, law, Process(3000.0, 0.8), cells=10)
    >>> metrics.s[:3].round(3), metrics.time[:3].round(6)  # cell centres, m; time in each, s
    (array([0.005, 0.015, 0.025]), array([1., 1., 1.]))
    >>> metrics.table()[0]
    ['s_start [m]', 's_end [m]', 'time [s]', 'travel_speed [m/s]', 'heat_input [kJ/mm]']
    """

    s_edges: np.ndarray
    time: np.ndarray
    travel_speed: np.ndarray
    heat_input: np.ndarray | None
    deposit: np.ndarray | None
    process: Process | None
    speed_uniformity: Uniformity
    heat_uniformity: Uniformity | None
    deposit_uniformity: Uniformity | None

    @property
    def s(self) -> np.ndarray:
        """Cell centres, m, shape (M,)."""
        return 0.5 * (self.s_edges[1:] + self.s_edges[:-1])

    @property
    def heat_input_kj_per_mm(self) -> np.ndarray | None:
        return None if self.heat_input is None else self.heat_input / J_PER_M_PER_KJ_PER_MM

    def summary_lines(self) -> list[str]:
        """Markdown bullet lines: the ranges and the uniformity of each quantity."""
        v = self.travel_speed
        out = [f"- Travel speed: {1e3 * v.min():.4g} .. {1e3 * v.max():.4g} mm/s "
               f"(mean {1e3 * self.s_edges[-1] / self.time.sum():.4g} mm/s); {self.speed_uniformity.describe()}"]
        if self.heat_input is not None:
            q = self.heat_input_kj_per_mm
            out.append(f"- Heat input eta U I / v: {q.min():.4g} .. {q.max():.4g} kJ/mm; "
                       f"{self.heat_uniformity.describe()}")
        if self.deposit is not None:
            a = 1e6 * self.deposit
            out.append(f"- Deposit per length (bead cross-section): {a.min():.4g} .. {a.max():.4g} mm^2; "
                       f"{self.deposit_uniformity.describe()}")
        return out

    def table(self) -> tuple[list[str], np.ndarray]:
        """CSV columns with units and the data, one row per cell."""
        cols = ["s_start [m]", "s_end [m]", "time [s]", "travel_speed [m/s]"]
        data = [self.s_edges[:-1], self.s_edges[1:], self.time, self.travel_speed]
        if self.heat_input is not None:
            cols.append("heat_input [kJ/mm]")
            data.append(self.heat_input_kj_per_mm)
        if self.deposit is not None:
            cols.append("deposit [mm^2]")
            data.append(1e6 * self.deposit)
        return cols, np.column_stack(data)

    def plot(self, title: str = "process along the seam", case: str = ""):
        """A matplotlib Figure: travel speed, heat input and deposit per length against arc length;
        ``case`` is a line under the title that states the weld."""
        from matplotlib.figure import Figure

        s_mm = 1e3 * self.s_edges
        panels = [("travel speed [mm/s]", 1e3 * self.travel_speed, self.speed_uniformity)]
        if self.heat_input is not None:
            panels.append(("heat input [kJ/mm]", self.heat_input_kj_per_mm, self.heat_uniformity))
        if self.deposit is not None:
            panels.append(("deposit [mm$^2$]", 1e6 * self.deposit, self.deposit_uniformity))
        fig = Figure(figsize=(7.0, 1.4 + 1.9 * len(panels)), layout="constrained")
        axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
        for ax, (label, values, uni) in zip(axes, panels, strict=True):
            ax.stairs(values, s_mm, color="C0", linewidth=1.3, baseline=None)
            top = float(values.max())
            ax.set_ylim(0.0, 1.15 * top if top > 0 else 1.0)
            ax.set_ylabel(label, fontsize=8)
            ax.grid(True, alpha=0.3)
            ax.set_title(uni.describe(), fontsize=8, loc="right")
        for ax in axes[:-1]:
            ax.tick_params(labelbottom=False)
        axes[-1].set_xlabel("arc length s [mm]")
        axes[-1].set_xlim(s_mm[0], s_mm[-1])
        fig.suptitle(_title(title, case, fig), fontsize="medium")
        return fig


def _title(title: str, case: str, fig) -> str:
    import textwrap

    chars = max(40, int(fig.get_figwidth() * 11))
    return textwrap.fill(title, chars) + ("\n" + textwrap.fill(case, chars) if case else "")


def _arc_length_of(seam: Seam, law: TravelLaw | PaperLaw, value: np.ndarray) -> np.ndarray:
    return seam.arc_length_of(value) if law.variable is Variable.PARAMETER else value


def process_metrics(seam: Seam, law: TravelLaw | PaperLaw, process: Process | None = None,
                    cells: int = DEFAULT_CELLS) -> ProcessMetrics:
    """Travel speed, heat input and deposit per length of ``law`` along ``seam`` over ``cells`` equal
    cells of arc length.

    The time spent in a cell is the difference of the exact times at which the law reaches its edges
    (the law's ``s(t)`` is non-decreasing); the time before the law leaves ``s = 0`` and after it
    reaches the end (dwells) goes to the first and the last cell.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion.seams import LineSeam
    >>> from serialdyn.motion.timelaws import TravelLaw
    >>> from serialdyn.motion.weaving import Pattern, Weave, weld_path
    >>> seam = LineSeam([0.0, 0.0, 0.0], [0.1, 0.0, 0.0])  # 100 mm along x0
    >>> law = TravelLaw(seam.length, 0.01)  # 10 mm/s: 10 s
    >>> metrics = process_metrics(seam, law, Process(3000.0, 0.8), cells=10)
    >>> metrics.travel_speed.round(6)  # m/s in each cell
    array([0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01])
    >>> metrics.heat_input_kj_per_mm.round(3)[:3]  # eta U I / v = 2400 W / 10 mm/s
    array([0.24, 0.24, 0.24])
    >>> ramped = process_metrics(seam, TravelLaw(seam.length, 0.01, ramp_time=1.0), cells=10)
    >>> bool(ramped.travel_speed[0] < ramped.travel_speed[5])  # slower where the law ramps up
    True
    """
    if not (isinstance(cells, int) and cells >= 1):
        raise ProcessError(f"cells: expected a whole number >= 1, got {cells!r}")
    edges = np.linspace(0.0, seam.length, cells + 1)
    times = travel_times(seam, law, edges)
    times[0], times[-1] = 0.0, law.duration
    dt = np.diff(times)
    ds = np.diff(edges)
    speed = ds / dt
    heat = deposit = None
    heat_u = deposit_u = None
    if process is not None:
        heat = process.net_power * dt / ds
        heat_u = Uniformity.of(heat)
        if process.deposit_rate is not None:
            deposit = process.deposit_rate * dt / ds
            deposit_u = Uniformity.of(deposit)
    return ProcessMetrics(edges, dt, speed, heat, deposit, process, Uniformity.of(speed), heat_u, deposit_u)


# -- the deposit map ----------------------------------------------------------------------------------

def hermite_quintic(t: np.ndarray, value: np.ndarray, rate: np.ndarray, acceleration: np.ndarray,
                    times: np.ndarray) -> np.ndarray:
    """Values at ``times`` (M,) of a quantity known at samples ``t`` (N,) with its value, rate and
    acceleration (each (N, d)): on each interval the quintic polynomial that matches the three at both
    ends. Shape (M, d). Exact for quintics; for a motion whose acceleration steps between two samples
    it is exact only at the samples.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.array([0.0, 1.0])
    >>> x = t[:, None] ** 5  # a quintic: reproduced exactly between the samples
    >>> values = hermite_quintic(t, x, 5 * t[:, None] ** 4, 20 * t[:, None] ** 3, np.array([0.5]))
    >>> values.round(6), 0.5 ** 5
    (array([[0.03125]]), 0.03125)
    """
    t = np.asarray(t, dtype=float)
    k = np.clip(np.searchsorted(t, times, side="right") - 1, 0, t.size - 2)
    h = (t[k + 1] - t[k])[:, None]
    x = ((times - t[k]) / h[:, 0])[:, None]
    p0, p1 = value[k], value[k + 1]
    v0, v1 = rate[k] * h, rate[k + 1] * h
    a0, a1 = acceleration[k] * h**2, acceleration[k + 1] * h**2
    x2, x3 = x * x, x * x * x
    x4, x5 = x3 * x, x3 * x2
    h00 = 1 - 10 * x3 + 15 * x4 - 6 * x5
    h10 = x - 6 * x3 + 8 * x4 - 3 * x5
    h20 = 0.5 * (x2 - 3 * x3 + 3 * x4 - x5)
    h01 = 10 * x3 - 15 * x4 + 6 * x5
    h11 = -4 * x3 + 7 * x4 - 3 * x5
    h21 = 0.5 * (x3 - 2 * x4 + x5)
    return h00 * p0 + h10 * v0 + h20 * a0 + h01 * p1 + h11 * v1 + h21 * a1


ARC_TABLE_NODES = 4097
"""Nodes of the table of the arc-length map ``s(u)`` of a seam with a native parameter; cubic Hermite
interpolation with the exact ``ds/du = |p'(u)|`` reproduces the map to about ``(length / 4096)^4``
times its fourth derivative (below 1e-13 of the length for the ellipses and splines of seams)."""


def _cubic_hermite(x: np.ndarray, y: np.ndarray, dy: np.ndarray, at: np.ndarray) -> np.ndarray:
    """The cubic Hermite interpolant of values ``y`` and slopes ``dy`` at increasing nodes ``x``."""
    k = np.clip(np.searchsorted(x, at, side="right") - 1, 0, x.size - 2)
    h = x[k + 1] - x[k]
    r = (at - x[k]) / h
    r2, r3 = r * r, r * r * r
    return ((2 * r3 - 3 * r2 + 1) * y[k] + (r3 - 2 * r2 + r) * h * dy[k] + (-2 * r3 + 3 * r2) * y[k + 1]
            + (r3 - r2) * h * dy[k + 1])


FOOT_RTOL = 1e-15
"""Newton's iterations for the foot point stop once no step exceeds this fraction of the parameter's
range: convergence is quadratic, so the next step would be below rounding (a straight seam stops
after one step, which is exact for it)."""


def _converged(step: np.ndarray, span: float) -> bool:
    return bool(np.all(np.abs(step) <= FOOT_RTOL * span))


def seam_coordinates(seam: Seam, points: np.ndarray, s_guess: np.ndarray,
                     tool_axis=(0.0, 0.0, -1.0)) -> tuple[np.ndarray, np.ndarray]:
    """Arc length of the foot point on ``seam`` and offset across it of ``points`` (N, 3), m.

    The foot point solves ``(X - p) . p' = 0`` by Newton's method from ``s_guess`` (N,), in the seam's
    native parameter where it has one (an ellipse's angle, a spline's chord length: no arc-length
    inversion per step) and in arc length otherwise, with ``d/du [(X - p) . p'] = (X - p) . p'' - |p'|^2``.
    The offset is ``(X - p) . y`` with ``y = x cross z_tool`` normalised (the weave frame). Points
    beyond the seam's ends are placed at the end, their distance along the end tangent left out.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion.seams import LineSeam
    >>> from serialdyn.motion.timelaws import TravelLaw
    >>> from serialdyn.motion.weaving import Pattern, Weave, weld_path
    >>> seam = LineSeam([0.0, 0.0, 0.0], [0.1, 0.0, 0.0])  # 100 mm along x0
    >>> law = TravelLaw(seam.length, 0.01)  # 10 mm/s: 10 s
    >>> points = np.array([[0.02, 0.003, 0.0], [0.05, -0.001, 0.01]])
    >>> s, w = seam_coordinates(seam, points, np.array([0.0, 0.0]))
    >>> s.round(6), w.round(6)  # along (m) and across (m, y = x cross z_tool = +y0 here)
    (array([0.02, 0.05]), array([ 0.003, -0.001]))
    """
    z = np.asarray(tool_axis, dtype=float)
    z = z / np.linalg.norm(z)
    s = np.clip(np.asarray(s_guess, dtype=float), 0.0, seam.length)
    if isinstance(seam, _NativeSeam):
        u_nodes = seam.parameter_of(np.linspace(0.0, seam.length, ARC_TABLE_NODES))
        s_nodes = seam.arc_length_of(u_nodes)
        rate = np.linalg.norm(seam.native(u_nodes)[1], axis=1)
        lo, hi = float(u_nodes[0]), float(u_nodes[-1])
        u = np.clip(_cubic_hermite(s_nodes, u_nodes, 1.0 / rate, s), lo, hi)
        for _ in range(FOOT_ITERATIONS):
            p, p1, p2, _ = seam.native(u)
            d = points - p
            f = np.einsum("ij,ij->i", d, p1)
            df = np.einsum("ij,ij->i", d, p2) - np.einsum("ij,ij->i", p1, p1)
            step = f / df
            u = np.clip(u - step, lo, hi)
            if _converged(step, hi - lo):
                break
        p, p1, _, _ = seam.native(u)
        s = np.clip(_cubic_hermite(u_nodes, s_nodes, rate, u), 0.0, seam.length)
        tangent = p1 / np.linalg.norm(p1, axis=1, keepdims=True)
    else:
        for _ in range(FOOT_ITERATIONS):
            g = seam.at_arc_length(s)
            d = points - g.position
            f = np.einsum("ij,ij->i", d, g.tangent)
            df = np.einsum("ij,ij->i", d, g.curvature) - 1.0
            step = f / df
            s = np.clip(s - step, 0.0, seam.length)
            if _converged(step, seam.length):
                break
        g = seam.at_arc_length(s)
        p, tangent = g.position, g.tangent
    y = np.cross(tangent, z)
    y /= np.linalg.norm(y, axis=1, keepdims=True)
    return s, np.einsum("ij,ij->i", points - p, y)


def _gaussian_kernel(sigma_cells: float) -> np.ndarray:
    half = max(1, math.ceil(SPOT_WIDTHS * sigma_cells))
    x = np.arange(-half, half + 1, dtype=float)
    k = np.exp(-0.5 * (x / sigma_cells) ** 2)
    return k / k.sum()


@dataclass(frozen=True)
class DepositMap:
    """Where the arc dwells on the bead: time density over a grid of arc length times offset across.

    Attributes
    ----------
    s_edges : ndarray, shape (M + 1,)
        Cell edges along the seam, arc length, m.
    w_edges : ndarray, shape (K + 1,)
        Cell edges across the seam, offset along ``y = x cross z_tool``, m. With a footprint
        (``spot > 0``) the grid extends :data:`SPOT_WIDTHS` standard deviations beyond the band.
    time : ndarray, shape (M, K)
        Time the bead point (spread by the footprint) spends over each cell, s; sums to the weld's
        duration, less what a footprint spreads beyond the seam's ends.
    band : tuple of float
        The offsets ``(w_min, w_max)`` the bead point covers, m: the weave's width on the bead is
        ``w_max - w_min``.
    band_cells : slice
        The columns of the grid inside the band.
    deposit_rate : float or None
        Wire volume rate, m^3/s, to turn the time density into a deposit height (:attr:`height`).
    spot : float
        Standard deviation of the footprint, m.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion.seams import LineSeam
    >>> from serialdyn.motion.timelaws import TravelLaw
    >>> from serialdyn.motion.weaving import Pattern, Weave, weld_path
    >>> seam = LineSeam([0.0, 0.0, 0.0], [0.1, 0.0, 0.0])  # 100 mm along x0
    >>> law = TravelLaw(seam.length, 0.01)  # 10 mm/s: 10 s
    >>> t = np.linspace(0.0, law.duration, 201)
    >>> path = weld_path(seam, law, t, Weave(Pattern("sine"), 0.002, frequency=2.0))
    >>> deposit = deposit_map(seam, t, path.tool, path.travel.value, cells=20, cells_across=10)
    >>> deposit.time.shape, round(1e3 * deposit.width, 3)  # cells along x across; mm
    ((20, 10), 4.0)
    >>> round(float(deposit.time.sum()), 6), deposit.along.round(3)[:3]  # s; s/m = 1 / v
    (10.0, array([100., 100., 100.]))
    """

    s_edges: np.ndarray
    w_edges: np.ndarray
    time: np.ndarray
    band: tuple[float, float]
    band_cells: slice
    deposit_rate: float | None = None
    spot: float = 0.0

    @property
    def density(self) -> np.ndarray:
        """Time per area, s/m^2, shape (M, K)."""
        area = np.diff(self.s_edges)[:, None] * np.diff(self.w_edges)[None, :]
        return self.time / area

    @property
    def height(self) -> np.ndarray | None:
        """Deposit height, m (time density times the wire's volume rate), shape (M, K); None without it."""
        return None if self.deposit_rate is None else self.deposit_rate * self.density

    @property
    def width(self) -> float:
        """Width of the band covered by the bead point, m."""
        return self.band[1] - self.band[0]

    @property
    def across(self) -> np.ndarray:
        """Time density across the bead, averaged along the seam, s/m^2, shape (K,)."""
        return self.density.mean(axis=0)

    @property
    def along(self) -> np.ndarray:
        """Time per length along the seam, s/m (``1 / v`` for a weave that does not move along), shape (M,)."""
        return self.time.sum(axis=1) / np.diff(self.s_edges)

    @property
    def across_uniformity(self) -> Uniformity:
        """Of the across profile inside the band."""
        return Uniformity.of(self.across[self.band_cells])

    @property
    def along_uniformity(self) -> Uniformity:
        return Uniformity.of(self.along)

    def summary_lines(self) -> list[str]:
        lo, hi = self.band
        out = [f"- Bead band covered by the torch tip: {1e3 * lo:.4g} .. {1e3 * hi:.4g} mm across the seam "
               f"(width {1e3 * self.width:.4g} mm)"
               + (f"; arc footprint sigma {1e3 * self.spot:g} mm" if self.spot else ""),
               f"- Deposit map uniformity across the bead: {self.across_uniformity.describe()}",
               f"- Deposit map uniformity along the seam: {self.along_uniformity.describe()}"]
        return out

    def table(self) -> tuple[list[str], np.ndarray]:
        """CSV columns with units and one row per cell (along-major)."""
        s = 0.5 * (self.s_edges[1:] + self.s_edges[:-1])
        w = 0.5 * (self.w_edges[1:] + self.w_edges[:-1])
        ss, ww = np.meshgrid(s, w, indexing="ij")
        cols = ["s [m]", "w [m]", "time [s]", "time_density [s/m^2]"]
        data = [ss.ravel(), ww.ravel(), self.time.ravel(), self.density.ravel()]
        if self.deposit_rate is not None:
            cols.append("height [m]")
            data.append(self.height.ravel())
        return cols, np.column_stack(data)

    def plot(self, title: str = "deposit map", case: str = ""):
        """A matplotlib Figure: the time density (or deposit height) as a heat map over the bead, with
        the profile across it; ``case`` is a line under the title that states the weld."""
        from matplotlib.figure import Figure

        fig = Figure(figsize=(9.0, 4.0), layout="constrained")
        ax, side = fig.subplots(1, 2, sharey=True, gridspec_kw={"width_ratios": (5, 1)})
        if self.deposit_rate is not None:
            values, label, prof = 1e3 * self.height, "deposit height [mm]", 1e3 * self.deposit_rate * self.across
            side_label = "mean along s [mm]"
        else:
            values, label, prof = self.density * 1e-6, "time density [s/mm$^2$]", self.across * 1e-6
            side_label = "mean along s [s/mm$^2$]"
        mesh = ax.pcolormesh(1e3 * self.s_edges, 1e3 * self.w_edges, values.T, cmap="inferno", shading="flat",
                             rasterized=True)
        fig.colorbar(mesh, ax=side, pad=0.05, fraction=0.3).set_label(label, fontsize=8)
        for w in self.band:
            ax.axhline(1e3 * w, color="0.7", linewidth=0.6, linestyle=":")
        ax.set_xlabel("arc length s [mm]")
        ax.set_ylabel("across the seam w [mm]")
        ax.set_title(f"across: {self.across_uniformity.describe()}; along: {self.along_uniformity.describe()}",
                     fontsize=8)
        w_mid = 0.5 * (self.w_edges[1:] + self.w_edges[:-1])
        side.plot(prof, 1e3 * w_mid, color="C0")
        side.set_xlim(left=0.0)
        side.locator_params(axis="x", nbins=2)
        side.tick_params(labelleft=False, labelsize=7)
        side.set_xlabel(side_label, fontsize=8)
        side.grid(True, alpha=0.3)
        fig.suptitle(_title(title, case, fig), fontsize="medium")
        return fig


def deposit_map(seam: Seam, t: np.ndarray, point: PointPath, s_guess: np.ndarray, tool_axis=(0.0, 0.0, -1.0),
                cells: int = DEFAULT_CELLS, cells_across: int = DEFAULT_CELLS_ACROSS, spot: float = 0.0,
                deposit_rate: float | None = None,
                position_at: Callable[[np.ndarray], np.ndarray] | None = None) -> DepositMap:
    """The time density of the bead point over the bead.

    Parameters
    ----------
    seam : Seam
        The seam the bead follows (its tangent sets "along", its weave frame "across").
    t : ndarray, shape (N,)
        Sample times of the motion, s, increasing.
    point : PointPath
        The bead point at those times: position, velocity, acceleration in T0 (N, 3): the torch tip
        with its weave (for the TTR robot the electrode tip G of eq. 10, whose swing makes the weave).
    s_guess : ndarray, shape (N,)
        The travel ``s(t)`` at those times, m: where the search for the foot point starts.
    tool_axis : array_like, shape (3,)
        ``z_tool`` in T0, for the across direction ``y = x cross z_tool``.
    cells, cells_across : int
        Grid cells along the seam and across the band.
    spot : float
        Standard deviation of the arc's Gaussian footprint, m (0: none).
    deposit_rate : float or None
        Wire volume rate, m^3/s, for the deposit height.
    position_at : callable or None
        ``position_at(times)`` gives the bead point at any times (M,) as (M, 3), m: exact where the
        weave's rate steps between samples (an unsmoothed zigzag). Default: quintic Hermite
        interpolation of ``point`` (:func:`hermite_quintic`).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion.seams import LineSeam
    >>> from serialdyn.motion.timelaws import TravelLaw
    >>> from serialdyn.motion.weaving import Pattern, Weave, weld_path
    >>> seam = LineSeam([0.0, 0.0, 0.0], [0.1, 0.0, 0.0])  # 100 mm along x0
    >>> law = TravelLaw(seam.length, 0.01)  # 10 mm/s: 10 s
    >>> t = np.linspace(0.0, law.duration, 201)
    >>> path = weld_path(seam, law, t, Weave(Pattern("sine"), 0.002, frequency=2.0))
    >>> deposit = deposit_map(seam, t, path.tool, path.travel.value, cells=20, cells_across=10)
    >>> [round(1e3 * w, 3) for w in deposit.band]  # mm: the weave's +-2 mm
    [-2.0, 2.0]
    >>> profile = deposit.across[deposit.band_cells]
    >>> bool(profile[0] > profile[5])  # a sine weave lingers at its edges
    True
    """
    t = np.asarray(t, dtype=float)
    if t.size < 2:
        raise ProcessError("deposit map: expected a motion of at least 2 samples")
    _, w0 = seam_coordinates(seam, point.position, s_guess, tool_axis)
    ds_cell = seam.length / cells
    band_guess = float(w0.max() - w0.min())
    # A path on the seam's line (no weave) has no width to resolve: the cells along set the sub-steps.
    cell = min(ds_cell, band_guess / cells_across) if band_guess > 1e-9 * seam.length else ds_cell
    vmax = max(float(np.linalg.norm(point.velocity, axis=1).max()), 1e-300)
    steps = np.diff(t)
    sub = np.maximum(1, np.ceil(steps * vmax * SUBSTEPS_PER_CELL / cell)).astype(int)
    total = int(sub.sum())
    if total > MAX_FINE_SAMPLES:
        sub = np.maximum(1, (sub * (MAX_FINE_SAMPLES / total)).astype(int))
    # Midpoints of equal sub-steps of each sample interval, each standing for its sub-step's time.
    k = np.repeat(np.arange(steps.size), sub)
    j = np.arange(k.size) - np.repeat(np.cumsum(sub) - sub, sub)
    frac = (j + 0.5) / sub[k]
    fine_t = t[k] + frac * steps[k]
    weight = steps[k] / sub[k]
    fine_s = s_guess[k] + frac * (s_guess[k + 1] - s_guess[k])
    s, w = np.empty_like(fine_t), np.empty_like(fine_t)
    for start in range(0, fine_t.size, FINE_CHUNK):
        part = slice(start, start + FINE_CHUNK)
        if position_at is None:
            fine_x = hermite_quintic(t, point.position, point.velocity, point.acceleration, fine_t[part])
        else:
            fine_x = np.asarray(position_at(fine_t[part]), dtype=float)
        s[part], w[part] = seam_coordinates(seam, fine_x, fine_s[part], tool_axis)
    lo, hi = float(w.min()), float(w.max())
    if hi - lo <= 1e-9 * seam.length:
        half = 0.5 * ds_cell
        lo, hi = lo - half, hi + half
    dw = (hi - lo) / cells_across
    margin = math.ceil(SPOT_WIDTHS * spot / dw) if spot > 0 else 0
    w_edges = lo + dw * np.arange(-margin, cells_across + margin + 1)
    s_edges = np.linspace(0.0, seam.length, cells + 1)
    i_s = np.clip(np.floor(s / ds_cell).astype(int), 0, cells - 1)
    i_w = np.clip(np.floor((w - lo) / dw).astype(int) + margin, margin, margin + cells_across - 1)
    time = np.zeros((cells, cells_across + 2 * margin))
    np.add.at(time, (i_s, i_w), weight)
    if spot > 0:
        # Across, the grid's margin holds the spread; along, the footprint is reflected at the seam's
        # ends, so that the time stays on the seam's cells and the along profile is not cut at its ends.
        kernel = _gaussian_kernel(spot / dw)
        time = np.apply_along_axis(lambda v: np.convolve(v, kernel, mode="same"), 1, time)
        kernel = _gaussian_kernel(spot / ds_cell)
        pad = kernel.size // 2
        padded = np.pad(time, ((pad, pad), (0, 0)), mode="symmetric")
        time = np.apply_along_axis(lambda v: np.convolve(v, kernel, mode="valid"), 0, padded)
    return DepositMap(s_edges, w_edges, time, (lo, hi), slice(margin, margin + cells_across), deposit_rate, spot)


# -- the uniform-filling law --------------------------------------------------------------------------

@dataclass(frozen=True)
class UniformFilling:
    """A time law and weave that fill a seam evenly.

    Attributes
    ----------
    law : TravelLaw
        Constant travel speed over the whole seam (no ramps): the heat input and the deposit per
        length are constant.
    weave : Weave or None
        The weave laid by length (``cycle`` m of seam per cycle), so that its cycles per metre are
        constant too.
    cycles_per_metre : float or None
        The weave's frequency per unit length, 1/m.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion.seams import LineSeam
    >>> from serialdyn.motion.timelaws import TravelLaw
    >>> from serialdyn.motion.weaving import Pattern, Weave, weld_path
    >>> seam = LineSeam([0.0, 0.0, 0.0], [0.1, 0.0, 0.0])  # 100 mm along x0
    >>> law = TravelLaw(seam.length, 0.01)  # 10 mm/s: 10 s
    >>> filling = uniform_filling_law(seam, TravelLaw(seam.length, 0.01, ramp_time=1.0),
    ...                               Weave(Pattern("zigzag"), 0.002, frequency=1.0))
    >>> round(filling.law.speed, 6), round(filling.weave.cycle, 6), round(filling.cycles_per_metre, 3)
    (0.009091, 0.009091, 110.0)
    """

    law: TravelLaw
    weave: Weave | None
    cycles_per_metre: float | None

    def describe(self) -> str:
        text = f"uniform filling: {self.law.describe()}"
        if self.weave is not None:
            text += f"; weave laid by length, {self.cycles_per_metre:.6g} cycles per m"
        return text


def uniform_filling_law(seam: Seam, law: TravelLaw | PaperLaw | None = None, weave: Weave | None = None,
                        speed: float | None = None) -> UniformFilling:
    """The law that makes travel speed, heat input and deposit per length constant along ``seam``.

    The speed is ``speed`` (m/s) or, by default, the mean speed of ``law``, ``length / duration``,
    so that the weld takes as long as with ``law``. A weave given by its frequency keeps the number of
    cycles it lays over the seam, ``nu duration``, and is laid by length: ``cycle = v / nu`` m per
    cycle.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion.seams import LineSeam
    >>> from serialdyn.motion.timelaws import TravelLaw
    >>> from serialdyn.motion.weaving import Pattern, Weave, weld_path
    >>> seam = LineSeam([0.0, 0.0, 0.0], [0.1, 0.0, 0.0])  # 100 mm along x0
    >>> law = TravelLaw(seam.length, 0.01)  # 10 mm/s: 10 s
    >>> ramped = TravelLaw(seam.length, 0.01, ramp_time=1.0)
    >>> filling = uniform_filling_law(seam, ramped)
    >>> round(filling.law.speed, 6), round(filling.law.duration, 6) == round(ramped.duration, 6)
    (0.009091, True)
    >>> round(process_metrics(seam, filling.law, cells=10).speed_uniformity.ratio, 9)
    1.0
    """
    if speed is None:
        if law is None:
            raise ProcessError("uniform filling: expected a speed (m/s) or a time law to take the duration of")
        speed = seam.length / law.duration
    uniform = TravelLaw(seam.length, _positive(speed, "speed (m/s)"))
    if weave is None:
        return UniformFilling(uniform, None, None)
    cycle = weave.cycle if weave.cycle is not None else uniform.speed / weave.frequency
    laid = Weave(weave.pattern, weave.amplitude, cycle=cycle, dwell=weave.dwell, smoothing=weave.smoothing,
                 ramp_in=weave.ramp_in, ramp_out=weave.ramp_out)
    return UniformFilling(uniform, laid, 1.0 / cycle)




@dataclass(frozen=True)
class WeldProcess:
    """The process metrics of a weld and its deposit map.

    Attributes
    ----------
    metrics : ProcessMetrics
        Travel speed, and heat input and deposit per length when the weld has a process.
    deposit : DepositMap
        Time density of the bead point over the bead.
    bead_point : str
        Name of the point whose path makes the bead (the torch tip: for the TTR robot the electrode
        tip G, which the swing of phi32 moves across the seam).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion.seams import LineSeam
    >>> from serialdyn.motion.timelaws import TravelLaw
    >>> from serialdyn.motion.weaving import Pattern, Weave, weld_path
    >>> seam = LineSeam([0.0, 0.0, 0.0], [0.1, 0.0, 0.0])
    >>> law = TravelLaw(seam.length, 0.01)
    >>> t = np.linspace(0.0, law.duration, 101)
    >>> path = weld_path(seam, law, t, Weave(Pattern("sine"), 0.002, frequency=2.0))
    >>> run = weld_process(seam, law, t, path.tool, path.travel.value, bead_point="TCP", cells=10,
    ...                    cells_across=10)
    >>> run.bead_point, run.deposit.time.shape
    ('TCP', (10, 10))
    >>> lines = run.summary_markdown().splitlines()
    >>> lines[0], lines[2].startswith("- No [process] table: travel speed and time density only")
    ('## Process along the seam', True)
    """

    metrics: ProcessMetrics
    deposit: DepositMap
    bead_point: str

    def summary_markdown(self) -> str:
        lines = ["## Process along the seam", ""]
        if self.metrics.process is not None:
            lines += [f"- Process: {self.metrics.process.describe()}"]
        else:
            lines += ["- No [process] table: travel speed and time density only (heat input and deposit need "
                      "the arc's voltage, current, efficiency and the wire's feed and diameter)."]
        cells = self.metrics.s_edges.size - 1
        lines += [f"- Over {cells} cells of {1e3 * self.metrics.s_edges[-1] / cells:.4g} mm of seam:",
                  *("  " + x for x in self.metrics.summary_lines()),
                  f"- Deposit map of {self.bead_point} over {self.deposit.time.shape[0]} x "
                  f"{self.deposit.band_cells.stop - self.deposit.band_cells.start} cells (along x across):",
                  *("  " + x for x in self.deposit.summary_lines()), ""]
        return "\n".join(lines)


def weld_process(seam: Seam, law: TravelLaw | PaperLaw, t: np.ndarray, bead: PointPath, travel: np.ndarray,
                 process: Process | None = None, tool_axis=(0.0, 0.0, -1.0), bead_point: str = "tip",
                 cells: int = DEFAULT_CELLS, cells_across: int = DEFAULT_CELLS_ACROSS,
                 position_at: Callable[[np.ndarray], np.ndarray] | None = None) -> WeldProcess:
    """Process metrics of ``law`` on ``seam`` and the deposit map of the bead point ``bead`` (its path at
    the motion's times ``t``, with the travel ``s(t)`` in ``travel``, m; ``position_at`` as for
    :func:`deposit_map`).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion.seams import LineSeam
    >>> from serialdyn.motion.timelaws import TravelLaw
    >>> from serialdyn.motion.weaving import Pattern, Weave, weld_path
    >>> seam = LineSeam([0.0, 0.0, 0.0], [0.1, 0.0, 0.0])  # 100 mm along x0
    >>> law = TravelLaw(seam.length, 0.01)  # 10 mm/s: 10 s
    >>> t = np.linspace(0.0, law.duration, 201)
    >>> path = weld_path(seam, law, t, Weave(Pattern("sine"), 0.002, frequency=2.0))
    >>> run = weld_process(seam, law, t, path.tool, path.travel.value, Process(3000.0, 0.8), cells=20,
    ...                    cells_across=10)
    >>> round(float(run.metrics.heat_input_kj_per_mm.mean()), 3), round(1e3 * run.deposit.width, 3)
    (0.24, 4.0)
    """
    metrics = process_metrics(seam, law, process, cells)
    deposit = deposit_map(seam, t, bead, travel, tool_axis, cells, cells_across,
                          spot=process.spot if process is not None else 0.0,
                          deposit_rate=process.deposit_rate if process is not None else None,
                          position_at=position_at)
    return WeldProcess(metrics, deposit, bead_point)


def process_of_weld(robot, spec, t: np.ndarray, path, solution, weave_joint: int | None, path_at, tracked, tip,
                    tcp: str = "TCP", positions_at: Callable[[np.ndarray], np.ndarray] | None = None) -> WeldProcess:
    """:func:`weld_process` for a weld of :func:`serialdyn.weld.weld`: ``spec`` its seam file, ``path``
    its :class:`~serialdyn.motion.weaving.WeldPath` at the times ``t``, ``path_at(times)`` the path at
    any times, ``solution`` the IK's :class:`~serialdyn.ik.IKSolution`, ``tracked`` and ``tip`` the
    kinematics of the tracked point and of the robot's tip along the weld's motion. ``positions_at(times)``,
    where given, is ``path_at(times).tool.position`` computed alone (the deposit map's many instants).

    The bead is laid by the torch tip: the tracked point, unless a joint weave swings the tool about
    it without moving it (the TTR robot's O3, on the axis of phi32), in which case the robot's tip (G,
    eq. 10) weaves. Between samples the tip comes exactly from the tool path for a geometric weave, and
    for a joint weave from the IK's motion (smooth: quintic Hermite) plus the exact weave through the
    forward kinematics.

    Examples
    --------
    >>> from serialdyn.weld import weld
    >>> result = weld("ttr", "ttr_line", time={"sample_rate": 20})  # the weld pipeline calls it
    >>> result.process.bead_point  # the electrode tip G weaves while O3 follows the seam
    'G'
    >>> result.process.deposit.time.shape  # cells along x across
    (200, 40)
    """
    from serialdyn.kinematics import point_kinematics
    from serialdyn.motion.core import Motion

    swung = weave_joint is not None and solution.point.name != tcp
    bead, point = (tip, robot.tip_point) if swung else (tracked, solution.point)
    if weave_joint is None:
        def position_at(times: np.ndarray) -> np.ndarray:
            return positions_at(times) if positions_at is not None else path_at(times).tool.position
    else:
        def position_at(times: np.ndarray) -> np.ndarray:
            m = solution.motion
            q = hermite_quintic(m.t, m.q, m.dq, m.ddq, times)
            q[:, weave_joint] += path_at(times).joint_weave.value
            zero = np.zeros_like(q)
            return point_kinematics(robot, Motion(times, q, zero, zero), point).position_0

    return weld_process(spec.seam, spec.law, t, PointPath(bead.position_0, bead.velocity_0, bead.acceleration_0),
                        path.travel.value, spec.process, spec.tool.z_axis, point.name, position_at=position_at)


def uniform_spec(spec):
    """A seam file's weld (:class:`serialdyn.motion.seamfile.WeldSpec`) with its time law and weave
    replaced by :func:`uniform_filling_law`, keeping the weld's duration.

    Examples
    --------
    >>> from serialdyn.motion import load_weld
    >>> spec = load_weld("line_zigzag")
    >>> uniform = uniform_spec(spec)
    >>> round(uniform.law.duration, 6) == round(spec.law.duration, 6), uniform.law.ramp_time
    (True, 0.0)
    """
    from dataclasses import replace

    weave = spec.weave
    filling = uniform_filling_law(spec.seam, spec.law, weave.weave if weave is not None else None)
    return replace(spec, law=filling.law,
                   weave=replace(weave, weave=filling.weave) if weave is not None else None)


__all__ = [
    "DepositMap", "Process", "ProcessError", "ProcessMetrics", "UniformFilling", "Uniformity", "WeldProcess",
    "deposit_map", "hermite_quintic", "process_from_table", "process_metrics", "process_of_weld", "seam_coordinates",
    "uniform_filling_law", "uniform_spec", "weld_process",
]
