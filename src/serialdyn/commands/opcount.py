"""``serialdyn opcount ROBOT``: floating-point operations per sample of the recursion and of the
generated kernel, beside published figures for the recursive Newton-Euler algorithm
(:func:`serialdyn.opcounts.opcount`)."""

from __future__ import annotations

import argparse

from serialdyn.commands._robot import add_robot_arguments, robot_from_args
from serialdyn.opcounts import opcount


def run(args: argparse.Namespace) -> int:
    print(opcount(robot_from_args(args)).text(), end="")
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "opcount", help="operations per sample of the recursion and of the generated kernel",
        description="Count additions, multiplications, divisions and sin/cos calls per sample of the inverse "
                    "dynamics: the numeric recursion, the generated CSE kernel, and published Newton-Euler figures.")
    add_robot_arguments(p)
    p.set_defaults(func=run)
