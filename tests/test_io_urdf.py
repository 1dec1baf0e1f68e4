"""URDF: the loader against hand-built models and against Pinocchio's URDF parser (UR5, Panda and a
chain with every supported feature), and the located rejection of what a serial chain cannot be."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial.transform import Rotation

from serialdyn.dynamics import virtual_powers
from serialdyn.io import DescriptionError, load_robot
from serialdyn.io._geometry import frame_on_axis, rpy_matrix
from serialdyn.io.errors import DescriptionWarning
from serialdyn.kinematics import point_kinematics
from serialdyn.model import JointType, inertia_about_origin
from serialdyn.motion import Motion
from tests.helpers import RTOL_METHODS, RTOL_ROUNDING, assert_rel_close

DATA = Path(__file__).resolve().parent / "data"


def robot_data(relative: str) -> Path:
    """A file of example-robot-data, found through the cmeel prefix on sys.path (where the
    ``example-robot-data`` wheel installs its share/ folder)."""
    for entry in sys.path:
        parts = Path(entry).parts
        if "cmeel.prefix" in parts:
            prefix = Path(*parts[: parts.index("cmeel.prefix") + 1])
            candidate = prefix / "share" / "example-robot-data" / "robots" / relative
            if candidate.is_file():
                return candidate
    raise FileNotFoundError(f"example-robot-data file {relative} (install the test extra)")


UR5 = "ur_description/urdf/ur5_robot.urdf"
PANDA = "panda_description/urdf/panda.urdf"


def random_motion(rng: np.random.Generator, n: int, samples: int = 10) -> Motion:
    return Motion(np.arange(samples) * 0.01, rng.uniform(-np.pi, np.pi, (samples, n)),
                  rng.uniform(-2, 2, (samples, n)), rng.uniform(-3, 3, (samples, n)))


def pinocchio_configuration(model: pin.Model, q: np.ndarray) -> np.ndarray:
    """Pinocchio stores a continuous joint's angle as (cos, sin)."""
    out: list[float] = []
    for joint, value in zip(model.joints[1:], q, strict=True):
        out += [np.cos(value), np.sin(value)] if joint.nq == 2 else [value]
    return np.array(out)


def pinocchio_forces(model: pin.Model, motion: Motion) -> np.ndarray:
    data = model.createData()
    return np.array([pin.rnea(model, data, pinocchio_configuration(model, q), dq, ddq)
                     for q, dq, ddq in zip(motion.q, motion.dq, motion.ddq, strict=True)])


def locked_pinocchio(path: Path, lock: dict[str, float]) -> pin.Model:
    model = pin.buildModelFromUrdf(str(path))
    q_ref = pin.neutral(model)
    for name, value in lock.items():
        q_ref[model.joints[model.getJointId(name)].idx_q] = value
    return pin.buildReducedModel(model, [model.getJointId(name) for name in lock], q_ref)


def test_ur5_against_pinocchio():
    path = robot_data(UR5)
    robot = load_robot(path)
    model = pin.buildModelFromUrdf(str(path))
    assert robot.joint_names == tuple(model.names[1:])
    motion = random_motion(np.random.default_rng(5), robot.n)
    assert_rel_close(virtual_powers(robot, motion).Q, pinocchio_forces(model, motion), RTOL_METHODS, "UR5")
    shoulder = robot.bodies[0]
    assert (shoulder.q_min, shoulder.q_max, shoulder.dq_max, shoulder.effort_max) == (
        -6.28318530718, 6.28318530718, 3.15, 150.0)
    assert {p.name for p in robot.points} == {"ee_link", "tool0"}
    data = model.createData()
    frame = model.getFrameId("tool0")
    expected = []
    for q in motion.q:
        pin.framesForwardKinematics(model, data, q)
        expected.append(data.oMf[frame].translation.copy())
    assert_rel_close(point_kinematics(robot, motion, "tool0").position_0, np.array(expected), RTOL_ROUNDING, "tool0")


def test_panda_without_a_tip_names_every_branch_at_once():
    path = robot_data(PANDA)
    with pytest.raises(DescriptionError) as info:
        load_robot(path)
    err = info.value
    assert err.element == "joint 'panda_finger_joint2'"
    assert "the tree branches" in str(err) and "--tip LINK" in str(err) and "panda_rightfinger" in str(err)


def test_panda_chain_ending_in_the_mimic_finger_is_refused_in_cli_syntax():
    path = robot_data(PANDA)
    with pytest.warns(DescriptionWarning, match="locked at 0 .*: panda_finger_joint1"), \
            pytest.raises(DescriptionError, match="follows joint 'panda_finger_joint1'; lock it with "
                                                  "--lock panda_finger_joint2=0") as info:
        load_robot(path, tip="panda_rightfinger")
    assert "<mimic" in path.read_text().splitlines()[info.value.line - 1]


def test_panda_chain_to_the_hand_locks_the_other_finger_at_zero_with_a_note():
    path = robot_data(PANDA)
    with pytest.warns(DescriptionWarning, match=r"1 joint\(s\) off the chain to tip link 'panda_hand_tcp' locked at 0 "
                                                r"\(override with --lock JOINT=VALUE\): panda_finger_joint1"):
        robot = load_robot(path, tip="panda_hand_tcp", lock={"panda_finger_joint2": 0.0})
    both = load_robot(path, tip="panda_hand_tcp", lock={"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0})
    assert robot.n == 7
    for a, b in zip(robot.bodies, both.bodies, strict=True):
        np.testing.assert_array_equal(a.inertia, b.inertia)


@pytest.mark.parametrize("lock", [{"panda_finger_joint1": 0.01, "panda_finger_joint2": 0.03},
                                  {"panda_finger_joint2": 0.02}], ids=["arm", "arm and one finger"])
def test_panda_with_locked_fingers_against_pinocchio_reduced_model(lock):
    path = robot_data(PANDA)
    robot = load_robot(path, lock=lock)
    model = locked_pinocchio(path, lock)
    assert robot.joint_names == tuple(model.names[1:])
    motion = random_motion(np.random.default_rng(7), robot.n)
    assert_rel_close(virtual_powers(robot, motion).Q, pinocchio_forces(model, motion), RTOL_METHODS, "Panda")


def test_panda_tip_point_is_the_chosen_fixed_link():
    robot = load_robot(robot_data(PANDA), tip="panda_hand_tcp",
                       lock={"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0})
    assert robot.n == 7 and robot.tip == "panda_hand_tcp"
    np.testing.assert_allclose(robot.tip_point.position, [0.0, 0.0, 0.107 + 0.1034], rtol=0, atol=1e-15)


def test_general_chain_against_pinocchio():
    """Continuous joint on -z, a general axis, prismatic, diagonal axis, rpy everywhere, fixed
    links with mass and inertial rpy (tests/data/general_chain.urdf)."""
    path = DATA / "general_chain.urdf"
    robot = load_robot(path)
    model = pin.buildModelFromUrdf(str(path))
    assert robot.joint_names == ("j1", "j2", "j3", "j4") == tuple(model.names[1:])
    assert [b.joint for b in robot.bodies] == [JointType.REVOLUTE, JointType.REVOLUTE, JointType.PRISMATIC,
                                               JointType.REVOLUTE]
    motion = random_motion(np.random.default_rng(11), robot.n)
    assert_rel_close(virtual_powers(robot, motion).Q, pinocchio_forces(model, motion), RTOL_METHODS, "general")
    data = model.createData()
    frame = model.getFrameId("tcp")
    expected = []
    for q in motion.q:
        pin.framesForwardKinematics(model, data, pinocchio_configuration(model, q))
        expected.append(data.oMf[frame].translation.copy())
    assert_rel_close(point_kinematics(robot, motion, "tcp").position_0, np.array(expected), RTOL_ROUNDING, "tcp")
    assert robot.bodies[0].q_min == -np.inf and robot.bodies[1].q_max == 2.5


SMALL = """<?xml version="1.0"?>
<robot name="small">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <joint name="j2" type="prismatic">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.2" effort="100" velocity="0.5"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="l2_to_tool" type="fixed">
    <parent link="l2"/>
    <child link="tool"/>
    <origin xyz="0.25 0 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <link name="tool">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
</robot>
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "robot.urdf"
    path.write_text(text)
    return path


def test_small_urdf_against_a_hand_built_robot(tmp_path):
    robot = load_robot(write(tmp_path, SMALL))
    b1, b2 = robot.bodies
    assert (b1.name, b1.joint_name, b1.joint) == ("l1", "j1", JointType.REVOLUTE)
    assert np.array_equal(b1.rotation, np.eye(3)) and np.array_equal(b1.offset, [0, 0, 0.5])
    assert b1.mass == 2.0 and np.array_equal(b1.com, [0.1, 0, 0])
    assert np.array_equal(b1.inertia, inertia_about_origin(2.0, [0.1, 0, 0], np.diag([0.01, 0.02, 0.03])))
    assert (b1.q_min, b1.q_max, b1.dq_max, b1.effort_max) == (-1.0, 1.0, 2.0, 10.0)
    # j2 slides along x of l1: body 2's frame relabels l2's axes (x, y, z) -> (z, x, y), exactly.
    assert (b2.name, b2.joint) == ("l2", JointType.PRISMATIC)
    assert np.array_equal(b2.rotation, [[0, 1, 0], [0, 0, 1], [1, 0, 0]])
    assert np.array_equal(b2.offset, [0.3, 0, 0])
    # l2 (1 kg at x = 0.2) and the tool merged: 0.5 kg at (0.25, 0.1) in l2, its axes turned by 90 deg.
    com_l2 = (1.0 * np.array([0.2, 0, 0]) + 0.5 * np.array([0.25, 0.1, 0])) / 1.5
    inertia_l2 = (inertia_about_origin(1.0, [0.2, 0, 0], np.diag([0.001, 0.004, 0.004]))
                  + inertia_about_origin(0.5, [0.25, 0.1, 0], np.diag([0.0002, 0.0001, 0.0003])))
    perm = [1, 2, 0]
    assert b2.mass == 1.5
    np.testing.assert_allclose(b2.com, com_l2[perm], rtol=0, atol=1e-16)
    np.testing.assert_allclose(b2.inertia, inertia_l2[np.ix_(perm, perm)], rtol=0, atol=1e-16)
    assert [(p.name, p.body) for p in robot.points] == [("tool", 1)]
    np.testing.assert_allclose(robot.point("tool").position, [0, 0, 0.25], rtol=0, atol=1e-16)
    assert robot.tip == "" and robot.gravity.tolist() == [0.0, 0.0, -9.81]


@pytest.mark.parametrize("axis", ["1 0 0", "0 1 0", "0 0 1", "-1 0 0", "0 -1 0", "0 0 -1"])
def test_coordinate_axes_and_right_angles_give_exact_zeros(tmp_path, axis):
    text = SMALL.replace('<axis xyz="1 0 0"/>', f'<axis xyz="{axis}"/>').replace(
        '<origin xyz="0.3 0 0"/>', '<origin xyz="0.3 0 0" rpy="1.5707963267948966 0 -3.141592653589793"/>')
    robot = load_robot(write(tmp_path, text))
    for body in robot.bodies:
        assert set(np.unique(body.rotation)) <= {-1.0, 0.0, 1.0}, body.rotation
    model = pin.buildModelFromUrdf(str(tmp_path / "robot.urdf"))
    motion = random_motion(np.random.default_rng(13), 2)
    assert_rel_close(virtual_powers(robot, motion).Q, pinocchio_forces(model, motion), RTOL_METHODS, axis)


def test_frame_on_axis_and_rpy_against_scipy():
    rng = np.random.default_rng(17)
    for _ in range(20):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        frame = frame_on_axis(axis)
        np.testing.assert_allclose(frame @ frame.T, np.eye(3), atol=1e-15)
        assert np.linalg.det(frame) == pytest.approx(1.0)
        np.testing.assert_allclose(frame[:, 2], axis, atol=1e-15)
        rpy = rng.uniform(-np.pi, np.pi, 3)
        np.testing.assert_allclose(rpy_matrix(rpy), Rotation.from_euler("xyz", rpy).as_matrix(), atol=1e-15)


def insert_after(text: str, anchor: str, addition: str) -> str:
    assert anchor in text
    return text.replace(anchor, anchor + addition, 1)


URDF_CASES = [
    # (id, edit of SMALL, marker of the line the error must point at, element, message part)
    ("bad XML", lambda t: t.replace('<link name="l1">', '<link name="l1"', 1), None, None, "invalid XML"),
    ("floating joint", lambda t: t.replace('type="prismatic"', 'type="floating"'), 'name="j2"', "joint 'j2'",
     "type 'floating': a floating joint"),
    ("planar joint", lambda t: t.replace('type="prismatic"', 'type="planar"'), 'name="j2"', "joint 'j2'",
     "planar joints"),
    ("unknown joint type", lambda t: t.replace('type="prismatic"', 'type="ball"'), 'name="j2"', "joint 'j2'",
     "unknown joint type 'ball'"),
    ("mimic joint", lambda t: insert_after(t, '<child link="l2"/>', '\n    <mimic joint="j1"/>'), "<mimic",
     "joint 'j2'", "mimic joints are not supported"),
    ("branching tree", lambda t: insert_after(t, '<link name="base"/>',
                                              '\n  <joint name="j4" type="continuous"><parent link="base"/>'
                                              '<child link="l4"/></joint>\n  <link name="l4"/>'),
     'name="j4"', "joint 'j4'", "the tree branches"),
    ("closed loop", lambda t: t.replace("</robot>", '  <joint name="j5" type="continuous"><parent link="l1"/>'
                                                   '<child link="l2"/></joint>\n</robot>'),
     'name="j5"', "joint 'j5'", "closes a kinematic loop"),
    ("missing link", lambda t: t.replace('<child link="l2"/>', '<child link="ghost"/>'), '<child link="ghost"/>',
     "joint 'j2'", "child link 'ghost' is not defined"),
    ("missing attribute", lambda t: t.replace('<mass value="1"/>', "<mass/>"), "<mass/>", "link 'l2'",
     "<mass> needs the attribute 'value'"),
    ("missing inertia moment", lambda t: t.replace('iyz="0" izz="0.004"', 'iyz="0"'), 'ixx="0.001"', "link 'l2'",
     "<inertia> needs the attribute 'izz'"),
    ("bad number", lambda t: t.replace('<origin xyz="0.3 0 0"/>', '<origin xyz="0.3 zero 0"/>'), "0.3 zero 0",
     "joint 'j2'", "expected 3 numbers separated by spaces"),
    ("non-physical inertia", lambda t: t.replace('iyy="0.004" iyz="0" izz="0.004"', 'iyy="0.004" iyz="0" izz="0.01"'),
     'izz="0.01"', "link 'l2'", "triangle inequality"),
    ("negative mass", lambda t: t.replace('<mass value="1"/>', '<mass value="-1"/>'), 'value="-1"', "link 'l2'",
     "expected a mass >= 0 kg"),
    ("revolute without limit", lambda t: t.replace('<limit lower="-1" upper="1" effort="10" velocity="2"/>', ""),
     'name="j1"', "joint 'j1'", "missing <limit>"),
    ("limit without effort", lambda t: t.replace('effort="10" ', ""), 'lower="-1"', "joint 'j1'",
     "<limit> needs the attribute 'effort'"),
    ("limits reversed", lambda t: t.replace('lower="-1" upper="1"', 'lower="1" upper="-1"'), 'lower="1"', "joint 'j1'",
     "lower 1.0 exceeds upper -1.0"),
    ("zero axis", lambda t: t.replace('<axis xyz="1 0 0"/>', '<axis xyz="0 0 0"/>'), '<axis xyz="0 0 0"/>',
     "joint 'j2'", "needs a direction"),
    ("disconnected link", lambda t: insert_after(t, '<link name="base"/>', '\n  <link name="orphan"/>'),
     '<link name="orphan"/>', "link 'orphan'", "not connected to the root link 'base'"),
    ("duplicate link", lambda t: insert_after(t, '<link name="base"/>', '\n  <link name="l1"/>'),
     ('<link name="l1"', 2), "link 'l1'", "a second link named 'l1'"),
    ("unexpanded xacro", lambda t: insert_after(t, '<link name="base"/>', '\n  <xacro:include filename="arm.xacro"/>'),
     "<xacro:include", "<xacro:include>", "unexpanded xacro"),
    ("not a robot", lambda t: '<?xml version="1.0"?>\n<sdf version="1.6"/>\n', "<sdf", None, "expected <robot>"),
]


@pytest.mark.parametrize(("edit", "marker", "element", "message"), [c[1:] for c in URDF_CASES],
                         ids=[c[0] for c in URDF_CASES])
def test_malformed_urdf_names_element_and_line(tmp_path, edit, marker, element, message):
    path = write(tmp_path, edit(SMALL))
    with pytest.raises(DescriptionError) as info:
        load_robot(path)
    err = info.value
    assert message in str(err), str(err)
    assert err.file == str(path) and str(err).startswith(str(path))
    assert err.line is not None, str(err)
    assert err.element == element
    if marker is not None:
        text, occurrence = marker if isinstance(marker, tuple) else (marker, 1)
        lines = [n for n, line in enumerate(path.read_text().splitlines(), start=1) if text in line]
        assert err.line == lines[occurrence - 1], str(err)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"lock": {"j9": 0.0}}, "lock 'j9': no joint named 'j9'"),
    ({"lock": {"j1": float("nan")}}, "expected a finite number"),
    ({"tip": "hand"}, "tip 'hand': no link of that name"),
    ({"tip": "base", "lock": {"j1": 0.0, "j2": 0.0}}, "no moving joint between the root link and tip link 'base'"),
])
def test_bad_tip_and_lock_options(tmp_path, kwargs, message):
    with pytest.raises(DescriptionError, match=message.replace("(", r"\(").replace(")", r"\)")):
        load_robot(write(tmp_path, SMALL), **kwargs)


def test_locking_a_fixed_joint_holds_what_is_held(tmp_path):
    path = write(tmp_path, SMALL)
    locked, plain = load_robot(path, lock={"l2_to_tool": 0.3}), load_robot(path)
    for a, b in zip(locked.bodies, plain.bodies, strict=True):
        np.testing.assert_array_equal(a.inertia, b.inertia)


def test_a_tip_before_the_last_joint_locks_the_rest_with_a_note(tmp_path):
    with pytest.warns(DescriptionWarning, match="locked at 0 .*: j2"):
        robot = load_robot(write(tmp_path, SMALL), tip="l1")
    assert robot.n == 1


def test_locked_joint_is_merged_at_its_value(tmp_path):
    """Locking j2 at 0.1 m is the same as a fixed joint 0.1 m further along x."""
    locked = load_robot(write(tmp_path, SMALL), lock={"j2": 0.1})
    fixed = load_robot(write(tmp_path, SMALL.replace('type="prismatic"', 'type="fixed"').replace(
        '<origin xyz="0.3 0 0"/>', '<origin xyz="0.4 0 0"/>')))
    assert locked.n == fixed.n == 1
    for name in ("mass", "com", "inertia"):
        np.testing.assert_allclose(getattr(locked.bodies[0], name), getattr(fixed.bodies[0], name), atol=1e-16)


def test_unspecified_limits_are_unknown_not_zero(tmp_path):
    """Exported URDFs write lower = upper = 0, effort = velocity = 0 for "not given"."""
    robot = load_robot(write(tmp_path, SMALL.replace('lower="-1" upper="1" effort="10" velocity="2"',
                                                     'lower="0" upper="0" effort="0" velocity="0"')))
    body = robot.bodies[0]
    assert (body.q_min, body.q_max, body.dq_max, body.effort_max) == (-np.inf, np.inf, np.inf, np.inf)
