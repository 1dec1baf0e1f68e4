"""``serialdyn report DIR``: build ``report.html`` from an output folder of ``ttr``, ``weld`` or ``track``."""

from __future__ import annotations

import argparse
from pathlib import Path

from serialdyn.cli import CommandError
from serialdyn.io.output import OutputError, write_file

READ = (".csv", ".md", ".json")
"""What the report reads; the figures are only linked."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "report",
        help="build report.html (3D animation, plots, tables; opens offline) from an output folder",
        description="Build DIR/report.html from the files of an output folder written by serialdyn ttr, weld or "
        "track with --html (scene.json, the CSVs, summary.md): one self-contained file.",
    )
    p.add_argument("dir", type=Path, metavar="DIR", help="the output folder")
    p.set_defaults(func=run)


def folder_files(folder: Path) -> dict[str, bytes]:
    """The folder's files by name: contents of the tables, summary and scene, empty for the rest."""
    if not folder.is_dir():
        raise CommandError(f"{folder}: not a folder")
    return {p.name: (p.read_bytes() if p.suffix in READ else b"") for p in sorted(folder.iterdir())
            if p.is_file() and not p.name.startswith(".")}


def run(args: argparse.Namespace) -> int:
    from serialdyn.report import ReportError, report_html

    files = folder_files(args.dir)
    try:
        html = report_html(files)
    except ReportError as exc:
        raise CommandError(f"{args.dir}: {exc}") from None
    try:
        write_file(args.dir / "report.html", html)
    except OutputError as exc:
        raise CommandError(str(exc)) from None
    print(f"wrote {args.dir / 'report.html'}")
    return 0
