"""``serialdyn symbolic ROBOT``: the actuator forces in closed form, as Markdown, LaTeX or Python."""

from __future__ import annotations

import argparse

from serialdyn.cli import CommandError
from serialdyn.commands._robot import add_robot_arguments, robot_from_args
from serialdyn.model import Robot

DEFAULT_DIGITS = 6
"""Significant digits of the numbers printed in closed forms (the kernels keep full precision)."""


def _symbol_list(text: str | None) -> list[str] | None:
    if text is None:
        return None
    return [s.strip() for s in text.split(",") if s.strip()]


def ttr_document(fmt: str = "markdown", symbols: list[str] | None = None, digits: int | None = DEFAULT_DIGITS,
                 params=None) -> str:
    """The TTR robot's closed forms in the paper's notation: in the joint variables, and along the
    paper's motion as functions of t."""
    from serialdyn import symbolic as S

    if symbols is None:
        dyn, mot = "all", "all"
    else:
        valid = set(S.TTR_DYNAMIC) | set(S.TTR_MOTION) | {"all", "none"}
        unknown = [s for s in symbols if s not in valid]
        if unknown:
            raise CommandError(f"unknown TTR parameter {', '.join(unknown)}; valid: all, none, "
                               f"{', '.join(S.TTR_DYNAMIC + S.TTR_MOTION)}")
        dyn = [s for s in symbols if s in S.TTR_DYNAMIC or s in ("all", "none")]
        mot = [s for s in symbols if s in S.TTR_MOTION or s in ("all", "none")]
    model = S.ttr_symbolic_model(params, dyn)
    law = S.ttr_motion_law(params, mot)
    forms = S.model_forms(model)
    along = S.motion_forms(model, law, forms)
    titles = ("TTR robot: actuator forces, eq. (20)-(21)", "TTR robot: actuator forces along the paper's motion")
    if fmt == "latex":
        return S.format_latex(list(zip(titles, (forms, along), strict=True)), digits)
    if fmt == "python":
        return S.format_python(list(zip(titles, (forms, along), strict=True)), digits)
    names = {**model.latex_names, **law.latex_names}
    motion_law = S.ClosedForms(tuple(f"{S.plain_name(n)}(t)" for n in model.joint_names),
                               tuple(f"{model.latex_names[s]}(t)" for s in model.q), law.q, (), (True,) * 3, names,
                               model.plain_names)
    variables = [(model.latex_names[model.q[0]], "bar (body 1), prismatic along O1 z1 = x0", "m"),
                 (model.latex_names[model.q[1]], "slide (body 2), prismatic along O2 z2 = y0", "m"),
                 (model.latex_names[model.q[2]], "electrode arm (body 3), revolute about O3 z3 (parallel to y0)",
                  "rad")]
    intro = ("Closed forms of the actuator forces of the TTR welding robot (Staicu, Popescu, Cretu), derived by "
             "running the recursive matrix method (eq. 3-14) and the principle of virtual powers (eq. 20-21) "
             "on symbols. f10 and f21 are forces (N) of the pneumatic actuators, m32 the torque (N m) of "
             "the arm's motor; a positive value drives its joint positive. The inertia J3 is about the "
             "joint axis O3 z3; the arm's centre of mass is at r3C = r3G / 2 (docs/ttr.md, erratum 5).")
    sections = [
        ("Actuator forces", "In the joint variables, their rates and accelerations:", forms),
        ("The paper's motion", "The seam of eq. (8) (read cos(2πt/T), erratum 1), the inverse kinematics "
         "of eq. (9) and the weaving law:", motion_law),
        ("Actuator forces along the motion", "As functions of time t:", along),
    ]
    return S.format_markdown("TTR robot: closed-form inverse dynamics", intro,
                             (*model.parameters, *law.parameters), variables, sections, digits, names)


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
    if args.robot == "ttr":
        if args.tip or args.lock:
            raise CommandError("--tip and --lock choose the chain of a URDF file; the TTR robot is one chain")
        text = ttr_document(args.format, symbols, digits)
    else:
        text = robot_document(robot_from_args(args), args.format, symbols, digits)
    print(text, end="")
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
