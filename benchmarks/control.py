"""Closed-loop benchmark: the cost of a control tick and of a whole tracked weld, beside MuJoCo.

``python -m benchmarks.control [--quick]`` prints the table; ``benchmarks.run`` adds it to its
report. Cases: the paper's TTR weld (8 s) and the UR5 along ``examples/seams/line_zigzag.toml``,
both at 1 kHz under the default scenario with ideal actuators and exact encoders (so that MuJoCo,
which integrates rigid bodies only, runs the same closed loop): computed torque with serialdyn's model, RK4 plant.

- one tick: the model's ``M`` and ``h`` for one state (the compiled kernel, in a compiled loop),
  one plant period (four such evaluations), and the whole tick (controller and plant) as the
  loop's time over its ticks;
- the loop: serialdyn's compiled loop, and the same controller code driving MuJoCo's ``mj_step``
  (RK4, same step) from a Python loop; real-time ratio = weld time over loop time.

Times are medians of several runs after a warm-up (which also compiles), as wall time and as the
process's CPU time: on a loaded machine the CPU time is the cost, the wall time what a user waits.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
SEAMS = REPO / "examples" / "seams"

TARGETS = {"ttr": 100.0, "ur5": 20.0}
"""Real-time ratios required of serialdyn's loop (issue 11), at 1 kHz."""


def _times(run, repeats: int) -> tuple[float, float]:
    """Median wall and CPU seconds of ``run()`` over ``repeats`` runs (after one warm-up)."""
    run()
    wall, cpu = [], []
    for _ in range(repeats):
        w, c = time.perf_counter(), time.process_time()
        run()
        wall.append(time.perf_counter() - w)
        cpu.append(time.process_time() - c)
    return statistics.median(wall), statistics.median(cpu)


def _kernel_ns(robot, calls: int) -> tuple[float, float]:
    """ns per ``M, h`` evaluation and per plant period (RK4), in compiled loops."""
    import numba

    from serialdyn.control.plant import COULOMB_SMOOTHING, Scratch, rk4_period
    from serialdyn.dynamics.kernel import mass_and_bias, robot_tables

    @numba.njit
    def many_mass_and_bias(chain, q, dq, M, h, a, r, work, count):
        for _ in range(count):
            mass_and_bias(chain, q, dq, M, h, a, r, work)

    @numba.njit
    def many_periods(chain, zeros, u, y, stages, s0, s1, s2, s3, s4, s5, s6, s7, s8, s9, count):
        for _ in range(count):
            rk4_period(chain, zeros, zeros, COULOMB_SMOOTHING, zeros, u, np.zeros(3), 0, np.zeros(3), y, 1e-3, 1,
                       stages, s0, s1, s2, s3, s4, s5, s6, s7, s8, s9)

    n = robot.n
    chain = robot_tables(robot)
    rng = np.random.default_rng(0)
    q, dq = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    M, h, a, r, work = np.zeros((n, n)), np.zeros(n), np.zeros((n, 3, 3)), np.zeros((n, 3)), np.zeros((n, 12))
    many_mass_and_bias(chain, q, dq, M, h, a, r, work, 10)
    start = time.process_time()
    many_mass_and_bias(chain, q, dq, M, h, a, r, work, calls)
    mh = (time.process_time() - start) / calls * 1e9
    s = Scratch(n)
    y = np.concatenate([q, np.zeros(2 * n)])
    u = np.zeros(n)
    many_periods(chain, np.zeros(n), u, y.copy(), s.stages, *s.arrays, 10)
    start = time.process_time()
    many_periods(chain, np.zeros(n), u, y.copy(), s.stages, *s.arrays, calls // 4)
    period = (time.process_time() - start) / (calls // 4) * 1e9
    return mh, period


def case(name: str, robot, seam: Path, repeats: int, mujoco: bool = True) -> dict:
    """One robot's figures (plain data)."""
    from serialdyn.control import DEFAULT, Actuators, Encoders, prepare, simulate

    # Exact encoders: a resolution rounds the two plants' round-off differences apart.
    sc = DEFAULT.replace(actuators=Actuators.ideal(robot.n), encoders=Encoders())
    start = time.perf_counter()
    p = prepare(robot, seam, sc)
    prepare_s = time.perf_counter() - start
    weld_s = float(p.t[-1])
    ticks = p.ticks
    ours = {}
    ours["wall_s"], ours["cpu_s"] = _times(lambda: simulate(p), repeats)
    mh_ns, period_ns = _kernel_ns(p.model, 20000)
    out = {
        "robot": name, "joints": robot.n, "weld_s": weld_s, "ticks": ticks, "rate_hz": sc.controller.rate,
        "prepare_s": prepare_s, "mass_and_bias_ns": mh_ns, "plant_period_ns": period_ns,
        "tick_ns": ours["cpu_s"] / ticks * 1e9, "loop_wall_s": ours["wall_s"], "loop_cpu_s": ours["cpu_s"],
        "realtime_wall": weld_s / ours["wall_s"], "realtime_cpu": weld_s / ours["cpu_s"],
    }
    if mujoco:
        try:
            import mujoco as _  # noqa: F401
        except ImportError:
            mujoco = False
    if mujoco:
        ours_r = simulate(p)
        theirs_r = simulate(p, plant="mujoco")
        mj_wall, mj_cpu = _times(lambda: simulate(p, plant="mujoco"), max(1, repeats // 2))
        out.update(mujoco_wall_s=mj_wall, mujoco_cpu_s=mj_cpu, mujoco_tick_ns=mj_cpu / ticks * 1e9,
                   mujoco_realtime_cpu=weld_s / mj_cpu, mujoco_realtime_wall=weld_s / mj_wall,
                   mujoco_max_joint_diff=float(np.abs(ours_r.q - theirs_r.q).max()))
    return out


def run(quick: bool = False) -> dict:
    """Both cases and the targets; plain data (JSON-ready)."""
    from benchmarks import models
    from serialdyn.robots.ttr import ttr_robot

    repeats = 3 if quick else 5
    cases = [case("ttr", ttr_robot(), SEAMS / "paper.toml", repeats)]
    try:
        ur5 = models.ur5()
    except (FileNotFoundError, ImportError):
        ur5 = None
    if ur5 is not None:
        cases.append(case("ur5", ur5, SEAMS / "line_zigzag.toml", repeats))
    targets = []
    for c in cases:
        goal = TARGETS[c["robot"]]
        targets.append({"target": f"{c['robot']}: {c['weld_s']:g} s weld at 1 kHz, times faster than real time "
                                  "(CPU time)", "value": c["realtime_cpu"], "limit": goal,
                        "met": c["realtime_cpu"] >= goal})
        if "mujoco_cpu_s" in c:
            targets.append({"target": f"{c['robot']}: serialdyn's loop against MuJoCo's (CPU time ratio)",
                            "value": c["mujoco_cpu_s"] / c["loop_cpu_s"], "limit": 1.0,
                            "met": c["loop_cpu_s"] <= c["mujoco_cpu_s"]})
    return {"cases": cases, "targets": targets, "load_average": os.getloadavg(), "quick": quick}


def markdown(result: dict) -> str:
    load = ", ".join(f"{x:.2f}" for x in result["load_average"])
    lines = [
        "**Closed loop** (`serialdyn track`, 1 kHz, computed torque with the model inside, RK4 plant; "
        f"load average at the end {load}). Per tick: CPU time; loops: median CPU (wall) seconds.",
        "",
        "| robot | ticks | M, h of one state | plant period (RK4) | whole tick | serialdyn loop | x real time "
        "| MuJoCo loop (Python) | x real time | max joint diff |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in result["cases"]:
        mj = (f"{c['mujoco_cpu_s']:.3f} s ({c['mujoco_wall_s']:.3f}) | {c['mujoco_realtime_cpu']:.0f} "
              f"| {c['mujoco_max_joint_diff']:.1e}") if "mujoco_cpu_s" in c else "- | - | -"
        lines.append(f"| {c['robot']} | {c['ticks']} | {c['mass_and_bias_ns'] / 1e3:.2f} µs "
                     f"| {c['plant_period_ns'] / 1e3:.2f} µs | {c['tick_ns'] / 1e3:.2f} µs "
                     f"| {c['loop_cpu_s']:.3f} s ({c['loop_wall_s']:.3f}) | {c['realtime_cpu']:.0f} "
                     f"({c['realtime_wall']:.0f}) | {mj} |")
    lines += ["", "| target | measured | required | met |", "|---|---|---|---|"]
    for t in result["targets"]:
        lines.append(f"| {t['target']} | {t['value']:.3g} | ≥ {t['limit']:g} | {'yes' if t['met'] else '**no**'} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.control", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    args = parser.parse_args(argv)
    print(markdown(run(args.quick)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
