"""Sweeps on Dask: variants per second on 1 and 2 workers, and how a placement study scales further.

``python -m benchmarks.sweep [--quick] [--out DIR]`` (or ``python -m benchmarks.run --sweep``) runs

- ``ttr``: a weave-frequency sweep of the TTR robot along ``examples/seams/ttr_line.toml`` (100
  samples per second, the closed-form IK), and
- ``ur5``: a placement study of the UR5 (example-robot-data) along
  ``examples/seams/line_zigzag.toml`` (20 samples per second, 6-row numerical IK): base x, y on a grid,

each by :func:`serialdyn.studies.sweep` on a ``distributed.LocalCluster`` of 1, then 2 single-threaded
worker processes, started and warmed up (modules imported on the workers) before the clock starts. It
measures Dask's cost per task (no-op tasks through the same cluster) and the client's cost of storing
one Parquet part, and from them and the measured task duration estimates the speed-up on 100 workers.

It writes ``sweep.json`` and ``sweep.md`` into DIR (default ``benchmarks/results``), and for a full
run into the default folder, the report into ``benchmarks/README.md`` between its sweep markers.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from benchmarks import models, write_results
from serialdyn.parallel import cpu_count, limit_threads

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "benchmarks" / "results"
README = REPO / "benchmarks" / "README.md"
BEGIN, END = "<!-- sweep: written by python -m benchmarks.sweep -->", "<!-- /sweep -->"
SEAMS = REPO / "examples" / "seams"

GOAL_SPEEDUP = 1.8
"""Strong scaling aimed at on 2 workers of a 2-core machine."""

ESTIMATE_WORKERS = 100
ESTIMATE_POSES = 10_000
"""The estimate is for a placement grid of this many poses (the size users take to a cluster)."""


def ttr_study(variants: int) -> str:
    return f"""title = "TTR weave frequency"
[variables]
weave.frequency = {{ min = 0.2, max = 3.0, num = {variants} }}
[weld]
sample_rate = 100
[objectives]
peak.m32 = "min"
"""


def ur5_study(side: int) -> str:
    return f"""title = "UR5 placement"
[variables]
base.x = {{ min = -0.25, max = 0.25, num = {side} }}
base.y = {{ min = -0.25, max = 0.25, num = {side} }}
[weld]
sample_rate = 20
[objectives]
peak.shoulder_lift_joint = "min"
[constraints]
reached = {{ min = 1.0 }}
"""


def _noop(x):
    return x


def _warm() -> None:
    import serialdyn.commands.weld
    import serialdyn.studies.run  # noqa: F401


def dask_overhead(client, tasks: int = 400) -> float:
    """Wall time per no-op task through the cluster, s: what the scheduler, the comms and the client
    spend on one task, with the workers doing nothing."""
    client.gather(client.map(_noop, range(20), pure=False))
    start = time.perf_counter()
    client.gather(client.map(_noop, range(tasks), pure=False))
    return (time.perf_counter() - start) / tasks


def part_write_cost(result, parts: int = 30) -> float:
    """Time the client takes to store one batch as a Parquet part, s (the table's rows, 8 at a time)."""
    from serialdyn.studies.dataset import Dataset

    rows = result.table.to_pylist()[:8]
    with tempfile.TemporaryDirectory() as tmp:
        ds = Dataset(Path(tmp) / "variants", result.table.schema, result.fingerprint, parts)
        ds.start()
        start = time.perf_counter()
        for _ in range(parts):
            ds.write(rows)
        return (time.perf_counter() - start) / parts


def _pool_chunk(args) -> int:
    robot, seam, study, ids = args
    from serialdyn.studies.design import variant_values
    from serialdyn.studies.run import make_context, row_of

    ctx = make_context(robot, seam, study)
    values = variant_values(ctx.study)
    with limit_threads(1):
        for i in ids:
            row_of(ctx, i, values[i])
    return len(ids)


def pool_rate(robot, seam: Path, study: Path, workers: int, variants: int) -> float:
    """Variants per second of the same evaluations in a plain ``multiprocessing`` pool (spawned and
    warmed up before the clock starts): what the machine gives, without Dask."""
    import multiprocessing

    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        pool.map(_pool_chunk, [(robot, seam, study, [0])] * workers)
        chunks = [(robot, seam, study, list(range(k, variants, workers))) for k in range(workers)]
        start = time.perf_counter()
        done = sum(pool.map(_pool_chunk, chunks))
        return done / (time.perf_counter() - start)


def run_case(name: str, robot, seam: Path, study: Path, workers: tuple[int, ...]) -> dict:
    from distributed import Client, LocalCluster

    from serialdyn.studies import sweep

    out = {"case": name, "runs": []}
    for w in workers:
        with LocalCluster(n_workers=w, threads_per_worker=1, processes=True, dashboard_address=":0") as lc, \
                Client(lc) as client:
            client.run(_warm)
            start = time.perf_counter()
            result = sweep(robot, seam, study, client)
            elapsed = time.perf_counter() - start
            run = {"workers": w, "variants": result.variants, "seconds": elapsed,
                   "variants_per_s": result.variants / elapsed, "tasks": int(result.task_seconds.size),
                   "task_median_s": float(np.median(result.task_seconds)),
                   "variant_s": float(result.task_seconds.sum() / max(result.variants, 1)),
                   "reachable": int(result.columns["reachable"].sum())}
            if w == max(workers):
                run["dask_overhead_s"] = dask_overhead(client)
                run["part_write_s"] = part_write_cost(result)
        run["pool_variants_per_s"] = pool_rate(robot, seam, study, w, result.variants)
        out["runs"].append(run)
    one = next(r for r in out["runs"] if r["workers"] == 1)
    for r in out["runs"]:
        r["speedup"] = r["variants_per_s"] / one["variants_per_s"]
        r["pool_speedup"] = r["pool_variants_per_s"] / one["pool_variants_per_s"]
    return out


def estimate(case: dict, workers: int = ESTIMATE_WORKERS, poses: int = ESTIMATE_POSES) -> dict:
    """Speed-up of a ``poses``-variant study on ``workers`` workers, from the measured cost of one variant
    ``v`` (on one worker, alone), Dask's cost per task ``o`` and the client's cost per stored part ``w``.

    Tasks of ``b = ceil(1 s / v)`` variants last ``d = b v``; the scheduler and the client handle one task
    at a time, so the cluster finishes at most one task per ``c = max(o, w)`` seconds while the workers
    together finish ``W / d``: ``S = min(W, d / c)``, and the efficiency ``S / W`` is about
    ``1 / (1 + W c / d)`` near the knee. The last wave of ``ceil(B / W)`` adds at most one task's time.
    """
    one, last = case["runs"][0], case["runs"][-1]
    v, o, w = one["variant_s"], last["dask_overhead_s"], last["part_write_s"]
    b = max(1, math.ceil(1.0 / v))
    d = b * v
    tasks = math.ceil(poses / b)
    c = max(o, w)
    rate = min(workers / d, 1.0 / c)
    waves = math.ceil(tasks / workers)
    wall = max(tasks / rate, waves * d)
    serial = poses * v
    return {"workers": workers, "poses": poses, "variant_s": v, "batch": b, "task_s": d, "tasks": tasks,
            "per_task_s": c, "wall_s": wall, "serial_s": serial, "speedup": serial / wall,
            "efficiency": serial / wall / workers}


def markdown(result: dict) -> str:
    env = result["environment"]
    lines = ["## Sweeps on Dask", "",
             f"`python -m benchmarks.sweep{' --quick' if result['quick'] else ''}` on {env['cpus']} CPUs "
             f"(load average {env['load'][0]:.2f} at the start), {env['date']}: "
             "`serialdyn.studies.sweep` on a LocalCluster of single-threaded worker processes, started and warmed "
             "up before the clock starts; the time includes the Parquet dataset and the table read back.", "",
             "The process pool runs the same evaluations in a plain `multiprocessing` pool of as many "
             "processes: what the machine gives without Dask.", "",
             "| case | variants | workers | time [s] | variants/s | tasks | median task [s] | speed-up | "
             "process pool: variants/s | speed-up |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for case in result["cases"]:
        for r in case["runs"]:
            lines.append(f"| {case['case']} | {r['variants']} | {r['workers']} | {r['seconds']:.2f} | "
                         f"{r['variants_per_s']:.2f} | {r['tasks']} | {r['task_median_s']:.3f} | "
                         f"{r['speedup']:.2f}x | {r['pool_variants_per_s']:.2f} | {r['pool_speedup']:.2f}x |")
    lines.append("")
    for case in result["cases"]:
        two = next((r for r in case["runs"] if r["workers"] == 2), None)
        if two is not None:
            verdict = "meets" if two["speedup"] >= GOAL_SPEEDUP else "misses"
            lines.append(f"- {case['case']}: {two['speedup']:.2f}x on 2 workers, {verdict} the goal of "
                         f"{GOAL_SPEEDUP}x; the process pool gets {two['pool_speedup']:.2f}x on the same machine "
                         f"at the same time.")
    lines.append(f"- Load average at the end: {env['load_end'][0]:.2f} on {env['cpus']} CPUs.")
    e = result["estimate"]
    last = next(c for c in result["cases"] if c["case"] == "ur5")["runs"][-1]
    knee = e["task_s"] / e["per_task_s"]
    bound = "the workers" if e["workers"] < knee else "the scheduler and the client"
    lines += ["",
              f"**{e['workers']} workers.** One UR5 placement variant costs {e['variant_s']:.3g} s of one worker "
              f"alone here; Dask's cost per task, measured with no-op tasks through the same cluster, is "
              f"{1e3 * last['dask_overhead_s']:.2f} ms, and storing one batch as a Parquet part costs the client "
              f"{1e3 * last['part_write_s']:.2f} ms; both are done one task at a time, while the workers run in "
              f"parallel. A {e['poses']}-pose study is {e['tasks']} tasks of {e['batch']} variant(s) "
              f"({e['task_s']:.2f} s each). {e['workers']} workers finish {e['workers'] / e['task_s']:.0f} tasks "
              f"per second and the scheduler and the client can take {1 / e['per_task_s']:.0f}, so {bound} set "
              f"the pace: about {e['wall_s']:.0f} s instead of {e['serial_s']:.0f} s on one worker, a speed-up of "
              f"about {e['speedup']:.0f}x (efficiency {100 * e['efficiency']:.0f} %). The pace passes from the "
              f"workers to the scheduler and the client near {knee:.0f} workers, where tasks finish as fast as "
              f"they can be handed out and stored; queueing makes the efficiency fall off before that point, so "
              f"on {e['workers']} workers `--batch {2 * e['batch']}` (tasks of {2 * e['task_s']:.1f} s, the knee "
              f"near {2 * knee:.0f} workers) keeps a margin. This assumes workers as fast as this machine's and "
              "the same seam; the task time scales with the seam's samples."]
    return "\n".join(lines) + "\n"


def run(quick: bool) -> dict:
    from serialdyn.io import load_robot

    ur5 = load_robot(models.example_robot_data(models.UR5_URDF))
    result = {"quick": quick, "environment": {"cpus": cpu_count(), "load": os.getloadavg(),
                                              "date": time.strftime("%Y-%m-%dT%H:%M", time.gmtime())},
              "cases": []}
    with tempfile.TemporaryDirectory() as tmp:
        ttr = Path(tmp) / "ttr.toml"
        ttr.write_text(ttr_study(48 if quick else 240))
        ur5_file = Path(tmp) / "ur5.toml"
        ur5_file.write_text(ur5_study(4 if quick else 7))
        print("ttr", file=sys.stderr, flush=True)
        result["cases"].append(run_case("ttr", "ttr", SEAMS / "ttr_line.toml", ttr, (1, 2)))
        print("ur5", file=sys.stderr, flush=True)
        result["cases"].append(run_case("ur5", ur5, SEAMS / "line_zigzag.toml", ur5_file, (1, 2)))
    result["estimate"] = estimate(result["cases"][1])
    result["environment"]["load_end"] = os.getloadavg()
    return result


def readme_with(text: str, readme: str) -> str:
    """``readme`` with the text between the sweep markers replaced (the markers added at its end when
    it has none)."""
    head, begin, rest = readme.partition(BEGIN)
    if not begin:
        return f"{readme.rstrip()}\n\n{BEGIN}\n{text.strip()}\n{END}\n"
    _, _, tail = rest.partition(END)
    return f"{head}{BEGIN}\n{text.strip()}\n{END}{tail}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.sweep", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small studies: a check in about a minute")
    parser.add_argument("--out", type=Path, default=RESULTS, help=f"results folder (default {RESULTS})")
    args = parser.parse_args(argv)
    result = run(args.quick)
    text = markdown(result)
    stem = "sweep_quick" if args.quick else "sweep"
    write_results(args.out, {f"{stem}.json": json.dumps(result, indent=1).encode(), f"{stem}.md": text.encode()})
    if not args.quick and args.out.resolve() == RESULTS:
        write_results(README.parent, {README.name: readme_with(text, README.read_text()).encode()})
    print(text)
    missed = [c["case"] for c in result["cases"] for r in c["runs"]
              if r["workers"] == 2 and r["speedup"] < GOAL_SPEEDUP]
    if missed and not args.quick:
        print(f"sweep: {', '.join(missed)} below the {GOAL_SPEEDUP}x goal on 2 workers", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
