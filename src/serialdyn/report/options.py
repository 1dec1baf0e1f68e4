"""The ``--html`` option of the commands, and the finishing touches of their output folders:
``summary.md`` embedding the figures, and the report."""

from __future__ import annotations

import argparse


def add_html_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument("--html", action="store_true",
                   help="also write report.html (one self-contained file: the robot in 3D along the weld with "
                        "a time slider, the plots, the tables) and scene.json, its 3D data")


def summary_with_figures(summary: bytes, names: list[str], html: bool) -> bytes:
    """``summary.md`` with the PNG figures embedded, and a link to the report."""
    pngs = sorted(n for n in names if n.endswith(".png"))
    if not pngs and not html:
        return summary
    lines = [summary.decode().rstrip("\n"), "", "## Figures", ""]
    if html:
        lines += ["Interactive report (3D animation, plots, tables): [report.html](report.html)", ""]
    for name in pngs:
        stem = name.removesuffix(".png")
        lines += [f"![{stem}]({name})", ""]
    return "\n".join(lines).encode()


def finish(files: dict[str, bytes], scene, html: bool) -> dict[str, bytes]:
    """The output files with the figures embedded in ``summary.md`` and, with ``html``, the report
    (``scene`` is called only then)."""
    files = dict(files)
    if "summary.md" in files:
        files["summary.md"] = summary_with_figures(files["summary.md"], list(files), html)
    if html:
        from serialdyn.report import report_files

        files.update(report_files(scene(), files))
    return files
