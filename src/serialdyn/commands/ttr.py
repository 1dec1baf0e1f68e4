"""``serialdyn ttr``: the seed paper's welding robot and case, end to end (Figs. 2-4)."""

from __future__ import annotations

import argparse
from functools import partial
from pathlib import Path

from serialdyn.cli import CommandError
from serialdyn.figures.options import add_formats_argument
from serialdyn.io.output import OutputError, check_writable, output_path, write_folder
from serialdyn.io.tables import FORMATS
from serialdyn.model import joint_units
from serialdyn.progress import waiting
from serialdyn.report.options import add_html_argument, finish
from serialdyn.resources import check_disk, check_memory
from serialdyn.robots.ttr import ParameterError, Span, TTRParameters
from serialdyn.robots.ttr.case import TABLE_COLUMNS, WHOLE_SAMPLES, paper_case

DEFAULT_OUT = Path("out/ttr")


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
    p.add_argument("--format", choices=FORMATS, default="csv", dest="table_format",
                   help="format of the table ttr.<format> (default %(default)s; parquet for pandas and polars)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help=f"override a parameter (SI units); names: {', '.join(TTRParameters.names())}")
    add_formats_argument(p)
    add_html_argument(p)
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


def ttr_scene(case):
    from serialdyn.report import ttr_scene as scene

    return scene(case)


def run(args: argparse.Namespace) -> int:
    params = parse_overrides(args.set)
    if args.samples is not None and args.samples < 1:
        raise CommandError(f"--samples: expected a whole number >= 1, got {args.samples}")
    if args.samples is not None:
        # A longer case keeps no array of every sample: its memory stops growing there.
        check_memory(min(args.samples, WHOLE_SAMPLES), 3, "--samples")
        check_disk(args.samples, TABLE_COLUMNS, args.table_format, args.out, "--samples")
        if args.html and args.samples > WHOLE_SAMPLES:
            raise CommandError(f"--html: the report holds every sample of the table; it takes at most "
                               f"{WHOLE_SAMPLES} samples (got --samples {args.samples})")
    try:
        check_writable(args.out)
    except OutputError as exc:
        raise CommandError(str(exc)) from None
    case = paper_case(params, Span(args.span), not args.no_weaving, args.samples)
    try:
        with waiting(f"drawing the figures and writing into {args.out}"):
            files = finish(case.files(formats=args.formats, table_format=args.table_format), partial(ttr_scene, case),
                           args.html)
            written = write_folder(args.out, files)
    except OutputError as exc:
        raise CommandError(str(exc)) from None
    sz, units = case.sizing, joint_units(case.robot).force
    for j, name in enumerate(case.robot.actuator_names):
        print(f"{name}: peak {sz.peak[j]:.4g} {units[j]}, rms {sz.rms[j]:.4g} {units[j]}, "
              f"energy {sz.energy[j]:.4g} J")
    print(f"wrote {len(written)} files to {args.out}")
    return 0
