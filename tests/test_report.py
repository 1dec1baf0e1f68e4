"""The HTML report in a real browser (Debian's chromium, headless, driven by Playwright): it opens
offline without a console error, draws the robot, moves it and the plots' cursor with the slider,
and prints the CSV's numbers; and the scene it animates is the robot's kinematics."""

from __future__ import annotations

import csv
import io
import tempfile
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from serialdyn.cli import main
from serialdyn.io import load_robot
from serialdyn.jacobians import point_jacobian_0
from serialdyn.kinematics import kinematics, point_kinematics
from serialdyn.motion import Motion
from serialdyn.report.scene import Scene, robot_poses
from serialdyn.robots import BUILTIN, ttr_robot
from serialdyn.robots.random import random_chain
from tests.test_io_urdf import PANDA, UR5, robot_data
from tests.weld_robots import ur5_like

EXAMPLES = Path(__file__).parents[1] / "examples" / "seams"
CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]
"""Flags that run chromium as root on a machine without a display or GPU, and keep it off the
network on its own account."""
PIXEL_STD_MIN = 5.0
"""Grey-level spread of a drawn 3D view: the robot, seam, grid and tick labels on white give 10 to
20; a blank view (white with its 1-pixel border) gives below 1."""
INK_MIN = 0.004
"""Fraction of the view's pixels drawn dark (a channel below 200), at least: about 0.01 for the TTR robot,
whose arm is thin beside its 1 m column; 0 when blank."""
TIP_MOVE_MIN = 5.0
"""Pixels the torch tip must move on screen between two slider positions far apart in time."""
TIP_RGB = np.array([255, 0, 255])
POSE_TOL = 1e-12
"""Poses are the recursion's own numbers: agreement to rounding."""


# -- the scene ------------------------------------------------------------------------------------

def scene_robot(name):
    if name == "ttr":
        return ttr_robot()
    if name == "ur5":
        return load_robot(str(robot_data(UR5)))
    if name == "panda":
        return load_robot(str(robot_data(PANDA)), lock={"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0})
    return random_chain(np.random.default_rng(3), 7)


@pytest.mark.parametrize("name", ["ttr", "ur5", "panda", "random"])
def test_scene_poses_are_the_robots_kinematics(name):
    robot = scene_robot(name)
    rng = np.random.default_rng(0)
    n, samples = robot.n, 50
    t = np.linspace(0.0, 1.0, samples)
    q = 0.3 * np.sin(np.outer(t, rng.uniform(1, 3, n)) + rng.uniform(0, 6, n))
    motion = Motion(t, q, np.zeros_like(q), np.zeros_like(q))
    tip = robot.tip_point
    idx, origins, axes, tool = robot_poses(robot, motion, [tip], frames=20)
    assert idx[0] == 0 and idx[-1] == samples - 1 and len(idx) == 20
    sub = Motion(t[idx], q[idx], q[idx] * 0, q[idx] * 0)
    assert np.allclose(origins[:, 1:], kinematics(robot, sub).origin_0, rtol=0, atol=POSE_TOL)
    assert np.array_equal(origins[:, 0], np.zeros((20, 3)))
    assert np.allclose(tool[:, -1], point_kinematics(robot, sub, tip).position_0, rtol=0, atol=POSE_TOL)
    # Each drawn axis is the joint's axis in T0: the angular part of the geometric Jacobian's
    # column for a revolute joint, the linear part for a prismatic one (independent of frames).
    direction = axes[:, :, 1] - axes[:, :, 0]
    direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
    jac = point_jacobian_0(robot, sub, robot.tip_point)
    for k, body in enumerate(robot.bodies):
        col = jac[:, 3:, k] if body.joint.value == "revolute" else jac[:, :3, k]
        expected = col / np.linalg.norm(col, axis=-1, keepdims=True)
        assert np.allclose(direction[:, k], expected, rtol=0, atol=1e-9), (name, k)


# -- in the browser -------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def reports(tmp_path_factory):
    """The TTR case, a UR5 weld and the paper's weld tracked in closed loop, written with --html."""
    root = tmp_path_factory.mktemp("reports")
    assert main(["ttr", "--out", str(root / "ttr"), "--html", "--formats", "png"]) == 0
    with pytest.MonkeyPatch.context() as mp:
        mp.setitem(BUILTIN, "ur5_like", ur5_like)
        assert main(["weld", str(robot_data(UR5)), "--seam", str(EXAMPLES / "line_zigzag.toml"), "--out",
                     str(root / "ur5"), "--rate", "50", "--html", "--formats", "png"]) == 0
    assert main(["track", "ttr", "--seam", str(EXAMPLES / "paper.toml"), "--out", str(root / "track"), "--rate",
                 "400", "--html", "--formats", "png"]) == 0
    return {"ttr": root / "ttr", "ur5": root / "ur5", "track": root / "track"}


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p, tempfile.TemporaryDirectory() as profile:
        context = p.chromium.launch_persistent_context(profile, executable_path=CHROMIUM, args=CHROMIUM_ARGS,
                                                       headless=True, viewport={"width": 1500, "height": 1000})
        yield context
        context.close()


class Page:
    """A report opened in the browser, with what it logged and what it asked of the network."""

    def __init__(self, context, path: Path):
        self.errors: list[str] = []
        self.requests: list[str] = []
        self.page = context.new_page()
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))

        def route(r):
            if r.request.url.startswith("file://"):
                r.continue_()
            else:
                self.requests.append(r.request.url)
                r.abort()

        self.page.route("**/*", route)
        self.page.goto(path.as_uri())
        self.page.wait_for_function("window.serialdynReport !== undefined")
        # No legend: the torch tip's colour is then the tip alone.
        self.page.evaluate("Plotly.relayout(window.serialdynReport.scene, {showlegend: false})")

    def frames(self) -> int:
        return self.page.evaluate("window.serialdynReport.data.t.length")

    def slide(self, k: int) -> None:
        self.page.locator("#slider").fill(str(k))
        self.page.wait_for_function(f"window.serialdynReport.frame() === {k}")
        self.page.wait_for_timeout(300)

    def scene_image(self) -> np.ndarray:
        png = self.page.locator("#robot3d").screenshot()
        return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)

    def close(self) -> None:
        self.page.close()


@pytest.fixture(params=["ttr", "ur5", "track"])
def opened(request, reports, browser):
    page = Page(browser, reports[request.param] / "report.html")
    yield request.param, reports[request.param], page
    page.close()


def tip_on_screen(img: np.ndarray) -> np.ndarray:
    mask = np.abs(img - TIP_RGB).sum(axis=-1) < 60
    assert mask.sum() > 10, "the torch tip is not on the screen"
    ys, xs = np.nonzero(mask)
    return np.array([xs.mean(), ys.mean()])


def test_the_report_opens_offline_and_draws_the_robot(opened):
    name, _, page = opened
    assert page.errors == [] and page.requests == []
    img = page.scene_image()
    assert img.std() > PIXEL_STD_MIN, f"the 3D view of {name} looks blank"
    assert (img[2:-2, 2:-2].min(axis=-1) < 200).mean() > INK_MIN
    assert "(row 0)" in page.page.locator("#time").inner_text()


def test_the_slider_moves_the_robot_and_the_plots_cursor(opened):
    _, _, page = opened
    before = tip_on_screen(page.scene_image())
    k = page.frames() // 2
    page.slide(k)
    after = tip_on_screen(page.scene_image())
    assert np.linalg.norm(after - before) > TIP_MOVE_MIN
    t = page.page.evaluate(f"window.serialdynReport.data.t[{k}]")
    cursors = page.page.evaluate("window.serialdynReport.plots.map(d => d.layout.shapes[0].x0)")
    assert cursors and all(c == t for c in cursors)
    page.page.locator("#play").click()
    page.page.wait_for_timeout(800)
    page.page.locator("#play").click()
    assert page.page.evaluate("window.serialdynReport.frame()") > k
    assert page.errors == []


def read_csv(path: Path) -> tuple[list[str], list[list[str]]]:
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def test_the_numbers_shown_are_the_csvs(opened):
    _, folder, page = opened
    k = (2 * page.frames()) // 3
    page.slide(k)
    row = page.page.evaluate(f"window.serialdynReport.data.index[{k}]")
    tables = page.page.locator("table.readout")
    assert tables.count() >= 1
    for i in range(tables.count()):
        table = tables.nth(i)
        header, rows = read_csv(folder / table.get_attribute("data-csv"))
        cells = table.locator("td")
        assert cells.count() >= 4
        for j in range(cells.count()):
            cell = cells.nth(j)
            column = header.index(cell.get_attribute("data-col"))
            assert float(cell.inner_text()) == float(rows[row][column])
    t_shown = float(page.page.locator("#time").inner_text().split()[2])
    assert t_shown == pytest.approx(float(rows[row][0]), abs=5e-4)


def test_report_rebuilds_from_the_folder(reports, capsys, tmp_path):
    folder = reports["ttr"]
    before = (folder / "report.html").read_bytes()
    (folder / "report.html").unlink()
    assert main(["report", str(folder)]) == 0
    assert (folder / "report.html").read_bytes() == before
    assert b"https://" not in before.split(b"<script>")[0]
    scene = Scene.from_json((folder / "scene.json").read_bytes())
    assert scene.path_label == "torch tip G" and len(scene.t) == 240
    summary = (folder / "summary.md").read_text()
    assert "![forces](forces.png)" in summary and "[report.html](report.html)" in summary
    assert main(["report", str(tmp_path)]) == 2
    assert "scene.json: missing from the folder" in capsys.readouterr().err


def test_a_tracked_weld_rebuilds_and_animates_the_true_robot(reports, capsys):
    folder = reports["track"]
    before = (folder / "report.html").read_bytes()
    (folder / "report.html").unlink()
    assert main(["report", str(folder)]) == 0
    assert (folder / "report.html").read_bytes() == before
    scene = Scene.from_json((folder / "scene.json").read_bytes())
    header, rows = read_csv(folder / "track.csv")
    data = np.array(rows, dtype=float)
    col = {name: k for k, name in enumerate(header)}
    # The animated robot is the true one: its tracked point, at each frame, is where the loop
    # recorded the tool (the CSV's tool_x,y,z, written to 6 decimals of metres, as the scene).
    tool_end = np.array([frame[-1] for frame in scene.tool])
    recorded = data[scene.index][:, [col["tool_x [m]"], col["tool_y [m]"], col["tool_z [m]"]]]
    assert np.allclose(tool_end, recorded, rtol=0, atol=2e-6)
    assert scene.path_label == "tracked point O3" and [c.label for c in scene.curves] == ["real seam"]
    real = np.array(scene.curves[0].points)
    programmed = np.array(scene.seam)
    # The default scenario's seam steps 2 mm sideways at mid-weld.
    step = np.linalg.norm(real - programmed, axis=1)
    assert step[0] == pytest.approx(0.0, abs=1e-6) and step[-1] == pytest.approx(2e-3, abs=2e-6)
    shifts = [e for e in scene.events if e.kind == "shift"]
    assert len(shifts) == 1 and shifts[0].t == pytest.approx(0.5 * data[-1, 0], abs=1e-2)
    summary = (folder / "summary.md").read_text()
    assert "![deviation](deviation.png)" in summary and "[report.html](report.html)" in summary
