"""``serialdyn opcount ROBOT``: floating-point operations per sample of the recursion and of the
generated kernel, beside published figures for the recursive Newton-Euler algorithm."""

from __future__ import annotations

import argparse

from serialdyn.commands._robot import add_robot_arguments, robot_from_args
from serialdyn.model import Robot


def published_rne(n: int) -> tuple[int, int]:
    """(multiplications, additions) of the recursive Newton-Euler algorithm of Luh, Walker and Paul
    (1980) for n revolute joints, as tabulated by Hollerbach (1980): 150n - 48 and 131n - 48."""
    return 150 * n - 48, 131 * n - 48


def table(robot: Robot) -> str:
    """The operation-count table of ``robot`` as plain text."""
    from serialdyn.codegen import inverse_dynamics_program, program_op_count, recursion_op_count
    from serialdyn.resources import ResourceError

    raw = recursion_op_count(robot)
    try:
        gen = program_op_count(inverse_dynamics_program(robot))
    except ResourceError as exc:
        gen, skipped = None, f"generated kernel: not derived: {exc}"
    else:
        skipped = None
    joints = ", ".join(b.joint.value for b in robot.bodies)
    rows = [("evaluation", "add", "mul", "div", "neg", "sin/cos")]
    for label, c in (("raw recursion (numeric path)", raw), ("generated kernel (CSE)", gen)):
        if c is None:
            continue
        rows.append((label, *(str(x) for x in (c.additions, c.multiplications, c.divisions, c.negations, c.trig))))
    mul, add = published_rne(robot.n)
    rows.append((f"published RNE, n = {robot.n} (150n-48 mul, 131n-48 add)", str(add), str(mul), "-", "-", "-"))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = [f"Operations per sample: {robot.name} ({robot.n} joints: {joints})", ""]
    for i, r in enumerate(rows):
        lines.append("  ".join(c.ljust(widths[0]) if j == 0 else c.rjust(widths[j]) for j, c in enumerate(r)))
        if i == 0:
            lines.append("  ".join("-" * w for w in widths))
    if skipped:
        lines += ["", skipped]
    lines += [
        "",
        "raw recursion: the operations kinematics.chain_state and virtual_powers_components perform per",
        "sample (counted on an instrumented scalar; exact zeros and ones of the model are skipped, as for",
        "NumPy arrays; subtractions count as additions, neg counts explicit negations). generated kernel:",
        "the operations of the CSE'd straight-line code as printed (subtractions counted as additions).",
        "published RNE: J. Y. S. Luh, M. W. Walker, R. P. C. Paul, ASME J. Dyn. Syst. Meas. Control 102 (1980)",
        "69-76, as tabulated by J. M. Hollerbach, IEEE Trans. SMC-10 (1980) 730-736, for a general arm",
        "of n revolute joints.",
    ]
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    print(table(robot_from_args(args)), end="")
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "opcount", help="operations per sample of the recursion and of the generated kernel",
        description="Count additions, multiplications, divisions and sin/cos calls per sample of the inverse "
                    "dynamics: the numeric recursion, the generated CSE kernel, and published Newton-Euler figures.")
    add_robot_arguments(p)
    p.set_defaults(func=run)
