"""Weld at scale: ``serialdyn weld`` on a 0.5 m UR5 seam at 1 kHz (50,901 samples), end to end.

``python -m benchmarks.weld [--quick]`` prints the table and exits non-zero when a target fails;
``benchmarks.run`` adds it to its report and its exit status. The seam is
``examples/seams/line_zigzag.toml`` (smoothed zigzag weave, flange orientation held: 6-row inverse
kinematics) stretched to 0.5 m along y; the UR5 is example-robot-data's URDF.

- end to end: the command as a user runs it (a new Python process: imports, inverse kinematics,
  dynamics, diagnostics, process metrics, tables, figures in PNG and SVG, the folder written), wall
  time and CPU time (the process and its figure workers);
- linear in samples: the library call (:func:`serialdyn.weld.weld`) and its tables at 1/4, 1/2 and
  all of the samples (sample rates 250, 500, 1000 per second), CPU time on one thread (the cost of
  the work, without the threads' waiting for one another), a straight-line fit;
- phases: the CPU time of each part of the command in one new process, one after the other (the
  imports, the weld with its inverse kinematics, dynamics, diagnostics and process, the tables,
  each figure in PNG and SVG): where the time goes, whatever the load.

Times are medians of several runs after a warm-up. The machine's load average is recorded beside
them: on a loaded machine the CPU time is the cost, the wall time what a user waits.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from benchmarks import exit_status

REPO = Path(__file__).resolve().parents[1]
SEAM = REPO / "examples" / "seams" / "line_zigzag.toml"
LINE = ("start = [0.60, 0.03, 0.22]", "end = [0.60, 0.19, 0.22]")
LONG_LINE = ("start = [0.60, -0.22, 0.22]", "end = [0.60, 0.28, 0.22]")
"""The shipped 0.16 m line stretched to 0.5 m (the arm reaches it with the torch held down)."""

RATE = 1000.0
LINEARITY_RATES = (250.0, 500.0, 1000.0)

TARGETS = {"end_to_end_s": 3.0, "linear_r2": 0.98}
"""Issue 13: the 50k-sample weld end to end in at most 3 s, its cost linear in the samples (R^2 of
the straight-line fit of CPU time against samples)."""


def seam_file(folder: Path) -> Path:
    """The 0.5 m seam file, written into ``folder``."""
    text = SEAM.read_text()
    for old, new in zip(LINE, LONG_LINE, strict=True):
        if old not in text:
            raise ValueError(f"{SEAM}: expected the line {old!r} to stretch")
        text = text.replace(old, new)
    path = folder / "line_0.5m.toml"
    path.write_text(text)
    return path


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def end_to_end(urdf: Path, seam: Path, folder: Path, repeats: int) -> dict:
    """Median wall and CPU seconds of ``serialdyn weld`` (a new process each run, one warm-up)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO / "src"), os.environ.get("PYTHONPATH", "")])}
    command = [sys.executable, "-m", "serialdyn", "weld", str(urdf), "--seam", str(seam), "--rate", f"{RATE:g}",
               "--out", str(folder / "out")]
    wall, cpu = [], []
    for i in range(repeats + 1):
        c0, w0 = _children_cpu(), time.perf_counter()
        subprocess.run(command, cwd=folder, env=env, check=True, capture_output=True)
        if i:
            wall.append(time.perf_counter() - w0)
            cpu.append(_children_cpu() - c0)
    files = sorted(p.name for p in (folder / "out").iterdir())
    size = sum(p.stat().st_size for p in (folder / "out").iterdir())
    return {"wall_s": statistics.median(wall), "cpu_s": statistics.median(cpu), "runs_wall_s": wall,
            "runs_cpu_s": cpu, "files": len(files), "bytes": size}


def linearity(urdf: Path, seam: Path, repeats: int) -> dict:
    """CPU seconds of the library weld and its tables at each of :data:`LINEARITY_RATES`, on one thread."""
    from serialdyn.io import load_robot
    from serialdyn.parallel import limit_threads
    from serialdyn.weld import weld

    robot = load_robot(urdf)
    points = []
    for rate in LINEARITY_RATES:
        cpu, wall, samples = [], [], 0
        for i in range(repeats + 1):
            c0, w0 = time.process_time(), time.perf_counter()
            with limit_threads(1):
                result = weld(robot, seam, time={"sample_rate": rate})
                result.tables()
            if i:
                cpu.append(time.process_time() - c0)
                wall.append(time.perf_counter() - w0)
            samples = result.motion.samples
        points.append({"rate": rate, "samples": samples, "cpu_s": statistics.median(cpu),
                       "wall_s": statistics.median(wall)})
    x = np.array([p["samples"] for p in points], dtype=float)
    y = np.array([p["cpu_s"] for p in points])
    slope, intercept = np.polyfit(x, y, 1)
    fit = slope * x + intercept
    r2 = 1.0 - float(np.sum((y - fit) ** 2)) / max(float(np.sum((y - y.mean()) ** 2)), 1e-300)
    return {"points": points, "slope_us_per_sample": 1e6 * float(slope), "intercept_s": float(intercept), "r2": r2}


def phases(urdf: Path, seam: Path) -> dict:
    """CPU seconds of each phase of the weld in a new process (see :func:`_phases_here`)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO / "src"), str(REPO),
                                                        os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run([sys.executable, "-m", "benchmarks.weld", "--phases-of", str(urdf), str(seam)], env=env,
                          check=True, capture_output=True, text=True, cwd=REPO)
    return json.loads(done.stdout)


def _phases_here(urdf: str, seam: str) -> dict:
    """The phases of ``serialdyn weld`` in this (new) process, in order, CPU seconds; the figures
    are drawn here one after the other, as each worker of the command draws its share."""
    out: dict = {}
    # From the process's start: Python, NumPy and this module's imports count with the command's.
    clock = [0.0]

    def lap(name: str) -> None:
        now = time.process_time()
        out[name] = now - clock[0]
        clock[0] = now

    import serialdyn.cli
    import serialdyn.commands.weld  # noqa: F401

    lap("start: Python, NumPy, the command's imports")
    from serialdyn.io import load_robot
    from serialdyn.parallel import keep_freed_memory, limit_threads
    from serialdyn.weld import weld

    keep_freed_memory()
    robot = load_robot(urdf)
    lap("read the robot")
    with limit_threads(1):
        result = weld(robot, seam, time={"sample_rate": RATE})
        lap("weld: IK, dynamics, diagnostics, process")
        result.tables()
        lap("tables (CSV)")
        result.summary_markdown()
        lap("summary")
        from serialdyn.figures import weld_figures
        from serialdyn.figures.core import figure_bytes, freeze_layout

        lap("import matplotlib and the figures")
        for name, job in weld_figures(result).items():
            fig = job()
            freeze_layout(fig)
            for fmt in ("png", "svg"):
                figure_bytes(fig, fmt)
            lap(f"figure {name} (PNG and SVG)")
    return out


def run(quick: bool = False) -> dict:
    """Both measurements and the targets; plain data (JSON-ready). Targets are checked in the full
    run only (``checked``): at one repeat on a shared machine they measure the load."""
    from benchmarks import models

    repeats = 1 if quick else 3
    load_before = os.getloadavg()
    urdf = models.example_robot_data(models.UR5_URDF)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        seam = seam_file(folder)
        e2e = end_to_end(urdf, seam, folder, repeats)
        lin = linearity(urdf, seam, repeats)
        phase = phases(urdf, seam)
    samples = lin["points"][-1]["samples"]
    targets = [
        {"target": f"UR5 weld, 0.5 m seam at {RATE:g} Hz ({samples} samples), end to end (wall)",
         "value": e2e["wall_s"], "limit": TARGETS["end_to_end_s"], "better": "below", "unit": "s",
         "met": e2e["wall_s"] <= TARGETS["end_to_end_s"], "checked": not quick},
        {"target": "UR5 weld: CPU time linear in the samples (straight-line fit)", "value": lin["r2"],
         "limit": TARGETS["linear_r2"], "better": "above", "unit": "R²", "met": lin["r2"] >= TARGETS["linear_r2"],
         "checked": not quick},
    ]
    return {"end_to_end": e2e, "linearity": lin, "phases": phase, "targets": targets, "quick": quick,
            "load_average_before": load_before, "load_average": os.getloadavg()}


def failures(result: dict) -> list[dict]:
    """The targets that the run checks and that are not met."""
    return [t for t in result["targets"] if t["checked"] and t["met"] is not True]


def markdown(result: dict) -> str:
    e2e, lin = result["end_to_end"], result["linearity"]
    load = ", ".join(f"{x:.2f}" for x in result["load_average"])
    before = ", ".join(f"{x:.2f}" for x in result["load_average_before"])
    lines = [
        f"**Weld at scale** (`serialdyn weld` UR5, {SEAM.name} stretched to 0.5 m, {RATE:g} Hz; load average "
        f"{before} before, {load} after). Median of {len(e2e['runs_wall_s'])} runs.",
        "",
        "| what | samples | wall | CPU |",
        "|---|---|---|---|",
        f"| end to end (new process, {e2e['files']} files, {e2e['bytes'] / 2**20:.1f} MiB) | "
        f"{lin['points'][-1]['samples']} | {e2e['wall_s']:.2f} s | {e2e['cpu_s']:.2f} s |",
    ]
    for p in lin["points"]:
        lines.append(f"| library weld + tables at {p['rate']:g} Hz (one thread) | {p['samples']} | {p['wall_s']:.2f} s "
                     f"| {p['cpu_s']:.2f} s |")
    lines += ["", f"CPU time = {lin['slope_us_per_sample']:.1f} µs/sample x samples + {lin['intercept_s']:.2f} s "
                  f"(R² {lin['r2']:.4f})."]
    if result.get("phases"):
        phase = result["phases"]
        lines += ["", "| phase (one process, in order) | CPU |", "|---|---|"]
        lines += [f"| {name} | {seconds:.2f} s |" for name, seconds in phase.items()]
        lines.append(f"| total | {sum(phase.values()):.2f} s |")
    lines += ["", "| target | measured | required | met |", "|---|---|---|---|"]
    for t in result["targets"]:
        sign = "≤" if t["better"] == "below" else "≥"
        met = "yes" if t["met"] else ("**no**" if t["checked"] else "no (not checked)")
        lines.append(f"| {t['target']} | {t['value']:.3g} {t['unit']} | {sign} {t['limit']:g} | {met} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.weld", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one run of each (targets reported, not checked)")
    parser.add_argument("--phases-of", nargs=2, metavar=("URDF", "SEAM"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.phases_of:
        print(json.dumps(_phases_here(*args.phases_of)))
        return 0
    result = run(args.quick)
    return exit_status(markdown(result), failures(result))


if __name__ == "__main__":
    sys.exit(main())
