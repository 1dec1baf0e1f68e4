"""Long runs as a user starts them: ``serialdyn ttr --samples N`` in each table format, and the
README's long-motion snippet, each in a process of its own (wall time, peak resident set).

``python -m benchmarks.long_runs [--quick]`` prints the table and exits non-zero when a target
fails; ``benchmarks.run`` adds it to its report and its exit status. The load average of the
machine is recorded before and after each run: on a shared machine the wall time depends on it.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks import exit_status

GIB = 1024**3
REPO = Path(__file__).resolve().parents[1]

TARGETS = {"ttr_command_s": 20.0, "ttr_command_bytes": 1 * GIB, "readme_bytes": 1 * GIB}
"""Issue 13: ``serialdyn ttr --samples 5000000`` in at most 20 s wall and 1 GiB peak; the README
snippet over 1e7 samples in at most 1 GiB."""

FULL = {"ttr_samples": 5_000_000, "formats": ("csv", "parquet", "npz"), "readme_samples": 10_000_000}
QUICK = {"ttr_samples": 500_000, "formats": ("csv",), "readme_samples": 1_000_000}
"""The quick run checks the peak memory only (wall times at small N are start-up and load)."""

SNIPPET = ("import json, resource, sys, time\n"
           "from benchmarks.pipelines import readme_snippet, run_snippet\n"
           "start = time.perf_counter()\n"
           "forces = run_snippet(readme_snippet(int(sys.argv[1])))\n"
           "print(json.dumps({'seconds': time.perf_counter() - start, 'shape': list(forces.shape)}))\n")


def _env() -> dict[str, str]:
    paths = [str(REPO / "src"), str(REPO)]
    extra = os.environ.get("PYTHONPATH")
    return {**os.environ, "PYTHONPATH": os.pathsep.join(paths + ([extra] if extra else [])), "SERIALDYN_QUIET": "1"}


_PEAK = """import json, resource, subprocess, sys
status = subprocess.call(sys.argv[2:])
usage = resource.getrusage(resource.RUSAGE_CHILDREN)
with open(sys.argv[1], "w") as fh:
    json.dump({"maxrss_kib": usage.ru_maxrss, "cpu_s": usage.ru_utime + usage.ru_stime}, fh)
sys.exit(status)
"""
"""Runs the command as a child of a small process: a child forked straight from a large one (a test
session) counts the parent's pages in its peak resident set until it runs the command."""


def timed(command: list[str]) -> dict:
    """Wall time, peak resident set (the largest of the process and its children) and output of
    ``command``."""
    load = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        report = Path(tmp) / "usage.json"
        start = time.perf_counter()
        proc = subprocess.run([sys.executable, "-c", _PEAK, str(report), *command], cwd=REPO, env=_env(),
                              capture_output=True, text=True)
        seconds = time.perf_counter() - start
        if proc.returncode != 0:
            raise RuntimeError(f"{' '.join(command)} failed ({proc.returncode}):\n{proc.stderr}")
        usage = json.loads(report.read_text())
    out = proc.stdout
    return {"seconds": seconds, "peak_rss_bytes": usage["maxrss_kib"] * 1024, "cpu_s": usage["cpu_s"],
            "load_before": load, "load_after": os.getloadavg(), "stdout": out}


def ttr_command(samples: int, fmt: str) -> dict:
    """``serialdyn ttr --samples N --format FMT`` into a temporary folder."""
    folder = Path(tempfile.mkdtemp(prefix="serialdyn-bench-"))
    try:
        run = timed([sys.executable, "-m", "serialdyn", "ttr", "--samples", str(samples), "--format", fmt,
                     "--out", str(folder / "ttr")])
        run["table_bytes"] = (folder / "ttr" / f"ttr.{fmt}").stat().st_size
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return {"what": f"serialdyn ttr --samples {samples} --format {fmt}", "samples": samples, "format": fmt, **run}


def readme(samples: int) -> dict:
    """The README's long-motion snippet with ``samples`` samples."""
    run = timed([sys.executable, "-c", SNIPPET, str(samples)])
    inner = json.loads(run.pop("stdout"))
    return {"what": f"README snippet (long motions), N = {samples:.0e}", "samples": samples,
            "ns_per_sample": inner["seconds"] / samples * 1e9, **run}


def run(quick: bool = False) -> dict:
    """Every long run and its targets; plain data (JSON-ready)."""
    config = QUICK if quick else FULL
    rows = [ttr_command(config["ttr_samples"], fmt) for fmt in config["formats"]]
    rows.append(readme(config["readme_samples"]))
    targets = []

    def check(what: str, value: float, limit: float, unit: str) -> None:
        targets.append({"target": what, "value": value, "limit": limit, "unit": unit, "met": value <= limit})

    for r in rows[:-1]:
        if not quick:
            check(f"{r['what']}: wall time", r["seconds"], TARGETS["ttr_command_s"], "s")
        check(f"{r['what']}: peak resident set", r["peak_rss_bytes"] / GIB, TARGETS["ttr_command_bytes"] / GIB, "GiB")
    r = rows[-1]
    check(f"{r['what']}: peak resident set", r["peak_rss_bytes"] / GIB, TARGETS["readme_bytes"] / GIB, "GiB")
    for r in rows:
        r.pop("stdout", None)
    return {"rows": rows, "targets": targets, "quick": quick}


def failures(result: dict) -> list[dict]:
    """The targets not met."""
    return [t for t in result["targets"] if not t["met"]]


def markdown(result: dict) -> str:
    lines = ["## Long runs (a process each)", "",
             "| run | wall [s] | CPU [s] | peak RSS [GiB] | table [GB] | load average before → after |",
             "|---|---|---|---|---|---|"]
    for r in result["rows"]:
        load = f"{r['load_before'][0]:.1f} → {r['load_after'][0]:.1f}"
        table = f"{r['table_bytes'] / 1e9:.2f}" if "table_bytes" in r else ""
        lines.append(f"| {r['what']} | {r['seconds']:.1f} | {r['cpu_s']:.1f} | {r['peak_rss_bytes'] / GIB:.2f} "
                     f"| {table} | {load} |")
    lines += ["", "| target | value | limit | met |", "|---|---|---|---|"]
    lines += [f"| {t['target']} | {t['value']:.3g} {t['unit']} | ≤ {t['limit']:g} {t['unit']} | "
              f"{'yes' if t['met'] else 'no'} |" for t in result["targets"]]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.long_runs", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller runs; peak memory only")
    args = parser.parse_args(argv)
    result = run(args.quick)
    return exit_status(markdown(result), failures(result))


if __name__ == "__main__":
    sys.exit(main())
