"""The C variant of a generated kernel, compiled ahead of its first call.

A :class:`~serialdyn.codegen.ScalarProgram` is printed as one C function, a loop over the samples
whose body is the program's scalar code (:func:`c_source`), compiled by the machine's C compiler
(``$CC``, else ``cc`` or ``gcc``) into a shared library beside the kernel's other variants in the
cache, and called through :mod:`ctypes`. Loading a compiled library takes a millisecond, with
nothing to import: a new process's first call starts at once, where numba's variant first
imports numba and loads its machine code (about half a second), and its threads each take a
part of the samples (ctypes lets go of the GIL during the call).

The library is built for the CPU it runs on (``-march=native``), so its file name carries a tag
of the machine (its architecture and CPU features, :func:`machine_tag`): a cache shared by
machines of different kinds (a home folder on a cluster) holds one library per kind. Products and
sums may fuse into FMA instructions (``-ffp-contract=fast``, as numba's ``contract``); sines and
cosines are the C library's, exact to rounding for every argument.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import itertools
import os
import platform
import shutil
import subprocess
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

from serialdyn.parallel import cpu_count

C_FLAGS = ("-O3", "-march=native", "-fno-math-errno", "-ffp-contract=fast", "-fPIC", "-shared")
"""How the kernels are compiled: optimised for this CPU; ``-fno-math-errno`` lets square roots
inline (no ``errno`` is read); IEEE semantics otherwise kept, so that a NaN or an infinity shows."""

COMPILE_TIMEOUT = 600
"""Seconds the compiler may take for one kernel before the build is given up."""

PARALLEL_SAMPLES = 16384
"""Samples from which a call is shared among the CPUs' threads."""

_C_OPERATORS = {"add": "+", "sub": "-", "mul": "*", "div": "/"}
_C_FUNCTIONS = {"sin": "sin", "cos": "cos", "tan": "tan", "exp": "exp", "log": "log", "sqrt": "sqrt", "abs": "fabs",
                "arctan2": "atan2", "pow": "pow"}


class CompilerError(RuntimeError):
    """No C compiler is available, or it failed on a kernel (the message says which, and why)."""


def compiler() -> str | None:
    """The C compiler that builds the kernels: ``$CC``, else ``cc`` or ``gcc`` on the path, or None.

    Examples
    --------
    >>> path = compiler()
    >>> path is None or isinstance(path, str)
    True
    """
    named = os.environ.get("CC")
    if named:
        return shutil.which(named)
    return shutil.which("cc") or shutil.which("gcc")


@functools.cache
def machine_tag() -> str:
    """A short tag of the kind of machine the libraries are built for: its architecture and CPU
    features, which ``-march=native`` compiles for.

    Examples
    --------
    >>> len(machine_tag()), machine_tag() == machine_tag()
    (12, True)
    """
    features = ""
    try:
        with open("/proc/cpuinfo") as fh:
            features = next((line for line in fh if line.startswith(("flags", "Features"))), "")
    except OSError:
        pass
    return hashlib.sha256(f"{platform.machine()}|{platform.system()}|{features}".encode()).hexdigest()[:12]


def c_source(program) -> str:
    """``void evaluate(n, *inputs, out)``: the loop over ``n`` samples of ``program``, each vector
    input sample-major (``q[width * i + j]``), scalar inputs ``t[i]``, ``out[outputs * i + j]``.

    Examples
    --------
    >>> import sympy
    >>> from serialdyn.codegen import Argument, scalar_program
    >>> x, y = sympy.symbols("x y")
    >>> print(c_source(scalar_program([sympy.sin(x) * y], [Argument("v", (x, y))])))  # doctest: +NORMALIZE_WHITESPACE
    #include <math.h>
    #include <stddef.h>
    void evaluate(ptrdiff_t n, const double *restrict v, double *restrict out)
    {
        for (ptrdiff_t i = 0; i < n; ++i) {
            const double v_0 = v[2 * i + 0];
            const double v_1 = v[2 * i + 1];
            const double x0 = sin(v_0);
            const double x1 = v_1 * x0;
            out[1 * i + 0] = x1;
        }
    }
    """
    from serialdyn.codegen import _names, _text

    names = _names(program)
    base = program.inputs
    args = "".join(f", const double *restrict {a.name}" for a in program.arguments)
    lines = ["#include <math.h>", "#include <stddef.h>", f"void evaluate(ptrdiff_t n{args}, double *restrict out)", "{",
             "    for (ptrdiff_t i = 0; i < n; ++i) {"]
    for a in program.arguments:
        for j in range(a.width):
            at = f"{a.width} * i + {j}" if a.vector else "i"
            lines.append(f"        const double {a.name}_{j} = {a.name}[{at}];")
    for k, (name, operands) in enumerate(program.operations):
        xs = [_text(x, names) for x in operands]
        if name in _C_OPERATORS:
            value = f"{xs[0]} {_C_OPERATORS[name]} {xs[1]}"
        elif name == "neg":
            value = f"-{xs[0]}"
        else:
            value = f"{_C_FUNCTIONS[name]}({', '.join(xs)})"
        lines.append(f"        const double {names[base + k]} = {value};")
    width = len(program.outputs)
    for j, o in enumerate(program.outputs):
        lines.append(f"        out[{width} * i + {j}] = {_text(o, names)};")
    return "\n".join([*lines, "    }", "}"]) + "\n"


def build(source: str, path: Path) -> None:
    """Compile ``source`` into the shared library ``path``, which appears whole or not at all.

    Raises :class:`CompilerError` without a compiler, or with the compiler's message when it fails.
    """
    cc = compiler()
    if cc is None:
        raise CompilerError("the C variant of the generated kernels needs a C compiler (cc or gcc on the PATH, "
                            "or $CC); the 'numpy' and 'numba' backends need none")
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=".build-", dir=path.parent) as tmp:
        c_file, library = Path(tmp) / "kernel.c", Path(tmp) / "kernel.so"
        c_file.write_text(source)
        try:
            done = subprocess.run([cc, *C_FLAGS, "-o", str(library), str(c_file), "-lm"], capture_output=True,
                                  text=True, timeout=COMPILE_TIMEOUT, check=False)
        except (OSError, subprocess.TimeoutExpired) as exc:
            raise CompilerError(f"{cc}: could not compile the kernel {path.name} ({exc})") from None
        if done.returncode != 0:
            tail = "\n".join(done.stderr.strip().splitlines()[-5:])
            raise CompilerError(f"{cc} failed on the kernel {path.name} (exit {done.returncode}):\n{tail}")
        os.replace(library, path)


def load(path: Path, arguments: int) -> Callable[..., None]:
    """The ``evaluate`` of the library ``path`` taking ``arguments`` input arrays; raises OSError
    when the file is missing or is not a loadable library."""
    fn = ctypes.CDLL(os.fspath(path)).evaluate
    fn.restype = None
    fn.argtypes = [ctypes.c_ssize_t, *[ctypes.c_void_p] * (arguments + 1)]
    return fn


def run(fn: Callable[..., None], arrays: list[np.ndarray], out: np.ndarray, threads: int | None = None) -> None:
    """``fn`` on C-contiguous float64 ``arrays`` (N, ...) into ``out`` (N, outputs), the samples
    shared among ``threads`` threads (default: the CPUs) from :data:`PARALLEL_SAMPLES` on."""
    n = out.shape[0]
    workers = min(cpu_count() if threads is None else threads, max(1, n // PARALLEL_SAMPLES))

    def part(a: int, b: int) -> None:
        fn(b - a, *[x[a:b].ctypes.data for x in arrays], out[a:b].ctypes.data)

    if workers <= 1:
        part(0, n)
        return
    from concurrent.futures import ThreadPoolExecutor

    bounds = np.linspace(0, n, workers + 1).astype(int)
    with ThreadPoolExecutor(workers) as pool:
        for future in [pool.submit(part, a, b) for a, b in itertools.pairwise(bounds)]:
            future.result()
