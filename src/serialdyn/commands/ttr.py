"""``serialdyn ttr``: the seed paper's welding robot and case, end to end (Figs. 2-4)."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from serialdyn.cli import CommandError
from serialdyn.dynamics import JointForces, virtual_powers
from serialdyn.io.output import OutputError, check_writable, csv_bytes, output_path, write_folder
from serialdyn.jacobians import Singularities, point_jacobian_0, singularities
from serialdyn.kinematics import PointKinematics, point_kinematics
from serialdyn.motion import Motion
from serialdyn.resources import check_memory
from serialdyn.robots.ttr import (
    FORCE_NAMES,
    JOINT_NAMES,
    ParameterError,
    Span,
    TTRParameters,
    ttr_closed_form_forces,
    ttr_motion,
    ttr_robot,
)
from serialdyn.sizing import ActuatorSizing, actuator_sizing

DEFAULT_OUT = Path("out/ttr")
FORCE_UNITS = ("N", "N", "N m")
POWER_NAMES = ("p10", "p21", "p32")
CSV_COLUMNS = (
    "t", *JOINT_NAMES, *(f"d{j}" for j in JOINT_NAMES), *(f"dd{j}" for j in JOINT_NAMES),
    "xG", "yG", "zG", *FORCE_NAMES, *POWER_NAMES,
    "vxG", "vyG", "vzG", "axG", "ayG", "azG", "detJ",
)
"""Columns of ttr.csv; units in the README and in summary.md."""

CSV_UNITS = (
    "s", "m", "m", "rad", "m/s", "m/s", "rad/s", "m/s^2", "m/s^2", "rad/s^2", "m", "m", "m",
    "N", "N", "N m", "W", "W", "W", "m/s", "m/s", "m/s", "m/s^2", "m/s^2", "m/s^2", "m",
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "ttr",
        help="the seed paper's TTR welding robot: actuator forces along the weld (Figs. 2-4)",
        description="Compute the actuator forces f10, f21 and torque m32 of the TTR welding robot along "
        "the paper's elliptic seam by virtual powers (eq. 20-21), and write a table, figures and a summary.",
    )
    p.add_argument("--out", type=output_path, default=DEFAULT_OUT, metavar="DIR",
                   help=f"output folder (default {DEFAULT_OUT})")
    p.add_argument("--span", choices=[s.value for s in Span], default=Span.QUARTER.value,
                   help="quarter ellipse 0..T/4 as the paper's figures (default) or half ellipse 0..T/2")
    p.add_argument("--no-weaving", action="store_true", help="keep the electrode still (phi32 = 0)")
    p.add_argument("--samples", type=int, default=None, metavar="N",
                   help="number of time samples, ends included (default: 100 per second, 801 for the quarter)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help=f"override a parameter (SI units); names: {', '.join(TTRParameters.names())}")
    p.set_defaults(func=run)


def parse_overrides(items: list[str]) -> TTRParameters:
    """``NAME=VALUE`` strings to parameters; errors list the valid names."""
    overrides: dict[str, float] = {}
    valid = ", ".join(TTRParameters.names())
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise CommandError(f"--set {item!r}: expected NAME=VALUE with NAME one of {valid}")
        if name not in TTRParameters.names():
            raise CommandError(f"--set {item!r}: unknown parameter {name!r}; valid names: {valid}")
        try:
            overrides[name] = float(text)
        except ValueError:
            raise CommandError(f"--set {item!r}: {text!r} is not a number (SI units)") from None
    try:
        return TTRParameters().replace(**overrides)
    except ParameterError as exc:
        raise CommandError(f"--set: {exc}") from None


@dataclass(frozen=True)
class TTRCase:
    """Everything the ``ttr`` command computes for one case."""

    params: TTRParameters
    span: Span
    weaving: bool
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


def compute(params: TTRParameters, span: Span, weaving: bool, samples: int | None) -> TTRCase:
    robot = ttr_robot(params)
    motion = ttr_motion(params, span, samples, weaving)
    forces = virtual_powers(robot, motion)
    tip = point_kinematics(robot, motion, "G")
    jac = point_jacobian_0(robot, motion, "G")[:, :3]
    return TTRCase(
        params=params,
        span=span,
        weaving=weaving,
        motion=motion,
        tip=tip,
        forces=forces,
        closed_form=ttr_closed_form_forces(params, motion),
        det_j=-np.linalg.det(jac),
        singular=singularities(jac, motion.t),
        sizing=actuator_sizing(forces, motion),
    )


def table(case: TTRCase) -> np.ndarray:
    m = case.motion
    return np.column_stack([
        m.t, m.q, m.dq, m.ddq, case.tip.position_0, case.forces.Q, case.sizing.power,
        case.tip.velocity_0, case.tip.acceleration_0, case.det_j,
    ])


def _intervals(s: Singularities) -> list[str]:
    return [f"t = {a:g} s" if count == 1 else f"{a:g} s <= t <= {b:g} s ({count} samples)"
            for a, b, count in s.intervals]


def summary_markdown(case: TTRCase) -> str:
    p, m, sz = case.params, case.motion, case.sizing
    weave = (f"weaving phi32 = phi32* (1 - cos 2 pi nu t), phi32* = {p.phi_star:g} rad, nu = {p.nu:g} 1/s"
             if case.weaving else "no weaving (phi32 = 0, automatic welding)")
    lines = [
        "# TTR welding robot: actuator forces along the weld",
        "",
        f"Seam: {case.span.value} ellipse (eq. 8-9), 0 <= t <= {m.t[-1]:g} s, {m.samples} samples; {weave}.",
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
    for j, name in enumerate(FORCE_NAMES):
        lines.append(
            f"| {name} | {FORCE_UNITS[j]} | {sz.peak[j]:.6g} | {sz.rms[j]:.6g} | {sz.peak_power[j]:.6g} "
            f"| {sz.energy[j]:.6g} | {sz.positive_energy[j]:.6g} |"
        )
    lines += ["", "## Singular instants", ""]
    lines.append(
        f"The positional Jacobian of the tip G is singular where det J = -l3 sin phi32 = 0 (erratum 4: "
        f"the arm hangs vertically and lambda10 and phi32 move G the same way). Samples with "
        f"sigma_min / sigma_max <= {case.singular.rtol:g}:"
    )
    lines.append("")
    found = _intervals(case.singular)
    lines += [f"- {x}" for x in found] or ["- none"]
    near = case.singular.near_instants
    if near.size:
        lines += ["", "Near-singular minima between samples: " + ", ".join(f"t = {x:g} s" for x in near)]
    rel = case.closed_form_rel_error
    lines += [
        "",
        "## Check against the closed form",
        "",
        "Largest difference between the recursion and eq. (20)-(21) expanded by hand, relative to the "
        "largest value of each actuator:",
        "",
        "| actuator | relative difference |",
        "|---|---|",
        *(f"| {name} | {rel[j]:.3e} |" for j, name in enumerate(FORCE_NAMES)),
        "",
        "## Files",
        "",
        "`ttr.csv` columns and units: " + ", ".join(f"{c} [{u}]" for c, u in zip(CSV_COLUMNS, CSV_UNITS, strict=True))
        + ". `detJ` is the paper's det[J] (eq. 16).",
        "",
    ]
    return "\n".join(lines)


def render(case: TTRCase) -> dict[str, bytes]:
    """All output files, in memory."""
    from serialdyn.charts import joint_force_chart, joint_forces_chart, render_charts

    files = {"ttr.csv": csv_bytes(CSV_COLUMNS, table(case)), "summary.md": summary_markdown(case).encode()}
    titles = ("Force f10 of the first actuator (Fig. 2)", "Force f21 of the second actuator (Fig. 3)",
              "Torque m32 of the third actuator (Fig. 4)")
    charts = {"forces": joint_forces_chart(case.forces, FORCE_NAMES, FORCE_UNITS,
                                           "TTR robot: actuator forces along the weld")}
    charts.update({name: joint_force_chart(case.forces, j, name, FORCE_UNITS[j], titles[j])
                   for j, name in enumerate(FORCE_NAMES)})
    files.update(render_charts(charts))
    return files


def run(args: argparse.Namespace) -> int:
    params = parse_overrides(args.set)
    if args.samples is not None and args.samples < 1:
        raise CommandError(f"--samples: expected a whole number >= 1, got {args.samples}")
    if args.samples is not None:
        check_memory(args.samples, len(JOINT_NAMES), "--samples")
    try:
        check_writable(args.out)
    except OutputError as exc:
        raise CommandError(str(exc)) from None
    case = compute(params, Span(args.span), not args.no_weaving, args.samples)
    try:
        written = write_folder(args.out, render(case))
    except OutputError as exc:
        raise CommandError(str(exc)) from None
    sz = case.sizing
    for j, name in enumerate(FORCE_NAMES):
        print(f"{name}: peak {sz.peak[j]:.4g} {FORCE_UNITS[j]}, rms {sz.rms[j]:.4g} {FORCE_UNITS[j]}, "
              f"energy {sz.energy[j]:.4g} J")
    print(f"wrote {len(written)} files to {args.out}")
    return 0
