"""The robots and motions of the benchmark, and the same robots as Pinocchio and MuJoCo models.

Every peer gets the physical parameters of our :class:`~serialdyn.model.Robot` (masses, centres of
mass, inertias, joint axes and placements) and nothing else: no contacts, damping, friction or
armature. The one exception is MuJoCo's rule that every principal moment of inertia be positive:
a zero moment is raised to ``MUJOCO_MIN_INERTIA`` and the model says how many were raised.
"""

from __future__ import annotations

import importlib.metadata
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from serialdyn.io import load_robot
from serialdyn.model import JointType, Robot
from serialdyn.motion import Motion
from serialdyn.oracles import PinocchioModel
from serialdyn.robots.random import random_chain as random_robot_chain
from serialdyn.robots.ttr import Span, TTRParameters

MUJOCO_MIN_INERTIA = 1e-12
"""kg m^2: the smallest principal moment given to MuJoCo, which rejects zero moments. For the
TTR robot the raised moments belong to axes the bodies never turn about (bodies 1 and 2 only
translate, the arm turns about its z axis only), so they cannot change its forces."""

UR5_URDF = "ur_description/urdf/ur5_robot.urdf"
PANDA_URDF = "panda_description/urdf/panda.urdf"
PANDA_LOCKED = ("panda_finger_joint1", "panda_finger_joint2")
"""The fingers: a mimic pair that serialdyn (like the arm's dynamics) holds at 0."""


def example_robot_data(relative: str) -> Path:
    """A file of the ``example-robot-data`` package (installed with its cmeel prefix)."""
    dist = importlib.metadata.distribution("example-robot-data")
    path = Path(dist.locate_file(f"cmeel.prefix/share/example-robot-data/robots/{relative}"))
    if not path.is_file():
        raise FileNotFoundError(f"example-robot-data has no {relative} (looked at {path})")
    return path


# ---------------------------------------------------------------- motions


def time_grid(start: int, stop: int, step: float) -> np.ndarray:
    """Samples ``start .. stop - 1`` of the grid ``t_i = i * step``: any chunk of the grid equals
    the same slice of the whole grid, bit for bit."""
    return np.arange(start, stop, dtype=float) * step


def ttr_step(params: TTRParameters, samples: int, span: Span = Span.QUARTER) -> float:
    """Time step of ``samples`` samples over the weld, both ends included, s."""
    return params.T * span.fraction / max(samples - 1, 1)


def sine_motion(rng: np.random.Generator, n: int, samples: int) -> Motion:
    """``q = a + b sin(w t + c)`` per joint over ``samples`` samples of 10 s, exact derivatives."""
    a, b = rng.uniform(-1, 1, n), rng.uniform(0.2, 1.0, n)
    w, c = rng.uniform(0.5, 3.0, n), rng.uniform(0, 2 * np.pi, n)
    t = np.linspace(0.0, 10.0, samples)
    phase = np.outer(t, w) + c
    return Motion(t, a + b * np.sin(phase), b * w * np.cos(phase), -b * w**2 * np.sin(phase))


# ---------------------------------------------------------------- robots


def random_chain(rng: np.random.Generator, n: int) -> Robot:
    """A chain of ``n`` bodies with alternating revolute and prismatic joints (revolute first) and
    random geometry and mass properties (:func:`serialdyn.robots.random.random_chain`)."""
    return random_robot_chain(rng, n, ("RP" * n)[:n])


def ur5() -> Robot:
    """UR5 from example-robot-data, read by ``serialdyn.io.load_robot``."""
    return load_robot(example_robot_data(UR5_URDF))


def panda() -> Robot:
    """Panda from example-robot-data with its fingers locked at 0, read by ``serialdyn.io.load_robot``."""
    return load_robot(example_robot_data(PANDA_URDF), lock=dict.fromkeys(PANDA_LOCKED, 0.0))


# ---------------------------------------------------------------- peers' models


def pinocchio_model(robot: Robot):
    """The robot as a Pinocchio model: joint k turns about or slides along the z axis of body frame k."""
    return PinocchioModel(robot).model


@dataclass(frozen=True)
class MujocoModel:
    xml: str
    raised_moments: int
    """Principal moments of inertia raised from below ``MUJOCO_MIN_INERTIA``."""

    def compile(self):
        import mujoco

        return mujoco.MjModel.from_xml_string(self.xml)


def _quat(rotation: np.ndarray) -> np.ndarray:
    import mujoco

    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rotation, dtype=float).ravel())
    return quat


def _fmt(values) -> str:
    return " ".join(repr(float(x)) for x in values)


def mujoco_model(robot: Robot) -> MujocoModel:
    """The robot as MJCF: nested bodies, one hinge or slide joint on each body's z axis, the
    inertia about the centre of mass in principal axes; contacts and constraints disabled."""
    raised = 0
    lines = [f'<mujoco model="{robot.name}">',
             f'  <option gravity="{_fmt(robot.gravity)}">',
             '    <flag contact="disable" constraint="disable"/>',
             "  </option>",
             "  <worldbody>"]
    for depth, body in enumerate(robot.bodies):
        moments, axes = np.linalg.eigh(0.5 * (body.inertia_com + body.inertia_com.T))
        if np.linalg.det(axes) < 0:
            axes[:, 0] = -axes[:, 0]
        raised += int(np.sum(moments < MUJOCO_MIN_INERTIA))
        moments = np.maximum(moments, MUJOCO_MIN_INERTIA)
        kind = "hinge" if body.joint is JointType.REVOLUTE else "slide"
        pad = "  " * (depth + 2)
        lines += [
            f'{pad}<body name="{body.name}" pos="{_fmt(body.offset)}" quat="{_fmt(_quat(body.rotation.T))}">',
            f'{pad}  <joint name="{body.joint_name}" type="{kind}" axis="0 0 1"/>',
            f'{pad}  <inertial pos="{_fmt(body.com)}" quat="{_fmt(_quat(axes))}" mass="{body.mass!r}" '
            f'diaginertia="{_fmt(moments)}"/>',
        ]
    for depth in range(robot.n - 1, -1, -1):
        lines.append("  " * (depth + 2) + "</body>")
    lines += ["  </worldbody>", "</mujoco>"]
    return MujocoModel("\n".join(lines), raised)
