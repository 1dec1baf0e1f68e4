"""Result objects shared by the inverse-dynamics methods."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from serialdyn.model import Robot
    from serialdyn.motion import Motion


class Method(StrEnum):
    """Inverse-dynamics methods; the paper states that all give the same results (section 2).

    Examples
    --------
    >>> Method("newton-euler")
    <Method.NEWTON_EULER: 'newton-euler'>
    """

    VIRTUAL_POWERS = "virtual-powers"
    NEWTON_EULER = "newton-euler"
    LAGRANGE = "lagrange"
    GENERATED = "generated"
    COMPILED = "compiled"


@dataclass(frozen=True)
class JointForces:
    """Actuator forces and torques along a motion.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Time, s.
    Q : ndarray, shape (N, n)
        Generalised force of each joint: N for a prismatic joint, N m for a revolute joint.
        A positive value drives its joint variable positive.
    method : str
        The method that computed Q (a :class:`Method` value).
    joint_names : tuple of str
        Names of the n joints, in the order of the columns of Q.
    actuator_names : tuple of str
        Names of the n actuator outputs (the robot's :attr:`~serialdyn.model.Robot.actuator_names`);
        the joint names when not given.
    units : tuple of str
        Unit of each column, ``N`` or ``N m``; empty when not known.

    Examples
    --------
    >>> from serialdyn.dynamics import virtual_powers
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> forces = virtual_powers(ttr_robot(), ttr_motion(samples=201))
    >>> forces.Q.shape, forces.actuator_names, forces.units
    ((201, 3), ('f10', 'f21', 'm32'), ('N', 'N', 'N m'))
    """

    t: np.ndarray
    Q: np.ndarray
    method: str
    joint_names: tuple[str, ...]
    actuator_names: tuple[str, ...] = ()
    units: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not self.actuator_names:
            object.__setattr__(self, "actuator_names", tuple(self.joint_names))

    @classmethod
    def of(cls, robot, t: np.ndarray, Q: np.ndarray, method: str) -> JointForces:
        """The forces ``Q`` (N, n) of ``robot`` at times ``t`` (N,), with its actuator names and units."""
        from serialdyn.model import joint_units

        return cls(t, Q, method, robot.joint_names, robot.actuator_names, joint_units(robot).force)

    def _unit(self, j: int) -> str:
        return self.units[j] if self.units else ""

    def __repr__(self) -> str:
        peaks = ", ".join(f"{name} {float(np.abs(self.Q[:, j]).max()):.4g}{' ' + self._unit(j) if self.units else ''}"
                          for j, name in enumerate(self.actuator_names))
        span = f"{float(self.t[0]):g}..{float(self.t[-1]):g} s" if self.t.size else "no samples"
        return f"JointForces({self.method}, {self.Q.shape[0]} samples over {span}, peak |Q|: {peaks})"

    def _repr_markdown_(self) -> str:
        lines = [f"**Actuator forces** ({self.method}), {self.Q.shape[0]} samples over "
                 f"{float(self.t[0]):g}..{float(self.t[-1]):g} s", "",
                 "| actuator | unit | peak abs | mean |", "|---|---|---|---|"]
        lines += [f"| {name} | {self._unit(j) or '-'} | {float(np.abs(self.Q[:, j]).max()):.6g} "
                  f"| {float(self.Q[:, j].mean()):.6g} |" for j, name in enumerate(self.actuator_names)]
        return "\n".join(lines) + "\n"

    def columns(self) -> list[str]:
        """The CSV header: ``t [s]`` and each actuator with its unit (``f10 [N]``, ``m32 [N m]``)."""
        return ["t [s]", *(f"{name} [{self._unit(j)}]" if self.units else name
                           for j, name in enumerate(self.actuator_names))]

    def csv(self) -> bytes:
        """The forces as CSV: :meth:`columns`, then one row per sample."""
        from serialdyn.io.output import csv_bytes

        return csv_bytes(self.columns(), np.column_stack([self.t, self.Q]))

    def write(self, path: str | Path, table_format: str = "csv") -> Path:
        """Write :meth:`csv` to the file ``path`` (replaced whole, or left as it was on failure); with
        ``table_format`` ``"parquet"`` or ``"npz"``, the same columns in that format
        (:mod:`serialdyn.io.tables`). A file that serialdyn did not write is never replaced."""
        from serialdyn.io.output import serialdyn_table, write_file
        from serialdyn.io.tables import table_bytes

        data = self.csv() if table_format == "csv" else table_bytes(self.columns(), [self.t, *self.Q.T], table_format)
        write_file(Path(path), data, replaces=serialdyn_table)
        return Path(path)

    def plot(self) -> dict:
        """``{"forces": matplotlib.figure.Figure}``: each actuator's force or torque over time
        (:func:`serialdyn.figures.forces.joint_forces_figure`)."""
        from serialdyn.figures.forces import joint_forces_figure

        return {"forces": joint_forces_figure(self)}


def check_finite(values: np.ndarray, joint_names: tuple[str, ...], t: np.ndarray, what: str, *,
                 robot: Robot | None = None, motion: Motion | None = None) -> None:
    """Refuse a non-finite result computed from finite inputs, naming the joint, the sample and,
    with ``robot`` and ``motion``, the inputs that led to it (:func:`serialdyn.finite.guard`).

    ``values`` has shape (N, n), one column per joint; ``what`` names the robot and quantity.
    """
    from serialdyn.finite import dynamics_sources, guard

    sources = dynamics_sources(robot, motion) if robot is not None and motion is not None else ()
    guard(values, what, t=t, columns=[f"joint {name!r}" for name in joint_names], sources=sources)
