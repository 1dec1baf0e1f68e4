"""Cold start of the generated kernels, each step in a new Python process on its own empty cache.

Per robot (TTR, UR5, Panda, and the TTR robot's kernel of t):

- generation on a cold cache: ``inverse_dynamics_kernel(robot)`` (``ttr_time_kernel`` for the
  kernel of t) with ``$SERIALDYN_CACHE`` an empty temporary folder; then numba's compilation of
  the kernel (its first numba call there; shown, no target);
- load from the cache in a new process, and whether SymPy was imported by loading and evaluating it;
- the C variant compiled ahead (on the cold cache), and a new process's first call of it;
- a new process's first call of the cached kernel: the numba variant (shown: importing numba
  alone takes some 0.4 s), and the ``auto`` backend (the C variant, or NumPy, until numba is
  loaded in the background);
- the kernel's forces against the recursion's on the same states.

``python -m benchmarks.coldstart [--quick]`` prints the table; ``benchmarks.run`` adds it to its report.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

from benchmarks import exit_status

TARGETS = {"generation_s": 1.5, "first_call_s": 0.2, "rel_diff": 1e-10}
"""Issue 13's cold start: a 6-joint kernel generated in 1.5 s on a cold cache, a process's first
call of a cached compiled kernel in 0.2 s; forces as the recursion's to 1e-10 relative."""

QUICK_TARGETS = frozenset({"no_sympy", "rel_diff"})
"""What ``--quick`` checks: single timings on a shared machine are not stable, these are."""

SHOWN_ONLY = frozenset({"first_numba_s"})
"""Targets shown and never enforced: numba's own import takes about 0.4 s before any call, so its
variant cannot start within 0.2 s; the C variant, compiled ahead, is the compiled kernel that does."""

LABELS = {"ttr": "TTR", "ttr-t": "TTR, kernel of t", "ur5": "UR5", "panda": "Panda"}

SAMPLES = 64
"""States per call: the first call's cost is that of starting, not of the samples."""


def _robot(name: str):
    from benchmarks import models
    from serialdyn.robots.ttr import ttr_robot

    return ttr_robot() if name in ("ttr", "ttr-t") else getattr(models, name)()


def _kernel(name: str, robot):
    from serialdyn.codegen import inverse_dynamics_kernel

    if name == "ttr-t":
        from serialdyn.robots.ttr.kernel import ttr_time_kernel

        return ttr_time_kernel()
    return inverse_dynamics_kernel(robot)


def _inputs(name: str, n: int):
    import numpy as np

    if name == "ttr-t":
        return (np.linspace(0.0, 8.0, SAMPLES),)
    rng = np.random.default_rng(3)
    return tuple(rng.uniform(-1.0, 1.0, (SAMPLES, n)) for _ in range(3))


def _reference(name: str, robot, inputs):
    import numpy as np

    from serialdyn.dynamics.powers import virtual_powers
    from serialdyn.motion import Motion

    if name == "ttr-t":
        from serialdyn.robots.ttr import TTRParameters, ttr_motion_at

        return virtual_powers(robot, ttr_motion_at(TTRParameters(), inputs[0])).Q
    q, dq, ddq = inputs
    return virtual_powers(robot, Motion(np.arange(SAMPLES, dtype=float), q, dq, ddq)).Q


def child(name: str, phase: str) -> dict:
    """One step in this process (a new one): ``generate`` (on the cold cache, then the C variant's
    compilation), ``cold`` (those and numba's compilation), ``cached-c`` (the first call of the
    cached C variant), ``cached`` or ``cached-numpy`` (load, evaluate, compare with the recursion),
    ``auto`` (the first call of the auto backend); the figures as plain data."""
    import numpy as np

    robot = _robot(name)
    inputs = _inputs(name, robot.n)
    out: dict = {}
    start = time.perf_counter()
    kernel = _kernel(name, robot)
    out["kernel_s"] = time.perf_counter() - start
    out["origin"] = kernel.origin
    if phase in ("cold", "generate") and _compiler():
        start = time.perf_counter()
        kernel(*inputs, backend="c")
        out["c_compile_s"] = time.perf_counter() - start
    if phase == "cold":
        start = time.perf_counter()
        kernel(*inputs, backend="numba")
        out["compile_s"] = time.perf_counter() - start
    elif phase == "cached-c":
        start = time.perf_counter()
        got = kernel(*inputs, backend="c")
        out["first_call_s"] = time.perf_counter() - start
        out["numba_imported"] = "numba" in sys.modules
        out["rel_diff"] = float(np.abs(got - _reference(name, robot, inputs)).max()
                                / np.abs(_reference(name, robot, inputs)).max())
    elif phase in ("cached", "cached-numpy"):
        got = kernel(*inputs)
        out["sympy_imported"] = "sympy" in sys.modules
        if phase == "cached":
            start = time.perf_counter()
            got = kernel(*inputs, backend="numba")
            out["first_call_s"] = time.perf_counter() - start
            out["numba_cache_hits"] = sum(kernel._numba_fn.stats.cache_hits.values())
        ref = _reference(name, robot, inputs)
        out["rel_diff"] = float(np.abs(got - ref).max() / np.abs(ref).max())
    elif phase == "auto":
        start = time.perf_counter()
        kernel(*inputs, backend="auto")
        out["first_call_s"] = time.perf_counter() - start
    return out


def _compiler() -> bool:
    from serialdyn._ckernel import compiler

    return compiler() is not None


def _run_child(name: str, phase: str, cache: str) -> dict:
    from benchmarks.suite import REPO, _subprocess_env

    env = {**_subprocess_env(), "SERIALDYN_CACHE": cache}
    # numba's cache goes beside the kernel's source, into the same (cold) folder.
    env.pop("NUMBA_CACHE_DIR", None)
    command = [sys.executable, "-m", "benchmarks.coldstart", "--child", name, phase]
    done = subprocess.run(command, cwd=REPO, env=env, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed:\n{done.stderr}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def measure(name: str, numba: bool = True) -> dict:
    """The steps of one robot's cold start, each in a new process, on a fresh cache; without
    ``numba``, only the NumPy variant (no compilation: the numba figures are None)."""
    with tempfile.TemporaryDirectory(prefix="serialdyn-cold-") as cache:
        cold = _run_child(name, "cold" if numba else "generate", cache)
        first_c = _run_child(name, "cached-c", cache) if _compiler() else {}
        cached = _run_child(name, "cached" if numba else "cached-numpy", cache)
        auto = _run_child(name, "auto", cache) if numba else {}
    return {"robot": name, "generation_s": cold["kernel_s"], "generated": cold["origin"] == "generated",
            "compile_s": cold.get("compile_s"), "c_compile_s": cold.get("c_compile_s"),
            "first_c_s": first_c.get("first_call_s"), "c_without_numba": not first_c.get("numba_imported", True),
            "c_rel_diff": first_c.get("rel_diff"),
            "load_s": cached["kernel_s"], "loaded": cached["origin"] == "cache",
            "sympy_imported": cached["sympy_imported"], "first_numba_s": cached.get("first_call_s"),
            "numba_from_cache": cached.get("numba_cache_hits", 0) > 0, "first_auto_s": auto.get("first_call_s"),
            "rel_diff": cached["rel_diff"]}


def run(quick: bool = False) -> dict:
    """The robots' cold starts and the targets; plain data (JSON-ready)."""
    names = ("ttr", "ur5") if quick else ("ttr", "ttr-t", "ur5", "panda")
    rows = [measure(name, numba=not quick) for name in names]
    targets = []

    def check(name: str, value: float | None, limit: float, better: str, key: str) -> None:
        if value is None:
            return
        met = value <= limit if better == "below" else value >= limit
        targets.append({"target": name, "value": value, "limit": limit, "better": better, "met": met,
                        "checked": (not quick or key in QUICK_TARGETS) and key not in SHOWN_ONLY})

    for r in rows:
        label = LABELS[r["robot"]]
        check(f"{label}: kernel generation on a cold cache [s]", r["generation_s"], TARGETS["generation_s"], "below",
              "generation_s")
        no_sympy = float(r["loaded"] and not r["sympy_imported"])
        check(f"{label}: cached kernel loads and runs without importing SymPy", no_sympy, 1.0, "above", "no_sympy")
        check(f"{label}: a new process's first call of the compiled kernel (C variant, cached) [s]", r["first_c_s"],
              TARGETS["first_call_s"], "below", "first_call_s")
        if r["first_c_s"] is not None:
            check(f"{label}: that first call imports no numba", float(r["c_without_numba"]), 1.0, "above", "no_sympy")
        check(f"{label}: a new process's first numba call of the cached kernel [s]", r["first_numba_s"],
              TARGETS["first_call_s"], "below", "first_numba_s")
        check(f"{label}: a new process's first call of the cached kernel, auto backend [s]", r["first_auto_s"],
              TARGETS["first_call_s"], "below", "first_call_s")
        check(f"{label}: forces against the recursion (max relative difference)", r["rel_diff"], TARGETS["rel_diff"],
              "below", "rel_diff")
        check(f"{label}: C variant's forces against the recursion (max relative difference)", r["c_rel_diff"],
              TARGETS["rel_diff"], "below", "rel_diff")
    return {"rows": rows, "targets": targets, "load_average": os.getloadavg(), "quick": quick}


def failures(result: dict) -> list[dict]:
    """The targets that the run checks and that are not met."""
    return [t for t in result["targets"] if t["checked"] and not t["met"]]


def _s(x: float | None, digits: int) -> str:
    return "-" if x is None else f"{x:.{digits}f}"


def markdown(result: dict) -> str:
    load = ", ".join(f"{x:.2f}" for x in result["load_average"])
    lines = ["**Cold start of the generated kernels** (each step a new Python process, on an empty "
             f"`$SERIALDYN_CACHE`; load average at the end {load}). Seconds of wall time.", "",
             "| robot | generation, cold | C compilation, cold | numba compilation, cold | load, cached | "
             "SymPy imported | first C call | first numba call | first call, auto | max rel. diff |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in result["rows"]:
        first = "-" if r["first_numba_s"] is None else (
            f"{r['first_numba_s']:.3f}{'' if r['numba_from_cache'] else ' (recompiled)'}")
        lines.append(f"| {r['robot']} | {r['generation_s']:.3f} | {_s(r.get('c_compile_s'), 2)} "
                     f"| {_s(r['compile_s'], 2)} | {r['load_s']:.3f} | {'yes' if r['sympy_imported'] else 'no'} "
                     f"| {_s(r.get('first_c_s'), 4)} | {first} | {_s(r['first_auto_s'], 3)} | {r['rel_diff']:.1e} |")
    lines += ["", "| target | measured | required | met | checked |", "|---|---|---|---|---|"]
    for t in result["targets"]:
        sign = "≤" if t["better"] == "below" else "≥"
        lines.append(f"| {t['target']} | {t['value']:.3g} | {sign} {t['limit']:g} | {'yes' if t['met'] else '**no**'} "
                     f"| {'yes' if t['checked'] else 'no'} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.coldstart", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="TTR and UR5, the NumPy variant only; timings shown, not enforced")
    parser.add_argument("--child", nargs=2, metavar=("ROBOT", "PHASE"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        print(json.dumps(child(*args.child)))
        return 0
    result = run(args.quick)
    return exit_status(markdown(result), failures(result))


if __name__ == "__main__":
    sys.exit(main())
