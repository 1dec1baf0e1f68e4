"""Screenshots of the HTML reports shown in the README (docs/figures/report_*.png).

    .venv/bin/python docs/figures/screenshots.py

Writes the TTR case and a UR5 weld with --html into a temporary folder, opens each report in
headless chromium (as the browser tests do), moves the slider to mid-weld, zooms on the seam for
the TTR robot, and saves a screenshot of the page.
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


def main_() -> None:
    figures = ROOT / "docs" / "figures"
    with tempfile.TemporaryDirectory() as tmp:
        ttr, ur5 = Path(tmp) / "ttr", Path(tmp) / "ur5"
        assert main(["ttr", "--out", str(ttr), "--html"]) == 0
        assert main(["weld", str(robot_data(UR5)), "--seam", str(ROOT / "examples" / "seams" / "line_zigzag.toml"),
                     "--out", str(ur5), "--html"]) == 0
        shoot(ttr / "report.html", figures / "report_ttr.png", 0.4, zoom=True)
        shoot(ur5 / "report.html", figures / "report_ur5.png", 0.5, zoom=False)


if __name__ == "__main__":
    main_()
