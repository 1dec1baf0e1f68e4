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

    def write(self, out_dir: str | Path) -> list[Path]:
        """Write the three documents (``symbolic.md``, ``symbolic.tex``, ``symbolic.txt``) into ``out_dir``."""
        return write_folder(Path(out_dir), {FILES[f]: self.text(f).encode() for f in FORMATS})


def symbolic(robot: Robot | str, symbols: list[str] | None = None, digits: int | None = DEFAULT_DIGITS,
             params=None) -> SymbolicResult:
    """The closed forms of the actuator forces of ``robot``, in every format.

    Parameters
    ----------
    robot : Robot or str
        A robot, or ``"ttr"`` for the seed paper's robot with its parameters and motion in the
        paper's notation.
    symbols : list of str, optional
        Parameters kept as symbols (``all``, ``none``, a group or names); default all for the TTR
        robot, none otherwise.
    digits : int or None
        Significant digits of printed numbers; None for full precision.
    params : TTRParameters, optional
        The TTR robot's numbers where they are not symbols.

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
    if isinstance(robot, str):
        if robot != "ttr":
            from serialdyn.io import load_robot

            robot = load_robot(robot)
        else:
            return SymbolicResult("ttr", **ttr_documents(symbols, digits, params))
    return SymbolicResult(robot.name, **robot_documents(robot, symbols, digits))


def ttr_document(fmt: str = "markdown", symbols: list[str] | None = None, digits: int | None = DEFAULT_DIGITS,
                 params=None) -> str:
    """The TTR robot's closed forms in the paper's notation, in one format (see :func:`ttr_documents`).

    Examples
    --------
    >>> for line in ttr_document("python").splitlines()[1:4]:
    ...     print(line)
    f10 = ddlambda10*(m1 + m2 + m3) + l3*m3*(-ddphi32*cos(phi32) + dphi32**2*sin(phi32))/2
    f21 = ddlambda21*(m2 + m3)
    m32 = J3*ddphi32 + l3*m3*(-ddlambda10*cos(phi32) + g*sin(phi32))/2
    """
    return ttr_documents(symbols, digits, params, (fmt,))[fmt]


def ttr_documents(symbols: list[str] | None = None, digits: int | None = DEFAULT_DIGITS, params=None,
                  formats=FORMATS) -> dict[str, str]:
    """The TTR robot's closed forms in the paper's notation, in the joint variables and along the
    paper's motion as functions of t, derived once and written in each of ``formats``.

    Examples
    --------
    >>> sorted(ttr_documents(formats=("markdown", "python")))
    ['markdown', 'python']
    """
    from serialdyn import symbolic as S

    if symbols is None:
        dyn, mot = "all", "all"
    else:
        valid = set(S.TTR_DYNAMIC) | set(S.TTR_MOTION) | {"all", "none"}
        unknown = [s for s in symbols if s not in valid]
        if unknown:
            raise S.SymbolError(f"unknown TTR parameter {', '.join(unknown)}; valid: all, none, "
                               f"{', '.join(S.TTR_DYNAMIC + S.TTR_MOTION)}")
        dyn = [s for s in symbols if s in S.TTR_DYNAMIC or s in ("all", "none")]
        mot = [s for s in symbols if s in S.TTR_MOTION or s in ("all", "none")]
    model = S.ttr_symbolic_model(params, dyn)
    law = S.ttr_motion_law(params, mot)
    forms = S.model_forms(model)
    along = S.motion_forms(model, law, forms)
    titles = ("TTR robot: actuator forces, eq. (20)-(21)", "TTR robot: actuator forces along the paper's motion")
    out = {}
    if "latex" in formats:
        out["latex"] = S.format_latex(list(zip(titles, (forms, along), strict=True)), digits)
    if "python" in formats:
        out["python"] = S.format_python(list(zip(titles, (forms, along), strict=True)), digits)
    if "markdown" not in formats:
        return out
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
    out["markdown"] = S.format_markdown("TTR robot: closed-form inverse dynamics", intro,
                                        (*model.parameters, *law.parameters), variables, sections, digits, names)
    return out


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
