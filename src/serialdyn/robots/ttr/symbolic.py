"""The TTR robot in symbols, in the paper's names: its closed forms and the paper's motion of t.

The symbolic model is :func:`serialdyn.robots.ttr.model.body_table` with SymPy symbols for the
chosen parameters, run through the same recursion as the numeric model
(:func:`serialdyn.symbolic.table_model`).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import sympy

from serialdyn import symbolic as S
from serialdyn.robots.ttr.model import FORCE_NAMES, body_table, gravity, point_table
from serialdyn.robots.ttr.parameters import DYNAMIC, MOTION, PARAMETERS, TTRParameters

TTR_DYNAMIC = DYNAMIC
"""Parameters of the TTR robot that enter its dynamics."""

TTR_MOTION = MOTION
"""Parameters of the paper's weld motion (eq. 8-9 and the weaving law)."""


PLAIN_NAMES = {"phi_star": "φ32_star"}
"""Plain-text names of the parameters whose name alone does not read as the paper's."""


def ttr_symbols(names: Iterable[str] = TTR_DYNAMIC + TTR_MOTION) -> dict[str, sympy.Symbol]:
    """The paper's symbols for the TTR parameters, by name (``phi_star`` is phi32*)."""
    return {n: sympy.Symbol(n) for n in names}


def _parameters(p: TTRParameters, names: Sequence[str], syms: dict[str, sympy.Symbol]) -> tuple[S.Parameter, ...]:
    return tuple(S.Parameter(syms[n], float(getattr(p, n)), PARAMETERS[n].unit, PARAMETERS[n].meaning)
                 for n in names)


def _table(p: TTRParameters, names: Sequence[str]) -> dict[str, tuple[float, str, str]]:
    return {n: (getattr(p, n), PARAMETERS[n].unit, PARAMETERS[n].meaning) for n in names}


def ttr_symbolic_model(params: TTRParameters | None = None, symbols: str | Iterable[str] = "all") -> S.SymbolicModel:
    """The TTR robot's body table with each named parameter a symbol or its value.

    The same table as :func:`serialdyn.robots.ttr.ttr_robot`: the constant rotations ``a_1``, ``a_2``
    of eq. 2, the offsets ``[-l1, 0, 0]`` and ``[0, 0, l2]``, the arm's centre ``r3C = r3G / 2`` and
    inertia ``diag(J3, 0, J3)`` about O3 (eq. 21).

    Parameters
    ----------
    params : TTRParameters, optional
        Values of the parameters that stay numbers (and of every parameter in ``values()``).
    symbols : str or iterable of str
        ``"all"``, ``"none"`` or names among ``l1 l2 l3 m1 m2 m3 J3 g``.
    """
    p = params or TTRParameters()
    chosen = S.choose_parameters(symbols, _table(p, TTR_DYNAMIC))
    syms = ttr_symbols(chosen)
    v = {n: syms.get(n, getattr(p, n)) for n in TTR_DYNAMIC}
    latex = {s: PARAMETERS[n].latex for n, s in syms.items()}
    return S.table_model("ttr", body_table(v), gravity(v), FORCE_NAMES, _parameters(p, chosen, syms),
                         point_table(v), latex)


def ttr_motion_law(params: TTRParameters | None = None, symbols: str | Iterable[str] = "all",
                   weaving: bool = True) -> S.MotionLaw:
    """The paper's weld motion in closed form of t: eq. (8) (erratum 1, ``cos(2 pi t / T)``),
    the inverse kinematics of eq. (9) and the weaving law ``phi32 = phi32* (1 - cos 2 pi nu t)``:

    ``lambda10 = r sin(2 pi t / T)``, ``lambda21 = 2 r (1 - cos(2 pi t / T))``.

    ``symbols`` is ``"all"``, ``"none"`` or names among ``r T nu phi_star``; the others take
    their values from ``params``. With ``weaving=False`` the electrode stays at ``phi32 = 0``.
    """
    p = params or TTRParameters()
    chosen = S.choose_parameters(symbols, _table(p, TTR_MOTION))
    syms = ttr_symbols(chosen)
    v = {n: syms.get(n, S.exact_number(getattr(p, n))) for n in TTR_MOTION}
    t = sympy.Symbol("t")
    wt = 2 * sympy.pi * t / v["T"]
    lam10 = v["r"] * sympy.sin(wt)
    lam21 = 2 * v["r"] * (1 - sympy.cos(wt))
    phi = v["phi_star"] * (1 - sympy.cos(2 * sympy.pi * v["nu"] * t)) if weaving else sympy.Integer(0)
    latex = {s: PARAMETERS[n].latex for n, s in syms.items()}
    latex[t] = "t"
    plain = {s: PLAIN_NAMES[n] for n, s in syms.items() if n in PLAIN_NAMES}
    return S.MotionLaw(t, (lam10, lam21, phi), _parameters(p, chosen, syms), latex, plain)


FORMATS = ("markdown", "latex", "python")


def ttr_document(fmt: str = "markdown", symbols: Sequence[str] | None = None, digits: int | None = 6,
                 params: TTRParameters | None = None) -> str:
    """The TTR robot's closed forms in the paper's notation, in one format (see :func:`ttr_documents`)."""
    return ttr_documents(symbols, digits, params, (fmt,))[fmt]


def ttr_documents(symbols: Sequence[str] | None = None, digits: int | None = 6, params: TTRParameters | None = None,
                  formats: Sequence[str] = FORMATS) -> dict[str, str]:
    """The TTR robot's closed forms in the paper's notation, in the joint variables and along the
    paper's motion as functions of t, derived once and written in each of ``formats`` (``"markdown"``,
    ``"latex"``, ``"python"``).

    ``symbols`` (default all) names the parameters kept as symbols among ``l1 l2 l3 m1 m2 m3 J3 g``
    and ``r T nu phi_star``, or ``all``/``none``; :class:`serialdyn.symbolic.SymbolError` for others.
    """
    if symbols is None:
        dyn, mot = "all", "all"
    else:
        valid = set(TTR_DYNAMIC) | set(TTR_MOTION) | {"all", "none"}
        unknown = [s for s in symbols if s not in valid]
        if unknown:
            raise S.SymbolError(f"unknown TTR parameter {', '.join(unknown)}; valid: all, none, "
                                f"{', '.join(TTR_DYNAMIC + TTR_MOTION)}")
        dyn = [s for s in symbols if s in TTR_DYNAMIC or s in ("all", "none")]
        mot = [s for s in symbols if s in TTR_MOTION or s in ("all", "none")]
    model = ttr_symbolic_model(params, dyn)
    law = ttr_motion_law(params, mot)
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
                               {**model.plain_names, **law.plain_names})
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
