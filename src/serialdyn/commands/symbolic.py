"""``serialdyn symbolic ROBOT``: the actuator forces in closed form, as Markdown, LaTeX or Python."""

from __future__ import annotations

import argparse

from serialdyn.cli import CommandError
from serialdyn.commands._robot import add_robot_arguments, robot_from_args
from serialdyn.model import Robot
from serialdyn.robots import capabilities

DEFAULT_DIGITS = 6
"""Significant digits of the numbers printed in closed forms (the kernels keep full precision)."""


def _symbol_list(text: str | None) -> list[str] | None:
    if text is None:
        return None
    return [s.strip() for s in text.split(",") if s.strip()]


def robot_document(robot: Robot, fmt: str = "markdown", symbols: list[str] | None = None,
                   digits: int | None = DEFAULT_DIGITS) -> str:
    """Closed forms of the actuator forces of any chain (simplified where small enough; otherwise
    as common subexpressions)."""
    from serialdyn import symbolic as S

    try:
        model = S.symbolic_model(robot, symbols if symbols is not None else "none")
    except S.SymbolError as exc:
        raise CommandError(str(exc)) from exc
    forms = S.model_forms(model)
    title = f"{robot.name}: actuator forces, eq. (20)-(21)"
    if fmt == "latex":
        return S.format_latex([(title, forms)], digits)
    if fmt == "python":
        return S.format_python([(title, forms)], digits)
    variables = []
    for k, b in enumerate(robot.bodies):
        unit = "m" if b.joint.value == "prismatic" else "rad"
        variables.append((model.latex_names[model.q[k]], f"{b.joint_name} ({b.joint.value}, body {b.name})", unit))
    names = ", ".join(model.force_names)
    intro = (f"Closed forms of the actuator forces {names} of {robot.name} (N for a prismatic joint, N m for a "
             "revolute one; positive drives the joint positive), from the recursive matrix method and the "
             "principle of virtual powers (eq. 3-21 of the seed paper) run on symbols.")
    if digits:
        intro += f" Numbers are shown to {digits} significant digits."
    note = "" if all(forms.simplified) else (
        "Expressions too large to simplify are given through intermediate quantities x_i, in order of evaluation.")
    return S.format_markdown(f"{robot.name}: closed-form inverse dynamics", intro, model.parameters, variables,
                             [("Actuator forces", note, forms)], digits, model.latex_names)


def run(args: argparse.Namespace) -> int:
    symbols = _symbol_list(args.symbols)
    digits = args.digits if args.digits > 0 else None
    from serialdyn.symbolic import SymbolError

    robot = robot_from_args(args)
    offer = capabilities(robot)
    if offer is not None and offer.symbolic_document is not None:
        try:
            text = offer.symbolic_document(args.format, symbols, digits)
        except SymbolError as exc:
            raise CommandError(str(exc)) from None
    else:
        text = robot_document(robot, args.format, symbols, digits)
    print(text, end="")
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "symbolic", help="closed-form actuator forces (Markdown, LaTeX or Python)",
        description="Print the actuator forces of a robot in closed form, derived by running the recursion of "
                    "the seed paper on symbols. A robot type with its own notation (the TTR robot) gives its "
                    "parameters and its motion.")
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
