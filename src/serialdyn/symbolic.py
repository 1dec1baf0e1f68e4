"""Closed forms of the recursive model: the numeric recursion run on SymPy symbols.

The same functions that evaluate a trajectory on NumPy arrays (``kinematics.chain_state``,
``kinematics.point_state``, ``jacobians.jacobian_columns``,
``dynamics.powers.virtual_powers_components``) are called here with SymPy symbols for
the joint variables and, as the user chooses, for each parameter of the robot. There is no
second implementation of the equations: the closed forms are the recursion of eq. (3)-(21) of
the seed paper, written out.

The expressions are built with SymPy's automatic distribution of numbers over sums switched
off, so that their size stays proportional to the operations of the recursion (a 6-joint arm
takes seconds, not minutes). Simplification is then applied where it pays: small expressions
are expanded, grouped by parameter and trigonometrically simplified; large ones are shown as
common-subexpression-eliminated sequences of intermediate quantities.
"""

from __future__ import annotations

import keyword
import math
import re
import time
from collections import defaultdict
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from types import SimpleNamespace
from typing import Any

import numpy as np
import sympy
from sympy.core.parameters import distribute
from sympy.printing.latex import LatexPrinter
from sympy.printing.str import StrPrinter

from serialdyn import _vec as V
from serialdyn.dynamics.powers import virtual_powers_components
from serialdyn.jacobians import jacobian_columns
from serialdyn.kinematics import ChainState, PointState, chain_state, point_state
from serialdyn.model import JointType, Robot

SYMBOLIC_TRIG = SimpleNamespace(sin=sympy.sin, cos=sympy.cos)
"""The functions the recursion needs, for SymPy expressions."""

SIMPLIFY_MAX_OPS = 1500
"""Largest expression (operations counted on its tree) that is expanded and trigonometrically
simplified (about 3 s at this size); trigsimp grows much faster than linearly (a 3-joint arm's
first torque, 4e4 operations, takes over ten minutes) and larger forms are shown through common
subexpressions instead."""

TRIGSIMP_MAX_OPS = 60
"""Largest factor of a simplified form handed to trigsimp; a 6-joint arm's torque has some thirty
such factors (one per acceleration and product of rates), and trigsimp on factors of a few hundred
operations takes seconds each."""

RESIDUE_RTOL = 1e-12
"""In a simplified form with floating-point coefficients, a term whose coefficient is below this
fraction of the largest one is rounding residue of terms that cancel exactly (the sum of two
products of rounded constants), and is dropped."""

SIMPLIFY_BUDGET_S = 20.0
"""Time after which the remaining expressions are no longer simplified, s."""

PARAMETER_GROUPS = ("inertial", "geometric", "gravity")
"""Named groups of parameters of a general robot: masses, centres of mass and inertias;
offsets of the joints; components of gravity."""


class SymbolError(ValueError):
    """An unknown parameter name or symbol group; the message lists the valid ones.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> from serialdyn.symbolic import SymbolError, symbolic_model
    >>> try:
    ...     symbolic_model(ttr_robot(), ["mass"])
    ... except SymbolError as exc:
    ...     print(str(exc)[:60])
    unknown parameter or group 'mass'; valid: none, all, inertia
    """


@dataclass(frozen=True)
class Parameter:
    """A parameter of a symbolic model.

    Attributes
    ----------
    symbol : sympy.Symbol
    value : float
        Its value in the numeric robot, SI units.
    unit : str
    meaning : str

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> from serialdyn.symbolic import symbolic_model
    >>> m3 = symbolic_model(ttr_robot(), ["m3"]).parameters[0]
    >>> m3.symbol, m3.value, m3.unit, m3.meaning
    (m3, 1.5, 'kg', 'mass of body 3 (arm)')
    """

    symbol: sympy.Symbol
    value: float
    unit: str
    meaning: str


@dataclass(frozen=True)
class SymbolicBody:
    """A body whose constants may be SymPy expressions; the attributes are those of
    :class:`serialdyn.model.Body` that the recursion reads (``rotation`` and ``inertia`` as
    nested 3x3 tuples, ``offset`` and ``com`` as 3-tuples).

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> from serialdyn.symbolic import symbolic_model
    >>> arm = symbolic_model(ttr_robot(), "inertial").bodies[2]
    >>> arm.name, arm.joint.value, arm.mass, arm.com
    ('arm', 'revolute', m3, (0, c3y, 0))
    """

    name: str
    joint: JointType
    rotation: tuple
    offset: tuple
    mass: Any
    com: tuple
    inertia: tuple
    joint_name: str


@dataclass(frozen=True)
class SymbolicModel:
    """A serial chain in symbols: joint variables, their rates and accelerations, and parameters.

    Attributes
    ----------
    name : str
    bodies : tuple of SymbolicBody
    gravity : tuple of 3 expressions
        Gravity in T0, m/s^2.
    q, dq, ddq : tuple of sympy.Symbol
        Joint variables, rates and accelerations (m or rad, per s, per s^2).
    joint_names : tuple of str
        Names of the joints of the numeric robot, in order.
    force_names : tuple of str
        Names of the actuator forces: the robot's :attr:`~serialdyn.model.Robot.actuator_names`
        (the joint names for a robot that names no actuators), or those of its type's table.
    parameters : tuple of Parameter
        The parameters that are symbols; every other constant is a number.
    points : dict
        Named body points: name -> (body index, position in the body frame as a 3-tuple).
    latex_names : dict
        LaTeX for each symbol of the model (the paper's notation).
    plain_names : dict
        Plain-text names of the joint symbols (``λ10'`` for the rate of lambda10).
    force_latex : tuple of str
        LaTeX of the force names; empty for the default (``f10`` -> ``f_{10}``, other names upright).

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> from serialdyn.symbolic import symbolic_model
    >>> model = symbolic_model(ttr_robot(), ["m2", "m3"])
    >>> model.q, model.force_names
    ((lambda10, lambda21, phi32), ('f10', 'f21', 'm32'))
    >>> model.forces[1]  # eq. (20)-(21), N
    ddlambda21*m2 + ddlambda21*m3
    >>> model.point("G").position_0  # the electrode tip in T0, m
    (lambda10 - 0.15*sin(phi32), lambda21 + 0.1, 1 - 0.15*cos(phi32))
    >>> model.jacobian("G").shape
    (6, 3)
    """

    name: str
    bodies: tuple[SymbolicBody, ...]
    gravity: tuple[Any, Any, Any]
    q: tuple[sympy.Symbol, ...]
    dq: tuple[sympy.Symbol, ...]
    ddq: tuple[sympy.Symbol, ...]
    joint_names: tuple[str, ...]
    force_names: tuple[str, ...]
    parameters: tuple[Parameter, ...]
    points: dict[str, tuple[int, tuple[Any, Any, Any]]] = field(default_factory=dict)
    latex_names: dict[sympy.Symbol, str] = field(default_factory=dict)
    plain_names: dict[sympy.Symbol, str] = field(default_factory=dict)
    force_latex: tuple[str, ...] = ()

    @property
    def n(self) -> int:
        return len(self.bodies)

    @property
    def force_heads(self) -> tuple[str, ...]:
        """LaTeX of each force name (:attr:`force_latex`, or derived from the names)."""
        return self.force_latex or tuple(_force_latex(n) for n in self.force_names)

    @cached_property
    def state(self) -> ChainState:
        """The recursion of eq. (3)-(7), (11)-(13) on the symbols (component form)."""
        with distribute(False):
            return chain_state(self.bodies, self.q, self.dq, self.ddq, trig=SYMBOLIC_TRIG)

    @cached_property
    def forces(self) -> tuple[sympy.Expr, ...]:
        """Actuator forces and torques of eq. (20)-(21), one expression per joint (N or N m)."""
        with distribute(False):
            comps = virtual_powers_components(self.bodies, self.state, self.gravity)
        return tuple(sympy.sympify(c) for c in comps)

    def point(self, name: str) -> PointState:
        """Position, velocity and acceleration of a named point (eq. 6, 10, 14), in components."""
        body, r = self._point(name)
        with distribute(False):
            return point_state(self.state, body, r)

    def jacobian(self, name: str) -> sympy.ImmutableMatrix:
        """Geometric Jacobian in T0 of a named point, rows ``[v; omega]``, shape (6, n)."""
        body, r = self._point(name)
        with distribute(False):
            cols = jacobian_columns(self.state, body, r)
        jac = sympy.zeros(6, self.n)
        for j, (lin, ang) in enumerate(cols):
            for i in range(3):
                jac[i, j] = lin[i]
                jac[3 + i, j] = ang[i]
        return sympy.ImmutableMatrix(jac)

    def values(self) -> dict[sympy.Symbol, float]:
        """The numeric value of every parameter symbol."""
        return {p.symbol: p.value for p in self.parameters}

    @property
    def joint_symbols(self) -> tuple[sympy.Symbol, ...]:
        return self.q + self.dq + self.ddq

    def _point(self, name: str) -> tuple[int, V.Vec]:
        try:
            body, r = self.points[name]
        except KeyError:
            valid = ", ".join(self.points) or "none"
            raise KeyError(f"model {self.name!r} has no point {name!r}; its points: {valid}") from None
        return body, r


def _vector(x) -> tuple:
    return tuple(_plain(v) for v in x)


def _matrix(x) -> tuple:
    return tuple(tuple(_plain(x[i][j]) for j in range(3)) for i in range(3))


def _plain(v):
    """Python numbers stay Python numbers, so that the recursion folds constants at Python speed
    and skips exact zeros and ones; integers stay exact (the 0 and +-1 of constant rotations)."""
    if isinstance(v, (int, float, np.integer, np.floating)):
        f = float(v)
        return int(f) if f.is_integer() else f
    return v


_IDENT = re.compile(r"[A-Za-z][A-Za-z0-9]*\Z")


def _joint_symbol_names(joint_names: Sequence[str], reserved: set[str]) -> list[str]:
    """A symbol name per joint: its own name where it is a plain identifier free of ``reserved`` (the
    parameters and the actuators, which a robot that names none calls by the joint names), else
    ``q<k>``, else ``q_<k>``."""
    names: list[str] = []
    taken = set(reserved)
    for k, name in enumerate(joint_names):
        own = name if _IDENT.match(name) and not keyword.iskeyword(name) else ""
        for candidate in (own, f"q{k + 1}", f"q_{k + 1}"):
            # Rates are "d" + name and accelerations "dd" + name: a name of that shape, or one whose
            # rates are taken, could collide with them.
            derived = {candidate, f"d{candidate}", f"dd{candidate}"}
            if candidate and not candidate.startswith("d") and not derived & taken:
                break
        else:
            raise SymbolError(f"joint {k + 1} ({name!r}): no symbol name is free of the robot's other names "
                              f"({name}, q{k + 1}, q_{k + 1} and their rates are taken)")
        names.append(candidate)
        taken |= {candidate, f"d{candidate}", f"dd{candidate}"}
    return names


def python_name(name: str) -> str:
    """A name as a Python identifier, for the ``name = expression`` form: ``(t)`` becomes ``_t`` and any
    other character that is not a letter, a digit or ``_`` becomes ``_`` (``elbow-joint`` ->
    ``elbow_joint``); a keyword or a name starting with a digit is given a ``_``.

    Examples
    --------
    >>> python_name("m32(t)"), python_name("elbow-joint"), python_name("2nd"), python_name("lambda")
    ('m32_t', 'elbow_joint', '_2nd', 'lambda_')
    """
    out = re.sub(r"\W", "_", name.replace("(t)", "_t"))
    if out[:1].isdigit():
        out = "_" + out
    return out + "_" if keyword.iskeyword(out) else out


def _joint_symbols(names: Sequence[str]) -> tuple[tuple, tuple, tuple]:
    q = tuple(sympy.Symbol(n) for n in names)
    dq = tuple(sympy.Symbol(f"d{n}") for n in names)
    ddq = tuple(sympy.Symbol(f"dd{n}") for n in names)
    return q, dq, ddq


def _joint_latex(names: Sequence[str], q, dq, ddq) -> dict[sympy.Symbol, str]:
    out = {}
    for name, s, ds, dds in zip(names, q, dq, ddq, strict=True):
        base = _latex_symbol(name)
        out[s] = base
        out[ds] = _with_accent(base, r"\dot")
        out[dds] = _with_accent(base, r"\ddot")
    return out


def _joint_plain(names: Sequence[str], q, dq, ddq) -> dict[sympy.Symbol, str]:
    out = {}
    for name, s, ds, dds in zip(names, q, dq, ddq, strict=True):
        base = plain_name(name)
        out.update({s: base, ds: base + "'", dds: base + "''"})
    return out


def _latex_symbol(name: str) -> str:
    m = re.fullmatch(r"([A-Za-z]+?)(\d*)", name)
    greek = {"phi": r"\varphi", "lambda": r"\lambda", "theta": r"\theta", "nu": r"\nu"}
    if m:
        stem, digits = m.groups()
        head = greek.get(stem, stem if len(stem) == 1 else sympy.latex(sympy.Symbol(stem)))
        return f"{head}_{{{digits}}}" if digits else head
    return sympy.latex(sympy.Symbol(name))


def _with_accent(base: str, accent: str) -> str:
    head, sep, sub = base.partition("_")
    return f"{accent}{{{head}}}{sep}{sub}"


# --- general robots -------------------------------------------------------------------------

_AXES = "xyz"
_INERTIA_INDEX = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


def symbolic_model(robot: Robot, symbols: str | Iterable[str] = "none") -> SymbolicModel:
    """The symbolic model of any serial chain.

    Parameters
    ----------
    robot : Robot
    symbols : str or iterable of str
        Which constants become symbols: ``"none"`` (numbers only; the joint variables are always
        symbols), ``"all"``, a group name (``"inertial"``: masses ``m{k}``, centres of mass
        ``c{k}x..z`` and inertias about O_k ``I{k}xx..zz``; ``"geometric"``: offsets
        ``p{k}x..z``; ``"gravity"``: ``g0x..z``), or any iterable of group names and parameter
        names. k counts bodies from 1, as the paper. Entries that are exactly zero stay zero
        (they are structure, not parameters); constant rotations stay numbers.

    Returns
    -------
    SymbolicModel

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.model import Body, Robot
    >>> from serialdyn.symbolic import symbolic_model
    >>> arm = Body("arm", "revolute", mass=2.0, com=[0.5, 0, 0], inertia=np.diag([0, 0.5, 0.5]), joint_name="phi")
    >>> pendulum = Robot("pendulum", (arm,), gravity=[0, -9.81, 0])
    >>> model = symbolic_model(pendulum, "all")
    >>> [p.symbol for p in model.parameters], model.values()[model.parameters[0].symbol]
    ([m1, c1x, I1yy, I1zz, g0y], 2.0)
    >>> model.force_names, model.q  # the actuator is named as its joint: the joint's symbol steps aside
    (('phi',), (q1,))
    >>> model.forces[0]
    I1zz*ddq1 - c1x*g0y*m1*cos(q1)
    """
    from serialdyn.resources import check_symbolic_size

    check_symbolic_size(robot)
    table = _robot_parameters(robot)
    chosen = choose_parameters(symbols, table, PARAMETER_GROUPS)
    syms = {name: sympy.Symbol(name) for name in chosen}

    def value(name: str, number: float):
        return syms[name] if name in syms else number

    bodies = []
    for k, b in enumerate(robot.bodies, start=1):
        offset = [value(f"p{k}{_AXES[i]}", b.offset[i]) if b.offset[i] != 0 else 0 for i in range(3)]
        com = [value(f"c{k}{_AXES[i]}", b.com[i]) if b.com[i] != 0 else 0 for i in range(3)]
        inertia = [[0] * 3 for _ in range(3)]
        for i, j in _INERTIA_INDEX:
            if b.inertia[i, j] != 0:
                entry = value(f"I{k}{_AXES[i]}{_AXES[j]}", b.inertia[i, j])
                inertia[i][j] = inertia[j][i] = entry
        mass = value(f"m{k}", b.mass) if b.mass != 0 else 0
        bodies.append(SymbolicBody(b.name, b.joint, _matrix(b.rotation), _vector(offset), _plain(mass),
                                   _vector(com), _matrix(inertia), b.joint_name))
    gravity = tuple(_plain(value(f"g0{_AXES[i]}", robot.gravity[i])) if robot.gravity[i] != 0 else 0
                    for i in range(3))
    forces = robot.actuator_names
    clash = [name for name in forces if python_name(name) in syms]
    if clash:
        raise SymbolError(f"actuator {clash[0]!r} of robot {robot.name!r} has the name of the parameter "
                          f"{python_name(clash[0])}; keep that parameter a number (symbols) or rename the actuator")
    names = _joint_symbol_names(robot.joint_names, set(table) | {python_name(f) for f in forces})
    q, dq, ddq = _joint_symbols(names)
    latex = _joint_latex(names, q, dq, ddq)
    params = []
    for name, (val, unit, meaning) in table.items():
        if name in syms:
            params.append(Parameter(syms[name], val, unit, meaning))
            latex[syms[name]] = _parameter_latex(name)
    points = {p.name: (p.body, tuple(_plain(x) for x in p.position)) for p in robot.points}
    tip = robot.tip_point
    points.setdefault(tip.name, (tip.body, tuple(_plain(x) for x in tip.position)))
    # An actuator named as a joint (a robot that names no actuators), or whose LaTeX is a joint symbol's,
    # is written Q_{name}: the generalized force of that actuator, apart from the joint symbols.
    joint_latex = {latex[s] for s in q}
    heads = tuple(f"Q_{{{_latex_text(f)}}}" if f in robot.joint_names or _force_latex(f) in joint_latex
                  else _force_latex(f) for f in forces)
    return SymbolicModel(robot.name, tuple(bodies), gravity, q, dq, ddq, robot.joint_names, forces,
                         tuple(params), points, latex, _joint_plain(names, q, dq, ddq), heads)


def _parameter_latex(name: str) -> str:
    m = re.fullmatch(r"([mcIpg])(\d+)([xyz]*)", name)
    if not m:
        return sympy.latex(sympy.Symbol(name))
    stem, k, axes = m.groups()
    if stem == "m":
        return f"m_{{{k}}}"
    if stem == "g":
        return f"g_{{0{axes}}}"
    return f"{stem}_{{{k}{axes}}}"


def _robot_parameters(robot: Robot) -> dict[str, tuple[float, str, str]]:
    """name -> (value, unit, meaning) for every non-zero constant of a robot, in a fixed order."""
    table: dict[str, tuple[float, str, str]] = {}
    for k, b in enumerate(robot.bodies, start=1):
        if b.mass != 0:
            table[f"m{k}"] = (float(b.mass), "kg", f"mass of body {k} ({b.name})")
        for i in range(3):
            if b.com[i] != 0:
                table[f"c{k}{_AXES[i]}"] = (float(b.com[i]), "m", f"centre of mass of body {k}, {_AXES[i]}{k}")
        for i, j in _INERTIA_INDEX:
            if b.inertia[i, j] != 0:
                axes = _AXES[i] + _AXES[j]
                table[f"I{k}{axes}"] = (float(b.inertia[i, j]), "kg m^2",
                                        f"inertia of body {k} about O{k}, {axes} in frame {k}")
        for i in range(3):
            if b.offset[i] != 0:
                table[f"p{k}{_AXES[i]}"] = (float(b.offset[i]), "m", f"offset of O{k} in frame {k - 1}, {_AXES[i]}")
    for i in range(3):
        if robot.gravity[i] != 0:
            table[f"g0{_AXES[i]}"] = (float(robot.gravity[i]), "m/s^2", f"gravity in T0, {_AXES[i]}0")
    return table


def _group_of(name: str) -> str:
    if name[0] in "mcI":
        return "inertial"
    if name[0] == "p":
        return "geometric"
    return "gravity"


def choose_parameters(symbols: str | Iterable[str], table: Mapping[str, Any], groups: Sequence[str] = ()) -> list[str]:
    """The names of ``table`` that ``symbols`` selects (``"all"``, ``"none"``, group names or parameter
    names), in the table's order; :class:`SymbolError` lists the valid ones for an unknown name.

    Examples
    --------
    >>> from serialdyn.symbolic import choose_parameters
    >>> table = {"m1": 2.0, "c1x": 0.5, "p1z": 0.1, "g0z": -9.81}
    >>> choose_parameters(["geometric", "m1"], table, ("inertial", "geometric", "gravity"))
    ['m1', 'p1z']
    >>> choose_parameters("all", table)
    ['m1', 'c1x', 'p1z', 'g0z']
    """
    items = [symbols] if isinstance(symbols, str) else list(symbols)
    chosen: list[str] = []
    for item in items:
        if item == "none":
            continue
        if item == "all":
            chosen.extend(table)
        elif item in groups:
            chosen.extend(n for n in table if _group_of(n) == item)
        elif item in table:
            chosen.append(item)
        else:
            valid = ", ".join(["none", "all", *groups, *table])
            raise SymbolError(f"unknown parameter or group {item!r}; valid: {valid}")
    return [n for n in table if n in set(chosen)]


def table_model(name: str, bodies: Sequence[Any], gravity: Sequence[Any], force_names: Sequence[str],
                parameters: Sequence[Parameter], points: Mapping[str, tuple[int, Sequence[Any]]],
                latex_names: Mapping[sympy.Symbol, str]) -> SymbolicModel:
    """A symbolic model from a body table whose constants are numbers or SymPy expressions.

    Parameters
    ----------
    name : str
    bodies : sequence
        Objects with the attributes of :class:`serialdyn.model.Body` that the recursion reads:
        ``name, joint, rotation`` (3x3), ``offset`` (3), ``mass, com`` (3), ``inertia`` (3x3, about
        O_k), ``joint_name``; the joint names become the joint symbols (``d`` and ``dd`` prefixed
        for rates and accelerations).
    gravity : sequence of 3
        Gravity in T0, m/s^2.
    force_names : sequence of str
        Names of the actuator forces, one per body.
    parameters : sequence of Parameter
        The parameters that are symbols in the table.
    points : mapping
        Named body points: name -> (0-based body index, position in the body frame).
    latex_names : mapping
        LaTeX of the parameter symbols.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> import numpy as np
    >>> import sympy
    >>> from serialdyn.symbolic import Parameter, table_model
    >>> m = sympy.Symbol("m")
    >>> lift = SimpleNamespace(name="lift", joint="prismatic", rotation=np.eye(3), offset=(0, 0, 0), mass=m,
    ...                        com=(0, 0, 0), inertia=np.zeros((3, 3)), joint_name="z")
    >>> model = table_model("lift", [lift], [0, 0, -9.81], ["f"], [Parameter(m, 2.0, "kg", "mass")], {},
    ...                     {m: "m"})
    >>> model.force_names, model.q, model.forces  # a vertical slide, N
    (('f',), (z,), (m*(ddz + 9.81),))
    """
    rows = tuple(SymbolicBody(b.name, JointType(b.joint), _matrix(b.rotation), _vector(b.offset), _plain(b.mass),
                              _vector(b.com), _matrix(b.inertia), b.joint_name) for b in bodies)
    joint_names = tuple(b.joint_name for b in rows)
    q, dq, ddq = _joint_symbols(joint_names)
    latex = _joint_latex(joint_names, q, dq, ddq)
    latex.update(latex_names)
    pts = {k: (body, _vector(pos)) for k, (body, pos) in points.items()}
    return SymbolicModel(name, rows, _vector(gravity), q, dq, ddq, joint_names, tuple(force_names), tuple(parameters),
                         pts, latex, _joint_plain(joint_names, q, dq, ddq))


@dataclass(frozen=True)
class MotionLaw:
    """Joint variables as expressions of time.

    Attributes
    ----------
    t : sympy.Symbol
        Time, s.
    q : tuple of expressions
        One per joint; ``dq`` and ``ddq`` are their exact time derivatives.
    parameters : tuple of Parameter
        The motion's parameters that are symbols.
    latex_names : dict
        LaTeX for these symbols and for t.
    plain_names : dict
        Plain-text names of the symbols that need one (others use :func:`plain_name`).

    Examples
    --------
    >>> import sympy
    >>> from serialdyn.symbolic import MotionLaw
    >>> t, w = sympy.symbols("t w")
    >>> law = MotionLaw(t, (sympy.sin(w * t),))
    >>> law.dq, law.ddq
    ((w*cos(t*w),), (-w**2*sin(t*w),))
    """

    t: sympy.Symbol
    q: tuple[sympy.Expr, ...]
    parameters: tuple[Parameter, ...] = ()
    latex_names: dict[sympy.Symbol, str] = field(default_factory=dict)
    plain_names: dict[sympy.Symbol, str] = field(default_factory=dict)

    @cached_property
    def dq(self) -> tuple[sympy.Expr, ...]:
        return tuple(sympy.diff(x, self.t) for x in self.q)

    @cached_property
    def ddq(self) -> tuple[sympy.Expr, ...]:
        return tuple(sympy.diff(x, self.t) for x in self.dq)


def exact_number(x: float):
    """A parameter value as an exact number when it is a short decimal (32 s, 0.5 1/s), so that
    the printed motion reads as the paper's; otherwise the float itself.

    Examples
    --------
    >>> import math
    >>> from serialdyn.symbolic import exact_number
    >>> exact_number(32.0), exact_number(0.5), exact_number(math.pi)
    (32, 1/2, 3.141592653589793)
    """
    f = float(x)
    r = sympy.nsimplify(f, rational=True)
    return r if float(r) == f and len(str(r)) <= 12 else f


def along_motion(exprs: Sequence[sympy.Expr], model: SymbolicModel, law: MotionLaw) -> tuple[sympy.Expr, ...]:
    """Substitute ``q(t)``, ``dq(t)``, ``ddq(t)`` of a motion law into expressions of the model.

    Examples
    --------
    >>> import numpy as np
    >>> import sympy
    >>> from serialdyn.model import Body, Robot
    >>> from serialdyn.symbolic import MotionLaw, along_motion, symbolic_model
    >>> arm = Body("arm", "revolute", mass=2.0, com=[0.5, 0, 0], inertia=np.diag([0, 0.5, 0.5]), joint_name="phi")
    >>> model = symbolic_model(Robot("pendulum", (arm,), gravity=[0, -9.81, 0]))
    >>> t = sympy.Symbol("t")
    >>> along_motion(model.forces, model, MotionLaw(t, (t**2 / 2,)))  # uniformly accelerated, N m
    (9.81*cos(t**2/2) + 0.5,)
    """
    if len(law.q) != model.n:
        raise ValueError(f"motion law has {len(law.q)} joint expressions, model {model.name!r} has {model.n} joints")
    subs = dict(zip(model.q, law.q, strict=True))
    subs.update(zip(model.dq, law.dq, strict=True))
    subs.update(zip(model.ddq, law.ddq, strict=True))
    return tuple(sympy.sympify(e).xreplace(subs) for e in exprs)


# --- simplification ----------------------------------------------------------------------------

def tree_ops(expr: sympy.Basic) -> int:
    """Operations of an expression counted on its tree (every use of a shared subexpression
    counts), without walking the tree: shared subexpressions are counted once and weighted.

    Examples
    --------
    >>> import sympy
    >>> from serialdyn.symbolic import tree_ops
    >>> x, y = sympy.symbols("x y")
    >>> tree_ops(x * y + sympy.sin(x)), tree_ops((x * y)**2 + x * y)  # x*y counts at each use
    (3, 5)
    """
    memo: dict[int, int] = {}

    def size(e) -> int:
        key = id(e)
        if key in memo:
            return memo[key]
        n = 0 if not e.args else max(len(e.args) - 1, 1) + sum(size(a) for a in e.args)
        memo[key] = n
        return n

    return size(sympy.sympify(expr))


def simplify_force(expr: sympy.Expr, parameters: Iterable[sympy.Symbol], rates: Iterable[sympy.Symbol] = (),
                   trig: bool = True, deadline: float = math.inf) -> sympy.Expr:
    """Expand, group and simplify one small closed form.

    The terms are grouped by their monomial in the parameter symbols (``m3 l3``, ``J3``); the
    kinematic factor of each group is simplified with trigsimp, and groups with the same factor
    are merged, which gives the shape of the paper's formulas:
    ``(m1 + m2 + m3) ddlambda10 - m3 l3 / 2 (ddphi cos phi - dphi^2 sin phi)``. Without
    parameter symbols the terms are grouped by their monomial in the joint ``rates`` instead
    (accelerations, products of velocities, gravity), the form ``M(q) ddq + h(q, dq)``.
    With ``trig=False`` the arguments of the trigonometric functions are left as they are
    (for forms along a motion, where ``phi32(t)`` should stay recognisable). trigsimp is applied
    to factors of at most :data:`TRIGSIMP_MAX_OPS` operations, and not after ``deadline``
    (a ``time.perf_counter`` value).

    Examples
    --------
    >>> import sympy
    >>> from serialdyn.symbolic import simplify_force
    >>> m, phi, ddx = sympy.symbols("m phi ddx")
    >>> simplify_force(m * ddx * sympy.sin(phi)**2 + m * ddx * sympy.cos(phi)**2 + 2 * m, [m])
    m*(ddx + 2)
    """
    keys = set(parameters) or set(rates)
    expanded = sympy.expand(sympy.sympify(expr), deep=trig)
    groups: dict[sympy.Expr, list[sympy.Expr]] = defaultdict(list)
    for term in _without_residue(sympy.Add.make_args(expanded)):
        key, rest = [], []
        for factor in sympy.Mul.make_args(term):
            base = factor.base if factor.is_Pow and factor.exp.is_Integer else factor
            (key if base in keys else rest).append(factor)
        groups[sympy.Mul(*key)].append(sympy.Mul(*rest))
    merged: dict[sympy.Expr, list[sympy.Expr]] = defaultdict(list)
    for key, rest in groups.items():
        kin = sympy.Add(*rest)
        if trig and time.perf_counter() < deadline and sympy.count_ops(kin) <= TRIGSIMP_MAX_OPS:
            kin = sympy.trigsimp(kin)
        kin = sympy.factor_terms(kin)
        if kin != 0:
            merged[kin].append(key)
    out = []
    for kin, ks in merged.items():
        coeff = sympy.factor_terms(sympy.Add(*ks))
        out.append(coeff * kin)
    return sympy.Add(*out)


def _without_residue(terms: Sequence[sympy.Expr]) -> list[sympy.Expr]:
    coeffs = [t.as_coeff_Mul()[0] for t in terms]
    biggest = max((abs(float(c)) for c in coeffs), default=0.0)
    return [t for t, c in zip(terms, coeffs, strict=True)
            if not (c.is_Float and abs(float(c)) < RESIDUE_RTOL * biggest)]


@dataclass(frozen=True)
class ClosedForms:
    """Closed forms of some quantities, simplified where small enough.

    Attributes
    ----------
    names : tuple of str
        Plain names (``f10``).
    latex_heads : tuple of str
        LaTeX for the names (``f_{10}``).
    expressions : tuple of expressions
        One per name; where ``intermediates`` is not empty they use its symbols.
    intermediates : tuple of (Symbol, expression)
        Common subexpressions, in the order of evaluation (empty when all were simplified).
    simplified : tuple of bool
        Whether each expression was fully simplified.
    latex_names : dict
        LaTeX of every symbol.
    plain_names : dict
        Plain-text names of the symbols that need one (others use :func:`plain_name`).

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> from serialdyn.symbolic import model_forms, symbolic_model
    >>> forms = model_forms(symbolic_model(ttr_robot(), ["m2", "m3"]))
    >>> forms.names, forms.latex_heads, forms.simplified, forms.intermediates
    (('f10', 'f21', 'm32'), ('f_{10}', 'f_{21}', 'm_{32}'), (True, True, True), ())
    >>> forms.expressions[1]
    ddlambda21*(m2 + m3)
    """

    names: tuple[str, ...]
    latex_heads: tuple[str, ...]
    expressions: tuple[sympy.Expr, ...]
    intermediates: tuple[tuple[sympy.Symbol, sympy.Expr], ...]
    simplified: tuple[bool, ...]
    latex_names: dict[sympy.Symbol, str]
    plain_names: dict[sympy.Symbol, str] = field(default_factory=dict)


def closed_forms(exprs: Sequence[sympy.Expr], names: Sequence[str], latex_heads: Sequence[str],
                 parameters: Iterable[sympy.Symbol], rates: Iterable[sympy.Symbol],
                 latex_names: Mapping[sympy.Symbol, str], plain_names: Mapping[sympy.Symbol, str] | None = None,
                 max_ops: int = SIMPLIFY_MAX_OPS, budget_s: float = SIMPLIFY_BUDGET_S,
                 trig: bool = True) -> ClosedForms:
    """Simplify each expression of at most ``max_ops`` operations while the time budget lasts,
    keeping the simplified form where it is shorter than the expression; show the others
    through common subexpressions ``x_0, x_1, ...``.

    Examples
    --------
    >>> import sympy
    >>> from serialdyn.symbolic import closed_forms
    >>> m, x, ddx = sympy.symbols("m x ddx")
    >>> forms = closed_forms([m * ddx + 2 * m * ddx + m * x, (x + 1)**40], ["f", "g"], ["f", "g"], [m], [ddx], {},
    ...                      max_ops=50)
    >>> forms.expressions[0], forms.simplified
    (m*(3*ddx + x), (True, False))
    """
    params = tuple(parameters)
    rates = tuple(rates)
    start = time.perf_counter()
    out: list[sympy.Expr] = []
    done: list[bool] = []
    for e in exprs:
        e = sympy.sympify(e)
        size = tree_ops(e)
        simple = None
        if size <= max_ops and time.perf_counter() - start < budget_s:
            simple = simplify_force(e, params, rates, trig, start + budget_s)
            # An expansion longer than the recursion's own tree is no simplification.
            if tree_ops(simple) > size:
                simple = None
        out.append(e if simple is None else simple)
        done.append(simple is not None)
    intermediates: tuple = ()
    if not all(done):
        taken = [e for e, ok in zip(out, done, strict=True) if not ok]
        with distribute(False):
            repl, reduced = sympy.cse(taken, symbols=sympy.numbered_symbols("x_"), order="none")
        it = iter(reduced)
        out = [e if ok else next(it) for e, ok in zip(out, done, strict=True)]
        intermediates = tuple(repl)
    latex = dict(latex_names)
    for s, _ in intermediates:
        latex[s] = f"x_{{{s.name[2:]}}}"
    return ClosedForms(tuple(names), tuple(latex_heads), tuple(out), intermediates, tuple(done), latex,
                       dict(plain_names or {}))


def _force_latex(name: str) -> str:
    m = re.fullmatch(r"([A-Za-z]+)(\d+)", name)
    return f"{m.group(1)}_{{{m.group(2)}}}" if m else _latex_text(name)


_LATEX_SPECIAL = {c: "\\" + c for c in "_#$%&{} "} | {"\\": r"\backslash ", "~": r"\sim ", "^": r"\wedge "}


def _latex_text(name: str) -> str:
    r"""A name in upright type, its LaTeX special characters escaped (``shoulder_pan`` ->
    ``\mathrm{shoulder\_pan}``)."""
    return r"\mathrm{" + "".join(_LATEX_SPECIAL.get(c, c) for c in name) + "}"


def model_forms(model: SymbolicModel, **kw) -> ClosedForms:
    """Closed forms of the actuator forces of a model (eq. 20-21).

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> from serialdyn.symbolic import model_forms, symbolic_model
    >>> forms = model_forms(symbolic_model(ttr_robot()))  # numbers only: grouped as M(q) ddq + h(q, dq)
    >>> forms.expressions[1], forms.expressions[2]
    (4.0*ddlambda21, -0.1125*ddlambda10*cos(phi32) + 0.01125*ddphi32 + 1.103625*sin(phi32))
    """
    return closed_forms(model.forces, model.force_names, model.force_heads,
                        [p.symbol for p in model.parameters if p.unit != "m/s^2"],
                        model.ddq + model.dq, model.latex_names, model.plain_names, **kw)


def motion_forms(model: SymbolicModel, law: MotionLaw, forms: ClosedForms | None = None, **kw) -> ClosedForms:
    """Closed forms of the actuator forces along a motion law, as functions of t.

    ``forms`` are the model's closed forms (:func:`model_forms`); where they are fully simplified
    the motion is substituted into them, so that the result keeps their shape, otherwise into
    the raw recursion.

    Examples
    --------
    >>> from serialdyn.robots.ttr.symbolic import ttr_motion_law, ttr_symbolic_model
    >>> from serialdyn.symbolic import model_forms, motion_forms
    >>> model = ttr_symbolic_model()
    >>> forms = motion_forms(model, ttr_motion_law(), model_forms(model))
    >>> forms.names, forms.expressions[1]  # f21 along the paper's seam, N
    (('f10(t)', 'f21(t)', 'm32(t)'), 8*pi**2*r*(m2 + m3)*cos(2*pi*t/T)/T**2)
    """
    base = forms.expressions if forms is not None and not forms.intermediates else model.forces
    exprs = along_motion(base, model, law)
    params = [p.symbol for p in (*model.parameters, *law.parameters) if p.unit not in ("m/s^2",)]
    latex = {**model.latex_names, **law.latex_names}
    names = [f"{n}(t)" for n in model.force_names]
    heads = [f"{h}(t)" for h in model.force_heads]
    plain = {**model.plain_names, **law.plain_names}
    return closed_forms(exprs, names, heads, params, (), latex, plain, trig=False, **kw)


# --- output ------------------------------------------------------------------------------------

def canonical(expr: sympy.Expr) -> sympy.Expr:
    """``expr`` rebuilt with SymPy's automatic evaluation, the form ``sympy.sympify`` gives back
    when it reads the printed Python form (simplification may leave products such as
    ``(x - 1)/50`` unevaluated; they print differently from their evaluated form).

    Examples
    --------
    >>> import sympy
    >>> from serialdyn.symbolic import canonical
    >>> x = sympy.Symbol("x")
    >>> unevaluated = sympy.Mul(sympy.Rational(1, 50), x - 1, evaluate=False)
    >>> str(unevaluated), str(canonical(unevaluated))
    ('(x - 1)/50', 'x/50 - 1/50')
    """
    memo: dict[int, sympy.Basic] = {}

    def rebuild(e: sympy.Basic) -> sympy.Basic:
        key = id(e)
        if key not in memo:
            memo[key] = e.func(*(rebuild(a) for a in e.args)) if e.args else e
        return memo[key]

    return rebuild(sympy.sympify(expr))


class _LatexDigits(LatexPrinter):
    """SymPy's LaTeX printer with floating-point numbers shown to a number of significant digits."""

    def __init__(self, digits: int | None, symbol_names: Mapping[sympy.Symbol, str]):
        super().__init__({"symbol_names": dict(symbol_names)})
        self._digits = digits

    def _print_Float(self, expr):
        return super()._print_Float(sympy.Float(expr, self._digits) if self._digits else expr)


class _StrDigits(StrPrinter):
    """SymPy's str printer with floating-point numbers shown to a number of significant digits."""

    def __init__(self, digits: int | None):
        super().__init__({"full_prec": False})
        self._digits = digits

    def _print_Float(self, expr):
        return super()._print_Float(sympy.Float(expr, self._digits) if self._digits else expr)


def latex_of(expr: sympy.Expr, forms: ClosedForms, digits: int | None = None) -> str:
    """LaTeX of a closed form with the model's notation, numbers to ``digits`` significant digits.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> from serialdyn.symbolic import latex_of, model_forms, symbolic_model
    >>> forms = model_forms(symbolic_model(ttr_robot(), ["m2", "m3"]))
    >>> print(latex_of(forms.expressions[1], forms))
    \\ddot{\\lambda}_{21} \\left(m_{2} + m_{3}\\right)
    """
    return _LatexDigits(digits, forms.latex_names).doprint(canonical(expr))


def python_of(expr: sympy.Expr, digits: int | None = None) -> str:
    """A SymPy-readable form, numbers to ``digits`` significant digits.

    Examples
    --------
    >>> import sympy
    >>> from serialdyn.symbolic import python_of
    >>> phi = sympy.Symbol("phi32")
    >>> python_of(1.1036250001 * sympy.sin(phi), digits=4)
    '1.104*sin(phi32)'
    """
    return _StrDigits(digits).doprint(canonical(expr))


def format_latex(sections: Sequence[tuple[str, ClosedForms]], digits: int | None = None) -> str:
    """An ``align`` environment per section, one equation per line.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> from serialdyn.symbolic import format_latex, model_forms, symbolic_model
    >>> forms = model_forms(symbolic_model(ttr_robot(), ["m2", "m3"]))
    >>> print(format_latex([("TTR robot", forms)]).splitlines()[3])
    f_{21} &= \\ddot{\\lambda}_{21} \\left(m_{2} + m_{3}\\right) \\\\
    """
    lines = []
    for title, forms in sections:
        lines.append(f"% {title}")
        lines.append(r"\begin{align}")
        rows = [f"{forms.latex_names[s]} &= {latex_of(e, forms, digits)}" for s, e in forms.intermediates]
        rows += [f"{h} &= {latex_of(e, forms, digits)}"
                 for h, e in zip(forms.latex_heads, forms.expressions, strict=True)]
        lines.extend(r + (r" \\" if i < len(rows) - 1 else "") for i, r in enumerate(rows))
        lines.append(r"\end{align}")
    return "\n".join(lines) + "\n"


def format_python(sections: Sequence[tuple[str, ClosedForms]], digits: int | None = None) -> str:
    """``name = expression`` lines that ``sympy.sympify`` reads back (names with ``(t)`` become
    ``name_t``).

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> from serialdyn.symbolic import format_python, model_forms, symbolic_model
    >>> forms = model_forms(symbolic_model(ttr_robot()))
    >>> print(format_python([("TTR robot", forms)], digits=4))
    # TTR robot
    f10 = 7.5*ddlambda10 - 0.1125*ddphi32*cos(phi32) + 0.1125*dphi32**2*sin(phi32)
    f21 = 4.0*ddlambda21
    m32 = -0.1125*ddlambda10*cos(phi32) + 0.01125*ddphi32 + 1.104*sin(phi32)
    <BLANKLINE>
    """
    lines = []
    for title, forms in sections:
        lines.append(f"# {title}")
        lines += [f"{s.name} = {python_of(e, digits)}" for s, e in forms.intermediates]
        lines += [f"{python_name(n)} = {python_of(e, digits)}"
                  for n, e in zip(forms.names, forms.expressions, strict=True)]
    return "\n".join(lines) + "\n"


_PLAIN_GREEK = {"lambda": "λ", "phi": "φ", "nu": "ν", "theta": "θ"}


def plain_name(name: str) -> str:
    """A symbol name with Greek letters spelled as such (``lambda10`` -> ``λ10``).

    Examples
    --------
    >>> from serialdyn.symbolic import plain_name
    >>> plain_name("lambda10"), plain_name("phi32"), plain_name("m3")
    ('λ10', 'φ32', 'm3')
    """
    for word, letter in _PLAIN_GREEK.items():
        if name.startswith(word):
            return letter + name[len(word):]
    return name


def _plain_names(forms: ClosedForms, expr: sympy.Expr) -> dict[sympy.Symbol, sympy.Symbol]:
    out = {}
    for s in expr.free_symbols:
        out[s] = sympy.Symbol(forms.plain_names.get(s, plain_name(s.name)))
    return out


def plain_of(expr: sympy.Expr, forms: ClosedForms, digits: int | None = None) -> str:
    """A one-line form with Greek letters and primes for time derivatives (``λ10''``).

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> from serialdyn.symbolic import model_forms, plain_of, symbolic_model
    >>> forms = model_forms(symbolic_model(ttr_robot()))
    >>> plain_of(forms.expressions[2], forms, digits=4)
    "-0.1125*λ10''*cos(φ32) + 0.01125*φ32'' + 1.104*sin(φ32)"
    """
    expr = canonical(expr)
    return _StrDigits(digits).doprint(expr.xreplace(_plain_names(forms, expr)))


def format_markdown(title: str, intro: str, parameter_rows: Sequence[Parameter],
                    variable_rows: Sequence[tuple[str, str, str]],
                    sections: Sequence[tuple[str, str, ClosedForms]], digits: int | None = None,
                    latex_names: Mapping[sympy.Symbol, str] | None = None) -> str:
    """A Markdown page: the parameters, the joint variables, then one equation per actuator
    (LaTeX display math and a plain one-line form), section by section.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> from serialdyn.symbolic import format_markdown, model_forms, symbolic_model
    >>> model = symbolic_model(ttr_robot(), ["m3"])
    >>> forms = model_forms(model)
    >>> page = format_markdown("TTR robot", "Its forces.", model.parameters, [], [("Forces", "", forms)], 6,
    ...                        model.latex_names)
    >>> print("\\n".join(page.splitlines()[4:9]))
    ## Parameters
    <BLANKLINE>
    | symbol | meaning | value | unit |
    | --- | --- | --- | --- |
    | $m_{3}$ | mass of body 3 (arm) | 1.5 | kg |
    """
    names = dict(latex_names or {})
    out = [f"# {title}", "", intro, ""]
    if parameter_rows:
        out += ["## Parameters", "", "| symbol | meaning | value | unit |", "| --- | --- | --- | --- |"]
        for p in parameter_rows:
            sym = names.get(p.symbol, sympy.latex(p.symbol))
            out.append(f"| ${sym}$ | {p.meaning} | {p.value:.6g} | {p.unit} |")
        out.append("")
    if variable_rows:
        out += ["## Joint variables", "", "| symbol | joint | unit |", "| --- | --- | --- |"]
        out += [f"| ${s}$ | {j} | {u} |" for s, j, u in variable_rows]
        out += ["", "Dots (and primes in the plain forms) are time derivatives.", ""]
    for heading, text, forms in sections:
        out += [f"## {heading}", ""]
        if text:
            out += [text, ""]
        if forms.intermediates:
            out += ["Intermediate quantities (common subexpressions):", "", "$$", r"\begin{aligned}"]
            out += [f"{forms.latex_names[s]} &= {latex_of(e, forms, digits)} \\\\" for s, e in forms.intermediates]
            out += [r"\end{aligned}", "$$", ""]
        for name, head, e in zip(forms.names, forms.latex_heads, forms.expressions, strict=True):
            out += [f"**{name}**", "", "$$", f"{head} = {latex_of(e, forms, digits)}", "$$", "",
                    "```text", f"{name} = {plain_of(e, forms, digits)}", "```", ""]
    return "\n".join(out)
