"""Generated kernels: the closed-form model as straight-line, common-subexpression-eliminated code.

The recursion of eq. (3)-(21) of the seed paper is run once on symbols (see
:mod:`serialdyn.symbolic`) with the robot's numbers baked in; SymPy's ``cse`` turns the result into
a sequence of scalar assignments, which is printed twice:

- a NumPy function, vectorised over a chunk of samples (no Python loop over samples);
- a numba function (optional ``jit`` extra), a parallel loop over blocks of samples whose body
  is the same scalar code, with sine and cosine in pairs from :mod:`serialdyn._fasttrig` so that
  LLVM vectorises it; compiled once and cached by numba.

Both are written to a cache directory (``$SERIALDYN_CACHE`` or ``~/.cache/serialdyn``), one file
per kernel, named by a SHA-256 key of what the kernel computes (the robot's full numeric
description, or the expressions themselves), the serialdyn version, :data:`GENERATOR_VERSION` and
the source of :mod:`serialdyn._fasttrig`. Each file carries its key and a checksum of its body: a
file whose key or checksum does not match, or that does not load, is regenerated.

Operation counts: :func:`recursion_op_count` counts the operations that the numeric recursion
performs per sample by running it once on an instrumented scalar type (exact zeros and ones are
skipped by ``_vec`` exactly as for NumPy arrays); :func:`program_op_count` counts those of the
generated code, as printed.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import json
import os
import sys
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType, SimpleNamespace
from typing import Any

import numpy as np
import sympy
from sympy.core.parameters import distribute

from serialdyn import __version__
from serialdyn.dynamics.common import JointForces, Method
from serialdyn.dynamics.virtual_powers import virtual_powers_components
from serialdyn.io.output import write_file
from serialdyn.kinematics import chain_state
from serialdyn.model import Robot
from serialdyn.motion.core import Motion
from serialdyn.progress import waiting

GENERATOR_VERSION = "2"
"""Changes whenever the generated code changes for the same input; part of every cache key."""

CACHE_ENV = "SERIALDYN_CACHE"
"""Environment variable naming the cache directory."""

DEFAULT_CHUNK = 16384
"""Samples per call of a NumPy kernel: its temporaries stay in cache, Python overhead is amortised."""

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
    """An input array of a kernel: ``symbols`` are its columns (one symbol: an array (N,)).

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
    symbols: tuple[sympy.Symbol, ...]
    vector: bool = True

    @property
    def width(self) -> int:
        return len(self.symbols)


@dataclass(frozen=True)
class ScalarProgram:
    """Straight-line code: ``assignments`` in order, then one expression per output column.

    Examples
    --------
    >>> import sympy
    >>> from serialdyn.codegen import Argument, scalar_program
    >>> x, y = sympy.symbols("x y")
    >>> program = scalar_program([sympy.sin(x) * y + sympy.sin(x), sympy.sin(x)**2], [Argument("v", (x, y))])
    >>> program.assignments, program.outputs  # sin(x) once
    (((_cse0, sin(x)),), (_cse0*y + _cse0, _cse0**2))
    """

    arguments: tuple[Argument, ...]
    assignments: tuple[tuple[sympy.Symbol, sympy.Expr], ...]
    outputs: tuple[sympy.Expr, ...]


def scalar_program(outputs: Sequence[Any], arguments: Sequence[Argument]) -> ScalarProgram:
    """Common-subexpression elimination of ``outputs`` (SymPy's ``cse``).

    Numbers are not distributed over sums, so that the program keeps the factored shape of the
    recursion rather than its expansion.

    Examples
    --------
    >>> import sympy
    >>> from serialdyn.codegen import Argument, scalar_program
    >>> x, y = sympy.symbols("x y")
    >>> len(scalar_program([sympy.cos(x) * y, sympy.cos(x) + y], [Argument("v", (x, y))]).assignments)
    1
    >>> scalar_program([x * y], [Argument("v", (x,))])
    Traceback (most recent call last):
    ...
    ValueError: the outputs depend on y, which are not among the kernel's inputs
    """
    outs = [sympy.sympify(e) for e in outputs]
    with distribute(False):
        repl, reduced = sympy.cse(outs, symbols=sympy.numbered_symbols("_cse"), order="none")
    # Checked after elimination: free_symbols walks a tree, and the recursion's trees are DAGs.
    known = {s for a in arguments for s in a.symbols} | {s for s, _ in repl}
    for e in (*(x for _, x in repl), *reduced):
        extra = sympy.sympify(e).free_symbols - known
        if extra:
            names = ", ".join(sorted(s.name for s in extra))
            raise ValueError(f"the outputs depend on {names}, which are not among the kernel's inputs")
    return ScalarProgram(tuple(arguments), tuple(repl), tuple(reduced))


_FUNCTIONS = {sympy.sin: ("sin", "trig"), sympy.cos: ("cos", "trig"), sympy.tan: ("tan", "trig"),
              sympy.exp: ("exp", "other"), sympy.log: ("log", "other"), sympy.atan2: ("arctan2", "other"),
              sympy.Abs: ("abs", "other")}


class _Printer:
    """Prints SymPy expressions as Python arithmetic and counts the operations it prints."""

    def __init__(self, names: dict[sympy.Symbol, str], module: str, numba: bool):
        self.names = names
        self.module = module
        self.numba = numba
        self.tally: Counter = Counter()

    def __call__(self, e: sympy.Basic) -> str:
        if e.is_Symbol:
            return self.names[e]
        if e.is_Number or e.is_NumberSymbol:
            return repr(float(e))
        if e.is_Add:
            return self._add(e)
        if e.is_Mul:
            return self._mul(e)
        if e.is_Pow:
            return self._pow(e)
        if e.func in _FUNCTIONS:
            name, kind = _FUNCTIONS[e.func]
            if self.numba:
                name = {"arctan2": "atan2", "abs": "fabs"}.get(name, name)
            self.tally[kind] += 1
            return f"{self.module}.{name}({', '.join(self(a) for a in e.args)})"
        raise ValueError(f"cannot generate code for {e.func.__name__} in {e}")

    def _atom(self, e: sympy.Basic) -> str:
        text = self(e)
        if e.is_Add or (e.is_Number and e < 0) or (e.is_Mul and e.could_extract_minus_sign()):
            return f"({text})"
        return text

    def _add(self, e: sympy.Add) -> str:
        def negative(t) -> bool:
            return (t.is_Number or t.is_Mul) and t.could_extract_minus_sign()

        # Positive terms first, numbers last: a leading minus would cost a negation.
        terms = sorted(e.args, key=lambda t: (negative(t), bool(t.is_Number)))
        parts = []
        for i, t in enumerate(terms):
            neg = negative(t)
            body = self._atom(-t) if neg else self(t)
            if i == 0:
                if neg:
                    self.tally["neg"] += 1
                parts.append(f"-{body}" if neg else body)
            else:
                self.tally["add"] += 1
                parts.append(f" - {body}" if neg else f" + {body}")
        return "".join(parts)

    def _mul(self, e: sympy.Mul) -> str:
        coeff, factors = e.as_coeff_mul()
        num, den = [], []
        for f in factors:
            if f.is_Pow and f.exp.is_Integer and f.exp < 0:
                den.append(f.base ** (-f.exp))
            else:
                num.append(f)
        sign = ""
        if coeff == -1:
            sign = "-"
            self.tally["neg"] += 1
        elif coeff != 1:
            num.insert(0, coeff)
        if not num:
            num = [sympy.Integer(1)]
        self.tally["mul"] += len(num) - 1
        text = "*".join(self._atom(f) for f in num)
        if den:
            self.tally["div"] += 1
            self.tally["mul"] += len(den) - 1
            d = "*".join(self._atom(f) for f in den)
            text = f"{text}/{d}" if len(den) == 1 and den[0].is_Symbol else f"{text}/({d})"
        return sign + text

    def _pow(self, e: sympy.Pow) -> str:
        base, exp = e.base, e.exp
        if exp.is_Integer and exp < 0:
            self.tally["div"] += 1
            inner = base if exp == -1 else base ** (-exp)
            return f"1.0/{self._atom(inner)}" if inner.is_Symbol else f"1.0/({self(inner)})"
        if exp.is_Integer:
            k = int(exp)
            self.tally["mul"] += k - 1
            if base.is_Symbol and k <= 3:
                return "*".join([self(base)] * k)
            return f"{self._atom(base)}**{k}"
        self.tally["other"] += 1
        if exp == sympy.Rational(1, 2):
            return f"{self.module}.sqrt({self(base)})"
        return f"{self._atom(base)}**{self._atom(exp)}"


def _code_names(program: ScalarProgram, numba: bool) -> dict[sympy.Symbol, str]:
    names: dict[sympy.Symbol, str] = {}
    for a in program.arguments:
        for j, s in enumerate(a.symbols):
            names[s] = f"{a.name}_{j}"
    for i, (s, _) in enumerate(program.assignments):
        names[s] = f"x{i}"
    return names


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


def _last_uses(program: ScalarProgram) -> dict[int, list[sympy.Symbol]]:
    """For each assignment index, the temporaries whose last use it is (to free NumPy memory)."""
    last: dict[sympy.Symbol, int] = {}
    temps = {s for s, _ in program.assignments}
    n = len(program.assignments)
    for i, (_, e) in enumerate(program.assignments):
        for s in e.free_symbols & temps:
            last[s] = i
    for e in program.outputs:
        for s in sympy.sympify(e).free_symbols & temps:
            last[s] = n
    out: dict[int, list[sympy.Symbol]] = {}
    for s, i in last.items():
        if i < n:
            out.setdefault(i, []).append(s)
    return out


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
    printer = _Printer(_code_names(program, False), "np", False)
    for _, e in program.assignments:
        printer(e)
    for e in program.outputs:
        if not sympy.sympify(e).is_Number:
            printer(sympy.sympify(e))
    return OpCount.of(printer.tally)


def numpy_source(program: ScalarProgram) -> str:
    """``evaluate(*arrays, out)``: vectorised over a chunk of samples. Vector arguments come
    joint-major, shape (width, N); scalar arguments (N,); ``out`` has shape (N, outputs).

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
    names = _code_names(program, False)
    printer = _Printer(names, "np", False)
    args = ", ".join(a.name for a in program.arguments)
    lines = ["import numpy as np", "", "", f"def evaluate({args}, out):"]
    lines += _input_lines(program, False, "    ")
    frees = _last_uses(program)
    for i, (s, e) in enumerate(program.assignments):
        lines.append(f"    {names[s]} = {printer(e)}")
        if i in frees:
            lines.append("    del " + ", ".join(names[x] for x in sorted(frees[i], key=lambda x: names[x])))
    for j, e in enumerate(program.outputs):
        e = sympy.sympify(e)
        lines.append(f"    out[:, {j}] = {printer(e)}")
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
    names = _code_names(program, True)
    printer = _Printer(dict(names), "math", True)
    pairs: dict[sympy.Expr, tuple[sympy.Dummy, sympy.Dummy]] = {}
    replaced: dict[sympy.Expr, sympy.Dummy] = {}
    lines: list[str] = []
    arguments: list[str] = []

    def hoisted(e: sympy.Expr) -> sympy.Expr:
        for node in sympy.postorder_traversal(e):
            if node.func not in (sympy.sin, sympy.cos) or node in replaced:
                continue
            arg = node.args[0]
            if arg not in pairs:
                k = len(arguments)
                text = printer.names[arg] if arg.is_Symbol else f"_a{k}"
                if not arg.is_Symbol:
                    lines.append(f"{indent}{text} = {printer(arg.xreplace(replaced))}")
                pairs[arg] = sympy.Dummy(), sympy.Dummy()
                printer.names[pairs[arg][0]], printer.names[pairs[arg][1]] = f"_s{k}", f"_c{k}"
                lines.append(f"{indent}_s{k}, _c{k} = sincos_in_range({text})")
                arguments.append(text)
            replaced[node] = pairs[arg][0 if node.func is sympy.sin else 1]
        return e.xreplace(replaced)

    lines += _input_lines(program, True, indent)
    for s, e in program.assignments:
        e = hoisted(e)
        lines.append(f"{indent}{names[s]} = {printer(e)}")
    width = len(program.outputs)
    for j, e in enumerate(program.outputs):
        e = hoisted(sympy.sympify(e))
        lines.append(f"{indent}out[{width}*i + {j}] = {printer(e)}")
    return lines, arguments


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


@dataclass
class Kernel:
    """A generated kernel, loaded from the cache or freshly generated.

    Call it with the input arrays (time first): ``kernel(q, dq, ddq)`` for inverse dynamics,
    ``kernel(t)`` for a kernel of t; it returns an array (N, outputs).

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

    @property
    def numpy_path(self) -> Path:
        return self.directory / f"{self.name}-{self.key[:32]}-numpy.py"

    @property
    def numba_path(self) -> Path:
        return self.directory / f"{self.name}-{self.key[:32]}-numba.py"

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
        if self._numba_fn is None:
            module = self._load(self.numba_path, "numba", numba_source)
            self._numba_fn, self._numba_block = module.evaluate, module.BLOCK
        out = np.empty((n, self.outputs))
        if n:
            inputs = [np.ascontiguousarray(a) for a in arrays]
            if self._numba_fn.signatures:
                outside = self._numba_fn(*inputs, out)
            else:
                with waiting(f"loading or compiling the numba kernel {self.name} (once per machine)"):
                    outside = self._numba_fn(*inputs, out)
            for b in np.flatnonzero(outside):
                sl = slice(b * self._numba_block, (b + 1) * self._numba_block)
                out[sl] = self.numpy(*[a[sl] for a in arrays])
        return out

    def __call__(self, *arrays, backend: str = "numpy") -> np.ndarray:
        if backend == "numpy":
            return self.numpy(*arrays)
        if backend == "numba":
            return self.numba(*arrays)
        raise ValueError(f"unknown backend {backend!r}; expected 'numpy' or 'numba'")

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


def inverse_dynamics_program(robot: Robot) -> ScalarProgram:
    """The actuator forces of eq. (20)-(21) of ``robot`` as a scalar program of (q, dq, ddq).

    Examples
    --------
    >>> from serialdyn.codegen import inverse_dynamics_program, program_op_count
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> program = inverse_dynamics_program(ttr_robot())
    >>> [a.name for a in program.arguments], len(program.outputs)
    (['q', 'dq', 'ddq'], 3)
    >>> program_op_count(program)
    OpCount(additions=7, multiplications=15, divisions=0, negations=0, trig=2, other=0)
    """
    from serialdyn.symbolic import symbolic_model

    model = symbolic_model(robot, symbols="none")
    args = (Argument("q", model.q), Argument("dq", model.dq), Argument("ddq", model.ddq))
    return scalar_program(model.forces, args)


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
    backend : {"numpy", "numba"}
        ``"numba"`` needs the optional ``jit`` extra.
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
    "CACHE_ENV", "DEFAULT_CHUNK", "GENERATOR_VERSION", "NUMBA_BLOCK", "NUMBA_FASTMATH", "Argument",
    "JitUnavailableError", "Kernel",
    "OpCount", "ScalarProgram", "cache_dir", "cached_inverse_dynamics_kernel", "expression_kernel",
    "generated_inverse_dynamics",
    "inverse_dynamics_kernel", "inverse_dynamics_program", "numba_source", "numpy_source", "program_op_count",
    "recursion_op_count", "robot_description", "scalar_program",
]
