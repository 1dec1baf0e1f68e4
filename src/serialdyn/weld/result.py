"""What a weld computes (:class:`WeldResult`), its tables, summary and figures."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from serialdyn.diagnostics import Continuity, LimitReport, Manipulability
from serialdyn.dynamics import JointForces
from serialdyn.figures.formats import DEFAULT_FORMATS
from serialdyn.ik import IKSolution
from serialdyn.io.motion_csv import force_header, joint_header
from serialdyn.io.output import write_folder
from serialdyn.io.tables import table_bytes
from serialdyn.kinematics import PointKinematics
from serialdyn.model import Robot, joint_units
from serialdyn.motion.core import Motion
from serialdyn.motion.seamfile import WeldSpec
from serialdyn.motion.timelaws import Ramp, TravelLaw
from serialdyn.motion.weaving import WeldPath
from serialdyn.robots import capabilities
from serialdyn.sizing import ActuatorSizing
from serialdyn.weld.process import WeldProcess
from serialdyn.weld.spin import SpinChoice


def _g(x: float) -> str:
    return f"{x:.6g}"


@dataclass(frozen=True)
class WeldResult:
    """Everything :func:`serialdyn.weld.weld` computes for one weld, over N samples of time.

    Attributes
    ----------
    robot : Robot
        The robot, with n joints.
    spec : WeldSpec
        The seam, time law, weave and tool, after overrides.
    path : WeldPath
        The seam point, the tool target and the weave offsets, arrays (N,) and (N, 3), m, T0.
    ik : IKSolution
        The inverse kinematics: the tracked point, residual (N,), the active joints.
    weave_joint : int or None
        The joint (0-based) that carries a joint weave, or None.
    motion : Motion
        ``t`` (N,) s, ``q``, ``dq``, ``ddq`` (N, n) in m or rad and their rates.
    tracked, tip : PointKinematics
        The tracked point and the robot's tip by forward kinematics: (N, 3), m, m/s, m/s^2, T0.
    forces : JointForces
        Actuator forces ``Q`` (N, n), N or N m, columns named by ``robot.actuator_names``.
    sizing : ActuatorSizing
        Peaks, RMS, power (N, n) W, energy J of every actuator.
    continuity : Continuity
        One-sided limits at every breakpoint, and the steps found.
    limits : LimitReport
        Stroke, rate and effort of every joint against its limits.
    task, tip_jacobian : Manipulability
        Manipulability (N,) and singularities of the task Jacobian and of the tip's positional one.
    process : WeldProcess or None
        Travel speed, heat input and deposit per length along the seam, and the deposit map
        (:mod:`serialdyn.weld.process`).
    spin : SpinChoice or None
        For a 5-axis torch (``free_rotation``), the spin about its axis chosen along the seam
        (:mod:`serialdyn.weld.spin`); ``spec.torch.rotation`` is then that law.

    Examples
    --------
    >>> from serialdyn.weld import weld
    >>> result = weld("ttr", "examples/seams/ttr_line.toml")
    >>> result.motion.q.shape == (len(result.motion.t), 3)
    True
    >>> "forces.csv" in result.tables()
    True
    """

    robot: Robot
    spec: WeldSpec
    path: WeldPath
    ik: IKSolution
    weave_joint: int | None
    motion: Motion
    tracked: PointKinematics
    tip: PointKinematics
    forces: JointForces
    sizing: ActuatorSizing
    continuity: Continuity
    limits: LimitReport
    task: Manipulability
    tip_jacobian: Manipulability
    process: WeldProcess | None = None
    spin: SpinChoice | None = None

    # -- display -------------------------------------------------------------------------------------

    def _peaks(self) -> str:
        units = joint_units(self.robot).force
        return ", ".join(f"{name} {self.sizing.peak[j]:.4g} {units[j]}"
                         for j, name in enumerate(self.robot.actuator_names))

    def __repr__(self) -> str:
        m = self.motion
        steps = len([s for s in self.continuity.steps if s.channel == "forces"])
        return (f"WeldResult(robot={self.robot.name!r}, seam={self.spec.source!r},\n"
                f"           {m.samples} samples over {_g(float(m.t[-1]))} s, IK {self.ik.method}, "
                f"{self.forces.method},\n"
                f"           peak |Q|: {self._peaks()},\n"
                f"           {len(self.continuity.events)} breakpoints, {steps} force steps)")

    def _repr_markdown_(self) -> str:
        units = joint_units(self.robot).force
        sz = self.sizing
        lines = [f"**Weld** `{self.robot.name}` along `{self.spec.source}`: {self.motion.samples} samples over "
                 f"{_g(float(self.motion.t[-1]))} s, IK {self.ik.method}, {self.forces.method}", "",
                 "| actuator | unit | peak abs | RMS | driving energy [J] |", "|---|---|---|---|---|"]
        lines += [f"| {name} | {units[j]} | {_g(sz.peak[j])} | {_g(sz.rms[j])} | {_g(sz.positive_energy[j])} |"
                  for j, name in enumerate(self.robot.actuator_names)]
        return "\n".join(lines) + "\n"

    # -- files ---------------------------------------------------------------------------------------

    def tables(self, table_format: str = "csv") -> dict[str, bytes]:
        """The tables, ``{file name: bytes}``: ``joints.csv``, ``path.csv``, ``forces.csv`` and
        ``diagnostics.csv``, one row per sample, units in the headers (``docs/formats.md``); with
        ``table_format`` ``"parquet"`` or ``"npz"``, the same columns in that format
        (:mod:`serialdyn.io.tables`)."""
        m, robot = self.motion, self.robot
        p = self.path
        pt, tp = self.ik.point.name, robot.tip_point.name
        # A tracked point that is the tip itself (a chain with no named points) is written once.
        tracked = pt != tp
        path_cols = ["t [s]", "s [m]", "ds [m/s]", "dds [m/s^2]", "seam_x [m]", "seam_y [m]", "seam_z [m]",
                     "target_x [m]", "target_y [m]", "target_z [m]",
                     *([f"{pt}_x [m]", f"{pt}_y [m]", f"{pt}_z [m]"] if tracked else []),
                     f"{tp}_x [m]", f"{tp}_y [m]", f"{tp}_z [m]",
                     f"v{tp}_x [m/s]", f"v{tp}_y [m/s]", f"v{tp}_z [m/s]",
                     f"a{tp}_x [m/s^2]", f"a{tp}_y [m/s^2]", f"a{tp}_z [m/s^2]",
                     "weave_along [m]", "weave_across [m]"]
        path_data = np.column_stack([m.t, p.travel.value, p.travel.rate, p.travel.acceleration, p.seam.position,
                                     p.tool.position, *([self.tracked.position_0] if tracked else []),
                                     self.tip.position_0, self.tip.velocity_0, self.tip.acceleration_0,
                                     p.along.value, p.across.value])
        power = self.sizing.power
        force_cols = ["t [s]", *force_header(robot), *(f"P_{n} [W]" for n in robot.actuator_names), "P_total [W]"]
        diag_cols = ["t [s]", "task_manipulability", "task_sigma_ratio", "tip_manipulability", "tip_sigma_ratio"]
        diag = np.column_stack([m.t, self.task.value, self.task.singular.ratio, self.tip_jacobian.value,
                                self.tip_jacobian.singular.ratio])
        tables = {
            "joints": (["t [s]", *joint_header(robot)], np.column_stack([m.t, m.q, m.dq, m.ddq])),
            "path": (path_cols, path_data),
            "forces": (force_cols, np.column_stack([m.t, self.forces.Q, power, power.sum(axis=1)])),
            "diagnostics": (diag_cols, diag),
        }
        if self.process is not None:
            tables["process"] = self.process.metrics.table()
            tables["deposit_map"] = self.process.deposit.table()
        return {f"{name}.{table_format}": table_bytes(cols, list(np.asarray(data, dtype=float).T), table_format)
                for name, (cols, data) in tables.items()}

    def files(self, figures: bool = True, formats: tuple[str, ...] = DEFAULT_FORMATS,
              table_format: str = "csv") -> dict[str, bytes]:
        """Every output file in memory: the tables (in ``table_format``), ``summary.md`` and (with
        ``figures``) the figures in ``formats`` (:data:`serialdyn.figures.FORMATS`)."""
        if not figures:
            return {**self.tables(table_format), "summary.md": self.summary_markdown().encode()}
        from serialdyn.figures import weld_figures
        from serialdyn.figures.core import rendering

        # The figures are drawn in forked processes while this one writes the tables.
        with rendering(weld_figures(self), formats) as drawn:
            out = {**self.tables(table_format), "summary.md": self.summary_markdown().encode()}
            out.update(drawn())
        return out

    def write(self, out_dir: str | Path, figures: bool = True, formats: tuple[str, ...] = DEFAULT_FORMATS,
              table_format: str = "csv") -> list[Path]:
        """Write :meth:`files` into the folder ``out_dir`` all at once; returns the paths written."""
        if not figures:
            return write_folder(Path(out_dir), self.files(False, formats, table_format))
        from serialdyn.figures import weld_figures
        from serialdyn.figures.core import rendering

        # The tables go to disk while the figures are drawn in forked processes.
        with rendering(weld_figures(self), formats) as drawn:
            return write_folder(Path(out_dir), self.files(False, formats, table_format), then=drawn)

    # -- figures -------------------------------------------------------------------------------------

    def plot(self) -> dict:
        """The weld's figures as ``{name: matplotlib.figure.Figure}`` (:mod:`serialdyn.figures.weld`):
        ``joints``, ``forces``, ``power``, ``tip_path_3d``, ``diagnostics`` and ``tip_path_plane`` for a
        planar seam."""
        from serialdyn.figures import weld_figures

        return {name: build() for name, build in weld_figures(self).items()}

    # -- summary -------------------------------------------------------------------------------------

    def _weave_unit(self) -> str:
        if self.weave_joint is None:
            return "m"
        return joint_units(self.robot).position[self.weave_joint]

    def advice(self) -> list[str]:
        """What to change to remove the steps found, in words."""
        c, spec, out = self.continuity, self.spec, []
        weave = spec.weave.weave if spec.weave else None
        start_weave = [s for s in c.of("weave", kind="start") if s.order >= 1]
        if start_weave and weave is not None and weave.ramp_in == 0:
            s = max(start_weave, key=lambda x: x.order)
            cycle = 1.0 / weave.nominal_frequency(getattr(spec.law, "speed", spec.seam.length / spec.law.duration))
            out.append(f"The weave starts with a non-zero {('', 'rate', 'acceleration')[s.order]} "
                       f"({_g(s.right)} {s.unit}), so the actuators' forces step at t = 0. Set `ramp_in` in [weave] "
                       f"(or `--ramp-in`), e.g. one cycle ({_g(cycle)} s), to start it from rest.")
        start_tool = [s for s in c.of("tool point", kind="start") if s.order >= 1]
        if start_tool:
            order = min(s.order for s in start_tool)
            if isinstance(spec.law, TravelLaw) and spec.law.ramp_time == 0:
                out.append("The travel starts and stops at full speed: set `ramp_time` in [time] (or `--ramp-time`) "
                           "to speed up and slow down smoothly.")
            elif not isinstance(spec.law, TravelLaw):
                out.append(f"The paper's law (eq. 8) starts and ends on the move: the tool's "
                           f"{('', 'velocity', 'acceleration')[order]} steps at t = 0 and at the end. A `travel` law "
                           f"with a `ramp_time` starts and stops from rest.")
        law_steps = c.of("tool point", order=2, kind="time law")
        if law_steps and isinstance(spec.law, TravelLaw) and spec.law.ramp is Ramp.LINEAR:
            out.append("The linear (trapezoidal) speed ramps make the acceleration step at their ends: "
                       "`ramp = \"cubic\"` or `\"quintic\"` keeps it continuous.")
        joins = c.of("seam point", kind="seam join")
        if any(s.order == 1 for s in joins):
            out.append("The seam has sharp corners (the direction of travel steps): give the polyline a `radius`.")
        elif any(s.order == 2 for s in joins):
            out.append("The curvature of the seam steps at joins (line to arc), so the centripetal acceleration "
                       "v^2 / R steps; a spline seam, or a lower speed, softens it.")
        frame = [s for s in c.of("tool point", order=1, kind="seam join")]
        if frame and not any(s.order == 1 for s in joins):
            out.append("The weave frame turns with the seam: where the curvature steps, a geometric weave's offset "
                       "makes the tool's velocity step (by about amplitude x speed / radius). A larger corner radius "
                       "or a spline seam softens it.")
        if weave is not None and weave.straight and weave.smoothing == 0 and c.of("weave", order=1, kind="weave"):
            out.append("The zigzag weave reverses its rate at once at each edge (infinite acceleration between "
                       "samples): set `smoothing` (e.g. 0.2) to keep accelerations finite.")
        return out

    def summary_markdown(self) -> str:
        """The summary (``summary.md``): the weld, the actuators, continuity, limits, singularities, files."""
        spec, m, sz, robot = self.spec, self.motion, self.sizing, self.robot
        f_units = joint_units(robot).force
        weave = spec.weave
        if weave is None:
            weave_text = "none"
        else:
            where = (f"on joint {robot.joint_names[self.weave_joint]}" if self.weave_joint is not None
                     else "geometric (weave frame: x along the seam, y = x cross z_tool, z_tool = "
                          f"[{', '.join(_g(x) for x in spec.tool.z_axis)}])")
            weave_text = f"{weave.weave.describe(self._weave_unit())}; {where}"
        lines = [
            f"# Weld{': ' + spec.title if spec.title else ''}",
            "",
            f"- Robot: `{robot.name}` ({robot.n} joints: {', '.join(robot.joint_names)}; actuators: "
            f"{', '.join(robot.actuator_names)})",
            f"- Seam file: `{spec.source}`",
            f"- Seam: {spec.seam.describe()}",
            f"- Time law: {spec.law.describe()}",
            f"- Weave: {weave_text}",
            f"- Tracked point: {self.ik.point.name}; inverse kinematics: {self.ik.method}"
            + (", orientation held" if spec.tool.orientation is not None or spec.torch is not None else ""),
            *([f"- Torch, relative to the seam: {spec.torch.describe()}"] if spec.torch is not None else []),
            *([f"- 5-axis task: {self.spin.describe()}"] if self.spin is not None else []),
            f"- Samples: {m.samples} over 0..{_g(float(m.t[-1]))} s ({_g(spec.sample_rate)} per second); "
            f"largest IK residual {float(self.ik.residual.max()):.3g}",
            "- Inverse dynamics: " + self.forces.method,
            "",
            "## Actuators",
            "",
            "| actuator | unit | peak abs | RMS | peak power [W] | net energy [J] | driving energy [J] |",
            "|---|---|---|---|---|---|---|",
        ]
        for j, name in enumerate(robot.actuator_names):
            lines.append(f"| {name} | {f_units[j]} | {_g(sz.peak[j])} | {_g(sz.rms[j])} | {_g(sz.peak_power[j])} "
                         f"| {_g(sz.energy[j])} | {_g(sz.positive_energy[j])} |")
        lines += ["", "## Continuity", ""]
        lines += self._continuity_lines()
        if self.process is not None:
            lines += ["", self.process.summary_markdown().rstrip()]
        lines += ["", "## Joint limits", "",
                  "| joint | range | limits | peak rate | rate limit | peak force | force limit | first violation |",
                  "|---|---|---|---|---|---|---|---|"]
        for j, lim in enumerate(self.limits.joints):
            lines.append(f"| {lim.name} | {_g(lim.q_low)}..{_g(lim.q_high)} {lim.unit} | {_g(lim.q_min)}.."
                         f"{_g(lim.q_max)} | {_g(lim.dq_peak)} {lim.unit}/s | {_g(lim.dq_max)} | "
                         f"{robot.actuator_names[j]} {_g(lim.effort_peak)} {f_units[j]} | {_g(lim.effort_max)} "
                         f"| {'-' if lim.ok else _g(lim.first_violation) + ' s'} |")
        lines += ["", "## Manipulability and singularities", ""]
        for label, man in ((f"task Jacobian of {self.ik.point.name} over the joints the IK moves", self.task),
                           (f"positional Jacobian of the tip {robot.tip_point.name} over all joints",
                            self.tip_jacobian)):
            t_w, v_w = man.worst
            runs = man.singular.intervals
            sing = ("; singular (sigma_min / sigma_max <= " + f"{man.singular.rtol:g}) at "
                    + ", ".join(f"t = {_g(a)} s" if n == 1 else f"{_g(a)}..{_g(b)} s ({n} samples)"
                                for a, b, n in runs)
                    if runs else "; never singular")
            near = man.singular.near_instants
            if near.size:
                sing += "; near-singular minima between samples at " + ", ".join(f"t = {_g(x)} s" for x in near)
            lines.append(f"- {label}: smallest manipulability {_g(v_w)} at t = {_g(t_w)} s, smallest "
                         f"sigma_min / sigma_max {_g(float(man.singular.ratio.min()))}{sing}.")
        offer = capabilities(robot)
        note = offer.notes.get("tip_singularity") if offer else None
        if note and self.tip_jacobian.singular.singular.any():
            lines.append(f"- {note}")
        lines += ["", "## Files", "",
                  "- `joints.csv`: t, joint values, rates, accelerations (units in the header)",
                  f"- `path.csv`: arc length and its rates, the seam point, the target, the tracked point "
                  f"{self.ik.point.name} and the tip {robot.tip_point.name} (position, velocity, acceleration) by "
                  f"forward kinematics, the weave offsets",
                  f"- `forces.csv`: actuator forces and torques ({', '.join(robot.actuator_names)}), powers Q dq and "
                  "their total",
                  "- `diagnostics.csv`: manipulability and sigma_min / sigma_max of both Jacobians",
                  "- `process.csv`: per cell of seam, time, travel speed, heat input and deposit per length",
                  "- `deposit_map.csv`: time density (and deposit height) over the bead, per cell along x across",
                  "- figures (PNG and SVG): `joints`, `forces`, `power`, `tip_path_3d`, `tip_path_plane` (when the "
                  "seam is planar), `diagnostics`, `process`, `deposit_map`", ""]
        return "\n".join(lines)

    def _continuity_lines(self) -> list[str]:
        c = self.continuity
        lines = [f"{len(c.events)} breakpoints checked (start, end, ramps, dwells, seam joins, weave edges); "
                 f"a step is a one-sided difference above {c.rtol:g} of the quantity's scale. Before the start "
                 "and after the end the robot is at rest.", ""]
        if c.smooth:
            lines.append("No value, rate or acceleration steps anywhere.")
        else:
            shown = [s for s in c.steps if s.kind != "weave"]
            edges = [s for s in c.steps if s.kind == "weave"]
            if shown:
                lines += ["| t [s] | breakpoint | what steps | largest step | before -> after | also |",
                          "|---|---|---|---|---|---|"]
            rows: dict[tuple, list] = {}
            for s in shown:
                rows.setdefault((s.t, s.event, s.channel, s.order), []).append(s)
            for (t, event, channel, order), items in rows.items():
                worst = max(items, key=lambda x: x.size)
                others = ", ".join(f"{x.component} {_g(x.size)} {x.unit}" for x in items if x is not worst)
                lines.append(f"| {_g(t)} | {event} | {channel}: {('value', 'rate', 'acceleration')[order]} "
                             f"| {worst.component}: {_g(worst.size)} {worst.unit} | {_g(worst.left)} -> "
                             f"{_g(worst.right)} | {others or '-'} |")
            if edges:
                groups: dict[tuple, list] = {}
                for s in edges:
                    groups.setdefault((s.channel, s.what, s.unit), []).append(s)
                lines += ["", f"At the weave's edges and blends ({len({s.t for s in edges})} instants):", ""]
                for (channel, what, unit), items in groups.items():
                    worst = max(items, key=lambda x: x.size)
                    lines.append(f"- {channel} {what}: steps at {len(items)} instants, largest {_g(worst.size)} "
                                 f"{unit} (t = {_g(worst.t)} s)")
        tips = self.advice()
        if tips:
            lines += ["", "What to do:", "", *(f"- {x}" for x in tips)]
        return lines
