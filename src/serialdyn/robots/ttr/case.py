"""The seed paper's case, end to end: the TTR robot along its elliptic seam (Figs. 2-4).

:func:`paper_case` builds the robot from the parameters, samples the paper's motion (eq. 8-9 and
the weaving law), computes the actuator forces by virtual powers (eq. 20-21), the tip's motion
(eq. 10), det[J] (eq. 16) and the singular instants, and checks the forces against the closed
form expanded by hand.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from serialdyn.dynamics import JointForces, virtual_powers
from serialdyn.figures.formats import DEFAULT_FORMATS
from serialdyn.io.motion_csv import force_header, joint_header
from serialdyn.io.output import write_folder
from serialdyn.io.tables import table_bytes
from serialdyn.jacobians import Singularities, point_jacobian_0, singularities
from serialdyn.kinematics import PointKinematics, point_kinematics
from serialdyn.model import Robot, joint_units
from serialdyn.motion import Motion
from serialdyn.robots.ttr import Span, TTRParameters, ttr_closed_form_forces, ttr_motion, ttr_robot
from serialdyn.sizing import ActuatorSizing, actuator_sizing

TIP = "G"
"""The electrode tip, whose path and velocity the table gives."""

@dataclass(frozen=True)
class TTRCase:
    """Everything :func:`paper_case` computes for one case, over N samples of time.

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
    motion : Motion
        ``t`` (N,) s; ``q``, ``dq``, ``ddq`` (N, 3): lambda10, lambda21 (m), phi32 (rad) and rates.
    tip : PointKinematics
        The electrode tip G in T0: position (N, 3) m, velocity m/s, acceleration m/s^2 (eq. 10).
    forces : JointForces
        f10, f21 (N) and m32 (N m) by virtual powers (eq. 20-21), ``Q`` (N, 3).
    closed_form : JointForces
        The same forces from the closed form expanded by hand.
    det_j : ndarray, shape (N,)
        det[J] of eq. (16), m (= -l3 sin phi32).
    singular : Singularities
        Samples where the tip's positional Jacobian is singular.
    sizing : ActuatorSizing
        Peaks, RMS, powers (N, 3) W and energies J of the actuators.

    Examples
    --------
    >>> import numpy as np
    >>> case = paper_case(samples=201)
    >>> case.forces.Q.shape, np.allclose(case.forces.Q, case.closed_form.Q)
    ((201, 3), True)
    """

    params: TTRParameters
    span: Span
    weaving: bool
    robot: Robot
    motion: Motion
    tip: PointKinematics
    forces: JointForces
    closed_form: JointForces
    det_j: np.ndarray
    singular: Singularities
    sizing: ActuatorSizing

    @property
    def closed_form_rel_error(self) -> np.ndarray:
        """Largest ``|Q - Q_closed|`` over the largest ``|Q_closed|``, per actuator, shape (3,)."""
        scale = np.abs(self.closed_form.Q).max(axis=0)
        err = np.abs(self.forces.Q - self.closed_form.Q).max(axis=0)
        return np.divide(err, scale, out=err.copy(), where=scale > 0)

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
                f"        {self.motion.samples} samples over {self.motion.t[-1]:g} s, peak |Q|: {peaks})")

    def _repr_markdown_(self) -> str:
        units = joint_units(self.robot).force
        sz = self.sizing
        lines = [f"**TTR robot**, {self.span.value} ellipse, {'weaving' if self.weaving else 'no weaving'}: "
                 f"{self.motion.samples} samples over {self.motion.t[-1]:g} s", "",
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
        """The rows of ``ttr.csv``, shape (N, 26), in the order of :meth:`columns`."""
        m = self.motion
        return np.column_stack([m.t, m.q, m.dq, m.ddq, self.tip.position_0, self.forces.Q, self.sizing.power,
                                self.tip.velocity_0, self.tip.acceleration_0, self.det_j])

    def summary_markdown(self) -> str:
        """The summary (``summary.md``): case, parameters, actuators, singular instants, check, files."""
        p, m, sz = self.params, self.motion, self.sizing
        names, units = self.robot.actuator_names, joint_units(self.robot).force
        weave = (f"weaving phi32 = phi32* (1 - cos 2 pi nu t), phi32* = {p.phi_star:g} rad, nu = {p.nu:g} 1/s"
                 if self.weaving else "no weaving (phi32 = 0, automatic welding)")
        lines = [
            "# TTR welding robot: actuator forces along the weld",
            "",
            f"Seam: {self.span.value} ellipse (eq. 8-9), 0 <= t <= {m.t[-1]:g} s, {m.samples} samples; {weave}.",
            "Method: recursive kinematics (eq. 11-14) and virtual powers (eq. 20-21).",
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
            "Largest difference between the recursion and eq. (20)-(21) expanded by hand, relative to the "
            "largest value of each actuator:", "",
            "| actuator | relative difference |", "|---|---|",
            *(f"| {name} | {rel[j]:.3e} |" for j, name in enumerate(names)),
            "", "## Files", "",
            "`ttr.csv` columns, with their units: " + ", ".join(self.columns())
            + ". `detJ` is the paper's det[J] (eq. 16).", "",
        ]
        return "\n".join(lines)

    def files(self, figures: bool = True, formats: tuple[str, ...] = DEFAULT_FORMATS,
              table_format: str = "csv") -> dict[str, bytes]:
        """Every output file in memory: ``ttr.csv`` (or ``ttr.parquet``, ``ttr.npz`` with
        ``table_format``, see :mod:`serialdyn.io.tables`), ``summary.md`` and (with ``figures``) the
        paper's Figs. 2-4 and all forces (:mod:`serialdyn.figures.ttr`), in ``formats``."""
        out = {f"ttr.{table_format}": table_bytes(self.columns(), list(self.table().T), table_format),
               "summary.md": self.summary_markdown().encode()}
        if figures:
            from serialdyn.figures import render, ttr_figures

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


def paper_case(params: TTRParameters | None = None, span: Span | str = Span.QUARTER, weaving: bool = True,
               samples: int | None = None) -> TTRCase:
    """The seed paper's case: the TTR robot along the elliptic seam, forces by virtual powers.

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

    Returns
    -------
    TTRCase
        Motion, tip, forces f10, f21, m32 (N, 3), det[J], singular instants, sizing.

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
    robot = ttr_robot(params)
    motion = ttr_motion(params, span, samples, weaving)
    forces = virtual_powers(robot, motion)
    jac = point_jacobian_0(robot, motion, TIP)[:, :3]
    return TTRCase(
        params=params, span=span, weaving=weaving, robot=robot, motion=motion,
        tip=point_kinematics(robot, motion, TIP), forces=forces,
        closed_form=ttr_closed_form_forces(params, motion), det_j=-np.linalg.det(jac),
        singular=singularities(jac, motion.t), sizing=actuator_sizing(forces, motion),
    )
