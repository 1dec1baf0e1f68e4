"""The seed paper's case, end to end: the TTR robot along its elliptic seam (Figs. 2-4).

:func:`paper_case` builds the robot from the parameters, samples the paper's motion (eq. 8-9 and
the weaving law), computes the actuator forces (eq. 20-21), the tip's motion (eq. 10), det[J]
(eq. 16) and the singular instants, and checks the forces against the closed form expanded by hand.

The case runs in chunks of time samples (:mod:`serialdyn.streaming`): the summary (peaks, RMS,
energies, singular instants, the check) is gathered chunk by chunk, the same to the bit whatever
the chunk, and the figures draw a reduced series (the samples a line over their pixel columns
shows). Up to :data:`WHOLE_SAMPLES` samples the case also keeps every array; a longer case keeps
none of them (memory independent of N) and writes its table chunk by chunk, computing it again.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from serialdyn.dynamics import JointForces, virtual_powers
from serialdyn.dynamics.common import check_finite
from serialdyn.figures.formats import DEFAULT_FORMATS
from serialdyn.finite import NonFiniteError
from serialdyn.io.motion_csv import force_header, joint_header
from serialdyn.io.output import write_folder
from serialdyn.io.tables import check_format, table_bytes, write_rows
from serialdyn.jacobians import SINGULAR_RTOL, Singularities, point_jacobian_0
from serialdyn.kinematics import PointKinematics, point_kinematics
from serialdyn.model import Robot, joint_units
from serialdyn.motion import Motion
from serialdyn.parallel import keep_freed_memory, ordered_map
from serialdyn.progress import bar
from serialdyn.robots.ttr import Span, TTRParameters, ttr_closed_form_forces, ttr_motion_at, ttr_robot
from serialdyn.robots.ttr.motion import default_samples
from serialdyn.sizing import ActuatorSizing
from serialdyn.streaming import (
    BlockSum,
    EnvelopeSamples,
    SingularInstants,
    SingularRuns,
    linspace_chunk,
    small_ratio,
)

TIP = "G"
"""The electrode tip, whose path and velocity the table gives."""

WHOLE_SAMPLES = 200_000
"""Cases of up to this many samples keep every array (about 1 kB per sample); longer ones keep
only their summary and reduced series, whatever N."""

TABLE_COLUMNS = 26
"""Columns of ``ttr.csv`` (:meth:`TTRCase.columns`): t, q, dq, ddq, the tip, the forces, the powers,
the tip's velocity and acceleration, det J."""

CASE_CHUNK = 32768
"""Time samples per chunk: each chunk's motion, kinematics and table rows take a few MB."""

CURVE_COLUMNS = 4096
"""Columns of the reduced series the figures draw: more than any axes of the figures has pixels."""

METHODS = ("auto", "generated", "virtual-powers")
"""How the forces are computed: ``generated`` is the closed form of t compiled by numba
(:func:`serialdyn.robots.ttr.kernel.ttr_time_kernel`), ``virtual-powers`` the recursion (eq.
20-21). ``auto`` takes ``virtual-powers``: in the case the forces are a tenth of the work per
sample (beside the motion, the tip's kinematics, the Jacobian and the table), and the numba
kernel's own thread pool competes with the chunks' threads and cannot run in the forked CSV
writers; measured on 1e6 samples, the recursion takes less CPU time."""


@dataclass(frozen=True)
class TTRCase:
    """Everything :func:`paper_case` computes for one case, over N samples of time.

    The summary (``sizing``, ``singular``, ``closed_form_rel_error``) and the reduced series
    ``curves`` are there for every N. The arrays of every sample (``motion``, ``tip``, ``forces``,
    ``closed_form``, ``det_j``, ``sizing.power``) are kept up to :data:`WHOLE_SAMPLES` samples and
    are None for a longer case, whose table :meth:`write` computes again chunk by chunk
    (:meth:`table_chunks`).

    Attributes
    ----------
    params : TTRParameters
        The robot's and the weld's parameters, SI units.
    span : Span
        Quarter (the paper's figures) or half ellipse.
    weaving : bool
        Whether the electrode weaves (phi32 = phi32* (1 - cos 2 pi nu t)).
    robot : Robot
        The robot built from ``params``; its actuators are f10, f21, m32.
    samples : int
        N, the time samples, ends included.
    duration : float
        The last time sample, s (the first is 0).
    method : str
        What computed the forces: ``"virtual-powers"`` or ``"generated"`` (see :data:`METHODS`).
    sizing : ActuatorSizing
        Peaks, RMS, energies J of the actuators; its powers (N, 3) W only when the arrays are kept.
    singular : Singularities or SingularInstants
        Samples where the tip's positional Jacobian is singular: every sample's ratio when the
        arrays are kept, else the runs and instants (:class:`serialdyn.streaming.SingularInstants`).
    closed_form_rel_error : ndarray, shape (3,)
        Largest ``|Q - Q_closed|`` over the largest ``|Q_closed|``, per actuator: the forces against
        the closed form expanded by hand.
    curves : JointForces
        The samples of the forces that the figures draw, ``Q`` (K, 3) N and N m at ``t`` (K,) s: in
        every one of :data:`CURVE_COLUMNS` columns of time the first smallest and largest value of
        each actuator, and the ends (K <= 6 * CURVE_COLUMNS + 2; all samples of a short case).
    motion : Motion or None
        ``t`` (N,) s; ``q``, ``dq``, ``ddq`` (N, 3): lambda10, lambda21 (m), phi32 (rad) and rates.
    tip : PointKinematics or None
        The electrode tip G in T0: position (N, 3) m, velocity m/s, acceleration m/s^2 (eq. 10).
    forces : JointForces or None
        f10, f21 (N) and m32 (N m), ``Q`` (N, 3).
    closed_form : JointForces or None
        The same forces from the closed form expanded by hand.
    det_j : ndarray, shape (N,), or None
        det[J] of eq. (16), m (= -l3 sin phi32).

    Examples
    --------
    >>> import numpy as np
    >>> case = paper_case(samples=201)
    >>> case.forces.Q.shape, np.allclose(case.forces.Q, case.closed_form.Q)
    ((201, 3), True)
    >>> long = paper_case(samples=250_001)
    >>> long.forces is None, long.curves.Q.shape[0] < 30_000, bool(long.closed_form_rel_error.max() < 1e-12)
    (True, True, True)
    """

    params: TTRParameters
    span: Span
    weaving: bool
    robot: Robot
    samples: int
    duration: float
    method: str
    sizing: ActuatorSizing
    singular: Singularities | SingularInstants
    closed_form_rel_error: np.ndarray
    curves: JointForces
    motion: Motion | None = None
    tip: PointKinematics | None = None
    forces: JointForces | None = None
    closed_form: JointForces | None = None
    det_j: np.ndarray | None = None
    _windows: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def kept(self) -> bool:
        """Whether the arrays of every sample are kept (N <= :data:`WHOLE_SAMPLES`)."""
        return self.motion is not None

    # -- display -------------------------------------------------------------------------------------

    def __repr__(self) -> str:
        units = joint_units(self.robot).force
        peaks = ", ".join(f"{name} {self.sizing.peak[j]:.4g} {units[j]}"
                          for j, name in enumerate(self.robot.actuator_names))
        paper = TTRParameters()
        changed = ", ".join(f"{k}={getattr(self.params, k):g}" for k in TTRParameters.names()
                            if getattr(self.params, k) != getattr(paper, k)) or "the paper's"
        return (f"TTRCase({self.span.value} ellipse, {'weaving' if self.weaving else 'no weaving'}, "
                f"parameters: {changed},\n"
                f"        {self.samples} samples over {self.duration:g} s, peak |Q|: {peaks})")

    def _repr_markdown_(self) -> str:
        units = joint_units(self.robot).force
        sz = self.sizing
        lines = [f"**TTR robot**, {self.span.value} ellipse, {'weaving' if self.weaving else 'no weaving'}: "
                 f"{self.samples} samples over {self.duration:g} s", "",
                 "| actuator | unit | peak abs | RMS | net energy [J] |", "|---|---|---|---|---|"]
        lines += [f"| {name} | {units[j]} | {sz.peak[j]:.6g} | {sz.rms[j]:.6g} | {sz.energy[j]:.6g} |"
                  for j, name in enumerate(self.robot.actuator_names)]
        return "\n".join(lines) + "\n"

    # -- files ---------------------------------------------------------------------------------------

    def columns(self) -> list[str]:
        """Header of ``ttr.csv``: each name with its unit in brackets (``docs/formats.md``)."""
        power = [f"p{name[1:]} [W]" for name in self.robot.actuator_names]
        return ["t [s]", *joint_header(self.robot), f"x{TIP} [m]", f"y{TIP} [m]", f"z{TIP} [m]",
                *force_header(self.robot), *power,
                *(f"v{x}{TIP} [m/s]" for x in "xyz"), *(f"a{x}{TIP} [m/s^2]" for x in "xyz"), "detJ [m]"]

    def table(self) -> np.ndarray:
        """The rows of ``ttr.csv``, shape (N, :data:`TABLE_COLUMNS`), in the order of :meth:`columns` (a kept case only;
        a longer one gives its rows in chunks, :meth:`table_chunks`)."""
        if not self.kept:
            raise ValueError(f"the case of {self.samples} samples keeps no arrays (more than {WHOLE_SAMPLES}); "
                             "its rows come in chunks from table_chunks()")
        m = self.motion
        return np.column_stack([m.t, m.q, m.dq, m.ddq, self.tip.position_0, self.forces.Q, self.sizing.power,
                                self.tip.velocity_0, self.tip.acceleration_0, self.det_j])

    def table_chunks(self, chunk: int = CASE_CHUNK, threads: int | None = None) -> Iterator[list[np.ndarray]]:
        """The columns of :meth:`table`, ``chunk`` rows at a time: a list of 26 arrays (k,) per
        chunk. A case that keeps no arrays computes each chunk again (the same values as when
        it was summed up: every stage is element-wise in the samples), on ``threads`` threads."""
        rows, starts = self._rows(chunk)
        yield from ordered_map(rows, starts, threads)

    def _rows(self, chunk: int) -> tuple[Callable[[int], list[np.ndarray]], range]:
        """The table's rows from sample ``a`` on, ``rows(a)``, and the chunks' first samples."""
        if chunk < 1:
            raise ValueError(f"chunk must be a positive number of samples, got {chunk}")
        starts = range(0, self.samples, chunk)
        if self.kept:
            table = self.table()
            return (lambda a: list(table[a:a + chunk].T)), starts
        forces = _forces_function(self.params, self.weaving, self.robot, self.method)

        def rows(a: int) -> list[np.ndarray]:
            t = linspace_chunk(0.0, self.duration, self.samples, a, min(a + chunk, self.samples))
            m = ttr_motion_at(self.params, t, self.weaving)
            Q = forces(m)
            tip = point_kinematics(self.robot, m, TIP)
            det = -np.linalg.det(point_jacobian_0(self.robot, m, TIP)[:, :3])
            return [t, *m.q.T, *m.dq.T, *m.ddq.T, *tip.position_0.T, *Q.T, *(Q * m.dq).T, *tip.velocity_0.T,
                    *tip.acceleration_0.T, det]

        return rows, starts

    def write_table(self, fh, table_format: str = "csv") -> int:
        """Write the table (:meth:`columns`, :meth:`table_chunks`) into the open binary file ``fh``
        chunk by chunk, a CSV computed and formatted on all CPUs (:func:`serialdyn.io.tables.write_rows`);
        returns the rows written."""
        rows, starts = self._rows(CASE_CHUNK)
        # A numba kernel's threads would not survive the fork of the CSV workers.
        processes = 1 if self.method == "generated" else None
        with bar(self.samples, f"writing ttr.{table_format}") as progress:
            return write_rows(fh, self.columns(), rows, starts, check_format(table_format), processes=processes,
                              done=progress.update)

    def window_forces(self, lo: float, hi: float) -> JointForces:
        """The forces at the samples in ``[lo, hi]`` s and one more on each side, reduced as
        :attr:`curves` over that window (every sample where the window holds few enough): what a
        detail panel draws."""
        if (lo, hi) not in self._windows:
            self._windows[lo, hi] = self._window_forces(lo, hi)
        return self._windows[lo, hi]

    def _window_forces(self, lo: float, hi: float) -> JointForces:
        step = self.duration / (self.samples - 1) if self.samples > 1 else 1.0
        guess = np.array([np.floor(lo / step) - 2, np.ceil(hi / step) + 3]) if step > 0 else np.array([0, 1])
        a0, b0 = (int(x) for x in np.clip(guess, 0, self.samples))
        t = linspace_chunk(0.0, self.duration, self.samples, a0, b0)
        # As serialdyn.figures.core.window on the whole series.
        a = a0 + max(int(np.searchsorted(t, lo, "left")) - 1, 0)
        b = min(a0 + int(np.searchsorted(t, hi, "right")) + 1, self.samples)
        curves = EnvelopeSamples(*_ends(self.duration, self.samples, a, b), CURVE_COLUMNS, 3)
        if self.kept:
            curves.add(self.forces.t[a:b], self.forces.Q[a:b])
        else:
            forces = _forces_function(self.params, self.weaving, self.robot, self.method)
            for c in range(a, b, CASE_CHUNK):
                t = linspace_chunk(0.0, self.duration, self.samples, c, min(c + CASE_CHUNK, b))
                curves.add(t, forces(ttr_motion_at(self.params, t, self.weaving)))
        t, Q = curves.result()
        return JointForces.of(self.robot, t, Q, self.method)

    def summary_markdown(self) -> str:
        """The summary (``summary.md``): case, parameters, actuators, singular instants, check, files."""
        p, sz = self.params, self.sizing
        names, units = self.robot.actuator_names, joint_units(self.robot).force
        weave = (f"weaving phi32 = phi32* (1 - cos 2 pi nu t), phi32* = {p.phi_star:g} rad, nu = {p.nu:g} 1/s"
                 if self.weaving else "no weaving (phi32 = 0, automatic welding)")
        lines = [
            "# TTR welding robot: actuator forces along the weld",
            "",
            f"Seam: {self.span.value} ellipse (eq. 8-9), 0 <= t <= {self.duration:g} s, {self.samples} samples; "
            f"{weave}.",
            METHOD_TEXT[self.method],
            "",
            "## Parameters (SI units)",
            "",
            "| " + " | ".join(TTRParameters.names()) + " |",
            "|" + "---|" * len(TTRParameters.names()),
            "| " + " | ".join(f"{getattr(p, n):.6g}" for n in TTRParameters.names()) + " |",
            "",
            "## Actuators",
            "",
            "| actuator | unit | peak abs | RMS | peak power [W] | net energy [J] | driving energy [J] |",
            "|---|---|---|---|---|---|---|",
        ]
        lines += [f"| {name} | {units[j]} | {sz.peak[j]:.6g} | {sz.rms[j]:.6g} | {sz.peak_power[j]:.6g} "
                  f"| {sz.energy[j]:.6g} | {sz.positive_energy[j]:.6g} |" for j, name in enumerate(names)]
        lines += ["", "## Singular instants", "",
                  f"The positional Jacobian of the tip G is singular where det J = -l3 sin phi32 = 0 (erratum 4: "
                  f"the arm hangs vertically and lambda10 and phi32 move G the same way). Samples with "
                  f"sigma_min / sigma_max <= {self.singular.rtol:g}:", ""]
        found = [f"t = {a:g} s" if count == 1 else f"{a:g} s <= t <= {b:g} s ({count} samples)"
                 for a, b, count in self.singular.intervals]
        lines += [f"- {x}" for x in found] or ["- none"]
        near = self.singular.near_instants
        if near.size:
            lines += ["", "Near-singular minima between samples: " + ", ".join(f"t = {x:g} s" for x in near)]
        rel = self.closed_form_rel_error
        lines += [
            "", "## Check against the closed form", "",
            "Largest difference between the forces computed and eq. (20)-(21) expanded by hand, relative to the "
            "largest value of each actuator:", "",
            "| actuator | relative difference |", "|---|---|",
            *(f"| {name} | {rel[j]:.3e} |" for j, name in enumerate(names)),
            "", "## Files", "",
            "`ttr.csv` columns, with their units: " + ", ".join(self.columns())
            + ". `detJ` is the paper's det[J] (eq. 16).", "",
        ]
        return "\n".join(lines)

    def files(self, figures: bool = True, formats: tuple[str, ...] = DEFAULT_FORMATS,
              table_format: str = "csv") -> dict[str, bytes | Callable]:
        """Every output file: ``ttr.csv`` (or ``ttr.parquet``, ``ttr.npz`` with ``table_format``, see
        :mod:`serialdyn.io.tables`), ``summary.md`` and (with ``figures``) the paper's Figs. 2-4 and
        all forces (:mod:`serialdyn.figures.ttr`), in ``formats``. Each is its bytes, but the table
        of a case that keeps no arrays: a function that writes it into an open binary file
        (:meth:`write_table`), as :func:`serialdyn.io.output.write_folder` takes."""
        check_format(table_format)
        name = f"ttr.{table_format}"
        if self.kept:
            table: bytes | Callable = table_bytes(self.columns(), list(self.table().T), table_format)
        else:
            def table(fh) -> None:
                self.write_table(fh, table_format)
        out = {name: table, "summary.md": self.summary_markdown().encode()}
        if figures:
            from serialdyn.figures import render, ttr_figures
            from serialdyn.figures.ttr import detail

            win = detail(self)
            if win is not None:
                # Computed here, not in the processes that draw: they share the result.
                self.window_forces(*win)
            out.update(render(ttr_figures(self), formats))
        return out

    def write(self, out_dir: str | Path, figures: bool = True, formats: tuple[str, ...] = DEFAULT_FORMATS,
              table_format: str = "csv") -> list[Path]:
        """Write :meth:`files` into the folder ``out_dir`` all at once; returns the paths written."""
        return write_folder(Path(out_dir), self.files(figures, formats, table_format))

    def plot(self) -> dict:
        """The figures as ``{name: matplotlib.figure.Figure}``: ``forces`` (f10, f21, m32 over time) and
        one per actuator (the paper's Figs. 2-4 in its case)."""
        from serialdyn.figures import ttr_figures

        return {name: build() for name, build in ttr_figures(self).items()}


METHOD_TEXT = {
    "virtual-powers": "Method: recursive kinematics (eq. 11-14) and virtual powers (eq. 20-21).",
    "generated": "Method: recursive kinematics (eq. 11-14) and virtual powers (eq. 20-21) run on symbols along "
                 "the motion, compiled into one closed form of t (serialdyn.codegen, numba).",
}
"""The summary's line on how the forces were computed, by :attr:`TTRCase.method`."""

_KERNELS: dict = {}
_NUMBA = threading.Lock()


def _forces_function(params: TTRParameters, weaving: bool, robot: Robot, method: str) -> Callable[[Motion], np.ndarray]:
    """The forces (k, 3) of a chunk of the paper's motion, by ``method``."""
    if method == "generated":
        key = (params, weaving)
        if key not in _KERNELS:
            from serialdyn.robots.ttr.kernel import ttr_time_kernel

            _KERNELS[key] = ttr_time_kernel(params, weaving)
        kernel = _KERNELS[key]

        def generated(m: Motion) -> np.ndarray:
            # The kernel is a parallel loop of its own: one launch at a time.
            with _NUMBA:
                Q = kernel(m.t, backend="numba")
            check_finite(Q, robot.joint_names, m.t, f"{robot.name}: generated force", robot=robot, motion=m)
            return Q

        return generated
    return lambda m: virtual_powers(robot, m, threads=1).Q


def _method(method: str) -> str:
    if method not in METHODS:
        raise ValueError(f"method {method!r}: expected one of {', '.join(METHODS)}")
    if method != "auto":
        return method
    return "virtual-powers"


def _ends(duration: float, samples: int, a: int, b: int) -> tuple[float, float]:
    """The first and last time of the samples ``a..b-1`` of the case's grid, s."""
    return (float(linspace_chunk(0.0, duration, samples, a, a + 1)[0]),
            float(linspace_chunk(0.0, duration, samples, b - 1, b)[0]))


class _Part(NamedTuple):
    """What a chunk adds to :class:`_Sums`, computed where the chunk is (in parallel)."""

    peaks: tuple[np.ndarray, ...]
    """Largest magnitudes (3,) of the forces, powers, differences from the closed form and closed form."""
    square: np.ndarray
    energy: np.ndarray
    positive: np.ndarray
    """The trapezoidal rule's terms (k - 1, 3) between the chunk's samples, as np.trapezoid writes them."""
    head: tuple[np.ndarray, np.ndarray]
    tail: tuple[np.ndarray, np.ndarray, np.ndarray]
    """The first sample's (forces, power), the last sample's (time, forces, power)."""


def _part(t: np.ndarray, Q: np.ndarray, power: np.ndarray, closed: np.ndarray) -> _Part:
    peaks = tuple(np.abs(x).max(axis=0) for x in (Q, power, Q - closed, closed))
    d = np.diff(t)[:, None]
    pos = np.maximum(power, 0.0)
    return _Part(peaks, d * (Q[1:] ** 2 + Q[:-1] ** 2) / 2.0, d * (power[1:] + power[:-1]) / 2.0,
                 d * (pos[1:] + pos[:-1]) / 2.0, (Q[0], power[0]), (t[-1], Q[-1], power[-1]))


class _Sums:
    """The summary of a case gathered chunk by chunk (the same to the bit for any chunking)."""

    def __init__(self, duration: float) -> None:
        self.peak, self.peak_power = np.zeros(3), np.zeros(3)
        self.error, self.scale = np.zeros(3), np.zeros(3)
        self.square, self.energy, self.positive = BlockSum(3), BlockSum(3), BlockSum(3)
        self.curves = EnvelopeSamples(0.0, duration, CURVE_COLUMNS, 3)
        self.runs = SingularRuns(SINGULAR_RTOL)
        self._last: tuple | None = None
        self.first: np.ndarray | None = None

    def add(self, t: np.ndarray, Q: np.ndarray, ratio: np.ndarray, part: _Part) -> None:
        """Take in a chunk: its times, forces and singular ratio, and the :func:`_part` of its sums."""
        for total, peak in zip((self.peak, self.peak_power, self.error, self.scale), part.peaks, strict=True):
            np.maximum(total, peak, out=total)
        self.curves.add(t, Q)
        self.runs.add(t, ratio)
        if self.first is None:
            self.first = Q[0].copy()
        if self._last is not None:
            # The term between the previous chunk's last sample and this chunk's first.
            t0, q0, p0 = self._last
            d = t[0] - t0
            pos0, pos1 = np.maximum(p0, 0.0), np.maximum(part.head[1], 0.0)
            self.square.add((d * (Q[0] ** 2 + q0 ** 2) / 2.0)[None])
            self.energy.add((d * (part.head[1] + p0) / 2.0)[None])
            self.positive.add((d * (pos1 + pos0) / 2.0)[None])
        self._last = part.tail
        self.square.add(part.square)
        self.energy.add(part.energy)
        self.positive.add(part.positive)

    def sizing(self, names: tuple[str, ...], duration: float, first: np.ndarray, power) -> ActuatorSizing:
        if duration > 0:
            rms = np.sqrt(self.square.total() / duration)
            energy, positive = self.energy.total(), self.positive.total()
        else:
            rms, energy, positive = np.abs(first), np.zeros(3), np.zeros(3)
        return ActuatorSizing(joint_names=names, power=power, peak=self.peak.copy(), rms=rms,
                              peak_power=self.peak_power.copy(), energy=energy, positive_energy=positive,
                              duration=duration)

    def rel_error(self) -> np.ndarray:
        return np.divide(self.error, self.scale, out=self.error.copy(), where=self.scale > 0)


def paper_case(params: TTRParameters | None = None, span: Span | str = Span.QUARTER, weaving: bool = True,
               samples: int | None = None, method: str = "auto", chunk: int = CASE_CHUNK,
               keep: bool | None = None, threads: int | None = None) -> TTRCase:
    """The seed paper's case: the TTR robot along the elliptic seam, forces by virtual powers.

    The case runs chunk by chunk: its memory does not grow with ``samples`` beyond
    :data:`WHOLE_SAMPLES`, where it stops keeping the arrays of every sample (see
    :class:`TTRCase`). A progress bar shows on a terminal when it takes longer than 2 s.

    Parameters
    ----------
    params : TTRParameters, optional
        Default the paper's numerical application (section 2).
    span : Span or str
        ``"quarter"`` (0..T/4, the paper's figures) or ``"half"`` (0..T/2, eq. 8).
    weaving : bool
        The paper's weaving of phi32; False keeps the electrode still.
    samples : int, optional
        Time samples, ends included; default 100 per second.
    method : {"auto", "generated", "virtual-powers"}
        How the forces are computed (:data:`METHODS`); the result says which ran.
    chunk : int
        Time samples per chunk; the result does not depend on it.
    keep : bool, optional
        Keep the arrays of every sample; default: up to :data:`WHOLE_SAMPLES` samples.
    threads : int, optional
        Threads that share the chunks (default: the CPUs); the result does not depend on it.

    Returns
    -------
    TTRCase
        Summary (peaks, RMS, energies, singular instants, the check against the closed form) and
        the reduced forces the figures draw; with ``keep``, motion, tip, forces f10, f21, m32
        (N, 3), det[J] and the ratio of singular values at every sample.

    Examples
    --------
    >>> from serialdyn.robots.ttr import TTRParameters
    >>> from serialdyn.robots.ttr.case import paper_case
    >>> case = paper_case(TTRParameters().replace(m3=2.0), samples=81)
    >>> case.forces.Q.shape, case.robot.actuator_names
    ((81, 3), ('f10', 'f21', 'm32'))
    >>> bool(case.closed_form_rel_error.max() < 1e-12)
    True
    """
    params = params or TTRParameters()
    span = Span(span)
    n = default_samples(params, span) if samples is None else samples
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise ValueError(f"samples: expected a whole number >= 1, got {samples!r}")
    n = int(n)
    if chunk < 1:
        raise ValueError(f"chunk must be a positive number of samples, got {chunk}")
    key = _method(method)
    keep = n <= WHOLE_SAMPLES if keep is None else keep
    if not keep:
        keep_freed_memory()
    robot = ttr_robot(params)
    duration = params.T * span.fraction if n > 1 else 0.0
    forces = _forces_function(params, weaving, robot, key)
    floor = 2.0 * np.sqrt(SINGULAR_RTOL)

    def work(a: int) -> tuple:
        t = linspace_chunk(0.0, duration, n, a, min(a + chunk, n))
        m = ttr_motion_at(params, t, weaving)
        try:
            Q = forces(m)
        except NonFiniteError as exc:
            raise exc.shifted(a) from None
        jac = point_jacobian_0(robot, m, TIP)[:, :3]
        if keep:
            sv = np.linalg.svd(jac, compute_uv=False)
            ratio = np.divide(sv[:, -1], sv[:, 0], out=np.zeros(len(t)), where=sv[:, 0] > 0)
        else:
            # Exact below the floor, where the summary reads it (singular samples and minima under sqrt(rtol)).
            ratio = small_ratio(jac, floor)
        power, closed = Q * m.dq, ttr_closed_form_forces(params, m).Q
        part = _part(t, Q, power, closed)
        if keep:
            return m, Q, ratio, part, power, closed, -np.linalg.det(jac)
        return m, Q, ratio, part

    sums = _Sums(duration)
    kept: list[tuple] = []
    with bar(n, "TTR case: forces along the seam") as progress:
        for done in ordered_map(work, range(0, n, chunk), threads):
            m, Q, ratio, part = done[:4]
            sums.add(m.t, Q, ratio, part)
            if keep:
                kept.append(done)
            progress.update(m.samples)
    t, Q = sums.curves.result()
    common = dict(params=params, span=span, weaving=weaving, robot=robot, samples=n, duration=duration, method=key,
                  closed_form_rel_error=sums.rel_error(), curves=JointForces.of(robot, t, Q, key))
    if not keep:
        return TTRCase(**common, sizing=sums.sizing(robot.actuator_names, duration, sums.first, None),
                       singular=sums.runs.result())

    def whole(k: int) -> np.ndarray:
        return np.concatenate([c[k] for c in kept])

    motion = Motion(*(np.concatenate([getattr(c[0], x) for c in kept]) for x in ("t", "q", "dq", "ddq")))
    ratio = whole(2)
    return TTRCase(**common, sizing=sums.sizing(robot.actuator_names, duration, sums.first, whole(4)),
                   singular=Singularities(motion.t, ratio, ratio <= SINGULAR_RTOL, SINGULAR_RTOL), motion=motion,
                   tip=point_kinematics(robot, motion, TIP), forces=JointForces.of(robot, motion.t, whole(1), key),
                   closed_form=JointForces.of(robot, motion.t, whole(5), "closed-form"), det_j=whole(6))
