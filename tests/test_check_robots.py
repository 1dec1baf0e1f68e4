"""``serialdyn check`` on every robot of the oracle set: the TTR robot (built in and from its TOML
file), UR5 and Panda from example-robot-data's URDFs, and the Puma 560 DH table. Every method and
both engines must agree within the command's tolerance; MuJoCo must have been evaluated on the
TTR robot and on the URDF arms."""

from pathlib import Path

import pytest

from serialdyn.cli import main
from tests.test_io_urdf import PANDA, UR5, robot_data

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize(
    ("robot", "options", "mujoco"),
    [
        ("ttr", [], True),
        (str(EXAMPLES / "ttr.toml"), [], True),
        (UR5, [], True),
        (PANDA, ["--lock", "panda_finger_joint1=0", "--lock", "panda_finger_joint2=0"], True),
        (str(EXAMPLES / "robots" / "puma560.toml"), [], False),
    ],
    ids=["ttr", "ttr.toml", "ur5", "panda", "puma560"],
)
def test_check_passes(robot, options, mujoco, capsys):
    spec = str(robot_data(robot)) if robot in (UR5, PANDA) else robot
    assert main(["check", spec, "--samples", "40", *options]) == 0
    out = capsys.readouterr().out
    assert "ok: all" in out and "FAIL" not in out
    for pair in ("virtual-powers  newton-euler", "virtual-powers  pinocchio"):
        assert pair in out
    # Lagrange is derived for chains of up to 6 joints; Panda has 7 and is reported as not evaluated.
    assert ("virtual-powers  lagrange" in out) is (robot != PANDA)
    assert ("virtual-powers  mujoco" in out) is mujoco


def test_the_library_check_takes_a_robot_name_as_the_command_does(tmp_path, monkeypatch):
    from serialdyn.checks import check
    from serialdyn.io import DescriptionError
    from serialdyn.robots.ttr import ttr_robot

    monkeypatch.chdir(tmp_path)
    by_name = check("ttr", samples=10, seed=3)
    by_model = check(ttr_robot(), samples=10, seed=3)
    assert by_name.ok and by_name.robot.name == by_model.robot.name == "ttr"
    assert by_name.comparisons == by_model.comparisons, "the same robot, the same random states"
    puma = check("puma560", samples=10)
    assert puma.ok and puma.robot.n == 6
    assert check(EXAMPLES / "robots" / "puma560.toml", samples=10).comparisons == puma.comparisons
    with pytest.raises(DescriptionError, match="not a file and not a robot name"):
        check("no_such_robot")
