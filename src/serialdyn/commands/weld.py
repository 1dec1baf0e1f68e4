"""``serialdyn weld``: follow a seam with any robot, weaving, and size its actuators.

The seam, time law, weave and tool come from a seam file (``docs/welding.md``), the weave and the
speed may be changed on the command line. The command solves the inverse kinematics (the closed
form of eq. 9 for the TTR robot, numerical for any other), the actuator forces by inverse dynamics
(eq. 20-21), and the diagnostics, then writes tables, figures and a summary into the output folder,
all at once: a failure (an unreachable point, a joint limit, a singularity) writes nothing.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from serialdyn.cli import CommandError
from serialdyn.commands._robot import add_robot_arguments, robot_from_args
from serialdyn.diagnostics import (
    Channel,
    Continuity,
    LimitReport,
    Manipulability,
    continuity,
    joint_limits,
    manipulability,
    weld_events,
)
from serialdyn.dynamics import METHODS, JointForces, Method, inverse_dynamics
from serialdyn.ik import (
    IKError,
    IKSolution,
    NumericalIK,
    PointTarget,
    add_joint_weave,
    check_limits,
    resolve_point,
    task_jacobian,
    ttr_geometry,
    ttr_inverse_kinematics,
)
from serialdyn.io import DescriptionError, load_robot
from serialdyn.io.output import OutputError, check_writable, csv_bytes, output_path, write_folder
from serialdyn.jacobians import point_jacobian_0
from serialdyn.kinematics import PointKinematics, point_kinematics
from serialdyn.model import BodyPoint, JointType, ModelError, Robot
from serialdyn.motion.core import Motion
from serialdyn.motion.seamfile import SeamFileError, WeldSpec, load_weld
from serialdyn.motion.seams import plane_of
from serialdyn.motion.timelaws import Ramp, TravelLaw, sample_times
from serialdyn.motion.weaving import Pattern, WeaveError, WeaveMode, WeldPath, weld_path
from serialdyn.sizing import ActuatorSizing, actuator_sizing

DEFAULT_OUT = Path("out/weld")
TTR_POINT = "O3"
"""The TTR robot's seam is the path of O3 (eq. 8-9); the electrode tip G weaves with phi32."""

TCP = "TCP"
"""Name of the tool centre point: the tracked point moved by the seam file's tool ``offset``."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "weld",
        help="follow a seam with any robot, with weaving: joint motion, actuator forces, diagnostics",
        description="Follow the seam of a seam file (docs/welding.md) with ROBOT, weaving as the file or "
        "the options say; solve the inverse kinematics (closed form, eq. 9, for ttr; numerical otherwise) "
        "and the actuator forces (eq. 20-21), and write tables, figures and a summary with diagnostics.",
    )
    add_robot_arguments(p)
    p.add_argument("--seam", type=Path, required=True, metavar="SEAM.toml", help="the seam file")
    p.add_argument("--out", type=output_path, default=DEFAULT_OUT, metavar="DIR",
                   help=f"output folder (default {DEFAULT_OUT})")
    w = p.add_argument_group("weaving (replaces the seam file's [weave] values)")
    w.add_argument("--weave", choices=[*(x.value for x in Pattern), "none"], metavar="PATTERN",
                   help="pattern: " + ", ".join(x.value for x in Pattern) + ", or none")
    size = w.add_mutually_exclusive_group()
    size.add_argument("--width", type=float, help="edge-to-edge width (m, or rad on a revolute joint)")
    size.add_argument("--amplitude", type=float, help="half the width; for raised-cosine the paper's phi*")
    rate = w.add_mutually_exclusive_group()
    rate.add_argument("--frequency", type=float, help="cycles per second")
    rate.add_argument("--cycle", type=float, help="m of seam per cycle")
    w.add_argument("--dwell", type=float, help="time at each edge, s")
    w.add_argument("--smoothing", type=float, help="zigzag/trapezoidal: blended fraction of each transfer (0-0.5)")
    w.add_argument("--ramp-in", type=float, help="time to grow the amplitude from 0 (starts the weave from rest), s")
    w.add_argument("--ramp-out", type=float, help="time to bring the amplitude back to 0, s")
    how = w.add_mutually_exclusive_group()
    how.add_argument("--weave-joint", metavar="J", help="weave on joint J (name or 1-based index)")
    how.add_argument("--weave-geometric", action="store_true", help="weave the tool point across the seam")
    m = p.add_argument_group("travel and sampling (replace the seam file's [time] values)")
    m.add_argument("--speed", type=float, help="travel speed, m/s")
    m.add_argument("--ramp-time", type=float, help="time to reach the speed and to stop, s")
    m.add_argument("--rate", type=float, help="samples per second")
    k = p.add_argument_group("tool and inverse kinematics")
    k.add_argument("--point", help="the point that follows the seam: a robot point or O<k> (default: O3 for "
                                   "ttr, the robot's tip otherwise)")
    k.add_argument("--initial", metavar="Q1,Q2,...", help="joint values where the IK search starts (m, rad)")
    k.add_argument("--ik", choices=("auto", "closed-form", "numerical"), default="auto",
                   help="closed form (ttr only, eq. 9) or numerical; auto takes the closed form where it applies")
    p.add_argument("--method", choices=[x.value for x in METHODS], default=Method.VIRTUAL_POWERS.value,
                   help="inverse-dynamics method (default: virtual powers, eq. 20-21)")
    p.add_argument("--no-figures", action="store_true", help="write the tables and the summary only")
    p.set_defaults(func=run)


# -- robots -------------------------------------------------------------------------------------------

def _robot(spec: Robot | str) -> Robot:
    if isinstance(spec, Robot):
        return spec
    try:
        return load_robot(spec)
    except (DescriptionError, ModelError, OSError) as exc:
        raise CommandError(str(exc)) from None


def joint_index(robot: Robot, joint) -> int:
    """A joint by name or 1-based index."""
    if isinstance(joint, str) and joint in robot.joint_names:
        return robot.joint_names.index(joint)
    try:
        k = int(joint)
    except (TypeError, ValueError):
        k = None
    if k is not None and not isinstance(joint, bool) and 1 <= k <= robot.n and str(joint).strip() == str(k):
        return k - 1
    raise CommandError(f"weave joint {joint!r}: expected one of {', '.join(robot.joint_names)} or 1..{robot.n}")


def joint_units(robot: Robot) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """Units of the joint variables and of the generalised forces."""
    q = tuple("m" if b.joint is JointType.PRISMATIC else "rad" for b in robot.bodies)
    f = tuple("N" if b.joint is JointType.PRISMATIC else "N m" for b in robot.bodies)
    return q, f


# -- the computation ----------------------------------------------------------------------------------

@dataclass(frozen=True)
class WeldRun:
    """Everything ``serialdyn weld`` computes for one weld."""

    robot: Robot
    ttr: bool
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


def tool_point(robot: Robot, spec: WeldSpec, point: str | None, ttr: bool) -> BodyPoint:
    """The point that follows the seam: ``point`` (the option), the seam file's, or the default (O3 for
    the TTR robot, the robot's tip otherwise), moved by the seam file's tool ``offset``."""
    name = point or spec.tool.point or (TTR_POINT if ttr else None)
    try:
        base = resolve_point(robot, name)
    except ValueError as exc:
        raise CommandError(str(exc)) from None
    if not np.any(spec.tool.offset):
        return base
    return BodyPoint(TCP, base.body, base.position + spec.tool.offset)


def _solver(robot: Robot, spec: WeldSpec, pt: BodyPoint, ik: str, ttr):
    """``(solve(target) -> IKSolution, at(target, guess) -> Motion)`` for this robot and tool."""
    orientation = spec.tool.orientation is not None
    closed = ttr is not None and pt.body == 2 and not np.any(pt.position) and not orientation and ik != "numerical"
    if ik == "closed-form" and not closed:
        raise CommandError("--ik closed-form: the closed form (eq. 9) is for the TTR robot following O3 "
                           "without a held orientation")
    if closed:
        def at(target: PointTarget, guess: np.ndarray) -> Motion:
            return ttr_inverse_kinematics(ttr, target, robot).motion

        return (lambda target: ttr_inverse_kinematics(ttr, target, robot)), at
    try:
        solver = NumericalIK(robot, pt, initial=spec.tool.initial, orientation=orientation)
    except ValueError as exc:
        raise CommandError(str(exc)) from None
    return solver.solve, solver.at


def compute(robot: Robot | str, spec: WeldSpec, point: str | None = None, ik: str = "auto",
            method: Method | str = Method.VIRTUAL_POWERS) -> WeldRun:
    """Solve a weld for ``robot`` (a Robot, or a description for ``serialdyn.io.load_robot``); raises
    :class:`IKError` where the robot cannot follow it."""
    robot = _robot(robot)
    ttr = ttr_geometry(robot)
    weave = spec.weave
    j_weave = None
    if weave is not None and weave.mode is WeaveMode.JOINT:
        try:
            j_weave = joint_index(robot, weave.joint)
        except CommandError as exc:
            raise CommandError(f"{spec.locations.get('weave.joint', spec.source)}: {exc}") from None
    initial = spec.tool.initial
    if initial is not None and len(initial) != robot.n:
        raise CommandError(f"{spec.locations.get('tool.initial', spec.source)}: expected {robot.n} joint values "
                           f"({', '.join(robot.joint_names)}), got {len(initial)}")
    t = sample_times(spec.law.duration, spec.sample_rate, joints=robot.n)
    mode = weave.mode if weave is not None else WeaveMode.GEOMETRIC

    def path_at(times: np.ndarray, side: str = "right") -> WeldPath:
        try:
            return weld_path(spec.seam, spec.law, times, weave.weave if weave else None, mode, spec.tool.z_axis,
                             side)
        except WeaveError as exc:
            raise CommandError(f"{spec.source}: {exc}") from None

    path = path_at(t)
    pt = tool_point(robot, spec, point, ttr is not None)
    solve, at = _solver(robot, spec, pt, ik, ttr)
    orientation = spec.tool.orientation

    def target_of(p: WeldPath) -> PointTarget:
        return PointTarget(p.t, p.tool.position, p.tool.velocity, p.tool.acceleration, orientation)

    target = target_of(path)
    solution = solve(target)
    motion = solution.motion if j_weave is None else add_joint_weave(solution.motion, j_weave, path.joint_weave)
    check_limits(robot, motion, target.position)
    forces = inverse_dynamics(robot, motion, method)
    tracked = point_kinematics(robot, motion, solution.point)
    tip = point_kinematics(robot, motion)

    events = weld_events(spec.seam, spec.law, weave.weave if weave else None)
    cont = _continuity(robot, events, solution.motion, motion, forces, path, path_at, target_of, at, j_weave, method)
    jac = task_jacobian(robot, solution.point, motion.q, solution.active, orientation is not None)
    return WeldRun(
        robot=robot, ttr=ttr is not None, spec=spec, path=path, ik=solution, weave_joint=j_weave, motion=motion,
        tracked=tracked, tip=tip, forces=forces, sizing=actuator_sizing(forces, motion), continuity=cont,
        limits=joint_limits(robot, motion, forces.Q), task=manipulability(jac, t),
        tip_jacobian=manipulability(point_jacobian_0(robot, motion)[:, :3], t),
    )


def _continuity(robot, events, base, motion, forces, path, path_at, target_of, at, j_weave, method) -> Continuity:
    """One-sided limits at every event of the tool path, the weave, the joints and the forces.

    ``base`` is the IK's motion (before a joint weave is added), from which Newton starts at each event.
    """
    te = np.array([e.t for e in events])
    i = np.clip(np.searchsorted(base.t, te), 0, base.samples - 1)
    dt = (te - base.t[i])[:, None]
    guess = base.q[i] + base.dq[i] * dt + 0.5 * base.ddq[i] * dt**2
    sides = {}
    for side in ("left", "right"):
        p = path_at(te, side)
        state = at(target_of(p), guess)
        weave = p.joint_weave if p.joint_weave is not None else p.across
        if j_weave is not None:
            state = add_joint_weave(state, j_weave, p.joint_weave)
        sides[side] = (p, state, weave)
    (pl, ml, wl), (pr, mr, wr) = sides["left"], sides["right"]
    tool_l = [pl.tool.position.copy(), pl.tool.velocity.copy(), pl.tool.acceleration.copy()]
    tool_r = [pr.tool.position.copy(), pr.tool.velocity.copy(), pr.tool.acceleration.copy()]
    seam_l = [pl.seam.position.copy(), pl.seam.velocity.copy(), pl.seam.acceleration.copy()]
    seam_r = [pr.seam.position.copy(), pr.seam.velocity.copy(), pr.seam.acceleration.copy()]
    joint_l = [ml.q.copy(), ml.dq.copy(), ml.ddq.copy()]
    joint_r = [mr.q.copy(), mr.dq.copy(), mr.ddq.copy()]
    weave_l = [wl.value.copy(), wl.rate.copy(), wl.acceleration.copy()]
    weave_r = [wr.value.copy(), wr.rate.copy(), wr.acceleration.copy()]
    # Before the start and after the end the robot is at rest where the weld begins and ends.
    for e, ev in enumerate(events):
        for kind, rest, moving in (("start", (tool_l, seam_l, joint_l, weave_l), (tool_r, seam_r, joint_r, weave_r)),
                                   ("end", (tool_r, seam_r, joint_r, weave_r), (tool_l, seam_l, joint_l, weave_l))):
            if ev.kind == kind:
                for r, mv in zip(rest, moving, strict=True):
                    r[0][e] = mv[0][e]
                    r[1][e] = 0.0
                    r[2][e] = 0.0
    fl = inverse_dynamics(robot, Motion(te, *joint_l), method).Q
    fr = inverse_dynamics(robot, Motion(te, *joint_r), method).Q
    q_units, f_units = joint_units(robot)
    names = robot.joint_names
    xyz = ("x", "y", "z")

    def scale(arrays) -> tuple[np.ndarray, ...]:
        return tuple(np.abs(a).max(axis=0) for a in arrays)

    weave_unit = "m" if j_weave is None else q_units[j_weave]
    weave_all = path.joint_weave if path.joint_weave is not None else path.across
    channels = [
        Channel("tool point", xyz, (("m",) * 3, ("m/s",) * 3, ("m/s^2",) * 3), tuple(tool_l), tuple(tool_r),
                scale((path.tool.position, path.tool.velocity, path.tool.acceleration))),
        Channel("seam point", xyz, (("m",) * 3, ("m/s",) * 3, ("m/s^2",) * 3), tuple(seam_l), tuple(seam_r),
                scale((path.seam.position, path.seam.velocity, path.seam.acceleration))),
        Channel("joints", names, (q_units, tuple(f"{u}/s" for u in q_units), tuple(f"{u}/s^2" for u in q_units)),
                tuple(joint_l), tuple(joint_r), scale((motion.q, motion.dq, motion.ddq))),
        Channel("forces", names, (f_units,), (fl,), (fr,), (np.abs(forces.Q).max(axis=0),)),
        Channel("weave", ("weave",), ((weave_unit,), (f"{weave_unit}/s",), (f"{weave_unit}/s^2",)),
                tuple(a[:, None] for a in weave_l), tuple(a[:, None] for a in weave_r),
                tuple(np.atleast_1d(np.abs(a).max()) for a in (weave_all.value, weave_all.rate,
                                                               weave_all.acceleration))),
    ]
    return continuity(events, channels)


# -- outputs ------------------------------------------------------------------------------------------

def tables(run: WeldRun) -> dict[str, bytes]:
    m, names = run.motion, run.robot.joint_names
    q_units, f_units = joint_units(run.robot)
    joints_cols = ["t [s]", *(f"{n} [{u}]" for n, u in zip(names, q_units, strict=True)),
                   *(f"d{n} [{u}/s]" for n, u in zip(names, q_units, strict=True)),
                   *(f"dd{n} [{u}/s^2]" for n, u in zip(names, q_units, strict=True))]
    p = run.path
    pt, tp = run.ik.point.name, run.robot.tip_point.name
    path_cols = ["t [s]", "s [m]", "ds [m/s]", "dds [m/s^2]", "seam_x [m]", "seam_y [m]", "seam_z [m]",
                 "target_x [m]", "target_y [m]", "target_z [m]",
                 f"{pt}_x [m]", f"{pt}_y [m]", f"{pt}_z [m]", f"{tp}_x [m]", f"{tp}_y [m]", f"{tp}_z [m]",
                 f"v{tp}_x [m/s]", f"v{tp}_y [m/s]", f"v{tp}_z [m/s]",
                 f"a{tp}_x [m/s^2]", f"a{tp}_y [m/s^2]", f"a{tp}_z [m/s^2]",
                 "weave_along [m]", "weave_across [m]"]
    path_data = np.column_stack([m.t, p.travel.value, p.travel.rate, p.travel.acceleration, p.seam.position,
                                 p.tool.position, run.tracked.position_0, run.tip.position_0, run.tip.velocity_0,
                                 run.tip.acceleration_0, p.along.value, p.across.value])
    force_cols = ["t [s]", *(f"{n} [{u}]" for n, u in zip(names, f_units, strict=True)),
                  *(f"P_{n} [W]" for n in names), "P_total [W]"]
    power = run.sizing.power
    diag_cols = ["t [s]", "task_manipulability", "task_sigma_ratio", "tip_manipulability", "tip_sigma_ratio"]
    diag = np.column_stack([m.t, run.task.value, run.task.singular.ratio, run.tip_jacobian.value,
                            run.tip_jacobian.singular.ratio])
    return {
        "joints.csv": csv_bytes(joints_cols, np.column_stack([m.t, m.q, m.dq, m.ddq])),
        "path.csv": csv_bytes(path_cols, path_data),
        "forces.csv": csv_bytes(force_cols, np.column_stack([m.t, run.forces.Q, power, power.sum(axis=1)])),
        "diagnostics.csv": csv_bytes(diag_cols, diag),
    }


def _g(x: float) -> str:
    return f"{x:.6g}"


def _weave_unit(run: WeldRun) -> str:
    if run.weave_joint is None:
        return "m"
    return joint_units(run.robot)[0][run.weave_joint]


def advice(run: WeldRun) -> list[str]:
    """What to change to remove the steps found, in words."""
    c, spec, out = run.continuity, run.spec, []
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


def summary_markdown(run: WeldRun) -> str:
    spec, m, sz, robot = run.spec, run.motion, run.sizing, run.robot
    _, f_units = joint_units(robot)
    weave = spec.weave
    if weave is None:
        weave_text = "none"
    else:
        where = (f"on joint {robot.joint_names[run.weave_joint]}" if run.weave_joint is not None
                 else "geometric (weave frame: x along the seam, y = x cross z_tool, z_tool = "
                      f"[{', '.join(_g(x) for x in spec.tool.z_axis)}])")
        weave_text = f"{weave.weave.describe(_weave_unit(run))}; {where}"
    lines = [
        f"# Weld{': ' + spec.title if spec.title else ''}",
        "",
        f"- Robot: `{robot.name}` ({robot.n} joints: {', '.join(robot.joint_names)})",
        f"- Seam file: `{spec.source}`",
        f"- Seam: {spec.seam.describe()}",
        f"- Time law: {spec.law.describe()}",
        f"- Weave: {weave_text}",
        f"- Tracked point: {run.ik.point.name}; inverse kinematics: {run.ik.method}"
        + (", orientation held" if spec.tool.orientation is not None else ""),
        f"- Samples: {m.samples} over 0..{_g(float(m.t[-1]))} s ({_g(spec.sample_rate)} per second); "
        f"largest IK residual {float(run.ik.residual.max()):.3g}",
        "- Inverse dynamics: " + run.forces.method,
        "",
        "## Actuators",
        "",
        "| joint | unit | peak abs | RMS | peak power [W] | net energy [J] | driving energy [J] |",
        "|---|---|---|---|---|---|---|",
    ]
    for j, name in enumerate(robot.joint_names):
        lines.append(f"| {name} | {f_units[j]} | {_g(sz.peak[j])} | {_g(sz.rms[j])} | {_g(sz.peak_power[j])} "
                     f"| {_g(sz.energy[j])} | {_g(sz.positive_energy[j])} |")
    lines += ["", "## Continuity", ""]
    c = run.continuity
    lines.append(f"{len(c.events)} breakpoints checked (start, end, ramps, dwells, seam joins, weave edges); "
                 f"a step is a one-sided difference above {c.rtol:g} of the quantity's scale. Before the start "
                 "and after the end the robot is at rest.")
    lines.append("")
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
                lines.append(f"- {channel} {what}: steps at {len(items)} instants, largest {_g(worst.size)} {unit} "
                             f"(t = {_g(worst.t)} s)")
    tips = advice(run)
    if tips:
        lines += ["", "What to do:", "", *(f"- {x}" for x in tips)]
    lines += ["", "## Joint limits", "",
              "| joint | range | limits | peak rate | rate limit | peak force | force limit | first violation |",
              "|---|---|---|---|---|---|---|---|"]
    for j, lim in enumerate(run.limits.joints):
        lines.append(f"| {lim.name} | {_g(lim.q_low)}..{_g(lim.q_high)} {lim.unit} | {_g(lim.q_min)}..{_g(lim.q_max)} "
                     f"| {_g(lim.dq_peak)} {lim.unit}/s | {_g(lim.dq_max)} | {_g(lim.effort_peak)} {f_units[j]} "
                     f"| {_g(lim.effort_max)} | {'-' if lim.ok else _g(lim.first_violation) + ' s'} |")
    lines += ["", "## Manipulability and singularities", ""]
    for label, man in ((f"task Jacobian of {run.ik.point.name} over the joints the IK moves", run.task),
                       (f"positional Jacobian of the tip {robot.tip_point.name} over all joints", run.tip_jacobian)):
        t_w, v_w = man.worst
        runs = man.singular.intervals
        sing = ("; singular (sigma_min / sigma_max <= " + f"{man.singular.rtol:g}) at "
                + ", ".join(f"t = {_g(a)} s" if n == 1 else f"{_g(a)}..{_g(b)} s ({n} samples)" for a, b, n in runs)
                if runs else "; never singular")
        near = man.singular.near_instants
        if near.size:
            sing += "; near-singular minima between samples at " + ", ".join(f"t = {_g(x)} s" for x in near)
        lines.append(f"- {label}: smallest manipulability {_g(v_w)} at t = {_g(t_w)} s, smallest "
                     f"sigma_min / sigma_max {_g(float(man.singular.ratio.min()))}{sing}.")
    if run.ttr and run.tip_jacobian.singular.singular.any():
        lines.append("- For the TTR robot det J = -l3 sin phi32 (erratum 4 of the paper): the tip's Jacobian is "
                     "singular wherever the arm hangs vertically (phi32 = 0), as the paper's weave does at the "
                     "start of every cycle; the closed-form IK follows O3 and is not affected.")
    lines += ["", "## Files", "",
              "- `joints.csv`: t, joint values, rates, accelerations (units in the header)",
              f"- `path.csv`: arc length and its rates, the seam point, the target, the tracked point "
              f"{run.ik.point.name} and the tip {robot.tip_point.name} (position, velocity, acceleration) by forward "
              f"kinematics, the weave offsets",
              "- `forces.csv`: actuator forces and torques, powers Q dq and their total",
              "- `diagnostics.csv`: manipulability and sigma_min / sigma_max of both Jacobians",
              "- figures (PNG and SVG): `joints`, `forces`, `power`, `tip_path_3d`, `tip_path_plane` (when the seam "
              "is planar), `diagnostics`", ""]
    return "\n".join(lines)


def figures(run: WeldRun) -> dict[str, bytes]:
    from serialdyn import weldplots as wp
    from serialdyn.plots import render_figures

    m, robot = run.motion, run.robot
    q_units, f_units = joint_units(robot)
    times = [e.t for e in run.continuity.events if e.kind != "weave"]
    seam = run.spec.seam
    s = np.linspace(0.0, seam.length, 400)
    seam_pts = seam.at_arc_length(s).position
    curves = [("seam", seam_pts), ("target", run.path.tool.position),
              (f"tracked point {run.ik.point.name}", run.tracked.position_0)]
    if robot.tip_point.name != run.ik.point.name:
        curves.append((_tip_label(robot), run.tip.position_0))
    figs = {
        "joints": (wp.joint_motion_figure, (m.t, m.q, m.dq, m.ddq, robot.joint_names, q_units,
                                            "joint motion", times)),
        "forces": (wp.forces_figure, (m.t, run.forces.Q, robot.joint_names, f_units, "actuator forces", times)),
        "power": (wp.power_figure, (m.t, run.sizing.power, robot.joint_names, "actuator powers Q dq")),
        "tip_path_3d": (wp.tip_path_3d_figure, (curves,)),
        "diagnostics": (wp.diagnostics_figure, (
            m.t, [(f"task ({run.ik.point.name})", run.task.value, run.task.singular.ratio),
                  (f"{_tip_label(robot)} (all joints)", run.tip_jacobian.value,
                   run.tip_jacobian.singular.ratio)],
            run.task.singular.rtol, [(x.t, x.event) for x in run.continuity.steps if x.kind != "weave"],
            "manipulability and singularities")),
    }
    plane = plane_of(seam_pts)
    if plane is not None:
        figs["tip_path_plane"] = (wp.tip_path_plane_figure, (plane, curves))
    out = render_figures(figs)
    return out


def render(run: WeldRun, with_figures: bool = True) -> dict[str, bytes]:
    """All output files, in memory."""
    files = {**tables(run), "summary.md": summary_markdown(run).encode()}
    if with_figures:
        files.update(figures(run))
    return files


# -- the command --------------------------------------------------------------------------------------

def overrides(args: argparse.Namespace) -> dict[str, dict]:
    """Command-line values that replace the seam file's, as :func:`parse_weld` takes them."""
    weave: dict = {}
    if args.weave is not None:
        weave["pattern"] = (args.weave, "--weave")
    for key, opt, other in (("width", "--width", "amplitude"), ("amplitude", "--amplitude", "width"),
                            ("frequency", "--frequency", "cycle"), ("cycle", "--cycle", "frequency")):
        value = getattr(args, key)
        if value is not None:
            weave[key] = (value, opt)
            weave[other] = (None, opt)
    for key, opt in (("dwell", "--dwell"), ("smoothing", "--smoothing"), ("ramp_in", "--ramp-in"),
                     ("ramp_out", "--ramp-out")):
        value = getattr(args, key)
        if value is not None:
            weave[key] = (value, opt)
    if args.weave_joint is not None:
        weave["mode"] = ("joint", "--weave-joint")
        weave["joint"] = (args.weave_joint, "--weave-joint")
    if args.weave_geometric:
        weave["mode"] = ("geometric", "--weave-geometric")
        weave["joint"] = (None, "--weave-geometric")
    time: dict = {}
    for key, opt in (("speed", "--speed"), ("ramp_time", "--ramp-time"), ("sample_rate", "--rate")):
        value = getattr(args, key.replace("sample_rate", "rate"))
        if value is not None:
            time[key] = (value, opt)
    if args.ramp_time is not None:
        time["acceleration"] = (None, "--ramp-time")
    tool: dict = {}
    if args.initial is not None:
        try:
            tool["initial"] = ([float(x) for x in args.initial.split(",")], "--initial")
        except ValueError:
            raise CommandError(f"--initial {args.initial!r}: expected joint values separated by commas") from None
    return {"weave": weave, "time": time, "tool": tool}


def run(args: argparse.Namespace) -> int:
    robot = robot_from_args(args)
    try:
        check_writable(args.out)
    except OutputError as exc:
        raise CommandError(str(exc)) from None
    try:
        spec = load_weld(args.seam, overrides(args))
    except SeamFileError as exc:
        raise CommandError(str(exc)) from None
    try:
        result = compute(robot, spec, args.point, args.ik, args.method)
    except IKError as exc:
        done = f"; solved up to t = {exc.partial.motion.t[-1]:.6g} s" if exc.partial is not None else ""
        raise CommandError(f"{exc}{done}. Nothing was written to {args.out}.") from None
    try:
        written = write_folder(args.out, render(result, not args.no_figures))
    except OutputError as exc:
        raise CommandError(str(exc)) from None
    sz = result.sizing
    _, f_units = joint_units(result.robot)
    for j, name in enumerate(result.robot.joint_names):
        print(f"{name}: peak {sz.peak[j]:.4g} {f_units[j]}, rms {sz.rms[j]:.4g} {f_units[j]}, "
              f"driving energy {sz.positive_energy[j]:.4g} J")
    steps = [s for s in result.continuity.steps if s.channel == "forces"]
    if steps:
        worst = max(steps, key=lambda s: s.relative)
        print(f"continuity: forces step at {len({s.t for s in steps})} instants (largest: {worst.what} by "
              f"{worst.size:.4g} {worst.unit} at t = {worst.t:g} s, {worst.event}); see summary.md")
    print(f"wrote {len(written)} files to {args.out}")
    return 0


def _tip_label(robot) -> str:
    name = robot.tip_point.name
    return "tip" if name == "tip" else f"tip {name}"
