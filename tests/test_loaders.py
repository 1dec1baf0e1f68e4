"""Loader fixes on the shapes of real robot files: large files, rounding-level inertias, inertias
that never enter the chain, mimic tags on fixed joints, odd numbers; and every example-robot-data
URDF that Pinocchio loads either loads as a chain or is refused naming the element."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from serialdyn.dynamics import virtual_powers
from serialdyn.io import DescriptionError, load_robot
from serialdyn.io.errors import DescriptionWarning
from serialdyn.io.motion_csv import read_motion_csv
from tests.helpers import RTOL_METHODS, assert_rel_close
from tests.test_io_urdf import SMALL, insert_after, random_motion, robot_data, write

BOX = '<inertia ixx="{a}" ixy="0" ixz="0" iyy="{a}" iyz="0" izz="{a}"/>'


def test_a_long_chain_of_fixed_links_loads_and_merges_every_mass(tmp_path):
    """40,000 fixed links beyond the last joint: one walk of the tree (it was quadratic)."""
    n = 40_000
    parts = [SMALL.replace("</robot>", "")]
    for k in range(n):
        parent = "tool" if k == 0 else f"f{k - 1}"
        parts.append(f'<link name="f{k}"><inertial><origin xyz="0 0 0.0001"/><mass value="0.001"/>'
                     f'{BOX.format(a="1e-9")}</inertial></link><joint name="fj{k}" type="fixed">'
                     f'<parent link="{parent}"/><child link="f{k}"/><origin xyz="0.0001 0 0"/></joint>')
    parts.append("</robot>")
    robot = load_robot(write(tmp_path, "\n".join(parts)))
    plain = load_robot(write(tmp_path, SMALL))
    assert robot.n == 2
    assert robot.bodies[1].mass == pytest.approx(plain.bodies[1].mass + n * 0.001, rel=1e-12)
    assert robot.point(f"f{n - 1}").position[0] == pytest.approx(plain.point("tool").position[0] + n * 1e-4, rel=1e-9)


def test_a_rounding_level_product_of_inertia_is_accepted(tmp_path):
    """icub's head: all moments zero but ixz = 2.40741e-35 kg m^2 on 1.34 kg."""
    text = SMALL.replace('<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>',
                         '<inertia ixx="0" ixy="0" ixz="2.40741e-35" iyy="0" iyz="0" izz="0"/>')
    robot = load_robot(write(tmp_path, text))
    assert robot.n == 2 and robot.bodies[1].inertia[0, 2] != 0.0


def test_a_real_negative_moment_is_still_refused_and_named(tmp_path):
    text = SMALL.replace('ixx="0.001" ixy="0" ixz="0" iyy="0.004"', 'ixx="-0.001" ixy="0" ixz="0" iyy="0.004"')
    with pytest.raises(DescriptionError, match=r"link 'l2': <inertia> is not physically realisable: .*-0.001 is "
                                               r"negative"):
        load_robot(write(tmp_path, text))


def test_a_non_physical_inertia_that_stays_with_the_base_is_dropped_with_a_warning(tmp_path):
    """anymal, b1, go1, hyq: the trunk's inertia (-2e-22, 8.5e-23, 3e-6) violates the triangle
    inequality, not positivity; it never moves on a fixed base."""
    text = SMALL.replace('<link name="base"/>', '<link name="base"><inertial><mass value="5"/><inertia ixx="3e-6" '
                                                'ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>')
    with pytest.warns(DescriptionWarning, match=r"dropped .*'base' \(line 3: .*violate the triangle inequality"):
        robot = load_robot(write(tmp_path, text))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        plain = load_robot(write(tmp_path, SMALL))
    for a, b in zip(robot.bodies, plain.bodies, strict=True):
        np.testing.assert_array_equal(a.inertia, b.inertia)


def test_a_mimic_tag_on_a_fixed_joint_is_ignored(tmp_path):
    """talos: fixed joints that carry a <mimic> tag."""
    text = insert_after(SMALL, '<joint name="l2_to_tool" type="fixed">', '<mimic joint="j1"/>')
    assert load_robot(write(tmp_path, text)).n == 2


@pytest.mark.parametrize("axis", ["1e-320 0 0", "0 0 0", "1e-12 0 0"])
def test_a_vanishing_axis_is_echoed_as_written(tmp_path, axis):
    text = SMALL.replace('<axis xyz="1 0 0"/>', f'<axis xyz="{axis}"/>')
    with pytest.raises(DescriptionError, match=f'<axis xyz="{axis}">: the joint axis needs a direction'):
        load_robot(write(tmp_path, text))


def test_a_tiny_but_clear_axis_is_normalised(tmp_path):
    text = SMALL.replace('<axis xyz="1 0 0"/>', '<axis xyz="1e-6 0 0"/>')
    assert load_robot(write(tmp_path, text)).n == 2


def test_tree_without_tip_reports_all_requirements_at_once(tmp_path):
    text = insert_after(SMALL, '<link name="base"/>',
                        '<joint name="b1" type="continuous"><parent link="base"/><child link="x1"/></joint>'
                        '<link name="x1"/><joint name="b2" type="continuous"><parent link="base"/>'
                        '<child link="x2"/></joint><link name="x2"/>')
    with pytest.raises(DescriptionError, match=r"2 moving joint\(s\) are not on the chain .*\(b1, b2\); choose the "
                                               r"chain with --tip LINK \(leaf links: .*x1, x2"):
        load_robot(write(tmp_path, text))
    with pytest.warns(DescriptionWarning, match="locked at 0 .*: b1, b2"):
        assert load_robot(write(tmp_path, text), tip="tool").n == 2
    with pytest.warns(DescriptionWarning, match=r"2 joint\(s\) .* locked at 0 .*: b2, j2$"):
        robot = load_robot(write(tmp_path, text), tip="x1", lock={"j1": 0.5})
    assert robot.joint_names == ("b1",)


@pytest.mark.parametrize(("cell", "message"), [
    ("1_000", "expected a number, got '1_000'"),
    ("1 000", "expected a number, got '1 000'"),
    ("1" * 140_000, "cannot split the line into cells"),
])
def test_motion_cells_that_are_not_data_numbers(tmp_path, cell, message):
    robot = load_robot(write(tmp_path, SMALL))
    path = tmp_path / "m.csv"
    if len(cell) > 1000:
        cell = f'"{cell}'  # an unclosed quote runs the field over the csv module's limit
    path.write_text("t,q1,q2,dq1,dq2,ddq1,ddq2\n0,0,0,0,0,0,0\n" + f"{cell},0,0,0,0,0,0\n")
    with pytest.raises(DescriptionError, match=message) as info:
        read_motion_csv(path, robot)
    assert info.value.line == 3



def _erd_files() -> list[Path]:
    base = robot_data("panda_description/urdf/panda.urdf").parents[2]
    return sorted(base.rglob("*.urdf"))


def _chain_tip(path: Path) -> str:
    """The leaf link with the most moving joints above it and no mimic joint on the way."""
    import xml.etree.ElementTree as ET

    root = ET.parse(path).getroot()
    parent, moving, mimic = {}, {}, {}
    for j in root.findall("joint"):
        child = j.find("child").get("link")
        parent[child] = j.find("parent").get("link")
        moving[child] = j.get("type") in ("revolute", "continuous", "prismatic")
        mimic[child] = moving[child] and j.find("mimic") is not None

    def depth(link):
        d = 0
        while link in parent:
            if mimic[link]:
                return -1
            d += moving[link]
            link = parent[link]
        return d

    return max((link.get("name") for link in root.findall("link")), key=depth)


@pytest.mark.slow
def test_every_example_robot_data_urdf_loads_as_a_chain_or_is_refused_naming_the_element():
    outcomes = {"loads": [], "loads with --tip": [], "refused": [], "pinocchio refuses": []}
    for path in _erd_files():
        try:
            model = pin.buildModelFromUrdf(str(path))
        except (RuntimeError, ValueError):
            outcomes["pinocchio refuses"].append(path.name)
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DescriptionWarning)
            try:
                robot = load_robot(path)
                kind = "loads"
            except DescriptionError:
                try:
                    robot = load_robot(path, tip=_chain_tip(path))
                    kind = "loads with --tip"
                except DescriptionError as exc:
                    assert exc.line is not None and str(exc).startswith(str(path)), str(exc)
                    assert exc.element or "no moving joint" in str(exc), str(exc)
                    outcomes["refused"].append(f"{path.name}: {exc.what[:80]}")
                    continue
        outcomes[kind].append(path.name)
        # The whole chain, where Pinocchio's model is the same chain (its continuous joints take
        # (cos, sin) and are left to the oracle tests): the dynamics agree.
        if kind == "loads" and robot.n == model.nv == model.nq:
            motion = random_motion(np.random.default_rng(3), robot.n, samples=3)
            data = model.createData()
            expected = np.array([pin.rnea(model, data, q, v, a)
                                 for q, v, a in zip(motion.q, motion.dq, motion.ddq, strict=True)])
            assert_rel_close(virtual_powers(robot, motion).Q, expected, RTOL_METHODS, path.name)
    counts = {k: len(v) for k, v in outcomes.items()}
    print(counts)
    assert counts["loads"] + counts["loads with --tip"] >= 50, outcomes
    assert counts["loads"] + counts["loads with --tip"] + counts["refused"] + counts["pinocchio refuses"] == len(
        _erd_files())
