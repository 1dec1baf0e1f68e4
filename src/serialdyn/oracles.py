"""Independent rigid-body engines as cross-checks: Pinocchio and MuJoCo, when installed.

Neither is a dependency of serialdyn: each is imported inside the functions that use it, and
:func:`available_oracles` says which can be used. A robot becomes a Pinocchio model or a MuJoCo
model with the same joints, placements and mass properties; the engines then compute the same
quantities as serialdyn's own methods, sample by sample.

Placements: the orientation of frame k in frame k-1 at ``q_k = 0`` is ``rotation^T`` (the robot's
``rotation`` is the paper's ``a_k``, which maps frame k-1 coordinates to frame k ones), its
origin ``offset``; every joint acts along or about the local z axis.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from serialdyn.model import JointType, Robot


@dataclass(frozen=True)
class Oracle:
    """An engine that computes inverse dynamics, the mass matrix and the bias forces.

    Attributes
    ----------
    name : str
    module : str
        The Python module it needs.
    build : callable
        ``build(robot)`` returns an object with ``inverse_dynamics(q, dq, ddq)`` (N, n),
        ``mass_matrix(q)`` (N, n, n) and ``bias_forces(q, dq)`` (N, n), all arrays with time first.

    Examples
    --------
    >>> [oracle.name for oracle in ORACLES]
    ['pinocchio', 'mujoco']
    >>> ORACLES[0].module
    'pinocchio'
    """

    name: str
    module: str
    build: Callable[[Robot], object]

    @property
    def installed(self) -> bool:
        return importlib.util.find_spec(self.module) is not None


class PinocchioModel:
    """A Pinocchio model of a robot: ``rnea``, ``crba`` and ``nonLinearEffects`` per sample.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.dynamics import virtual_powers
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> robot, motion = ttr_robot(), ttr_motion(samples=5)
    >>> model = PinocchioModel(robot)
    >>> np.allclose(model.inverse_dynamics(motion.q, motion.dq, motion.ddq), virtual_powers(robot, motion).Q)
    True
    """

    def __init__(self, robot: Robot):
        if robot.n > PINOCCHIO_MAX_JOINTS:
            raise NotApplicable(f"Pinocchio's data for a chain grows with the cube of its joints (about 70 MB at "
                                f"100 joints, 1.7 GB at 300); used up to {PINOCCHIO_MAX_JOINTS} joints, the robot "
                                f"has {robot.n}")
        import pinocchio as pin

        self._pin = pin
        model = pin.Model()
        model.name = robot.name
        parent = 0
        for body in robot.bodies:
            joint = pin.JointModelRZ() if body.joint is JointType.REVOLUTE else pin.JointModelPZ()
            placement = pin.SE3(np.array(body.rotation.T), np.array(body.offset))
            parent = model.addJoint(parent, joint, placement, body.joint_name)
            inertia = pin.Inertia(body.mass, np.array(body.com), np.array(body.inertia_com))
            model.appendBodyToJoint(parent, inertia, pin.SE3.Identity())
        model.gravity = pin.Motion(np.array(robot.gravity), np.zeros(3))
        self.model = model
        self.data = model.createData()

    def inverse_dynamics(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        pin = self._pin
        return np.array([pin.rnea(self.model, self.data, a, b, c) for a, b, c in zip(q, dq, ddq, strict=True)])

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        pin = self._pin
        out = []
        for a in q:
            # crba fills the upper triangle only.
            upper = np.triu(pin.crba(self.model, self.data, a))
            out.append(upper + np.triu(upper, 1).T)
        return np.array(out)

    def bias_forces(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        pin = self._pin
        return np.array([pin.nonLinearEffects(self.model, self.data, a, b).copy() for a, b in zip(q, dq, strict=True)])


class NotApplicable(ValueError):
    """The engine cannot represent this robot exactly; the message says why.

    Examples
    --------
    >>> import dataclasses
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> robot = ttr_robot()
    >>> bar = dataclasses.replace(robot.bodies[0], mass=0.0)
    >>> massless = dataclasses.replace(robot, bodies=(bar, *robot.bodies[1:]))
    >>> try:
    ...     mjcf(massless)
    ... except NotApplicable as exc:
    ...     print(exc)
    MuJoCo needs a mass above 1e-15 kg for every moving body; body 'bar' has 0.0 kg
    """


PINOCCHIO_MAX_JOINTS = 150
"""Longest chain given to Pinocchio: its ``Data`` (pinocchio 3 and 4) holds arrays of about
70 MB x (n / 100)^3 and takes seconds to allocate beyond that (17 s and several GB at 500 joints)."""

MUJOCO_MAX_JOINTS = 496
"""Longest chain given to MuJoCo: the MJCF nests one ``<body>`` per joint, and MuJoCo's XML
parser (TinyXML2) refuses documents nested deeper than 500 elements."""

MUJOCO_MINVAL = 1e-15
"""MuJoCo's ``mjMINVAL``: every moving body needs a mass and principal inertias above it."""

TRANSLATING_GYRATION = 0.1
"""Radius of gyration, m, of the inertia given to MuJoCo for a body that only translates and has
none: MuJoCo demands one, and the body's rotational inertia never enters its dynamics."""

PARALLEL_ATOL = 1e-12
"""Joint axes whose unit vectors differ by less than this are parallel."""


def _rotation_axes(robot: Robot) -> list[np.ndarray]:
    """Per body, the unit axes (in its own frame) of the revolute joints from the base to it.

    Evaluated at q = 0; a set of parallel axes stays parallel at every q, since turning about
    parallel axes leaves their common direction where it is.
    """
    out = []
    orientation = np.eye(3)
    axes_0: list[np.ndarray] = []
    for body in robot.bodies:
        orientation = orientation @ body.rotation.T
        if body.joint is JointType.REVOLUTE:
            axes_0.append(orientation[:, 2])
        out.append(np.array([orientation.T @ a for a in axes_0]).reshape(-1, 3))
    return out


def _mujoco_inertia(robot: Robot) -> list[np.ndarray]:
    """The inertias about the centres of mass to give MuJoCo, which needs them positive definite.

    A singular inertia is completed, without changing any joint force, where the body's angular
    velocity can only lie along directions the completion does not touch: anything for a body that
    only translates; for a body turning about one fixed axis ``a``, inertia along the principal
    directions with zero moment, which are perpendicular to ``a`` (``a . D a = 0``, and the
    gyroscopic term ``a x I a`` does no work along ``a``). Otherwise :class:`NotApplicable`.
    """
    out = []
    for body, axes in zip(robot.bodies, _rotation_axes(robot), strict=True):
        if body.mass < MUJOCO_MINVAL:
            raise NotApplicable(
                f"MuJoCo needs a mass above {MUJOCO_MINVAL:g} kg for every moving body; "
                f"body {body.name!r} has {body.mass!r} kg"
            )
        inertia = body.inertia_com
        moments, directions = np.linalg.eigh(inertia)
        null = moments < MUJOCO_MINVAL
        if not null.any():
            out.append(inertia)
            continue
        if not len(axes):
            out.append(body.mass * TRANSLATING_GYRATION**2 * np.eye(3))
            continue
        axis = axes[0]
        single_axis = all(np.abs(np.cross(axis, a)).max() < PARALLEL_ATOL for a in axes)
        untouched = np.all(np.abs(axis @ directions[:, null]) < PARALLEL_ATOL)
        if single_axis and untouched and moments.max() >= MUJOCO_MINVAL:
            completed = np.where(null, moments.max(), moments)
            out.append(directions @ np.diag(completed) @ directions.T)
            continue
        raise NotApplicable(
            f"MuJoCo needs positive principal inertias for every moving body; body {body.name!r} "
            f"rotates and its inertia about the centre of mass, {inertia.tolist()} kg m^2, is singular "
            f"along a direction its rotation uses"
        )
    return out


def _numbers(values) -> str:
    return " ".join(repr(float(x)) for x in np.ravel(values))


def mjcf(robot: Robot) -> str:
    """The robot as an MJCF document: nested bodies, one slide or hinge joint about local z each,
    full inertias about the centres of mass, gravity, and no contact, damping, armature, friction
    or limits, so that MuJoCo's inverse dynamics is the rigid-body one.

    Raises :class:`NotApplicable` for a body MuJoCo cannot hold (no mass, or a rotating body with
    a singular inertia) and for a chain longer than :data:`MUJOCO_MAX_JOINTS`.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> mjcf(ttr_robot()).splitlines()[0]
    '<mujoco model="ttr">'
    """
    if robot.n > MUJOCO_MAX_JOINTS:
        raise NotApplicable(f"MuJoCo's XML parser reads at most {MUJOCO_MAX_JOINTS} nested bodies, one per joint; "
                            f"the robot has {robot.n} joints")
    inertias = _mujoco_inertia(robot)
    lines = [
        f'<mujoco model="{robot.name}">',
        '  <compiler angle="radian" autolimits="false" inertiafromgeom="false"/>',
        f'  <option gravity="{_numbers(robot.gravity)}">',
        '    <flag contact="disable" constraint="disable" spring="disable" damper="disable"/>',
        "  </option>",
        "  <worldbody>",
    ]
    for depth, body in enumerate(robot.bodies):
        pad = "    " + "  " * depth
        frame = body.rotation.T
        i = inertias[depth]
        lines += [
            f'{pad}<body name="{body.name}" pos="{_numbers(body.offset)}" '
            f'xyaxes="{_numbers(frame[:, 0])} {_numbers(frame[:, 1])}">',
            f'{pad}  <joint name="{body.joint_name}" type="{"hinge" if body.joint is JointType.REVOLUTE else "slide"}" '
            'axis="0 0 1" pos="0 0 0" damping="0" armature="0" frictionloss="0" stiffness="0"/>',
            f'{pad}  <inertial pos="{_numbers(body.com)}" mass="{body.mass!r}" '
            f'fullinertia="{_numbers([i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]])}"/>',
        ]
    for depth in range(robot.n - 1, -1, -1):
        lines.append("    " + "  " * depth + "</body>")
    lines += ["  </worldbody>", "</mujoco>"]
    return "\n".join(lines)


class MujocoModel:
    """A MuJoCo model of a robot: ``mj_inverse`` per sample (``qfrc_inverse``, ``qM``, ``qfrc_bias``).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.dynamics import virtual_powers
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> robot, motion = ttr_robot(), ttr_motion(samples=5)
    >>> model = MujocoModel(robot)
    >>> np.allclose(model.inverse_dynamics(motion.q, motion.dq, motion.ddq), virtual_powers(robot, motion).Q)
    True
    """

    def __init__(self, robot: Robot):
        import mujoco

        self._mj = mujoco
        self.model = mujoco.MjModel.from_xml_string(mjcf(robot))
        self.data = mujoco.MjData(self.model)
        self.n = robot.n

    def _inverse(self, q, dq, ddq) -> None:
        self.data.qpos[:] = q
        self.data.qvel[:] = dq
        self.data.qacc[:] = ddq
        self._mj.mj_inverse(self.model, self.data)

    def inverse_dynamics(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        out = []
        for a, b, c in zip(q, dq, ddq, strict=True):
            self._inverse(a, b, c)
            out.append(self.data.qfrc_inverse.copy())
        return np.array(out)

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        out = []
        zero = np.zeros(self.n)
        for a in q:
            self._inverse(a, zero, zero)
            full = np.zeros((self.n, self.n))
            try:
                self._mj.mj_fullM(self.model, self.data, full)
            except TypeError:
                # MuJoCo 3 takes the sparse matrix itself: mj_fullM(m, dst, d.qM).
                self._mj.mj_fullM(self.model, full, self.data.qM)
            out.append(full)
        return np.array(out)

    def bias_forces(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        out = []
        zero = np.zeros(self.n)
        for a, b in zip(q, dq, strict=True):
            self._inverse(a, b, zero)
            out.append(self.data.qfrc_bias.copy())
        return np.array(out)


ORACLES: tuple[Oracle, ...] = (
    Oracle("pinocchio", "pinocchio", PinocchioModel),
    Oracle("mujoco", "mujoco", MujocoModel),
)
"""The engines serialdyn can compare itself with, whether installed or not."""

INSTALL_ORACLES = "pip install 'serialdyn[oracles]'"
"""How to install every oracle: the ``oracles`` extra (Pinocchio's ``pin`` and ``mujoco`` wheels)."""


def available_oracles() -> tuple[Oracle, ...]:
    """The oracles whose Python module is installed.

    Examples
    --------
    >>> all(oracle.installed for oracle in available_oracles())
    True
    """
    return tuple(o for o in ORACLES if o.installed)
