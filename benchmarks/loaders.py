"""Loading large robot descriptions: ``serialdyn.io.load_robot`` on URDF files of 40,000 fixed links.

``python -m benchmarks.loaders [--quick]`` prints the table; ``benchmarks.run`` adds it to its report.
Two shapes of file, both 40,000 fixed links (issue 12: under 2 s of CPU time each):

- **tail**: a 6-joint arm whose tool carries a chain of 40,000 fixed links (a long rigid tail);
- **interleaved**: 40 moving joints with 1,000 fixed links between each pair, every fixed link with
  its own mass, inertia and a turned origin, so that the merge of fixed links into bodies works on
  every body.

Each is timed as process CPU time (``time.process_time``), best of a few loads, beside the same file
with a tenth of the fixed links: a loader linear in file size takes about ten times as long on the
larger one.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

from serialdyn.io import load_robot

FIXED_LINKS = 40_000
TARGET_CPU_S = 2.0
"""Issue 12: a URDF with 40,000 fixed links loads in under 2 s of CPU time."""

_INERTIAL = ('<inertial><origin xyz="0.001 0 0.0005" rpy="0 0.1 0"/><mass value="0.001"/><inertia ixx="1e-9" '
             'ixy="0" ixz="0" iyy="2e-9" iyz="0" izz="2e-9"/></inertial>')


def _moving(k: int, parent: str, child: str) -> str:
    axis = ("0 0 1", "0 1 0", "1 0 0")[k % 3]
    return (f'<joint name="j{k}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="0 0 0.1" rpy="0.1 0 0"/><axis xyz="{axis}"/>'
            f'<limit lower="-3" upper="3" effort="50" velocity="2"/></joint>')


def _fixed(name: str, parent: str) -> str:
    return (f'<link name="{name}">{_INERTIAL}</link><joint name="{name}_fixed" type="fixed"><parent link="{parent}"/>'
            f'<child link="{name}"/><origin xyz="0.0001 0 0" rpy="0 0 0.0001"/></joint>')


def tail_urdf(fixed: int = FIXED_LINKS, joints: int = 6) -> str:
    """An arm of ``joints`` revolute joints whose last link carries a chain of ``fixed`` fixed links."""
    parts = ['<?xml version="1.0"?>', '<robot name="tail">', '<link name="l0"/>']
    for k in range(1, joints + 1):
        parts += [f'<link name="l{k}">{_INERTIAL}</link>', _moving(k, f"l{k - 1}", f"l{k}")]
    parent = f"l{joints}"
    for i in range(fixed):
        parts.append(_fixed(f"f{i}", parent))
        parent = f"f{i}"
    return "\n".join([*parts, "</robot>"])


def interleaved_urdf(fixed: int = FIXED_LINKS, joints: int = 40) -> str:
    """``joints`` revolute joints with ``fixed // joints`` fixed links after each."""
    parts = ['<?xml version="1.0"?>', '<robot name="interleaved">', '<link name="l0"/>']
    parent = "l0"
    per_body = fixed // joints
    for k in range(1, joints + 1):
        parts += [f'<link name="l{k}">{_INERTIAL}</link>', _moving(k, parent, f"l{k}")]
        parent = f"l{k}"
        for i in range(per_body):
            parts.append(_fixed(f"f{k}_{i}", parent))
            parent = f"f{k}_{i}"
    return "\n".join([*parts, "</robot>"])


SHAPES = {"tail": tail_urdf, "interleaved": interleaved_urdf}


def _cpu_seconds(path: Path, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.process_time()
        load_robot(path)
        best = min(best, time.process_time() - start)
    return best


def run(quick: bool = False) -> list[dict]:
    """Each shape at 40,000 fixed links (4,000 with ``quick``) and a tenth of that: CPU seconds."""
    load = os.getloadavg()
    fixed = FIXED_LINKS // 10 if quick else FIXED_LINKS
    repeats = 2 if quick else 3
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for shape, build in SHAPES.items():
            times = {}
            for count in (fixed // 10, fixed):
                path = Path(tmp) / f"{shape}{count}.urdf"
                path.write_text(build(count))
                robot = load_robot(path)
                times[count] = _cpu_seconds(path, repeats)
            rows.append({"shape": shape, "fixed_links": fixed, "joints": robot.n,
                         "bytes": path.stat().st_size, "cpu_s": times[fixed], "cpu_s_tenth": times[fixed // 10],
                         "growth": times[fixed] / max(times[fixed // 10], 1e-9),
                         "load_average": load, "met": None if quick else times[fixed] <= TARGET_CPU_S})
    return rows


def failures(rows: list[dict]) -> list[dict]:
    """The rows that miss the target, as :func:`benchmarks.suite.failures` names them."""
    return [{"target": f"{r['shape']} URDF of {r['fixed_links']} fixed links loads in under {TARGET_CPU_S:g} s CPU "
                       f"({r['cpu_s']:.2f} s)"} for r in rows if r["met"] is False]


def markdown(rows: list[dict]) -> str:
    load = ", ".join(f"{x:.2f}" for x in rows[0]["load_average"]) if rows else "?"
    lines = ["## Loading large URDF files: `load_robot` CPU time", "",
             f"Best of a few loads (process CPU time); target for 40,000 fixed links: under {TARGET_CPU_S:g} s. "
             "Growth: the time over that of the same shape with a tenth of the fixed links (about 10 when linear). "
             f"Load average (1, 5, 15 min) at the start: {load}.",
             "", "| shape | fixed links | joints | file [MB] | CPU [s] | a tenth [s] | growth | target |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        verdict = {None: "not checked", True: "met", False: "MISSED"}[r["met"]]
        lines.append(f"| {r['shape']} | {r['fixed_links']} | {r['joints']} | {r['bytes'] / 1e6:.1f} | {r['cpu_s']:.3f} "
                     f"| {r['cpu_s_tenth']:.3f} | {r['growth']:.1f} | {verdict} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    rows = run(quick="--quick" in (argv if argv is not None else sys.argv[1:]))
    print(markdown(rows), end="")
    return 1 if failures(rows) else 0


if __name__ == "__main__":
    sys.exit(main())
