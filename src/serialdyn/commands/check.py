"""``serialdyn check ROBOT``: every method and every installed engine on random states, compared.

The comparison is :func:`serialdyn.checks.check`; this command prints its report and exits with
status 1 when a pair disagrees by more than :data:`serialdyn.checks.CHECK_RTOL`.
"""

from __future__ import annotations

import argparse

from serialdyn.checks import CHECK_RTOL, DEFAULT_SAMPLES, check
from serialdyn.cli import CommandError
from serialdyn.commands._robot import add_robot_arguments, robot_from_args


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "check",
        help="compare every dynamics method and installed engine on random states",
        description=(
            "Evaluate the actuator forces by every inverse-dynamics method and every installed engine "
            "(Pinocchio, MuJoCo), and the mass matrix and bias forces, on random joint states; print "
            f"the largest disagreement of each pair; exit with status 1 above a relative {CHECK_RTOL:g}."
        ),
    )
    add_robot_arguments(parser)
    parser.add_argument("--samples", type=int, default=DEFAULT_SAMPLES, metavar="N",
                        help=f"number of random states (default {DEFAULT_SAMPLES})")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the random states (default 0)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.samples < 1:
        raise CommandError(f"--samples must be at least 1, got {args.samples}")
    if not 0 <= args.seed < 2**128:
        raise CommandError(f"--seed: expected a whole number from 0 to 2**128 - 1, got {args.seed}")
    report = check(robot_from_args(args), args.samples, args.seed)
    print(report.text(), end="")
    return 0 if report.ok else 1
