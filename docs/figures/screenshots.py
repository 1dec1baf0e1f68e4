"""Screenshots of the HTML reports shown in the README (docs/figures/report_*.png).

    .venv/bin/python docs/figures/screenshots.py [ttr] [ur5] [track]

Writes the TTR case, a UR5 weld and the paper's weld tracked in closed loop with --html into a
temporary folder (those named, or all three), opens each report in headless chromium (as the
browser tests do), moves the slider to mid-weld (past the seam's shift for the tracked weld),
zooms on the seam for the TTR robot, and saves a screenshot of the page.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from tests.test_io_urdf import UR5, robot_data  # noqa: E402
from tests.test_report import CHROMIUM, CHROMIUM_ARGS  # noqa: E402

from serialdyn.cli import main  # noqa: E402


def shoot(report: Path, out: Path, frame: float, zoom: bool) -> None:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p, tempfile.TemporaryDirectory() as profile:
        context = p.chromium.launch_persistent_context(profile, executable_path=CHROMIUM, args=CHROMIUM_ARGS,
                                                       headless=True, viewport={"width": 1400, "height": 900})
        page = context.new_page()
        page.goto(report.as_uri())
        page.wait_for_function("window.serialdynReport !== undefined")
        page.evaluate(f"window.serialdynReport.setFrame(Math.round({frame} * "
                      "(window.serialdynReport.data.t.length - 1)))")
        if zoom:
            page.locator("#view").click()
        page.wait_for_timeout(1500)
        page.screenshot(path=str(out))
        context.close()


def main_(names: list[str]) -> None:
    figures = ROOT / "docs" / "figures"
    seams = ROOT / "examples" / "seams"
    cases = {
        "ttr": (["ttr", "--html"], 0.4, True),
        "ur5": (["weld", str(robot_data(UR5)), "--seam", str(seams / "line_zigzag.toml"), "--html"], 0.5, False),
        "track": (["track", "ttr", "--seam", str(seams / "paper.toml"), "--html"], 0.6, True),
    }
    with tempfile.TemporaryDirectory() as tmp:
        for name in names or cases:
            args, frame, zoom = cases[name]
            out = Path(tmp) / name
            assert main([*args, "--out", str(out)]) == 0
            shoot(out / "report.html", figures / f"report_{name}.png", frame, zoom)


if __name__ == "__main__":
    main_(sys.argv[1:])
