"""Inverse dynamics by Lagrange's equations, derived in SymPy and evaluated as generated NumPy code.

An implementation independent of both the virtual-powers code (eq. 20-21 of the seed paper) and
the Newton-Euler recursion: nothing here propagates velocities or forces. The positions and
orientations of the bodies are built symbolically from the robot's constants, the kinetic and
potential energies

.. math::
    T = \\sum_k \\tfrac12 m_k \\dot r_{C_k}\\cdot\\dot r_{C_k} + \\tfrac12\\,\\Omega_k^T I_k\\,\\Omega_k,
    \\qquad V = -\\sum_k m_k\\, g\\cdot r_{C_k},

with ``r_{C_k}(q)`` the centre of mass of body k in T0, ``dr_C/dt = (dr_C/dq) dq`` and the angular
velocity in the body frame from ``Omega~ = a_{k0} d(a_{k0}^T)/dt`` (``a_{k0}^T`` being the
orientation of frame k in T0), and Lagrange's equations

.. math::
    \\frac{d}{dt}\\frac{\\partial T}{\\partial\\dot q_i} - \\frac{\\partial T}{\\partial q_i}
        + \\frac{\\partial V}{\\partial q_i} = Q_i

are written in the mass-matrix form ``Q = M(q) ddq + C(q, dq) + G(q)`` with
``M = d^2T / d dq^2``, ``C_i = sum_j d^2T/(d dq_i d q_j) dq_j - dT/dq_i`` and ``G = dV/dq``.

Differentiating the fully nested product of n rotations makes SymPy's expression trees grow
exponentially with n, so the derivation names every position, orientation and partial derivative
entry as an intermediate symbol and differentiates by the chain rule through them; the
intermediates become the common subexpressions of the generated code. The derivation is cached
per robot in memory and limited to :data:`MAX_JOINTS` joints.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np
import sympy as sp
from sympy.printing.numpy import NumPyPrinter

from serialdyn.dynamics.common import JointForces, Method, check_finite
from serialdyn.model import JointType, Robot
from serialdyn.motion.core import Motion

MAX_JOINTS = 6
"""Largest chain derived symbolically; beyond it the derivation takes too long to be a cross-check."""


class _Program:
    """Named intermediates (``w0 = expr0``, ``w1 = expr1(w0)``, ...) and their partial derivatives.

    ``diff(expr, x)`` is the total partial derivative of ``expr`` with respect to the variable ``x``,
    through every intermediate in it; the derivative of an intermediate is itself an intermediate,
    computed once.
    """

    def __init__(self) -> None:
        self.defs: dict[sp.Symbol, sp.Expr] = {}
        self._depends: dict[sp.Symbol, frozenset[sp.Symbol]] = {}
        self._derivative: dict[tuple[sp.Symbol, sp.Symbol], sp.Expr] = {}
        self._origin: dict[sp.Symbol, tuple[sp.Symbol, sp.Symbol]] = {}
        self._rank: dict[sp.Symbol, int] = {}

    def variables(self, *groups: Iterable[sp.Symbol]) -> None:
        """Declare the variables in a fixed order, so that mixed second derivatives are made once."""
        for x in (x for group in groups for x in group):
            self._rank.setdefault(x, len(self._rank))

    def define(self, expr) -> sp.Expr:
        expr = sp.sympify(expr)
        if expr.is_Number or expr.is_Symbol:
            return expr
        symbol = sp.Symbol(f"w{len(self.defs)}")
        self._depends[symbol] = self._variables(expr)
        self.defs[symbol] = expr
        return symbol

    def _variables(self, expr: sp.Expr) -> frozenset[sp.Symbol]:
        out: set[sp.Symbol] = set()
        for s in expr.free_symbols:
            out |= self._depends.get(s, {s})
        return frozenset(out)

    def diff(self, expr, x: sp.Symbol) -> sp.Expr:
        return self._diff(sp.sympify(expr), x)

    def _diff(self, e: sp.Expr, x: sp.Symbol) -> sp.Expr:
        # One pass of the chain and product rules; SymPy's own diff would walk ``e`` once per symbol.
        if e.is_Number:
            return sp.S.Zero
        if e.is_Symbol:
            if e == x:
                return sp.S.One
            if e in self.defs and x in self._depends[e]:
                return self._diff_symbol(e, x)
            return sp.S.Zero
        if e.is_Add:
            return _sum([self._diff(a, x) for a in e.args])
        if e.is_Mul:
            terms = []
            for i, a in enumerate(e.args):
                da = self._diff(a, x)
                if da is not sp.S.Zero:
                    terms.append(_product([*e.args[:i], da, *e.args[i + 1:]]))
            return _sum(terms)
        if e.is_Pow and e.exp.is_Integer:
            return e.exp * e.base ** (e.exp - 1) * self._diff(e.base, x)
        if isinstance(e, sp.cos):
            return -sp.sin(e.args[0]) * self._diff(e.args[0], x)
        if isinstance(e, sp.sin):
            return sp.cos(e.args[0]) * self._diff(e.args[0], x)
        raise TypeError(f"no derivative rule for {type(e).__name__}: {e}")

    def _diff_symbol(self, s: sp.Symbol, x: sp.Symbol) -> sp.Expr:
        key = (s, x)
        if key not in self._derivative:
            parent, y = self._origin.get(s, (None, None))
            if parent is not None and self._rank[x] < self._rank[y]:
                # d/dx (dp/dy) = d/dy (dp/dx): differentiate in the declared order of the variables.
                self._derivative[key] = self.diff(self.diff(parent, x), y)
            else:
                self._derivative[key] = self.define(self.diff(self.defs[s], x))
                if self._derivative[key] in self.defs:
                    self._origin.setdefault(self._derivative[key], (s, x))
        return self._derivative[key]

    def needed(self, exprs: Iterable[sp.Expr]) -> list[tuple[sp.Symbol, sp.Expr]]:
        """The definitions that ``exprs`` use, in the order they were made (dependencies first)."""
        used: set[sp.Symbol] = set()
        stack = [s for e in exprs for s in e.free_symbols if s in self.defs]
        while stack:
            s = stack.pop()
            if s not in used:
                used.add(s)
                stack.extend(t for t in self.defs[s].free_symbols if t in self.defs)
        return [(s, e) for s, e in self.defs.items() if s in used]


def _sum(terms: list[sp.Expr]) -> sp.Expr:
    # Unevaluated: SymPy's canonical ordering of each new sum and product is the derivation's main
    # cost and buys nothing here, as the expressions are only differentiated and printed.
    terms = [t for t in terms if t is not sp.S.Zero]
    if not terms:
        return sp.S.Zero
    return terms[0] if len(terms) == 1 else sp.Add(*terms, evaluate=False)


def _product(factors: list[sp.Expr]) -> sp.Expr:
    factors = [f for f in factors if f is not sp.S.One]
    if any(f is sp.S.Zero for f in factors):
        return sp.S.Zero
    if not factors:
        return sp.S.One
    return factors[0] if len(factors) == 1 else sp.Mul(*factors, evaluate=False)


class _KernelPrinter(NumPyPrinter):
    """Prints sums and products in the order they are held, with explicit parentheses.

    The generated kernel is run, never read; SymPy's default printer orders the terms of every sum
    and inspects signs, which costs more than the derivation itself for six joints.
    """

    def _print_Add(self, expr, order=None):
        return " + ".join(self._print(a) for a in expr.args)

    def _print_Mul(self, expr):
        return "*".join(self._print(a) if a.is_Symbol else f"({self._print(a)})" for a in expr.args)

    def _print_Pow(self, expr, rational=False):
        return f"({self._print(expr.base)})**({self._print(expr.exp)})"


def _number(x: float) -> sp.Expr:
    # Exact zeros and units keep the trees small (many constant rotations are permutations).
    if x == 0.0:
        return sp.S.Zero
    if x == 1.0:
        return sp.S.One
    if x == -1.0:
        return sp.S.NegativeOne
    return sp.Float(float(x), 17)


def _matrix(values: np.ndarray) -> list[list[sp.Expr]]:
    return [[_number(x) for x in row] for row in np.asarray(values)]


def _vector(values: np.ndarray) -> list[sp.Expr]:
    return [_number(x) for x in np.asarray(values)]


def _mat_mul(a, b) -> list[list[sp.Expr]]:
    return [[sum((a[i][m] * b[m][j] for m in range(3)), sp.S.Zero) for j in range(3)] for i in range(3)]


def _mat_vec(a, v) -> list[sp.Expr]:
    return [sum((a[i][m] * v[m] for m in range(3)), sp.S.Zero) for i in range(3)]


def _dot(u, v) -> sp.Expr:
    return sum((u[i] * v[i] for i in range(3)), sp.S.Zero)


@dataclass(frozen=True)
class LagrangeModel:
    """Generated mass matrix and bias of one robot, from Lagrange's equations.

    Attributes
    ----------
    n : int
        Number of joints.
    kernel : callable
        The lambdified ``(q, dq) -> (upper triangle of M row by row, C + G)``, each argument a
        sequence of n arrays over samples.
    """

    n: int
    kernel: Callable

    def terms(self, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``M(q)`` (N, n, n) in kg, kg m or kg m^2 and ``C(q, dq) + G(q)`` (N, n) in N or N m,
        from q and dq of shape (N, n)."""
        samples = q.shape[0]
        upper, bias = self.kernel(tuple(q.T), tuple(dq.T))
        mass = np.empty((samples, self.n, self.n))
        index = 0
        for i in range(self.n):
            for j in range(i, self.n):
                mass[:, i, j] = mass[:, j, i] = np.broadcast_to(upper[index], samples)
                index += 1
        h = np.column_stack([np.broadcast_to(b, samples) for b in bias])
        return mass, h


@dataclass(frozen=True)
class _Constants:
    """The numbers of a robot that enter its dynamics, hashable (the key of the derivation cache)."""

    joints: tuple[str, ...]
    rotations: tuple[tuple[float, ...], ...]
    offsets: tuple[tuple[float, ...], ...]
    masses: tuple[float, ...]
    coms: tuple[tuple[float, ...], ...]
    inertias_com: tuple[tuple[float, ...], ...]
    gravity: tuple[float, ...]

    @classmethod
    def of(cls, robot: Robot) -> _Constants:
        def flat(arrays) -> tuple[tuple[float, ...], ...]:
            return tuple(tuple(float(x) for x in np.ravel(a)) for a in arrays)

        bodies = robot.bodies
        return cls(
            joints=tuple(b.joint.value for b in bodies),
            rotations=flat(b.rotation for b in bodies),
            offsets=flat(b.offset for b in bodies),
            masses=tuple(b.mass for b in bodies),
            coms=flat(b.com for b in bodies),
            inertias_com=flat(b.inertia_com for b in bodies),
            gravity=tuple(float(x) for x in robot.gravity),
        )


def lagrange_model(robot: Robot) -> LagrangeModel:
    """Derive (or fetch from the in-memory cache) the Lagrange model of ``robot``."""
    if robot.n > MAX_JOINTS:
        from serialdyn.resources import ResourceError

        raise ResourceError(
            f"robot {robot.name!r} has {robot.n} joints; the symbolic Lagrange method is limited to "
            f"{MAX_JOINTS} joints (use {Method.NEWTON_EULER.value!r} or {Method.VIRTUAL_POWERS.value!r})"
        )
    return _derive(_Constants.of(robot))


@functools.lru_cache(maxsize=32)
def _derive(constants: _Constants) -> LagrangeModel:
    n = len(constants.joints)
    q = sp.symbols(f"q1:{n + 1}")
    dq = sp.symbols(f"dq1:{n + 1}")
    prog = _Program()
    prog.variables(q, dq)
    orientation = _matrix(np.eye(3))
    origin: list[sp.Expr] = [sp.S.Zero] * 3
    gravity = _vector(constants.gravity)
    upper = {(i, j): sp.S.Zero for i in range(n) for j in range(i, n)}
    potential = sp.S.Zero
    for k in range(n):
        rotation = np.reshape(constants.rotations[k], (3, 3))
        origin = [prog.define(origin[i] + _mat_vec(orientation, _vector(constants.offsets[k]))[i]) for i in range(3)]
        fixed = [[prog.define(x) for x in row] for row in _mat_mul(orientation, _matrix(rotation.T))]
        if constants.joints[k] == JointType.REVOLUTE.value:
            c, s = sp.cos(q[k]), sp.sin(q[k])
            orientation = [[prog.define(f[0] * c + f[1] * s), prog.define(f[1] * c - f[0] * s), f[2]] for f in fixed]
        else:
            orientation = fixed
            origin = [prog.define(origin[i] + q[k] * fixed[i][2]) for i in range(3)]
        com = [prog.define(origin[i] + _mat_vec(orientation, _vector(constants.coms[k]))[i]) for i in range(3)]
        joints = range(k + 1)
        # Columns of dr_C/dq and of the body-frame angular velocity, Omega~ = R^T dR/dt with
        # R = a_{k0}^T the orientation of frame k in T0.
        linear = [[prog.diff(com[i], q[j]) for i in range(3)] for j in joints]
        angular = []
        for j in joints:
            rate = [[prog.diff(orientation[a][b], q[j]) for b in range(3)] for a in range(3)]
            column = [[orientation[m][c] for m in range(3)] for c in range(3)]
            d_column = [[rate[m][c] for m in range(3)] for c in range(3)]
            angular.append([prog.define(_dot(column[2], d_column[1])), prog.define(_dot(column[0], d_column[2])),
                            prog.define(_dot(column[1], d_column[0]))])
        velocity = [sum((linear[j][i] * dq[j] for j in joints), sp.S.Zero) for i in range(3)]
        omega = [sum((angular[j][i] * dq[j] for j in joints), sp.S.Zero) for i in range(3)]
        inertia = _matrix(np.reshape(constants.inertias_com[k], (3, 3)))
        mass = _number(constants.masses[k])
        kinetic_k = mass * _dot(velocity, velocity) / 2 + _dot(omega, _mat_vec(inertia, omega)) / 2
        for i in joints:
            momentum_k = prog.diff(kinetic_k, dq[i])
            for j in range(i, k + 1):
                upper[i, j] += prog.diff(momentum_k, dq[j])
        potential -= mass * _dot(gravity, com)
    # T = 1/2 dq^T M dq with M = d^2 T / d dq^2 named entry by entry, so that Lagrange's equations
    # differentiate n (n + 1) / 2 short expressions rather than the whole energy.
    mass_matrix = {key: prog.define(value) for key, value in upper.items()}
    kinetic = sum((mass_matrix[i, j] * dq[i] * dq[j] * (sp.S.Half if i == j else sp.S.One)
                   for i, j in mass_matrix), sp.S.Zero)
    momentum = [kinetic.diff(dq[i]) for i in range(n)]
    upper_out = [momentum[i].diff(dq[j]) for i in range(n) for j in range(i, n)]
    bias = [
        sum((prog.diff(momentum[i], q[j]) * dq[j] for j in range(n)), sp.S.Zero)
        - prog.diff(kinetic, q[i]) + prog.diff(potential, q[i])
        for i in range(n)
    ]
    outputs = [upper_out, bias]

    def program(exprs):
        flat = [e for group in exprs for e in group]
        defs = prog.needed(flat)
        extra, reduced = sp.cse(flat, symbols=sp.numbered_symbols("x"), optimizations=None)
        sizes = [len(group) for group in exprs]
        split = [reduced[sum(sizes[:g]):sum(sizes[:g + 1])] for g in range(len(sizes))]
        return defs + extra, split

    printer = _KernelPrinter({"fully_qualified_modules": False})
    kernel = sp.lambdify((q, dq), outputs, modules="numpy", cse=program, printer=printer)
    return LagrangeModel(n, kernel)


def lagrange(robot: Robot, motion: Motion) -> JointForces:
    """Actuator forces and torques along ``motion`` from Lagrange's equations.

    Parameters
    ----------
    robot : Robot
        At most :data:`MAX_JOINTS` joints.
    motion : Motion
        With ``motion.n == robot.n``.

    Returns
    -------
    JointForces
        ``Q = M(q) ddq + C(q, dq) + G(q)``, shape (N, n), in N or N m.
    """
    motion.require_joints(robot)
    model = lagrange_model(robot)
    with np.errstate(over="ignore", invalid="ignore"):
        # An overflow is reported by check_finite, with the joint and the sample.
        mass, bias = model.terms(motion.q, motion.dq)
        out = np.einsum("nij,nj->ni", mass, motion.ddq) + bias
    check_finite(out, robot.joint_names, motion.t, f"{robot.name}: Lagrange force", robot=robot,
                 motion=motion)
    return JointForces.of(robot, motion.t, out, Method.LAGRANGE.value)
