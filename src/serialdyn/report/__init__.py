"""The self-contained HTML report of a result: the robot animated in 3D along the weld, the time
plots with a cursor that follows the slider, the tables' values at that time, the summary.

:func:`report_files` gives ``scene.json`` and ``report.html`` for an output folder's files;
``serialdyn ttr --html``, ``serialdyn weld ... --html``, ``serialdyn track ... --html`` and
``serialdyn report DIR`` write them.
"""

from __future__ import annotations

from collections.abc import Mapping

from serialdyn.report.cases import track_scene, ttr_scene, weld_scene
from serialdyn.report.html import ReportError, report_html
from serialdyn.report.scene import Scene


def report_files(scene: Scene, files: Mapping[str, bytes]) -> dict[str, bytes]:
    """``{"scene.json": ..., "report.html": ...}`` for an output folder's ``files`` and its scene.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from serialdyn.io.output import write_folder
    >>> from serialdyn.robots.ttr.case import paper_case
    >>> case = paper_case(samples=101)
    >>> files = case.files(figures=False)
    >>> report = report_files(ttr_scene(case), files)
    >>> sorted(report)
    ['report.html', 'scene.json']
    >>> out = Path(tempfile.mkdtemp()) / "paper"
    >>> sorted(p.name for p in write_folder(out, {**files, **report}))
    ['report.html', 'scene.json', 'summary.md', 'ttr.csv']
    """
    data = scene.to_json()
    return {"scene.json": data, "report.html": report_html({**files, "scene.json": data})}


__all__ = ["ReportError", "Scene", "report_files", "report_html", "track_scene", "ttr_scene", "weld_scene"]
