"""Floating-point operations per sample of the inverse dynamics: :func:`opcount` counts the
numeric recursion and the generated kernel, beside published figures for the recursive
Newton-Euler algorithm."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from serialdyn.io.output import write_folder
from serialdyn.model import Robot

NOTES = (
    "raw recursion: the operations kinematics.chain_state and virtual_powers_components perform per",
    "sample (counted on an instrumented scalar; exact zeros and ones of the model are skipped, as for",
    "NumPy arrays; subtractions count as additions, neg counts explicit negations). generated kernel:",
    "the operations of the CSE'd straight-line code as printed (subtractions counted as additions).",
    "published RNE: J. Y. S. Luh, M. W. Walker, R. P. C. Paul, ASME J. Dyn. Syst. Meas. Control 102 (1980)",
    "69-76, as tabulated by J. M. Hollerbach, IEEE Trans. SMC-10 (1980) 730-736, for a general arm",
    "of n revolute joints.",
)


def published_rne(n: int) -> tuple[int, int]:
    """(multiplications, additions) of the recursive Newton-Euler algorithm of Luh, Walker and Paul
    (1980) for n revolute joints, as tabulated by Hollerbach (1980): 150n - 48 and 131n - 48.

    Examples
    --------
    >>> published_rne(6)
    (852, 738)
    """
    return 150 * n - 48, 131 * n - 48


@dataclass(frozen=True)
class OpCountReport:
    """Operations per sample of one robot's inverse dynamics.

    Attributes
    ----------
    robot : Robot
    recursion : serialdyn.codegen.OpCount
        The numeric recursion (eq. 3-21) per sample.
    generated : serialdyn.codegen.OpCount or None
        The generated, common-subexpression-eliminated kernel per sample; None where the chain is
        longer than the symbolic derivation takes (``skipped`` says so).
    published : tuple of int
        (multiplications, additions) of the published recursive Newton-Euler algorithm for n joints.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> opcount(ttr_robot())
    OpCountReport(robot='ttr', n=3: recursion 33 mul 19 add, generated 15 mul 8 add, published RNE 402 mul 345 add)
    """

    robot: Robot
    recursion: object
    generated: object
    published: tuple[int, int]
    skipped: str = ""

    def _rows(self) -> list[tuple[str, ...]]:
        rows = [("evaluation", "add", "mul", "div", "neg", "sin/cos")]
        for label, c in (("raw recursion (numeric path)", self.recursion), ("generated kernel (CSE)", self.generated)):
            if c is None:
                continue
            rows.append((label, *(str(x) for x in (c.additions, c.multiplications, c.divisions, c.negations,
                                                   c.trig))))
        mul, add = self.published
        rows.append((f"published RNE, n = {self.robot.n} (150n-48 mul, 131n-48 add)", str(add), str(mul), "-", "-",
                     "-"))
        return rows

    def text(self) -> str:
        """The table as plain text, as ``serialdyn opcount`` prints it."""
        rows = self._rows()
        joints = ", ".join(b.joint.value for b in self.robot.bodies)
        widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
        lines = [f"Operations per sample: {self.robot.name} ({self.robot.n} joints: {joints})", ""]
        for i, r in enumerate(rows):
            lines.append("  ".join(c.ljust(widths[0]) if j == 0 else c.rjust(widths[j]) for j, c in enumerate(r)))
            if i == 0:
                lines.append("  ".join("-" * w for w in widths))
        skipped = ["", self.skipped] if self.skipped else []
        return "\n".join([*lines, *skipped, "", *NOTES]) + "\n"

    def markdown(self) -> str:
        """The table in Markdown."""
        rows = self._rows()
        lines = [f"**Operations per sample**: `{self.robot.name}` ({self.robot.n} joints)", "",
                 "| " + " | ".join(rows[0]) + " |", "|" + "---|" * len(rows[0])]
        lines += ["| " + " | ".join(r) + " |" for r in rows[1:]]
        if self.skipped:
            lines += ["", self.skipped]
        return "\n".join(lines) + "\n"

    def _repr_markdown_(self) -> str:
        return self.markdown()

    def __repr__(self) -> str:
        r, g = self.recursion, self.generated
        gen = "not derived" if g is None else f"{g.multiplications} mul {g.additions} add"
        return (f"OpCountReport(robot={self.robot.name!r}, n={self.robot.n}: recursion {r.multiplications} mul "
                f"{r.additions} add, generated {gen}, published RNE "
                f"{self.published[0]} mul {self.published[1]} add)")

    def write(self, out_dir: str | Path) -> list[Path]:
        """Write ``opcount.txt`` and ``opcount.md`` into the folder ``out_dir``."""
        return write_folder(Path(out_dir), {"opcount.txt": self.text().encode(),
                                            "opcount.md": self.markdown().encode()})


def opcount(robot: Robot) -> OpCountReport:
    """Operations per sample of the recursion and of the generated kernel of ``robot``.

    Examples
    --------
    >>> from serialdyn.opcounts import opcount
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> report = opcount(ttr_robot())
    >>> report.generated.multiplications < report.recursion.multiplications
    True
    """
    from serialdyn.codegen import inverse_dynamics_program, program_op_count, recursion_op_count
    from serialdyn.resources import ResourceError

    try:
        generated, skipped = program_op_count(inverse_dynamics_program(robot)), ""
    except ResourceError as exc:
        generated, skipped = None, f"generated kernel: not derived: {exc}"
    return OpCountReport(robot, recursion_op_count(robot), generated, published_rne(robot.n), skipped)


def table(robot: Robot) -> str:
    """The operation-count table of ``robot`` as plain text.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> print(table(ttr_robot()).splitlines()[0])
    Operations per sample: ttr (3 joints: prismatic, prismatic, revolute)
    """
    return opcount(robot).text()
