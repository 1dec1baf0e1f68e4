"""Closed forms of the actuator forces as documents: :func:`symbolic` returns them in Markdown,
LaTeX and Python, derived by running the recursion of the seed paper on SymPy symbols
(:mod:`serialdyn.symbolic`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from serialdyn.io.output import write_folder
from serialdyn.model import Robot, joint_units

DEFAULT_DIGITS = 6
"""Significant digits of the numbers printed in closed forms (the kernels keep full precision)."""

FORMATS = ("markdown", "latex", "python")
"""The document formats: Markdown with LaTeX equations, LaTeX align environments, ``name = expression``
lines that ``sympy.sympify`` reads."""

FILES = {"markdown": "symbolic.md", "latex": "symbolic.tex", "python": "symbolic.txt"}


@dataclass(frozen=True)
class SymbolicResult:
    """The closed forms of one robot's actuator forces in every format.

    Attributes
    ----------
    robot : str
        The robot's name.
    markdown, latex, python : str
        The documents (see :data:`FORMATS`).

    Examples
    --------
    >>> result = symbolic("ttr")
    >>> result.robot, result.python.splitlines()[0]
    ('ttr', '# TTR robot: actuator forces, eq. (20)-(21)')
    """

    robot: str
    markdown: str
    latex: str
    python: str

    def text(self, fmt: str = "markdown") -> str:
        """The document in ``fmt``, one of :data:`FORMATS`."""
        if fmt not in FORMATS:
            raise ValueError(f"format {fmt!r}: expected one of {', '.join(FORMATS)}")
        return getattr(self, fmt)

    @property
    def equations(self) -> tuple[str, ...]:
        """The left-hand sides of the Python form, in order (forces and any intermediates)."""
        return tuple(line.partition(" = ")[0] for line in self.python.splitlines() if " = " in line)

    def __repr__(self) -> str:
        return (f"SymbolicResult(robot={self.robot!r}, {len(self.equations)} equations; "
                f"markdown {len(self.markdown)} chars, latex {len(self.latex)}, python {len(self.python)})")

    def _repr_markdown_(self) -> str:
        return self.markdown

    def plot(self) -> dict:
        """``{"sizes": matplotlib.figure.Figure}``: the operations of each closed form, force by force
        (:func:`serialdyn.figures.symbolic.closed_form_figure`)."""
        from serialdyn.figures.symbolic import closed_form_figure

        return {"sizes": closed_form_figure(self)}

    def write(self, out_dir: str | Path) -> list[Path]:
        """Write the three documents (``symbolic.md``, ``symbolic.tex``, ``symbolic.txt``) into ``out_dir``."""
        return write_folder(Path(out_dir), {FILES[f]: self.text(f).encode() for f in FORMATS})


def symbolic(robot: Robot | str, symbols: list[str] | None = None,
             digits: int | None = DEFAULT_DIGITS) -> SymbolicResult:
    """The closed forms of the actuator forces of ``robot``, in every format.

    A robot whose type has its own notation (:attr:`serialdyn.robots.Capabilities.symbolic_documents`;
    the TTR robot, whatever its source) is written in it, with its parameters and reference motion;
    any other chain with the general parameter names of :func:`serialdyn.symbolic.symbolic_model`.

    Parameters
    ----------
    robot : Robot or str
        A robot, or a name or description for :func:`serialdyn.io.load_robot`.
    symbols : list of str, optional
        Parameters kept as symbols (``all``, ``none``, a group or names); default all for a robot
        type with its own notation, none otherwise.
    digits : int or None
        Significant digits of printed numbers; None for full precision.

    Returns
    -------
    SymbolicResult

    Raises
    ------
    serialdyn.symbolic.SymbolError
        A symbol the robot does not have; the message lists the valid ones.

    Examples
    --------
    >>> from serialdyn.closed_form import symbolic
    >>> result = symbolic("ttr", symbols=["m3"])
    >>> result.equations[:3]
    ('f10', 'f21', 'm32')
    """
    from serialdyn.robots import capabilities

    if isinstance(robot, str):
        from serialdyn.io import load_robot

        robot = load_robot(robot)
    offer = capabilities(robot)
    if offer is not None and offer.symbolic_documents is not None:
        return SymbolicResult(robot.name, **offer.symbolic_documents(symbols, digits, FORMATS))
    return SymbolicResult(robot.name, **robot_documents(robot, symbols, digits))


def robot_document(robot: Robot, fmt: str = "markdown", symbols: list[str] | None = None,
                   digits: int | None = DEFAULT_DIGITS) -> str:
    """Closed forms of the actuator forces of any chain, in one format (see :func:`robot_documents`).

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> robot_document(ttr_robot(), "latex").splitlines()[0]
    '% ttr: actuator forces, eq. (20)-(21)'
    """
    return robot_documents(robot, symbols, digits, (fmt,))[fmt]


def robot_documents(robot: Robot, symbols: list[str] | None = None, digits: int | None = DEFAULT_DIGITS,
                    formats=FORMATS) -> dict[str, str]:
    """Closed forms of the actuator forces of any chain (simplified where small enough; otherwise
    as common subexpressions), derived once and written in each of ``formats``.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> sorted(robot_documents(ttr_robot(), formats=("latex",)))
    ['latex']
    """
    from serialdyn import symbolic as S

    model = S.symbolic_model(robot, symbols if symbols is not None else "none")
    forms = S.model_forms(model)
    title = f"{robot.name}: actuator forces, eq. (20)-(21)"
    out = {}
    if "latex" in formats:
        out["latex"] = S.format_latex([(title, forms)], digits)
    if "python" in formats:
        out["python"] = S.format_python([(title, forms)], digits)
    if "markdown" not in formats:
        return out
    variables = []
    units = joint_units(robot).position
    for k, b in enumerate(robot.bodies):
        unit = units[k]
        variables.append((model.latex_names[model.q[k]], f"{b.joint_name} ({b.joint.value}, body {b.name})", unit))
    names = ", ".join(model.force_names)
    intro = (f"Closed forms of the actuator forces {names} of {robot.name} (N for a prismatic joint, N m for a "
             "revolute one; positive drives the joint positive), from the recursive matrix method and the "
             "principle of virtual powers (eq. 3-21 of the seed paper) run on symbols.")
    if digits:
        intro += f" Numbers are shown to {digits} significant digits."
    note = "" if all(forms.simplified) else (
        "Expressions too large to simplify are given through intermediate quantities x_i, in order of evaluation.")
    out["markdown"] = S.format_markdown(f"{robot.name}: closed-form inverse dynamics", intro, model.parameters,
                                        variables, [("Actuator forces", note, forms)], digits, model.latex_names)
    return out
