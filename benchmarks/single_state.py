"""The cost of one control tick from Python: ``serialdyn.dynamics.inverse_dynamics(robot, q, dq, ddq)``
for one state beside ``pinocchio.rnea(model, data, q, v, a)``, for the TTR robot and UR5.

``python -m benchmarks.single_state [--quick]`` prints the table and exits non-zero when a target
fails (:func:`targets`); ``benchmarks.run`` adds the table to its report and the targets to its
own. The two calls are timed in alternation, best of several repeats each, in CPU time of the
process (one thread each), so that other work on a shared machine falls on neither; the forces of
both are compared on the same states. The states are contiguous float64 arrays, which take the
direct call of :mod:`serialdyn._onestate`; the table says so, or that the extension is missing.
"""

from __future__ import annotations

import os
import sys
import time
import timeit

import numpy as np

from benchmarks import exit_status, models
from serialdyn.dynamics import inverse_dynamics
from serialdyn.dynamics.single import ONE_STATE
from serialdyn.robots.ttr import ttr_robot

AGREEMENT_RTOL = 1e-10
"""Largest relative difference accepted between our forces and Pinocchio's on the timed states."""

RATIO_TARGET = 1.0
"""Issue 10: one call of ours costs no more than ``pinocchio.rnea`` from Python (time ratio)."""


def _states(n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)


def measure(robot, calls: int, repeats: int, seed: int = 0) -> dict:
    """Seconds per call of ours and of ``pin.rnea`` for one state of ``robot``, and their agreement."""
    import pinocchio as pin

    model = models.pinocchio_model(robot)
    data = model.createData()
    q, dq, ddq = _states(robot.n, np.random.default_rng(seed))
    ours = inverse_dynamics(robot, q, dq, ddq)
    theirs = np.array(pin.rnea(model, data, q, dq, ddq))
    rel = float(np.abs(ours - theirs).max() / max(np.abs(theirs).max(), 1e-300))
    best = {"serialdyn": np.inf, "pinocchio": np.inf}
    calls_of = {"serialdyn": lambda: inverse_dynamics(robot, q, dq, ddq),
                "pinocchio": lambda: pin.rnea(model, data, q, dq, ddq)}
    for _ in range(repeats):
        for name, call in calls_of.items():
            best[name] = min(best[name], timeit.Timer(call, timer=time.process_time).timeit(number=calls) / calls)
    return {"robot": robot.name, "n": robot.n, "serialdyn_s": best["serialdyn"], "pinocchio_s": best["pinocchio"],
            "ratio": best["serialdyn"] / best["pinocchio"], "rel_diff": rel, "agree": rel <= AGREEMENT_RTOL,
            "direct": robot.__dict__.get(ONE_STATE) is not None}


def run(quick: bool = False) -> list[dict]:
    """The TTR robot and UR5: one call each, ours beside Pinocchio's."""
    calls, repeats = (500, 3) if quick else (5000, 7)
    return [measure(robot, calls, repeats) for robot in (ttr_robot(), models.ur5())]


def markdown(rows: list[dict]) -> str:
    lines = ["## One state from Python: `inverse_dynamics(robot, q, dq, ddq)` beside `pinocchio.rnea`", "",
             "| robot | n | serialdyn [us] | pinocchio [us] | ratio | max rel. difference |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['robot']} | {r['n']} | {r['serialdyn_s'] * 1e6:.2f} | {r['pinocchio_s'] * 1e6:.2f} "
                     f"| {r['ratio']:.2f} | {r['rel_diff']:.1e}{'' if r['agree'] else ' (DISAGREE)'} |")
    if all(r["direct"] for r in rows):
        lines += ["", "Ours through the direct call of `serialdyn._onestate` (the kernel's recursion as a C function)."]
    else:
        lines += ["", "Ours through the checked path: `serialdyn._onestate` is not built, or numba is absent."]
    return "\n".join(lines) + "\n"


def targets(rows: list[dict], quick: bool = False) -> list[dict]:
    """The targets of these rows, as :func:`benchmarks.suite.targets` gives its own: the agreement
    with Pinocchio always checked, the time ratio in a full run only (a quick run's few calls
    measure it less well)."""
    out = []
    for r in rows:
        out.append({"target": f"one state from Python, {r['robot']}: forces against pin.rnea (relative difference)",
                    "value": r["rel_diff"], "limit": AGREEMENT_RTOL, "better": "below", "unit": "",
                    "met": r["agree"], "checked": True})
        out.append({"target": f"one state from Python, {r['robot']}: inverse_dynamics time / pin.rnea time",
                    "value": r["ratio"], "limit": RATIO_TARGET, "better": "below", "unit": "x",
                    "met": r["ratio"] <= RATIO_TARGET, "checked": not quick})
    return out


def main(argv: list[str] | None = None) -> int:
    quick = "--quick" in (argv if argv is not None else sys.argv[1:])
    rows = run(quick=quick)
    print(f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    return exit_status(markdown(rows), [t for t in targets(rows, quick) if t["checked"] and not t["met"]], end="")


if __name__ == "__main__":
    sys.exit(main())
