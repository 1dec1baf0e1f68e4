"""``serialdyn weld``: follow a seam with any robot, weaving, and size its actuators.

The seam, time law, weave and tool come from a seam file (``docs/welding.md``), the weave and the
speed may be changed on the command line. The command solves the inverse kinematics (the closed
form of eq. 9 for the TTR robot, numerical for any other), the actuator forces by inverse dynamics
(eq. 20-21), and the diagnostics, then writes tables, figures and a summary into the output folder,
all at once: a failure (an unreachable point, a joint limit, a singularity) writes nothing.
"""

from __future__ import annotations

import argparse
import multiprocessing
from collections.abc import Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from contextlib import contextmanager
from functools import partial
from pathlib import Path

from serialdyn.cli import CommandError
from serialdyn.commands._robot import add_robot_arguments, robot_from_args
from serialdyn.dynamics import METHODS, Method
from serialdyn.figures.options import add_formats_argument
from serialdyn.finite import NonFiniteError
from serialdyn.ik import IKError
from serialdyn.io.output import OutputError, check_writable, output_path, write_folder
from serialdyn.io.tables import FORMATS
from serialdyn.model import ModelError, joint_units
from serialdyn.motion.seamfile import SeamFileError, load_weld
from serialdyn.motion.weaving import Pattern
from serialdyn.parallel import Packed, SharedArena, cpu_count, keep_freed_memory
from serialdyn.report.options import add_html_argument, finish
from serialdyn.weld import WeldError, weld
from serialdyn.weld.pipeline import IK_CHOICES
from serialdyn.weld.process import uniform_spec

DEFAULT_OUT = Path("out/weld")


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
    m.add_argument("--law", choices=("file", "uniform"), default="file",
                   help="the seam file's time law, or the uniform-filling law: constant travel speed (the "
                        "file's mean speed), the weave laid by length, so heat input and deposit per length "
                        "are constant")
    k = p.add_argument_group("tool and inverse kinematics")
    k.add_argument("--point", help="the point that follows the seam: a robot point or O<k> (default: O3 for "
                                   "ttr, the robot's tip otherwise)")
    k.add_argument("--initial", metavar="Q1,Q2,...", help="joint values where the IK search starts (m, rad)")
    k.add_argument("--ik", choices=IK_CHOICES, default="auto",
                   help="closed form (ttr only, eq. 9) or numerical; auto takes the closed form where it applies")
    p.add_argument("--method", choices=[x.value for x in METHODS], default=Method.VIRTUAL_POWERS.value,
                   help="inverse-dynamics method (default: virtual powers, eq. 20-21)")
    p.add_argument("--no-figures", action="store_true", help="write the tables and the summary only")
    add_formats_argument(p)
    add_html_argument(p)
    p.add_argument("--format", choices=FORMATS, default="csv", dest="table_format",
                   help="format of the tables (default %(default)s; parquet for pandas and polars); "
                        "--formats chooses the figures'")
    p.set_defaults(func=run)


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


def _import_figures() -> None:
    import serialdyn.figures.core
    import serialdyn.figures.weld  # noqa: F401


_ARENA: list[SharedArena] = []
"""The memory through which the figure process receives the weld (made before it is forked)."""


def _figure_files(packed: Packed, formats: tuple[str, ...]) -> dict[str, bytes]:
    from serialdyn.figures import render, weld_figures

    return render(weld_figures(_ARENA[0].unpack(packed)), formats)


class Drawer:
    """The figure process of :func:`figure_process`."""

    def __init__(self, pool: ProcessPoolExecutor, arena: SharedArena) -> None:
        self._pool, self._arena = pool, arena

    def figures(self, result, formats: tuple[str, ...]) -> Future[dict[str, bytes]]:
        """The weld's figure files, drawn from now on (the result handed over in shared memory)."""
        return self._pool.submit(_figure_files, self._arena.pack(result), formats)


@contextmanager
def figure_process(wanted: bool) -> Iterator[Drawer | None]:
    """A process forked now, which imports matplotlib and the figures while this one solves the weld,
    then draws them (on all CPUs) while this one writes the tables: the imports leave the run's
    critical path. None where it would not pay (one CPU, no fork, no figures)."""
    if not wanted or cpu_count() < 2 or "fork" not in multiprocessing.get_all_start_methods():
        yield None
        return
    _ARENA[:] = [SharedArena()]
    pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork"), initializer=_import_figures)
    try:
        pool.submit(int)  # starts the process at once
        yield Drawer(pool, _ARENA[0])
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        _ARENA.clear()


def weld_scene(result):
    from serialdyn.report import weld_scene as scene

    return scene(result)


def run(args: argparse.Namespace) -> int:
    # A long weld allocates arrays of N samples again and again (Newton steps, paths, tables): kept on
    # the heap, they are not faulted in afresh each time, which halves the page faults of a 50k weld.
    keep_freed_memory()
    robot = robot_from_args(args)
    try:
        check_writable(args.out)
    except OutputError as exc:
        raise CommandError(str(exc)) from None
    try:
        spec = load_weld(args.seam, overrides(args))
    except SeamFileError as exc:
        raise CommandError(str(exc)) from None
    if args.law == "uniform":
        spec = uniform_spec(spec)
    with figure_process(not args.no_figures) as drawer:
        try:
            result = weld(robot, spec, point=args.point, ik=args.ik, method=args.method)
        except IKError as exc:
            done = f"; solved up to t = {exc.partial.motion.t[-1]:.6g} s" if exc.partial is not None else ""
            raise CommandError(f"{exc}{done}. Nothing was written to {args.out}.") from None
        except NonFiniteError as exc:
            raise CommandError(f"{exc}. Nothing was written to {args.out}.") from None
        except (WeldError, ModelError) as exc:
            raise CommandError(str(exc)) from None
        scene = partial(weld_scene, result)
        try:
            if drawer is None:
                files = result.files(figures=not args.no_figures, formats=args.formats,
                                     table_format=args.table_format)
                written = write_folder(args.out, finish(files, scene, args.html))
            else:
                figures = drawer.figures(result, args.formats)
                tables = result.files(figures=False, table_format=args.table_format)
                summary = tables.pop("summary.md")

                def rest() -> dict[str, bytes]:
                    # The tables are on disk by now: the summary (which embeds the figures) and the
                    # report wait for the figures.
                    done = finish({**tables, "summary.md": summary, **figures.result()}, scene, args.html)
                    return {name: content for name, content in done.items() if name not in tables}

                written = write_folder(args.out, tables, then=rest)
        except OutputError as exc:
            raise CommandError(str(exc)) from None
    sz = result.sizing
    f_units = joint_units(result.robot).force
    for j, name in enumerate(result.robot.actuator_names):
        print(f"{name}: peak {sz.peak[j]:.4g} {f_units[j]}, rms {sz.rms[j]:.4g} {f_units[j]}, "
              f"driving energy {sz.positive_energy[j]:.4g} J")
    steps = [s for s in result.continuity.steps if s.channel == "forces"]
    if steps:
        worst = max(steps, key=lambda s: s.relative)
        print(f"continuity: forces step at {len({s.t for s in steps})} instants (largest: {worst.what} by "
              f"{worst.size:.4g} {worst.unit} at t = {worst.t:g} s, {worst.event}); see summary.md")
    pm, dm = result.process.metrics, result.process.deposit
    print(f"travel speed {1e3 * pm.travel_speed.min():.4g}..{1e3 * pm.travel_speed.max():.4g} mm/s "
          f"({pm.speed_uniformity.describe()})"
          + (f", heat input {pm.heat_input_kj_per_mm.min():.4g}..{pm.heat_input_kj_per_mm.max():.4g} kJ/mm"
             if pm.heat_input is not None else ""))
    print(f"deposit map of {result.process.bead_point}: width {1e3 * dm.width:.4g} mm; across "
          f"{dm.across_uniformity.describe()}; along {dm.along_uniformity.describe()}")
    print(f"wrote {len(written)} files to {args.out}")
    return 0
