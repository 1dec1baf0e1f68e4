"""``serialdyn symbolic ROBOT``: the actuator forces in closed form, as Markdown, LaTeX or Python."""

from __future__ import annotations

import argparse

from serialdyn.cli import CommandError
from serialdyn.closed_form import DEFAULT_DIGITS, symbolic
from serialdyn.commands._robot import add_robot_arguments, robot_from_args


def _symbol_list(text: str | None) -> list[str] | None:
    if text is None:
        return None
    return [s.strip() for s in text.split(",") if s.strip()]


def run(args: argparse.Namespace) -> int:
    from serialdyn.symbolic import SymbolError

    symbols = _symbol_list(args.symbols)
    digits = args.digits if args.digits > 0 else None
    robot = robot_from_args(args)
    try:
        result = symbolic(robot, symbols, digits)
    except SymbolError as exc:
        raise CommandError(str(exc)) from None
    print(result.text(args.format), end="")
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "symbolic", help="closed-form actuator forces (Markdown, LaTeX or Python)",
        description="Print the actuator forces of a robot in closed form, derived by running the recursion of "
                    "the seed paper on symbols. For the TTR robot: the paper's parameters and its motion.")
    add_robot_arguments(p)
    fmt = p.add_mutually_exclusive_group()
    fmt.add_argument("--markdown", dest="format", action="store_const", const="markdown",
                     help="Markdown with LaTeX equations, for reading (default)")
    fmt.add_argument("--latex", dest="format", action="store_const", const="latex", help="LaTeX align environments")
    fmt.add_argument("--python", dest="format", action="store_const", const="python",
                     help="name = expression lines that sympy.sympify reads")
    p.add_argument("--symbols", metavar="LIST",
                   help="comma-separated parameters to keep as symbols: all, none, a group (inertial, geometric, "
                        "gravity) or names (m1, c2x, I3zz, ...); TTR: l1 l2 l3 m1 m2 m3 J3 g r T nu phi_star. "
                        "Default: all for ttr, none otherwise")
    p.add_argument("--digits", type=int, default=DEFAULT_DIGITS,
                   help=f"significant digits of printed numbers (default {DEFAULT_DIGITS}; 0: full precision)")
    p.set_defaults(func=run, format="markdown")
