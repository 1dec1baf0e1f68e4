"""The compiled recursion's rows of the growth case alone: random chains of 1-12 joints, the
compiled recursion beside Pinocchio's ``rneaInParallel`` on one and two threads.

``python -m benchmarks.recursion [--quick]`` prints the points, the straight-line fit of the
one-thread cost against the joints and the smallest ratio to rneaInParallel on 2 threads, with the
load average before and after, and exits non-zero when a target of issue 13 fails (the same
targets as the full benchmark's: ratio >= ``compiled_vs_pin2`` at every chain, R² >= ``growth_r2``;
``--quick`` checks the agreement only, as ``benchmarks.run --quick`` does).
"""

from __future__ import annotations

import dataclasses
import os
import sys

from benchmarks import exit_status, suite


def run(quick: bool = False) -> dict:
    config = dataclasses.replace(suite.QUICK if quick else suite.FULL, numba=True)
    load_start = os.getloadavg()
    growth = suite.growth_case(config, compiled_only=True)
    return {"growth": growth, "load_average_start": load_start, "load_average_end": os.getloadavg(),
            "quick": quick}


def targets(result: dict) -> list[dict]:
    """Ratio to rneaInParallel (2 threads) at every chain, linear cost, agreement with Pinocchio."""
    growth = result["growth"]
    pairs: dict[int, dict[str, float]] = {}
    for p in growth["points"]:
        if p["threads"] == 2:
            pairs.setdefault(p["joints"], {})[p["method"]] = p["ns"]
    ratios = {n: v[suite.REFERENCE] / v[suite.COMPILED] for n, v in pairs.items()}
    worst = min(ratios, key=ratios.get)
    fit = growth["fits"][suite.COMPILED]
    rel = max(p["rel_diff"] for p in growth["points"])
    timed = not result["quick"]
    return [
        {"target": f"compiled recursion vs rneaInParallel (2 threads), the smallest (at {worst} joints)",
         "value": ratios[worst], "limit": suite.TARGETS["compiled_vs_pin2"], "met":
         ratios[worst] >= suite.TARGETS["compiled_vs_pin2"], "checked": timed},
        {"target": "compiled recursion time linear in the joints (R² of the straight-line fit)", "value": fit["r2"],
         "limit": suite.TARGETS["growth_r2"], "met": fit["r2"] >= suite.TARGETS["growth_r2"], "checked": timed},
        {"target": "every point against Pinocchio (max relative difference)", "value": rel,
         "limit": suite.TARGETS["rel_diff"], "met": rel <= suite.TARGETS["rel_diff"], "checked": True},
    ]


def markdown(result: dict) -> str:
    growth = result["growth"]
    by_joints: dict[int, dict[tuple[str, int], float]] = {}
    for p in growth["points"]:
        by_joints.setdefault(p["joints"], {})[(p["method"], p["threads"])] = p["ns"]
    pin1, pin2 = suite.peers.pin_parallel_name(1), suite.REFERENCE
    lines = [f"## Compiled recursion on random chains, N = {suite.sci(growth['samples'])}", "",
             "load average " + " ".join(f"{x:.2f}" for x in result["load_average_start"]) + " before, "
             + " ".join(f"{x:.2f}" for x in result["load_average_end"]) + " after", "",
             "| joints | compiled, 1 thread (CPU) [ns] | rneaInParallel, 1 thread (CPU) [ns] | compiled, 2 threads "
             "[ns] | rneaInParallel, 2 threads [ns] | ratio (2 threads) |", "|---|---|---|---|---|---|"]
    for n, v in sorted(by_joints.items()):
        c2, p2 = v[(suite.COMPILED, 2)], v[(pin2, 2)]
        lines.append(f"| {n} | {v[(suite.COMPILED, 1)]:.1f} | {v[(pin1, 1)]:.1f} | {c2:.1f} | {p2:.1f} | "
                     f"{p2 / c2:.2f} |")
    fit = growth["fits"][suite.COMPILED]
    lines += ["", f"One thread: {fit['ns_per_joint']:.1f} ns per joint + {fit['ns_intercept']:.1f} ns, "
              f"R² = {fit['r2']:.3f}.", ""]
    for t in targets(result):
        state = "met" if t["met"] else ("NOT MET" if t["checked"] else "not met (not checked)")
        lines.append(f"- {t['target']}: {t['value']:.3g} (limit {t['limit']:g}): {state}")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    result = run(quick="--quick" in (argv if argv is not None else sys.argv[1:]))
    return exit_status(markdown(result), [t for t in targets(result) if t["checked"] and not t["met"]], end="")


if __name__ == "__main__":
    sys.exit(main())
