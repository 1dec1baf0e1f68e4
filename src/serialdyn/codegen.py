"""Generated kernels: the closed-form model as straight-line, common-subexpression-eliminated code.

The numeric recursion of eq. (3)-(21) of the seed paper is run once on traced scalars (see
:class:`serialdyn._vec.Tape`) with the robot's numbers baked in: what it records, each distinct
operation once and with constants folded, is a :class:`ScalarProgram` of scalar assignments
(:func:`inverse_dynamics_program`). SymPy expressions become such programs too
(:func:`scalar_program`; a motion law of t fused with the recursion in
:func:`motion_law_program`). A program is printed three times:

- a NumPy function, vectorised over a chunk of samples (no Python loop over samples);
- a numba function (optional ``jit`` extra), a parallel loop over blocks of samples whose body
  is the same scalar code, with sine and cosine in pairs from :mod:`serialdyn._fasttrig` so that
  LLVM vectorises it; compiled once and cached by numba;
- a C function, the same loop compiled ahead of its first call by the machine's C compiler into a
  shared library in the cache (:mod:`serialdyn._ckernel`), which a new process loads in a
  millisecond without importing numba.

Both are written to a cache directory (``$SERIALDYN_CACHE`` or ``~/.cache/serialdyn``), one file
per kernel, named by a SHA-256 key of what the kernel computes (the robot's full numeric
description, the key of a motion law, or the expressions themselves), the serialdyn version,
:data:`GENERATOR_VERSION` and the source of :mod:`serialdyn._fasttrig`. Each file carries its key
and a checksum of its body: a file whose key or checksum does not match, or that does not load, is
regenerated.

This module imports SymPy only where SymPy expressions are given: generating the kernel of a
robot needs none, and neither does loading any kernel from the cache. numba is imported on the
first call of a numba variant; :meth:`Kernel.auto` answers with the C variant (or the NumPy one)
meanwhile.

Operation counts: :func:`recursion_op_count` counts the operations that the numeric recursion
performs per sample by running it once on an instrumented scalar type (exact zeros and ones are
skipped by ``_vec`` exactly as for NumPy arrays); :func:`program_op_count` counts those of the
generated code, as printed.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import importlib.util
import json
import math
import os
import sys
import threading
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType, SimpleNamespace
from typing import Any

import numpy as np

from serialdyn import __version__
from serialdyn import _vec as V
from serialdyn.dynamics.common import JointForces, Method
from serialdyn.dynamics.powers import virtual_powers_components
from serialdyn.io.output import write_file
from serialdyn.kinematics import chain_state
from serialdyn.model import Robot
from serialdyn.motion.core import Motion
from serialdyn.progress import waiting

GENERATOR_VERSION = "3"
"""Changes whenever the generated code changes for the same input; part of every cache key."""

CACHE_ENV = "SERIALDYN_CACHE"
"""Environment variable naming the cache directory."""

DEFAULT_CHUNK = 16384
"""Samples per call of a NumPy kernel: its temporaries stay in cache, Python overhead is amortised."""

AUTO_WAIT_SAMPLES = 500_000
"""Samples from which :meth:`Kernel.auto` waits for the numba variant rather than evaluating the
NumPy one: about where the NumPy variant of a 6-joint arm (some 400 ns per sample) takes as long
as numba's start in a new process."""

_HEADER = "# serialdyn generated kernel"


class JitUnavailableError(ImportError):
    """The numba backend was asked for but numba is not installed.

    Examples
    --------
    >>> from serialdyn.codegen import JitUnavailableError
    >>> issubclass(JitUnavailableError, ImportError)  # raised by backend="numba" without numba
    True
    """


# --- operation counts ----------------------------------------------------------------------------

@dataclass(frozen=True)
class OpCount:
    """Floating-point operations per sample.

    Attributes
    ----------
    additions : int
        Additions and subtractions.
    multiplications : int
    divisions : int
    negations : int
        Sign changes that are not folded into a subtraction.
    trig : int
        Calls of sin and cos.
    other : int
        Calls of other functions (sqrt, exp, ...).

    Examples
    --------
    >>> from serialdyn.codegen import OpCount
    >>> count = OpCount(additions=7, multiplications=15, trig=2)
    >>> count.total
    24
    """

    additions: int = 0
    multiplications: int = 0
    divisions: int = 0
    negations: int = 0
    trig: int = 0
    other: int = 0

    @property
    def total(self) -> int:
        return self.additions + self.multiplications + self.divisions + self.negations + self.trig + self.other

    @classmethod
    def of(cls, tally: Counter) -> OpCount:
        return cls(tally["add"], tally["mul"], tally["div"], tally["neg"], tally["trig"], tally["other"])


class _Counted:
    """A scalar that records every arithmetic operation made on it into a shared tally."""

    __slots__ = ("_tally",)

    def __init__(self, tally: Counter):
        self._tally = tally

    def _op(self, kind: str) -> _Counted:
        self._tally[kind] += 1
        return _Counted(self._tally)

    def __add__(self, other):
        return self._op("add")

    __radd__ = __add__
    __sub__ = __add__
    __rsub__ = __add__

    def __mul__(self, other):
        return self._op("mul")

    __rmul__ = __mul__

    def __truediv__(self, other):
        return self._op("div")

    __rtruediv__ = __truediv__

    def __neg__(self):
        return self._op("neg")

    def __pow__(self, exponent):
        self._tally["mul"] += max(int(exponent) - 1, 0)
        return _Counted(self._tally)


def recursion_op_count(robot: Robot) -> OpCount:
    """Operations per sample of the numeric recursion (eq. 3-21 as ``kinematics.chain_state`` and
    ``virtual_powers_components`` evaluate them), counted on an instrumented scalar.

    The operations between constants of the robot (done once, not per sample) are not counted.

    Examples
    --------
    >>> from serialdyn.codegen import recursion_op_count
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> recursion_op_count(ttr_robot())
    OpCount(additions=19, multiplications=33, divisions=0, negations=16, trig=2, other=0)
    """
    tally: Counter = Counter()

    def trig_fn(_x):
        tally["trig"] += 1
        return _Counted(tally)

    trig = SimpleNamespace(sin=trig_fn, cos=trig_fn)
    joints = [[_Counted(tally) for _ in range(robot.n)] for _ in range(3)]
    state = chain_state(robot.bodies, *joints, trig=trig)
    virtual_powers_components(robot.bodies, state, robot.gravity)
    return OpCount.of(tally)


# --- the scalar program ----------------------------------------------------------------------------

@dataclass(frozen=True)
class Argument:
    """An input array of a kernel: ``symbols`` are its columns (SymPy symbols for
    :func:`expression_kernel`, or names); one symbol with ``vector=False``: an array (N,).

    Examples
    --------
    >>> import sympy
    >>> from serialdyn.codegen import Argument
    >>> q = Argument("q", sympy.symbols("q1 q2"))
    >>> t = Argument("t", (sympy.Symbol("t"),), vector=False)
    >>> q.width, t.width, t.vector
    (2, 1, False)
    """

    name: str
    symbols: tuple[Any, ...]
    vector: bool = True

    @property
    def width(self) -> int:
        return len(self.symbols)


Operand = int | float
"""A value of a :class:`ScalarProgram`: an int indexes its values (the input columns, then the
results of its operations), a float is a constant."""

OPERATIONS = {"add": 2, "sub": 2, "mul": 2, "div": 2, "neg": 1, "sin": 1, "cos": 1, "tan": 1, "exp": 1,
              "log": 1, "sqrt": 1, "abs": 1, "arctan2": 2, "pow": 2}
"""The operations of a scalar program and their number of operands."""

_UFUNCS = {np.add: "add", np.subtract: "sub", np.multiply: "mul", np.divide: "div", np.negative: "neg",
           np.sin: "sin", np.cos: "cos", np.tan: "tan", np.exp: "exp", np.log: "log", np.sqrt: "sqrt",
           np.absolute: "abs", np.arctan2: "arctan2", np.power: "pow"}
_UFUNC_OF = {v: k for k, v in _UFUNCS.items()}


@dataclass(frozen=True)
class ScalarProgram:
    """Straight-line code on scalars: value ``k`` is input column ``k`` (the columns of the
    ``arguments`` in order) for ``k < inputs``, else the result of ``operations[k - inputs]``,
    each an operation name of :data:`OPERATIONS` and its operands; then one operand per output.

    Examples
    --------
    >>> import sympy
    >>> from serialdyn.codegen import Argument, scalar_program
    >>> x, y = sympy.symbols("x y")
    >>> program = scalar_program([sympy.sin(x) * y + sympy.sin(x), sympy.sin(x)**2], [Argument("v", (x, y))])
    >>> program.inputs, program.operations  # sin(x) once, as value 2
    (2, (('sin', (0,)), ('mul', (1, 2)), ('add', (2, 3)), ('mul', (2, 2))))
    >>> program.outputs
    (4, 5)
    """

    arguments: tuple[Argument, ...]
    operations: tuple[tuple[str, tuple[Operand, ...]], ...]
    outputs: tuple[Operand, ...]

    @property
    def inputs(self) -> int:
        return sum(a.width for a in self.arguments)


def _is_ref(x: Operand) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


class _Builder:
    """Records the operations of a scalar program once each (identical operations on identical
    operands share one value: common subexpressions), folding constants where the result is
    exact to rounding: ``c (d x)`` is ``(c d) x``, ``c x + d x`` is ``(c + d) x``, ``c x - c y``
    is ``c (x - y)``, ``-(c x)`` is ``(-c) x``, ``a + (-b)`` is ``a - b``."""

    def __init__(self, inputs: int):
        self.inputs = inputs
        self.ops: list[tuple[str, tuple[Operand, ...]]] = []
        self._memo: dict[tuple, int] = {}

    def _op(self, ref: Operand) -> tuple[str, tuple[Operand, ...]] | None:
        return self.ops[ref - self.inputs] if _is_ref(ref) and ref >= self.inputs else None

    def _scaled(self, x: Operand) -> tuple[float, Operand]:
        """``(c, y)`` with ``x = c y`` (c = 1 when ``x`` is no product by a constant)."""
        op = self._op(x)
        if op is not None and op[0] == "mul" and not _is_ref(op[1][0]):
            return op[1][0], op[1][1]
        if op is not None and op[0] == "neg":
            return -1.0, op[1][0]
        return 1.0, x

    def emit(self, name: str, *args: Operand) -> Operand:
        args = tuple(a if _is_ref(a) else float(a) for a in args)
        if not any(_is_ref(a) for a in args):
            with np.errstate(all="ignore"):
                return float(_UFUNC_OF[name](*args))
        if name == "neg":
            c, y = self._scaled(args[0])
            return y if c == -1.0 else self.mul(-c, y) if c != 1.0 else self._record(name, args)
        if name in ("add", "sub"):
            return self._sum(name, *args)
        if name == "mul":
            return self.mul(*args)
        return self._record(name, args)

    def mul(self, a: Operand, b: Operand) -> Operand:
        if not _is_ref(a) or not _is_ref(b):
            c, x = (a, b) if not _is_ref(a) else (b, a)
            if c == 0.0:
                # Dropped as the recursion drops products by exact zeros (inputs are finite).
                return 0.0
            if c == 1.0:
                return x
            d, y = self._scaled(x)
            c *= d
            if c == -1.0:
                return self._record("neg", (y,))
            return y if c == 1.0 else self._record("mul", (c, y))
        ca, a = self._scaled(a)
        cb, b = self._scaled(b)
        prod = self._record("mul", tuple(sorted((a, b))))
        return self.mul(ca * cb, prod) if ca * cb != 1.0 else prod

    def _sum(self, name: str, a: Operand, b: Operand) -> Operand:
        sign = 1.0 if name == "add" else -1.0
        if not _is_ref(b):
            if b == 0.0:
                return a
            return self._record("add", (a, sign * b)) if sign * b > 0 else self._record("sub", (a, -sign * b))
        if not _is_ref(a):
            if a == 0.0:
                return self.mul(sign, b)
        ca, x = self._scaled(a) if _is_ref(a) else (a, None)
        cb, y = self._scaled(b)
        if x is not None and x == y and ca + sign * cb != 0.0:
            return self.mul(ca + sign * cb, x)
        if x is not None and abs(ca) != 1.0 and abs(ca) == abs(cb):
            # c x + c y is c (x + y): one multiplication fewer.
            return self.mul(ca, self._sum("add" if sign * cb == ca else "sub", x, y))
        if cb == -1.0:
            return self._sum("sub" if sign > 0 else "add", a, y)
        if name == "add" and ca == -1.0:
            return self._sum("sub", b, x)
        if name == "add":
            return self._record("add", tuple(sorted((a, b), key=lambda v: (_is_ref(v), v))))
        return self._record("sub", (a, b))

    def _record(self, name: str, args: tuple[Operand, ...]) -> int:
        key = (name, tuple((_is_ref(a), a) for a in args))
        ref = self._memo.get(key)
        if ref is None:
            self.ops.append((name, args))
            ref = self._memo[key] = self.inputs + len(self.ops) - 1
        return ref

    def program(self, arguments: Sequence[Argument], outputs: Sequence[Operand]) -> ScalarProgram:
        """The operations that ``outputs`` need, in the order they were recorded."""
        needed: set[int] = set()
        stack = [o for o in outputs if _is_ref(o)]
        while stack:
            ref = stack.pop()
            if ref not in needed:
                needed.add(ref)
                op = self._op(ref)
                if op is not None:
                    stack.extend(a for a in op[1] if _is_ref(a))
        kept = [k for k in range(len(self.ops)) if self.inputs + k in needed]
        renumber = {self.inputs + k: self.inputs + i for i, k in enumerate(kept)}

        def new(x: Operand) -> Operand:
            return renumber.get(x, x) if _is_ref(x) else x

        ops = tuple((self.ops[k][0], tuple(new(a) for a in self.ops[k][1])) for k in kept)
        return ScalarProgram(tuple(arguments), ops, tuple(new(o) for o in outputs))


def _replay(tape: V.Tape, builder: _Builder, value: dict[int, Operand]) -> Callable[[Any], Operand]:
    """Record the operations of ``tape`` into ``builder``, its variables being the operands
    ``value`` (by tape index); returns the operand of a traced value or a number."""
    def operand(x: Any) -> Operand:
        return value[x.index] if isinstance(x, V.Traced) else float(x)

    for i, (ufunc, args) in enumerate(tape._ops):
        if ufunc is not None:
            value[i] = builder.emit(_UFUNCS[ufunc], *(operand(a) for a in args))
        elif i not in value:
            raise ValueError("a variable of the tape is not among the kernel's inputs")
    return operand


def tape_program(tape: V.Tape, leaves: Sequence[V.Traced], outputs: Sequence[Any],
                 arguments: Sequence[Argument]) -> ScalarProgram:
    """The scalar program of ``outputs``, traced variables of ``tape`` (or numbers) that depend on
    ``leaves``, the input columns of ``arguments`` in order. No SymPy: the operations are those
    the numeric code performed, with constants folded (see :class:`_Builder`).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn import _vec as V
    >>> from serialdyn.codegen import Argument, tape_program
    >>> tape = V.Tape()
    >>> x, y = tape.variable(), tape.variable()
    >>> s = np.sin(x)
    >>> program = tape_program(tape, [x, y], [2.0 * (3.0 * s) + s * y, -(s * y)], [Argument("v", ("x", "y"))])
    >>> program.operations  # 6 sin(x) + sin(x) y, then -(sin(x) y): the product once
    (('sin', (0,)), ('mul', (6.0, 2)), ('mul', (1, 2)), ('add', (3, 4)), ('neg', (4,)))
    """
    builder = _Builder(len(leaves))
    operand = _replay(tape, builder, {leaf.index: k for k, leaf in enumerate(leaves)})
    return builder.program(arguments, [operand(o) for o in outputs])


def _sympy_operands(exprs: Sequence[Any], builder: _Builder, columns: dict) -> list[Operand]:
    """SymPy expressions as operands of ``builder``, shared subexpressions built once."""
    import sympy

    functions = {sympy.sin: "sin", sympy.cos: "cos", sympy.tan: "tan", sympy.exp: "exp", sympy.log: "log",
                 sympy.Abs: "abs", sympy.atan2: "arctan2"}
    memo: dict[Any, Operand] = {}
    unknown: set[str] = set()

    def power(x: Operand, k: int) -> Operand:
        result = None
        while k:
            if k & 1:
                result = x if result is None else builder.emit("mul", result, x)
            k >>= 1
            if k:
                x = builder.emit("mul", x, x)
        return result

    def build(e) -> Operand:
        if e in memo:
            return memo[e]
        if e.is_Symbol:
            if e not in columns:
                unknown.add(e.name)
                return 0.0
            out = columns[e]
        elif e.is_number:
            out = float(e)
        elif e.is_Add:
            out = 0.0
            for a in e.args:
                out = builder.emit("add", out, build(a))
        elif e.is_Mul:
            num: Operand = 1.0
            den: Operand = 1.0
            for f in e.args:
                if f.is_Pow and f.exp.is_Integer and f.exp < 0:
                    den = builder.emit("mul", den, power(build(f.base), int(-f.exp)))
                else:
                    num = builder.emit("mul", num, build(f))
            out = num if den == 1.0 else builder.emit("div", num, den)
        elif e.is_Pow:
            base, exp = e.base, e.exp
            if exp.is_Integer and exp > 0:
                out = power(build(base), int(exp))
            elif exp.is_Integer:
                out = builder.emit("div", 1.0, power(build(base), int(-exp)))
            elif exp == sympy.Rational(1, 2):
                out = builder.emit("sqrt", build(base))
            else:
                out = builder.emit("pow", build(base), build(exp))
        elif e.func in functions:
            out = builder.emit(functions[e.func], *(build(a) for a in e.args))
        else:
            raise ValueError(f"cannot generate code for {e.func.__name__} in {e}")
        memo[e] = out
        return out

    out = [build(sympy.sympify(e)) for e in exprs]
    if unknown:
        raise ValueError(f"the outputs depend on {', '.join(sorted(unknown))}, which are not among the kernel's inputs")
    return out


def scalar_program(outputs: Sequence[Any], arguments: Sequence[Argument]) -> ScalarProgram:
    """The scalar program of SymPy expressions of the ``arguments``' symbols: each distinct
    subexpression computed once (common-subexpression elimination), constants folded.

    Examples
    --------
    >>> import sympy
    >>> from serialdyn.codegen import Argument, scalar_program
    >>> x, y = sympy.symbols("x y")
    >>> [name for name, _ in scalar_program([sympy.cos(x) * y, sympy.cos(x) + y], [Argument("v", (x, y))]).operations]
    ['cos', 'mul', 'add']
    >>> scalar_program([x * y], [Argument("v", (x,))])
    Traceback (most recent call last):
    ...
    ValueError: the outputs depend on y, which are not among the kernel's inputs
    """
    columns = {s: k for k, s in enumerate(s for a in arguments for s in a.symbols)}
    builder = _Builder(len(columns))
    return builder.program(arguments, _sympy_operands(outputs, builder, columns))


_KINDS = {"add": "add", "sub": "add", "mul": "mul", "div": "div", "neg": "neg", "sin": "trig", "cos": "trig",
          "tan": "trig"}


def program_op_count(program: ScalarProgram) -> OpCount:
    """Operations per sample of the generated code, as printed.

    Examples
    --------
    >>> import sympy
    >>> from serialdyn.codegen import Argument, program_op_count, scalar_program
    >>> x, y = sympy.symbols("x y")
    >>> program = scalar_program([sympy.sin(x) * y + sympy.sin(x), sympy.sin(x)**2], [Argument("v", (x, y))])
    >>> program_op_count(program)  # one sine, shared
    OpCount(additions=1, multiplications=2, divisions=0, negations=0, trig=1, other=0)
    """
    return OpCount.of(Counter(_KINDS.get(name, "other") for name, _ in program.operations))


def _names(program: ScalarProgram) -> list[str]:
    names = [f"{a.name}_{j}" for a in program.arguments for j in range(a.width)]
    return names + [f"x{k}" for k in range(len(program.operations))]


def _expression(name: str, args: list[str], module: str) -> str:
    if name in ("add", "sub", "mul", "div"):
        a, b = args
        return f"{a} {dict(add='+', sub='-', mul='*', div='/')[name]} {b}"
    if name == "neg":
        return f"-{args[0]}"
    if name == "pow":
        return f"{args[0]}**{args[1]}"
    if module == "math":
        name = {"arctan2": "atan2", "abs": "fabs"}.get(name, name)
    return f"{module}.{name}({', '.join(args)})"


def _text(x: Operand, names: Sequence[str]) -> str:
    if _is_ref(x):
        return names[x]
    if not math.isfinite(x):
        raise ValueError(f"a constant of the kernel is {x!r}; the expressions must have finite constants")
    return repr(x) if x >= 0 else f"({x!r})"


def _input_lines(program: ScalarProgram, numba: bool, indent: str) -> list[str]:
    lines = []
    for a in program.arguments:
        for j in range(a.width):
            if a.vector:
                src = f"{a.name}_rows[{j}, i]" if numba else f"{a.name}[{j}]"
            else:
                src = f"{a.name}[i]" if numba else a.name
            lines.append(f"{indent}{a.name}_{j} = {src}")
    return lines


def numpy_source(program: ScalarProgram) -> str:
    """``evaluate(*arrays, out)``: vectorised over a chunk of samples. Vector arguments come
    joint-major, shape (width, N); scalar arguments (N,); ``out`` has shape (N, outputs).
    Each intermediate array is freed after its last use.

    Examples
    --------
    >>> import numpy as np
    >>> import sympy
    >>> from serialdyn.codegen import Argument, numpy_source, scalar_program
    >>> x, y = sympy.symbols("x y")
    >>> source = numpy_source(scalar_program([x * y, x + y], [Argument("v", (x, y))]))
    >>> namespace = {}
    >>> exec(source, namespace)
    >>> out = np.empty((2, 2))
    >>> namespace["evaluate"](np.array([[1.0, 3.0], [2.0, 4.0]]), out)  # v joint-major: (width, N)
    >>> print(out)
    [[ 2.  3.]
     [12.  7.]]
    """
    names = _names(program)
    base = program.inputs
    last: dict[int, int] = {}
    for k, (_, args) in enumerate(program.operations):
        for a in args:
            if _is_ref(a) and a >= base:
                last[a] = k
    for o in program.outputs:
        if _is_ref(o) and o >= base:
            last[o] = len(program.operations)
    frees: dict[int, list[int]] = {}
    for ref, k in last.items():
        frees.setdefault(k, []).append(ref)
    args = ", ".join(a.name for a in program.arguments)
    lines = ["import numpy as np", "", "", f"def evaluate({args}, out):"]
    lines += _input_lines(program, False, "    ")
    for k, (name, operands) in enumerate(program.operations):
        lines.append(f"    {names[base + k]} = {_expression(name, [_text(a, names) for a in operands], 'np')}")
        if k in frees:
            lines.append("    del " + ", ".join(names[r] for r in sorted(frees[k])))
    for j, o in enumerate(program.outputs):
        lines.append(f"    out[:, {j}] = {_text(o, names)}")
    return "\n".join(lines) + "\n"


NUMBA_FASTMATH = frozenset({"contract"})
"""numba ``fastmath`` flags of the per-block loops, which inline
:func:`serialdyn._fasttrig.sincos_in_range` (its tests use the same): products and sums may fuse
into FMA instructions. That changes none of the exact steps of its reduction (every product there
is exact), and it keeps sin and cos within 1 ulp."""

NUMBA_BLOCK = 128
"""Samples per block of a numba kernel: each thread takes whole blocks, whose transposed inputs
stay in the first-level cache; the range of the sine and cosine arguments is checked
once per block (see :func:`numba_source`)."""


def _numba_body(program: ScalarProgram, indent: str) -> tuple[list[str], list[str]]:
    """The scalar code of sample ``i`` of a block, sin and cos computed in pairs by
    ``sincos_in_range``: one call per distinct argument, placed before the first statement that
    needs it. Also returns the names of the arguments of these calls."""
    names = _names(program)
    base = program.inputs
    pairs: dict[Operand, int] = {}
    lines = _input_lines(program, True, indent)
    for k, (name, operands) in enumerate(program.operations):
        if name in ("sin", "cos"):
            arg = operands[0]
            if arg not in pairs:
                pairs[arg] = len(pairs)
                lines.append(f"{indent}_s{pairs[arg]}, _c{pairs[arg]} = sincos_in_range({names[arg]})")
            names[base + k] = f"_{name[0]}{pairs[arg]}"
            continue
        lines.append(f"{indent}{names[base + k]} = {_expression(name, [_text(a, names) for a in operands], 'math')}")
    width = len(program.outputs)
    for j, o in enumerate(program.outputs):
        lines.append(f"{indent}out[{width}*i + {j}] = {_text(o, names)}")
    return lines, [names[a] for a in pairs]


def _numba_block(program: ScalarProgram) -> list[str]:
    """A function ``block(n, *flat inputs, flat out) -> outside`` that evaluates ``n`` samples and
    tells whether an argument of ``sincos_in_range`` left its range. It first copies each vector
    input into rows (``q_rows[j, i]``): the loop over the samples then reads with unit stride, and
    LLVM vectorises it (with numba 0.68 on AVX2 it did not with loads of stride 6, but did with
    stores of stride 3 and 6)."""
    args = ", ".join(a.name for a in program.arguments)
    flags = "{" + ", ".join(repr(f) for f in sorted(NUMBA_FASTMATH)) + "}"
    lines = [f"@numba.njit(fastmath={flags}, error_model='numpy', cache=True)", f"def block(n, {args}, out):"]
    vectors = [a for a in program.arguments if a.vector]
    for a in vectors:
        lines.append(f"    {a.name}_rows = np.empty(({a.width}, n))")
    if vectors:
        lines.append("    for i in range(n):")
        for a in vectors:
            lines.append(f"        for j in range({a.width}):")
            lines.append(f"            {a.name}_rows[j, i] = {a.name}[{a.width}*i + j]")
    body, checks = _numba_body(program, " " * 8)
    lines += ["    outside = False", "    for i in range(n):", *body]
    lines += [f"        outside |= abs({c}) > SINCOS_MAX" for c in checks]
    return [*lines, "    return outside", "", ""]


def numba_source(program: ScalarProgram) -> str:
    """``evaluate(*arrays, out) -> outside``: a parallel loop (numba ``prange``) over blocks of
    ``BLOCK`` (:data:`NUMBA_BLOCK`) samples. Vector arguments have shape (N, width), scalar
    arguments (N,), all C-contiguous; ``out`` has shape (N, outputs); ``outside[b]`` is true
    where block ``b`` has a sine or cosine argument outside the range of
    :func:`serialdyn._fasttrig.sincos_in_range` (or infinite): its samples in ``out`` are then
    not to be used (:meth:`Kernel.numba` evaluates them again with the NumPy variant).

    Each block is a call of ``block``, a loop over its samples that LLVM vectorises: the block's
    vector inputs are transposed to rows, and it is a function of its own (the same loop written
    in the body of the ``prange`` loop is not vectorised, with numba 0.68). Sines and cosines come
    in pairs from :func:`~serialdyn._fasttrig.sincos_in_range`, without branches.

    Examples
    --------
    >>> import sympy
    >>> from serialdyn.codegen import Argument, numba_source, scalar_program
    >>> x, y = sympy.symbols("x y")
    >>> source = numba_source(scalar_program([sympy.sin(x) * y], [Argument("v", (x, y))]))
    >>> "def evaluate(v, out):" in source, "numba.prange" in source, "sincos_in_range" in source
    (True, True, True)
    """
    args = ", ".join(a.name for a in program.arguments)
    first = program.arguments[0].name
    lines = ["import math", "", "import numba", "import numpy as np", "",
             "from serialdyn._fasttrig import SINCOS_MAX, sincos_in_range", "",
             f"BLOCK = {NUMBA_BLOCK}", "", ""]
    lines += _numba_block(program)
    width = {a.name: a.width if a.vector else 1 for a in program.arguments}
    flat = ", ".join(f"{a}.reshape({a}.size)" for a in width)
    views = ", ".join(f"_flat[{k}][{w}*_start:{w}*_stop]" if w > 1 else f"_flat[{k}][_start:_stop]"
                      for k, w in enumerate(width.values()))
    n_out = len(program.outputs)
    lines += ["@numba.njit(parallel=True, fastmath=False, error_model='numpy', cache=True)",
              f"def evaluate({args}, out):",
              f"    _n = {first}.shape[0]",
              f"    _flat = ({flat},)",
              "    _out = out.reshape(out.size)",
              "    _outside = np.zeros((_n + BLOCK - 1) // BLOCK, dtype=np.bool_)",
              "    for _block in numba.prange(_outside.shape[0]):",
              "        _start = _block * BLOCK",
              "        _stop = min(_start + BLOCK, _n)",
              f"        _outside[_block] = block(_stop - _start, {views}, _out[{n_out}*_start:{n_out}*_stop])",
              "    return _outside"]
    return "\n".join(lines) + "\n"


# --- cache --------------------------------------------------------------------------------------

def cache_dir(path: str | os.PathLike | None = None) -> Path:
    """The kernel cache: ``path``, else ``$SERIALDYN_CACHE``, else ``~/.cache/serialdyn``.

    Examples
    --------
    >>> import os
    >>> from serialdyn.codegen import CACHE_ENV, cache_dir
    >>> cache_dir("kernels").name, CACHE_ENV
    ('kernels', 'SERIALDYN_CACHE')
    >>> cache_dir() == (cache_dir(os.environ[CACHE_ENV]) if CACHE_ENV in os.environ
    ...                 else cache_dir(os.path.expanduser("~/.cache/serialdyn")))
    True
    """
    if path is not None:
        return Path(path)
    env = os.environ.get(CACHE_ENV)
    return Path(env) if env else Path.home() / ".cache" / "serialdyn"


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def _file_text(key: str, title: str, body: str) -> str:
    return f"{_HEADER}: {title}\n# key: {key}\n# checksum: {_digest(body)}\n{body}"


def _check_file(path: Path, key: str) -> str | None:
    """None when ``path`` holds the kernel of ``key`` intact, else why not."""
    try:
        text = path.read_text()
    except FileNotFoundError:
        return "not cached"
    except (OSError, UnicodeDecodeError) as exc:
        return f"unreadable ({exc})"
    lines = text.split("\n", 3)
    if len(lines) < 4 or not lines[0].startswith(_HEADER):
        return "not a generated kernel"
    if lines[1] != f"# key: {key}":
        return "key mismatch (stale)"
    if lines[2] != f"# checksum: {_digest(lines[3])}":
        return "checksum mismatch (modified or corrupt)"
    return None


def _import(path: Path, name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    # Registered under a name fixed by the key: numba's on-disk cache finds the module by it.
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
        if not callable(getattr(module, "evaluate", None)):
            raise ImportError(f"{path} defines no evaluate()")
    except BaseException:
        sys.modules.pop(name, None)
        raise
    return module


def _numba():
    try:
        import numba
    except ImportError as exc:
        raise JitUnavailableError(
            "the numba backend of the generated kernels needs numba, the optional 'jit' extra "
            "(pip install 'serialdyn[jit]'); the 'numpy' backend needs nothing more"
        ) from exc
    return numba


def _read_only(a: np.ndarray) -> np.ndarray:
    """A read-only view: numba compiles one machine code per writability of the inputs, so that
    every call (and the warm-up of :meth:`Kernel.auto`) takes the same one."""
    view = a.view()
    view.flags.writeable = False
    return view


def _compiler_installed() -> bool:
    from serialdyn._ckernel import compiler

    return compiler() is not None


def _numba_installed() -> bool:
    """Whether numba can be imported, without importing it (that takes about half a second)."""
    if "numba" in sys.modules:
        return sys.modules["numba"] is not None
    return importlib.util.find_spec("numba") is not None


@dataclass
class Kernel:
    """A generated kernel, loaded from the cache or freshly generated.

    Call it with the input arrays (time first): ``kernel(q, dq, ddq)`` for inverse dynamics,
    ``kernel(t)`` for a kernel of t; it returns an array (N, outputs). ``backend`` is
    ``"numpy"`` (default), ``"numba"``, ``"c"`` or ``"auto"`` (see :meth:`auto`).

    Attributes
    ----------
    name : str
    key : str
        SHA-256 of what the kernel computes, the serialdyn version and the generator version.
    arguments : tuple of (name, width or None)
        Input arrays: width columns, or None for an array (N,).
    outputs : int
    directory : Path
    origin : str
        ``"cache"`` or ``"generated"``.
    reason : str
        Why it was generated (``"not cached"``, ``"checksum mismatch ..."``), empty when cached.

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> import sympy
    >>> from serialdyn.codegen import Argument, expression_kernel
    >>> cache = tempfile.TemporaryDirectory()
    >>> x, y = sympy.symbols("x y")
    >>> kernel = expression_kernel("demo", [x * y, x + y], [Argument("v", (x, y))], directory=cache.name)
    >>> kernel.origin, kernel.reason, kernel.arguments, kernel.outputs
    ('generated', 'not cached', (('v', 2),), 2)
    >>> print(kernel(np.array([[1.0, 2.0], [3.0, 4.0]])))  # (N, width) in, (N, outputs) out
    [[ 2.  3.]
     [12.  7.]]
    >>> expression_kernel("demo", [x * y, x + y], [Argument("v", (x, y))], directory=cache.name).origin
    'cache'
    >>> cache.cleanup()
    """

    name: str
    key: str
    arguments: tuple[tuple[str, int | None], ...]
    outputs: int
    directory: Path
    origin: str
    reason: str
    _build: Callable[[], ScalarProgram]
    _numpy: ModuleType | None = None
    _numba_fn: Any = None
    _numba_block: int = 0
    _c_fn: Any = None
    _preparing: threading.Thread | None = None

    @property
    def numpy_path(self) -> Path:
        return self.directory / f"{self.name}-{self.key[:32]}-numpy.py"

    @property
    def numba_path(self) -> Path:
        return self.directory / f"{self.name}-{self.key[:32]}-numba.py"

    @property
    def c_path(self) -> Path:
        """The compiled C variant, for this kind of machine (:func:`serialdyn._ckernel.machine_tag`)."""
        from serialdyn._ckernel import machine_tag

        return self.directory / f"{self.name}-{self.key[:32]}-c-{machine_tag()}.so"

    def _load(self, path: Path, suffix: str, make: Callable[[ScalarProgram], str]):
        reason = _check_file(path, self.key)
        if reason is None:
            try:
                return _import(path, f"serialdyn_kernel_{self.key[:32]}_{suffix}")
            except Exception as exc:
                reason = f"does not load ({type(exc).__name__}: {exc})"
        with waiting(f"generating the {suffix} kernel {self.name} (once; cached in {self.directory})"):
            program = self._build()
            path.parent.mkdir(parents=True, exist_ok=True)
            write_file(path, _file_text(self.key, f"{self.name} ({suffix})", make(program)).encode())
        self.origin, self.reason = "generated", reason
        return _import(path, f"serialdyn_kernel_{self.key[:32]}_{suffix}")

    def load(self) -> Kernel:
        """Load (or generate) the NumPy variant now; returns self."""
        if self._numpy is None:
            self._numpy = self._load(self.numpy_path, "numpy", numpy_source)
        return self

    def numpy(self, *arrays, chunk: int = DEFAULT_CHUNK) -> np.ndarray:
        """Evaluate with NumPy, ``chunk`` samples at a time; returns (N, outputs)."""
        arrays, n = self._check(arrays)
        self.load()
        fn = self._numpy.evaluate
        cols = [np.ascontiguousarray(a.T) if w is not None else a
                for a, (_, w) in zip(arrays, self.arguments, strict=True)]
        out = np.empty((n, self.outputs))
        for start in range(0, n, chunk):
            sl = slice(start, start + chunk)
            fn(*[c[:, sl] if w is not None else c[sl] for c, (_, w) in zip(cols, self.arguments, strict=True)],
               out[sl])
        return out

    def numba(self, *arrays) -> np.ndarray:
        """Evaluate with the compiled numba variant (parallel over samples); returns (N, outputs).

        The blocks of samples in which a sine or cosine argument exceeds
        :data:`serialdyn._fasttrig.SINCOS_MAX` (1e6 rad) in magnitude, or is infinite, are
        evaluated by the NumPy variant instead.
        """
        _numba()
        arrays, n = self._check(arrays)
        if self._preparing is not None:
            self._preparing.join()
        out = np.empty((n, self.outputs))
        if n:
            inputs = [_read_only(np.ascontiguousarray(a)) for a in arrays]
            if self._numba_fn is not None and self._numba_fn.signatures:
                outside = self._numba_fn(*inputs, out)
            else:
                with waiting(f"loading or compiling the numba kernel {self.name} (once per machine)"):
                    self._prepare_numba()
                    outside = self._numba_fn(*inputs, out)
            for b in np.flatnonzero(outside):
                sl = slice(b * self._numba_block, (b + 1) * self._numba_block)
                out[sl] = self.numpy(*[a[sl] for a in arrays])
        return out

    def c(self, *arrays, threads: int | None = None) -> np.ndarray:
        """Evaluate with the C variant, compiled ahead of the call (:mod:`serialdyn._ckernel`): loaded
        in a millisecond from the cache, or compiled there first by the machine's C compiler; the
        samples shared among ``threads`` threads (default: the CPUs). Returns (N, outputs).

        Raises :class:`serialdyn._ckernel.CompilerError` where it must be compiled and no C
        compiler is available."""
        from serialdyn._ckernel import run

        arrays, n = self._check(arrays)
        out = np.empty((n, self.outputs))
        if n:
            if self._c_fn is None:
                self._prepare_c()
            run(self._c_fn, [np.ascontiguousarray(a) for a in arrays], out, threads)
        return out

    @property
    def c_ready(self) -> bool:
        """Whether the C variant is loaded in this process, or compiled in the cache (so that it loads at once)."""
        return self._c_fn is not None or self.c_path.is_file()

    def _prepare_c(self) -> None:
        """Load the C variant from the cache, or compile it there first."""
        from serialdyn import _ckernel

        path = self.c_path
        with contextlib.suppress(OSError):
            self._c_fn = _ckernel.load(path, len(self.arguments))
            return
        with waiting(f"compiling the C kernel {self.name} (once per machine; cached in {self.directory})"):
            _ckernel.build(_ckernel.c_source(self._build()), path)
        if self.origin == "cache" and not self.reason:
            self.reason = "C variant not cached"
        self._c_fn = _ckernel.load(path, len(self.arguments))

    def _prepare_numba(self) -> None:
        """Load (or generate and compile) the numba variant and run it once on one sample: numba
        then loads its machine code from its cache, or compiles it."""
        if self._numba_fn is None:
            module = self._load(self.numba_path, "numba", numba_source)
            self._numba_fn, self._numba_block = module.evaluate, module.BLOCK
        if not self._numba_fn.signatures:
            one = [_read_only(np.zeros((1, w) if w is not None else 1)) for _, w in self.arguments]
            self._numba_fn(*one, np.empty((1, self.outputs)))

    @property
    def numba_ready(self) -> bool:
        """Whether the numba variant is loaded and compiled in this process (its next call starts at once)."""
        fn = self._numba_fn
        return fn is not None and bool(fn.signatures) and (self._preparing is None or not self._preparing.is_alive())

    def auto(self, *arrays) -> np.ndarray:
        """Evaluate with the fastest variant ready at once: numba's where it is loaded in this
        process (or, from :data:`AUTO_WAIT_SAMPLES` samples on, once it is), else the compiled C
        variant where the cache holds it for this machine, else the NumPy variant. Meanwhile a background
        thread compiles the C variant into the cache if a C compiler is at hand, for the next
        processes, and loads (or compiles) the numba variant for the next calls. A new process's
        first call thus waits neither for numba's own start (importing numba and initialising its
        compiler take about half a second) nor for a compiler. Without numba and a compiler: the
        NumPy variant. All variants are the same program; their results agree to rounding."""
        if self.numba_ready:
            return self.numba(*arrays)
        if self._preparing is None and (_numba_installed() or _compiler_installed()):
            self._preparing = threading.Thread(target=self._prepare_quietly, name=f"kernel {self.name}", daemon=True)
            self._preparing.start()
        _, n = self._check(arrays)
        if n >= AUTO_WAIT_SAMPLES and _numba_installed():
            return self.numba(*arrays)
        if self._c_fn is not None or (self.c_path.is_file() and self._c_loads()):
            return self.c(*arrays)
        return self.numpy(*arrays)

    def _c_loads(self) -> bool:
        from serialdyn import _ckernel

        try:
            self._c_fn = _ckernel.load(self.c_path, len(self.arguments))
        except OSError:
            return False
        return True

    def _prepare_quietly(self) -> None:
        # A failure here is raised again, with its message, by the next c() or numba() call.
        if _compiler_installed() and not self.c_path.is_file():
            with contextlib.suppress(Exception):
                from serialdyn import _ckernel

                _ckernel.build(_ckernel.c_source(self._build()), self.c_path)
        if _numba_installed():
            with contextlib.suppress(Exception):
                self._prepare_numba()

    def __call__(self, *arrays, backend: str = "numpy") -> np.ndarray:
        if backend == "numpy":
            return self.numpy(*arrays)
        if backend == "numba":
            return self.numba(*arrays)
        if backend == "auto":
            return self.auto(*arrays)
        if backend == "c":
            return self.c(*arrays)
        raise ValueError(f"unknown backend {backend!r}; expected 'numpy', 'numba', 'c' or 'auto'")

    def _check(self, arrays) -> tuple[list[np.ndarray], int]:
        if len(arrays) != len(self.arguments):
            names = ", ".join(a for a, _ in self.arguments)
            raise TypeError(f"kernel {self.name!r} takes {len(self.arguments)} arrays ({names}), got {len(arrays)}")
        out = []
        n = None
        for a, (name, width) in zip(arrays, self.arguments, strict=True):
            arr = np.asarray(a, dtype=float)
            shape = "(N,)" if width is None else f"(N, {width})"
            if (width is None and arr.ndim != 1) or (width is not None and (arr.ndim != 2 or arr.shape[1] != width)):
                raise ValueError(f"kernel {self.name!r}: {name} must have shape {shape} (time first), got {arr.shape}")
            if n is not None and arr.shape[0] != n:
                raise ValueError(f"kernel {self.name!r}: {name} has {arr.shape[0]} samples, expected {n}")
            n = arr.shape[0]
            out.append(arr)
        return out, n


@functools.cache
def _fasttrig_digest() -> str:
    """SHA-256 of :mod:`serialdyn._fasttrig`'s source. Part of every key: numba's disk cache does not
    see changes in the functions that a cached function calls, and the numba kernels inline them."""
    return _digest(Path(__file__).with_name("_fasttrig.py").read_text())


def _kernel(name: str, key_data: Any, arguments: Sequence[tuple[str, int | None]], outputs: int,
            build: Callable[[], ScalarProgram], directory, load: bool = True) -> Kernel:
    payload = json.dumps({"what": key_data, "serialdyn": __version__, "generator": GENERATOR_VERSION,
                          "fasttrig": _fasttrig_digest()}, sort_keys=True)
    key = _digest(payload)
    kernel = Kernel(name, key, tuple(arguments), outputs, cache_dir(directory), "cache", "", build)
    return kernel.load() if load else kernel


def expression_kernel(name: str, outputs: Sequence[Any], arguments: Sequence[Argument],
                      directory: str | os.PathLike | None = None) -> Kernel:
    """A kernel of any SymPy expressions of the ``arguments``' symbols.

    For instance the forces of a symbolic model with ``q(t)`` substituted (see
    :func:`serialdyn.symbolic.along_motion`) and one scalar argument ``t``: the motion and the
    dynamics fused into one closed form of time.

    Parameters
    ----------
    name : str
        A file-name-safe label.
    outputs : sequence of expressions
    arguments : sequence of Argument
        ``Argument("q", (q1, q2, q3))`` for an input (N, 3); ``Argument("t", (t,), vector=False)``
        for an input (N,).

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> import sympy
    >>> from serialdyn.codegen import Argument, expression_kernel
    >>> cache = tempfile.TemporaryDirectory()
    >>> t, w = sympy.symbols("t w")
    >>> kernel = expression_kernel("swing", [0.02 * (1 - sympy.cos(sympy.pi * t))], [Argument("t", (t,), vector=False)],
    ...                            directory=cache.name)
    >>> print(kernel(np.array([0.0, 0.5, 1.0])).round(6))  # the paper's weave, rad
    [[0.  ]
     [0.02]
     [0.04]]
    >>> cache.cleanup()
    """
    import sympy

    outs = tuple(sympy.sympify(e) for e in outputs)
    args = tuple(arguments)
    key_data = {"expressions": [sympy.srepr(e) for e in outs],
                "arguments": [[a.name, [s.name for s in a.symbols], a.vector] for a in args]}
    spec = [(a.name, a.width if a.vector else None) for a in args]
    for a in args:
        if not a.vector and a.width != 1:
            raise ValueError(f"argument {a.name!r}: a scalar argument has exactly one symbol")
    return _kernel(name, key_data, spec, len(outs), lambda: scalar_program(outs, args), directory)


def robot_description(robot: Robot) -> dict:
    """Everything numeric that the inverse dynamics of ``robot`` depends on, exactly (floats
    as their shortest round-trip repr).

    Examples
    --------
    >>> from serialdyn.codegen import robot_description
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> description = robot_description(ttr_robot())
    >>> description["gravity"], [b["joint"] for b in description["bodies"]], description["bodies"][2]["mass"]
    ([0.0, 0.0, -9.81], ['prismatic', 'prismatic', 'revolute'], 1.5)
    """
    def arr(x):
        return np.asarray(x, dtype=float).tolist()

    return {
        "gravity": arr(robot.gravity),
        "bodies": [{"joint": b.joint.value, "rotation": arr(b.rotation), "offset": arr(b.offset),
                    "mass": float(b.mass), "com": arr(b.com), "inertia": arr(b.inertia)} for b in robot.bodies],
    }


def _safe_name(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name) or "robot"


def _joint_arguments(robot: Robot) -> tuple[Argument, ...]:
    return tuple(Argument(name, tuple(f"{name}{k + 1}" for k in range(robot.n))) for name in ("q", "dq", "ddq"))


def _recursion_outputs(robot: Robot, q: Sequence, dq: Sequence, ddq: Sequence) -> list:
    state = chain_state(robot.bodies, q, dq, ddq)
    return virtual_powers_components(robot.bodies, state, robot.gravity)


def inverse_dynamics_program(robot: Robot) -> ScalarProgram:
    """The actuator forces of eq. (20)-(21) of ``robot`` as a scalar program of (q, dq, ddq).

    The numeric recursion (eq. 3-21) is run once on traced joint variables
    (:class:`serialdyn._vec.Tape`): the program is the operations it performs after the exact
    zeros and ones of the robot are skipped, each distinct one once, with constants folded. No
    SymPy is involved, so its cost is that of one evaluation of the recursion in Python.

    Examples
    --------
    >>> from serialdyn.codegen import inverse_dynamics_program, program_op_count
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> program = inverse_dynamics_program(ttr_robot())
    >>> [a.name for a in program.arguments], len(program.outputs)
    (['q', 'dq', 'ddq'], 3)
    >>> program_op_count(program)
    OpCount(additions=8, multiplications=15, divisions=0, negations=1, trig=2, other=0)
    """
    from serialdyn.resources import check_symbolic_size

    check_symbolic_size(robot, "the generated kernel")
    tape = V.Tape()
    leaves = [tape.variable() for _ in range(3 * robot.n)]
    n = robot.n
    outputs = _recursion_outputs(robot, leaves[:n], leaves[n:2 * n], leaves[2 * n:])
    return tape_program(tape, leaves, outputs, _joint_arguments(robot))


def motion_law_program(robot: Robot, law: Any) -> ScalarProgram:
    """The actuator forces of ``robot`` along a motion law in closed form of t, as a scalar
    program of t: the law's joint expressions (a :class:`serialdyn.symbolic.MotionLaw`, SymPy
    expressions of ``law.t`` and their exact derivatives) fused with the recursion of
    eq. (3)-(21), run on them as in :func:`inverse_dynamics_program`.

    Examples
    --------
    >>> import numpy as np
    >>> import sympy
    >>> from serialdyn import Body, Robot
    >>> from serialdyn.codegen import motion_law_program
    >>> from serialdyn.symbolic import MotionLaw
    >>> t = sympy.Symbol("t")
    >>> lift = Robot("lift", (Body("slide", "prismatic", mass=2.0),), gravity=[0.0, 0.0, -9.81])
    >>> program = motion_law_program(lift, MotionLaw(t, (t**2,)))  # q = t^2: Q = 2 (2 + 9.81)
    >>> program.operations, program.outputs
    ((), (23.62,))
    """
    if len(law.q) != robot.n:
        raise ValueError(f"motion law has {len(law.q)} joint expressions, robot {robot.name!r} has {robot.n} joints")
    builder = _Builder(1)
    columns = {law.t: 0}
    q, dq, ddq = (_sympy_operands(exprs, builder, columns) for exprs in (law.q, law.dq, law.ddq))
    # The recursion on a tape whose leaves are the law's values, then both recorded as one program.
    tape = V.Tape()
    leaves = [tape.variable() for _ in range(3 * robot.n)]
    n = robot.n
    outputs = _recursion_outputs(robot, leaves[:n], leaves[n:2 * n], leaves[2 * n:])
    operand = _replay(tape, builder, {leaf.index: x for leaf, x in zip(leaves, (*q, *dq, *ddq), strict=True)})
    return builder.program((Argument("t", ("t",), vector=False),), [operand(o) for o in outputs])


def motion_law_kernel(name: str, robot: Robot, law: Callable[[], Any], law_key: Any,
                      directory: str | os.PathLike | None = None) -> Kernel:
    """The generated kernel of :func:`motion_law_program`: ``kernel(t) -> Q``, (N,) -> (N, n).

    ``law`` makes the motion law (called only when the kernel is generated); ``law_key`` is
    plain data (JSON) that identifies it, part of the cache key with :func:`robot_description`:
    a cached kernel loads without SymPy.

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> import sympy
    >>> from serialdyn import Body, Robot
    >>> from serialdyn.codegen import motion_law_kernel
    >>> from serialdyn.symbolic import MotionLaw
    >>> t = sympy.Symbol("t")
    >>> lift = Robot("lift", (Body("slide", "prismatic", mass=2.0),), gravity=[0.0, 0.0, -9.81])
    >>> kernel = motion_law_kernel("lift-sine", lift, lambda: MotionLaw(t, (sympy.sin(t),)), {"q": "sin t"},
    ...                            tempfile.mkdtemp())
    >>> tt = np.array([0.0, 1.0])
    >>> np.allclose(kernel(tt)[:, 0], 2.0 * (9.81 - np.sin(tt)))
    True
    """
    key = {"motion-law": law_key, "robot": robot_description(robot)}
    return _kernel(_safe_name(name), key, [("t", None)], robot.n, lambda: motion_law_program(robot, law()),
                   directory)


def inverse_dynamics_kernel(robot: Robot, directory: str | os.PathLike | None = None) -> Kernel:
    """The generated inverse-dynamics kernel of ``robot``: ``kernel(q, dq, ddq) -> Q``, each (N, n).

    The key is computed from :func:`robot_description` alone, so a cached kernel loads without
    any symbolic work.

    Examples
    --------
    >>> import tempfile
    >>> from serialdyn.codegen import inverse_dynamics_kernel
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> cache = tempfile.TemporaryDirectory()
    >>> kernel = inverse_dynamics_kernel(ttr_robot(), cache.name)
    >>> motion = ttr_motion(samples=5)
    >>> print(kernel(motion.q, motion.dq, motion.ddq)[0].round(6))  # f10, f21 (N), m32 (N m) at t = 0
    [-0.022207  0.030843  0.002221]
    >>> cache.cleanup()
    """
    return _invdyn_kernel(robot, directory, load=True)


def _invdyn_kernel(robot: Robot, directory, load: bool) -> Kernel:
    spec = [("q", robot.n), ("dq", robot.n), ("ddq", robot.n)]
    return _kernel(f"invdyn-{_safe_name(robot.name)}", {"inverse-dynamics": robot_description(robot)}, spec,
                   robot.n, lambda: inverse_dynamics_program(robot), directory, load)


def cached_inverse_dynamics_kernel(robot: Robot, backend: str = "numba",
                                   directory: str | os.PathLike | None = None) -> Kernel | None:
    """The generated inverse-dynamics kernel of ``robot`` if its ``backend`` variant is in the
    cache, else None; nothing is generated.

    Examples
    --------
    >>> import tempfile
    >>> from serialdyn.codegen import cached_inverse_dynamics_kernel, inverse_dynamics_kernel
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> cache = tempfile.TemporaryDirectory()
    >>> cached_inverse_dynamics_kernel(ttr_robot(), "numpy", cache.name) is None  # nothing generated
    True
    >>> _ = inverse_dynamics_kernel(ttr_robot(), cache.name)
    >>> cached_inverse_dynamics_kernel(ttr_robot(), "numpy", cache.name).origin
    'cache'
    >>> cache.cleanup()
    """
    kernel = _invdyn_kernel(robot, directory, load=False)
    if backend == "c":
        return kernel if kernel.c_path.is_file() else None
    path = kernel.numba_path if backend == "numba" else kernel.numpy_path
    return kernel if _check_file(path, kernel.key) is None else None


def generated_inverse_dynamics(robot: Robot, motion: Motion, backend: str = "numpy",
                               directory: str | os.PathLike | None = None) -> JointForces:
    """Actuator forces and torques along ``motion`` from the generated kernel (eq. 20-21 in closed form).

    Parameters
    ----------
    robot : Robot
    motion : Motion
        With ``motion.n == robot.n``.
    backend : {"numpy", "numba", "c", "auto"}
        ``"numba"`` needs the optional ``jit`` extra, ``"c"`` a C compiler the first time on a
        machine; ``"auto"`` is numba once it is loaded in this process, the C variant or NumPy until
        then (see :meth:`Kernel.auto`).
    directory : path, optional
        Kernel cache (default: ``$SERIALDYN_CACHE`` or ``~/.cache/serialdyn``).

    Returns
    -------
    JointForces
        ``Q`` of shape (N, n), in N or N m.

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from serialdyn.codegen import generated_inverse_dynamics
    >>> from serialdyn.dynamics import virtual_powers
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> cache = tempfile.TemporaryDirectory()
    >>> robot, motion = ttr_robot(), ttr_motion(samples=5)
    >>> forces = generated_inverse_dynamics(robot, motion, directory=cache.name)
    >>> forces.method, forces.Q.shape
    ('generated', (5, 3))
    >>> bool(np.allclose(forces.Q, virtual_powers(robot, motion).Q, rtol=1e-12, atol=1e-15))  # the recursion's
    True
    >>> cache.cleanup()
    """
    motion.require_joints(robot)
    kernel = inverse_dynamics_kernel(robot, directory)
    q = kernel(motion.q, motion.dq, motion.ddq, backend=backend)
    bad = ~np.isfinite(q)
    if bad.any():
        i, j = (int(x) for x in np.argwhere(bad)[0])
        raise FloatingPointError(f"{robot.name}: non-finite force for joint {robot.joint_names[j]!r} at sample {i} "
                                 f"(t = {motion.t[i]!r} s) from finite inputs")
    return JointForces.of(robot, motion.t, q, Method.GENERATED.value)


__all__ = [
    "AUTO_WAIT_SAMPLES", "CACHE_ENV", "DEFAULT_CHUNK", "GENERATOR_VERSION", "NUMBA_BLOCK", "NUMBA_FASTMATH", "Argument",
    "JitUnavailableError", "Kernel",
    "OpCount", "ScalarProgram", "cache_dir", "cached_inverse_dynamics_kernel", "expression_kernel",
    "generated_inverse_dynamics",
    "inverse_dynamics_kernel", "inverse_dynamics_program", "motion_law_kernel", "motion_law_program",
    "numba_source", "numpy_source", "program_op_count", "recursion_op_count", "robot_description", "scalar_program",
    "tape_program",
]
