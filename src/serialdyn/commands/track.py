"""``serialdyn track``: a weld tracked in closed loop (``docs/control.md``).

Parses the options into a :class:`serialdyn.control.Scenario`, calls
:func:`serialdyn.control.track`, and writes its result (``track.csv``, ``summary.md``, figures,
with ``--html`` the report) into the output folder all at once.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from serialdyn.cli import CommandError
from serialdyn.commands._robot import add_robot_arguments, robot_from_args
from serialdyn.figures.options import add_formats_argument
from serialdyn.report.options import add_html_argument

DEFAULT_OUT = Path("out/track")


def register(sub: argparse._SubParsersAction) -> None:
    from serialdyn.control.controllers import ControllerKind
    from serialdyn.control.scenario import Integrator

    p = sub.add_parser(
        "track",
        help="track a weld in closed loop: controller with the model inside, seam sensor, disturbances",
        description="Follow the seam of a seam file with ROBOT in closed loop: the true robot may differ from "
        "the model, the real seam from the programmed one; a controller (computed torque with serialdyn's "
        "inverse model, PD + gravity, or PID) and a seam-correction loop keep the tool on the real seam. "
        "Default scenario: a 2 mm sideways seam shift at mid-weld, a true robot 10 %% heavier, computed torque at "
        "1 kHz. Writes track.csv, summary.md and figures (and report.html with --html).",
    )
    add_robot_arguments(p)
    p.add_argument("--seam", type=Path, required=True, metavar="SEAM.toml", help="the seam file (docs/welding.md)")
    p.add_argument("--scenario", type=Path, metavar="FILE.toml",
                   help="disturbances, sensors, controller and plant (docs/control.md), a file or the name of a "
                        "shipped scenario (ttr_disturbed); options below override it")
    p.add_argument("--controller", choices=[k.value for k in ControllerKind], help="joint controller")
    p.add_argument("--rate", type=float, metavar="HZ", help="control rate (default 1000)")
    p.add_argument("--wn", type=float, metavar="RAD_S", help="designed natural frequency of the joint loop")
    p.add_argument("--zeta", type=float, help="designed damping ratio of the joint loop")
    p.add_argument("--shift", type=float, metavar="MM", help="sideways seam step, mm (replaces the deviations)")
    p.add_argument("--shift-at", type=float, metavar="S", help="when the seam steps, s (default: mid-weld)")
    p.add_argument("--mass-mismatch", type=float, metavar="FRACTION", help="true masses over the model's, minus 1")
    p.add_argument("--no-correction", action="store_true", help="switch the seam-correction loop off")
    p.add_argument("--seed", type=int, help="seed of the sensors' noise")
    p.add_argument("--integrator", choices=[k.value for k in Integrator],
                   help="the plant's integrator: fixed-step rk4 (compiled) or a solve_ivp method")
    p.add_argument("--substeps", type=int, metavar="K", help="rk4 steps per control period")
    p.add_argument("--point", help="the tracked point (default: the seam file's; O3 for ttr; the tip otherwise)")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, metavar="DIR",
                   help=f"output folder (default {DEFAULT_OUT})")
    p.add_argument("--no-figures", action="store_true", help="write the table and the summary only")
    add_formats_argument(p)
    add_html_argument(p)
    p.set_defaults(func=run)


def scenario_from_args(args: argparse.Namespace):
    """The scenario file (or the default) with the options applied."""
    from serialdyn.control import DEFAULT, Deviation, Mismatch, SeamCorrection, load_scenario
    from serialdyn.io.errors import DescriptionError

    try:
        sc = load_scenario(args.scenario) if args.scenario is not None else DEFAULT
    except DescriptionError as exc:
        raise CommandError(str(exc)) from None
    try:
        ctrl = {k: v for k, v in (("kind", args.controller), ("rate", args.rate), ("wn", args.wn),
                                  ("zeta", args.zeta)) if v is not None}
        if ctrl:
            sc = sc.replace(controller=dataclasses.replace(sc.controller, **ctrl))
        if args.shift is not None or args.shift_at is not None:
            amplitude = 2.0 if args.shift is None else args.shift
            sc = sc.replace(deviations=(Deviation("step", amplitude * 1e-3, args.shift_at),))
        if args.mass_mismatch is not None:
            sc = sc.replace(mismatch=dataclasses.replace(sc.mismatch, mass=args.mass_mismatch) if sc.mismatch
                            else Mismatch(mass=args.mass_mismatch))
        if args.no_correction:
            sc = sc.replace(correction=SeamCorrection(0.0, sc.correction.rate_limit))
        for key in ("seed", "integrator", "substeps"):
            if getattr(args, key) is not None:
                sc = sc.replace(**{key: getattr(args, key)})
    except ValueError as exc:
        raise CommandError(str(exc)) from None
    return sc


def run(args: argparse.Namespace) -> int:
    from serialdyn.control import TrackError, track
    from serialdyn.io.errors import DescriptionError
    from serialdyn.io.output import OutputError, check_writable, write_folder
    from serialdyn.motion.seamfile import SeamFileError

    robot = robot_from_args(args)
    scenario = scenario_from_args(args)
    try:
        check_writable(args.out)
    except OutputError as exc:
        raise CommandError(str(exc)) from None
    try:
        result = track(robot, args.seam, scenario, point=args.point)
    except (TrackError, SeamFileError, DescriptionError) as exc:
        raise CommandError(f"{exc}. Nothing was written to {args.out}.") from None
    try:
        written = write_folder(args.out, result.files(not args.no_figures, args.formats, args.html))
    except OutputError as exc:
        raise CommandError(str(exc)) from None
    if result.unstable_design:
        print(f"warning: {result.unstable_design} (the actuators' limits kept this run bounded)")
    settle = result.settling_time()
    print(f"deviation from the real seam: rms {result.rms_deviation * 1e3:.4g} mm, peak "
          f"{result.peak_deviation * 1e3:.4g} mm" + ("" if settle is None else f"; settles in {settle:.4g} s after "
                                                    f"the shift (designed {result.designed_settling_time:.4g} s)"))
    for x in result.limits:
        print(f"joint limit: {x.joint} crosses {x.limit:g} at t = {x.t:.6g} s")
    print(f"{result.t[-1]:g} s of weld simulated in {result.elapsed:.3g} s ({result.realtime_ratio:.0f}x real time, "
          f"{result.t[-1] / max(result.cpu_time, 1e-9):.0f}x in CPU time); wrote {len(written)} files to {args.out}")
    return 0
