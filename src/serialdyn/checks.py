"""Every dynamics method and every installed engine on random states, compared: :func:`check`.

The paper states that Newton-Euler, Lagrange and virtual powers give the same forces; this makes
the claim checkable for any robot. :func:`check` draws random joint states, evaluates the actuator
forces Q by each method in :data:`serialdyn.dynamics.METHODS` and by each installed oracle
(Pinocchio, MuJoCo), and the mass matrix M and bias forces h by the recursion, Lagrange and the
oracles, and returns the largest disagreement of every pair in a :class:`CheckReport`.
"""

from __future__ import annotations

import importlib
import itertools
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from serialdyn.dynamics import METHODS, Method
from serialdyn.dynamics.forward import bias_forces, mass_matrix
from serialdyn.io.output import write_folder
from serialdyn.model import JointType, Robot
from serialdyn.motion import Motion
from serialdyn.oracles import INSTALL_ORACLES, ORACLES, NotApplicable
from serialdyn.resources import SYMBOLIC_MAX_JOINTS
from serialdyn.tolerance import robot_scales

CHECK_RTOL = 1e-10
"""Largest disagreement accepted, relative to the quantity's largest ``|value|`` plus the robot's own
scale of it (:func:`serialdyn.tolerance.robot_scales`): ``|a - b| <= CHECK_RTOL (max|a| + floor)``.
The floor keeps rounding on a quantity that is exactly zero from counting as 100 %."""

DEFAULT_SAMPLES = 100

PRISMATIC_RANGE = 1.0
"""Half-range, m, of random prismatic positions when the joint has no stroke limits."""

RATE_SCALE = 2.0
"""Standard deviation of random rates (m/s, rad/s) and accelerations (x 5) without limits."""


@dataclass(frozen=True)
class Comparison:
    """The largest disagreement between two sources of one quantity.

    Attributes
    ----------
    quantity : str
        ``Q`` (actuator forces, N or N m), ``M`` (mass matrix) or ``h`` (bias forces).
    first, second : str
        The two sources (a method or an engine).
    abs_err : float
        Largest ``|a - b|`` over samples and entries, in the quantity's units.
    rel_err : float
        ``abs_err`` over the largest ``|a|`` or ``|b|``.
    floor : float
        The robot's scale of the quantity (same units), the absolute part of the tolerance.
    scale : float
        The largest ``|a|`` or ``|b|``, the relative part.

    Examples
    --------
    >>> import numpy as np
    >>> (pair,) = compare("Q", {"a": np.ones((3, 2)), "b": np.ones((3, 2)) + 1e-12})
    >>> pair.first, pair.second, pair.ok
    ('a', 'b', True)
    """

    quantity: str
    first: str
    second: str
    abs_err: float
    rel_err: float
    floor: float = 0.0
    scale: float = 0.0

    @property
    def tolerance(self) -> float:
        """Largest ``abs_err`` accepted: relative and absolute terms."""
        return CHECK_RTOL * (self.scale + self.floor)

    @property
    def ok(self) -> bool:
        return self.abs_err <= self.tolerance


def random_states(robot: Robot, samples: int, seed: int) -> Motion:
    """Random positions within the stroke limits (else a turn or +-1 m), rates and accelerations.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> motion = random_states(ttr_robot(), samples=4, seed=0)
    >>> motion.q.shape, motion.ddq.shape
    ((4, 3), (4, 3))
    """
    rng = np.random.default_rng(seed)
    q = np.empty((samples, robot.n))
    dq = np.empty((samples, robot.n))
    for j, body in enumerate(robot.bodies):
        if math.isfinite(body.q_min) and math.isfinite(body.q_max):
            low, high = body.q_min, body.q_max
        elif body.joint is JointType.REVOLUTE:
            low, high = -math.pi, math.pi
        else:
            low, high = -PRISMATIC_RANGE, PRISMATIC_RANGE
        q[:, j] = rng.uniform(low, high, samples)
        rate = body.dq_max if math.isfinite(body.dq_max) else RATE_SCALE
        dq[:, j] = rng.uniform(-rate, rate, samples)
    ddq = rng.normal(scale=5.0 * RATE_SCALE, size=(samples, robot.n))
    return Motion(np.arange(samples, dtype=float), q, dq, ddq)


def compare(quantity: str, values: dict[str, np.ndarray], floor: float = 0.0) -> list[Comparison]:
    """Every pair of sources of one quantity, in the order given; ``floor`` is the robot's scale of it.

    Examples
    --------
    >>> import numpy as np
    >>> values = {"a": np.ones(3), "b": np.ones(3), "c": np.full(3, 1.5)}
    >>> [(p.first, p.second, round(p.rel_err, 3)) for p in compare("Q", values)]
    [('a', 'b', 0.0), ('a', 'c', 0.333), ('b', 'c', 0.333)]
    """
    out = []
    for (a, x), (b, y) in itertools.combinations(values.items(), 2):
        err = float(np.abs(x - y).max())
        scale = max(float(np.abs(x).max()), float(np.abs(y).max()))
        out.append(Comparison(quantity, a, b, err, err / scale if scale > 0 else math.inf if err else 0.0,
                              floor, scale))
    return out


def evaluate(robot: Robot, motion: Motion) -> tuple[list[Comparison], list[str]]:
    """The comparisons, and a line for each source that could not be evaluated and why.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> robot = ttr_robot()
    >>> comparisons, skipped = evaluate(robot, random_states(robot, 4, 0))
    >>> all(c.ok for c in comparisons), skipped
    (True, [])
    """
    skipped: list[str] = []
    forces: dict[str, np.ndarray] = {}
    masses: dict[str, np.ndarray] = {Method.NEWTON_EULER.value: mass_matrix(robot, motion.q)}
    biases: dict[str, np.ndarray] = {Method.NEWTON_EULER.value: bias_forces(robot, motion.q, motion.dq)}
    for method, function in METHODS.items():
        if method is Method.LAGRANGE and robot.n > lagrange_module().MAX_JOINTS:
            skipped.append(f"{method.value}: derived for at most {lagrange_module().MAX_JOINTS} joints, "
                           f"the robot has {robot.n}")
            continue
        if method is Method.GENERATED and robot.n > SYMBOLIC_MAX_JOINTS:
            skipped.append(f"{method.value}: the symbolic derivation is limited to {SYMBOLIC_MAX_JOINTS} joints, "
                           f"the robot has {robot.n}")
            continue
        forces[method.value] = function(robot, motion).Q
        if method is Method.LAGRANGE:
            model = lagrange_module().lagrange_model(robot)
            masses[method.value], biases[method.value] = model.terms(motion.q, motion.dq)
    for oracle in ORACLES:
        if not oracle.installed:
            skipped.append(f"{oracle.name}: not installed (Python module {oracle.module!r}; {INSTALL_ORACLES})")
            continue
        try:
            engine = oracle.build(robot)
        except NotApplicable as exc:
            skipped.append(f"{oracle.name}: {exc}")
            continue
        forces[oracle.name] = engine.inverse_dynamics(motion.q, motion.dq, motion.ddq)
        masses[oracle.name] = engine.mass_matrix(motion.q)
        biases[oracle.name] = engine.bias_forces(motion.q, motion.dq)
    floors = robot_scales(robot, motion.dq, motion.ddq, PRISMATIC_RANGE)
    comparisons = (compare("Q", forces, floors.Q) + compare("M", masses, floors.M)
                   + compare("h", biases, floors.h))
    return comparisons, skipped

@dataclass(frozen=True)
class CheckReport:
    """What :func:`check` found for one robot.

    Attributes
    ----------
    robot : Robot
    samples, seed : int
        The number of random states and the seed that drew them.
    comparisons : tuple of Comparison
        Every pair of sources of Q (N or N m), M and h, in order.
    skipped : tuple of str
        A line for each source that could not be evaluated, and why.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> report = check(ttr_robot(), samples=4)
    >>> report.ok, report.failed
    (True, ())
    """

    robot: Robot
    samples: int
    seed: int
    comparisons: tuple[Comparison, ...]
    skipped: tuple[str, ...]

    @property
    def failed(self) -> tuple[Comparison, ...]:
        """The pairs that disagree by more than their tolerance (:data:`CHECK_RTOL`, with its floor)."""
        return tuple(c for c in self.comparisons if not c.ok)

    @property
    def ok(self) -> bool:
        """Whether every pair agrees within its tolerance (:data:`CHECK_RTOL`, with its floor)."""
        return not self.failed

    @property
    def sources(self) -> tuple[str, ...]:
        """The methods and engines that were evaluated, in order."""
        seen: dict[str, None] = {}
        for c in self.comparisons:
            seen.setdefault(c.first)
            seen.setdefault(c.second)
        return tuple(seen)

    @property
    def oracles(self) -> tuple[str, ...]:
        """The independent engines that were evaluated (``pinocchio``, ``mujoco``)."""
        return tuple(o.name for o in ORACLES if o.name in self.sources)

    def __repr__(self) -> str:
        worst = max((c.rel_err for c in self.comparisons), default=0.0)
        verdict = "ok" if self.ok else f"FAIL ({len(self.failed)} pairs)"
        return (f"CheckReport(robot={self.robot.name!r}, {self.samples} random states, seed {self.seed}: {verdict},\n"
                f"            {len(self.comparisons)} pairs of {', '.join(self.sources)}; largest relative "
                f"disagreement {worst:.3e}; {len(self.skipped)} not evaluated)")

    def _repr_markdown_(self) -> str:
        return self.markdown()

    def text(self) -> str:
        """The report as plain text, as ``serialdyn check`` prints it."""
        robot = self.robot
        lines = [f"robot {robot.name!r}: {robot.n} joints ({', '.join(robot.joint_names)}); "
                 f"{self.samples} random states, seed {self.seed}",
                 f"tolerance: largest |a - b| over samples and entries <= {CHECK_RTOL:g} x (largest |a| or |b| "
                 "+ the robot's scale of the quantity: mass x g x reach for forces, mass x reach^2 for M)",
                 "Q: actuator forces, M: mass matrix, h: Coriolis, centrifugal and gravity forces",
                 f"oracles run: {', '.join(self.oracles) or 'none'}"
                 + ("" if all(o.installed for o in ORACLES) else f" (to run the others: {INSTALL_ORACLES})"), ""]
        width = max((len(c.first) for c in self.comparisons), default=0)
        width2 = max((len(c.second) for c in self.comparisons), default=0)
        lines.append(f"{'':3}{'first':<{width}}  {'second':<{width2}}  {'max abs':>10}  {'max rel':>10}  "
                     f"{'tolerance':>10}")
        for c in self.comparisons:
            lines.append(f"{c.quantity:<3}{c.first:<{width}}  {c.second:<{width2}}  {c.abs_err:10.3e}  "
                         f"{c.rel_err:10.3e}  {c.tolerance:10.3e}  {'ok' if c.ok else 'FAIL'}")
        lines += [f"not evaluated: {line}" for line in self.skipped]
        lines.append("")
        if self.failed:
            lines.append(f"FAIL: {len(self.failed)} of {len(self.comparisons)} pairs disagree by more than their "
                         "tolerance")
        else:
            lines.append(f"ok: all {len(self.comparisons)} pairs agree within their tolerance")
        return "\n".join(lines) + "\n"

    def markdown(self) -> str:
        """The report as a Markdown table."""
        lines = [f"**Check** `{self.robot.name}`: {self.samples} random states, seed {self.seed}; tolerance "
                 f"{CHECK_RTOL:g} relative: {'ok' if self.ok else 'FAIL'}", "",
                 "| quantity | first | second | max abs | max rel | |", "|---|---|---|---|---|---|"]
        lines += [f"| {c.quantity} | {c.first} | {c.second} | {c.abs_err:.3e} | {c.rel_err:.3e} | "
                  f"{'ok' if c.ok else 'FAIL'} |" for c in self.comparisons]
        if self.skipped:
            lines += ["", *(f"- not evaluated: {line}" for line in self.skipped)]
        return "\n".join(lines) + "\n"

    def csv(self) -> bytes:
        """The comparisons as CSV: quantity, first, second, abs_err, rel_err, ok."""
        rows = ["quantity,first,second,abs_err,rel_err,ok"]
        rows += [f"{c.quantity},{c.first},{c.second},{c.abs_err!r},{c.rel_err!r},{int(c.ok)}" for c in self.comparisons]
        return ("\n".join(rows) + "\n").encode()

    def write(self, out_dir: str | Path) -> list[Path]:
        """Write ``check.md`` and ``check.csv`` into the folder ``out_dir`` all at once."""
        return write_folder(Path(out_dir), {"check.md": self.markdown().encode(), "check.csv": self.csv()})

    def plot(self) -> dict:
        """``{"disagreement": matplotlib.figure.Figure}``: each pair's relative disagreement on a log
        scale, beside the tolerance."""
        from matplotlib.figure import Figure

        fig = Figure(figsize=(7.0, 0.3 * len(self.comparisons) + 1.2))
        ax = fig.subplots()
        labels = [f"{c.quantity}: {c.first} / {c.second}" for c in self.comparisons]
        values = [max(c.rel_err, 1e-17) for c in self.comparisons]
        ax.barh(range(len(values)), values, color=["C0" if c.ok else "C3" for c in self.comparisons])
        ax.axvline(CHECK_RTOL, color="0.3", linestyle="--", linewidth=0.8, label=f"tolerance {CHECK_RTOL:g}")
        ax.set_xscale("log")
        ax.set_yticks(range(len(values)), labels, fontsize=7)
        ax.invert_yaxis()
        ax.set_xlabel("largest relative disagreement")
        ax.legend(fontsize=7)
        ax.set_title(f"{self.robot.name}: methods and engines compared", fontsize=9)
        fig.subplots_adjust(left=0.45, right=0.97, bottom=0.8 / (0.3 * len(self.comparisons) + 1.2))
        return {"disagreement": fig}


def check(robot: Robot | str | os.PathLike, samples: int = DEFAULT_SAMPLES, seed: int = 0) -> CheckReport:
    """Every inverse-dynamics method and installed engine on ``samples`` random states, compared.

    Parameters
    ----------
    robot : Robot, str or path
        A robot, or what ``serialdyn check ROBOT`` takes: a description file or a robot name
        (``"ttr"``, ``"puma560"``, ``"ur5"``; see :func:`serialdyn.io.load_robot`).
    samples : int
        Number of random states (at least 1).
    seed : int
        Seed of the random states.

    Returns
    -------
    CheckReport
        The largest disagreement of every pair of sources of Q, M and h; ``.ok`` when all agree
        within :data:`CHECK_RTOL`.

    Examples
    --------
    >>> from serialdyn.checks import check
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> report = check(ttr_robot(), samples=20)
    >>> report.ok, report.sources[:2]
    (True, ('virtual-powers', 'newton-euler'))
    >>> check("puma560", samples=5).robot.n
    6
    """
    if samples < 1:
        raise ValueError(f"samples must be at least 1, got {samples}")
    if not isinstance(robot, Robot):
        from serialdyn.io import load_robot

        robot = load_robot(robot)
    comparisons, skipped = evaluate(robot, random_states(robot, samples, seed))
    return CheckReport(robot, samples, seed, tuple(comparisons), tuple(skipped))


def lagrange_module():
    """``serialdyn.dynamics.lagrange``, imported when first needed (it brings in SymPy).

    Examples
    --------
    >>> lagrange_module().__name__
    'serialdyn.dynamics.lagrange'
    """
    return importlib.import_module("serialdyn.dynamics.lagrange")
