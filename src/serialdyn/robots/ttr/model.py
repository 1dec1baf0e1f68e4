"""The TTR robot's body table: the one description its numeric and symbolic models are built from.

Body 1 (bent bar) translates along O1 z1 = x0, body 2 (slide) along O2 z2 = y0, body 3 (electrode
arm) turns about O3 z3 = y0 (eq. 1-3 of the seed paper). Bodies 1 and 2 carry their mass at O1 and
O2, which does not change the results since they only translate (paper, section 2). The arm is a
thin rod along ``r3G = [0, -l3, 0]`` with its centre of mass at ``r3C = r3G / 2`` and inertia
``J3`` about its axes x3 and z3 through O3 (eq. 6, 21).

:func:`body_table` takes the parameters as numbers (:func:`ttr_robot`) or as SymPy symbols
(:func:`serialdyn.robots.ttr.symbolic.ttr_symbolic_model`); :func:`recognize` reads them back from
any robot built as this table, whatever its source (built in, or read from a description).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from serialdyn.model import Body, BodyPoint, JointType, Robot
from serialdyn.robots.ttr.parameters import DYNAMIC, ParameterError, TTRParameters

A1 = np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
"""``a_1 = a_y^{pi/2}`` of eq. (2)."""

A2 = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
"""``a_2 = a_z^{pi/2}`` of eq. (2)."""

JOINT_NAMES = ("lambda10", "lambda21", "phi32")
FORCE_NAMES = ("f10", "f21", "m32")
"""The actuators: the forces of the two pneumatic cylinders (N) and the torque of the arm's motor (N m)."""

SEAM_POINT = "O3"
"""The point that follows the seam (eq. 8-9); the electrode tip G weaves about it with phi32."""

TIP = "G"

MATCH_RTOL = 1e-12
"""Relative tolerance within which a robot's constants are read as the table's (rounding of a
description written to its last digits)."""


@dataclass(frozen=True)
class BodyRow:
    """One row of the body table, with the attributes of :class:`serialdyn.model.Body` that the
    recursion reads; constants are numbers or SymPy expressions (``rotation`` and ``inertia`` as
    3x3 nested sequences, ``offset`` and ``com`` as 3-sequences)."""

    name: str
    joint: JointType
    rotation: Any
    offset: tuple
    mass: Any
    com: tuple
    inertia: tuple
    joint_name: str


def body_table(v: Mapping[str, Any]) -> tuple[BodyRow, ...]:
    """The three bodies of eq. (1)-(3), (6) and (21) for the parameters ``v`` (``l1 l2 l3 m1 m2 m3 J3``).

    Examples
    --------
    >>> from serialdyn.robots.ttr import TTRParameters
    >>> import dataclasses
    >>> rows = body_table(dataclasses.asdict(TTRParameters()))
    >>> [(row.name, row.joint.value, row.joint_name) for row in rows]
    [('bar', 'prismatic', 'lambda10'), ('slide', 'prismatic', 'lambda21'), ('arm', 'revolute', 'phi32')]
    """
    zero = (0.0, 0.0, 0.0)
    none = (zero, zero, zero)
    j3 = v["J3"]
    return (
        BodyRow("bar", JointType.PRISMATIC, A1, zero, v["m1"], zero, none, JOINT_NAMES[0]),
        BodyRow("slide", JointType.PRISMATIC, A1 @ A2, (-v["l1"], 0.0, 0.0), v["m2"], zero, none, JOINT_NAMES[1]),
        BodyRow("arm", JointType.REVOLUTE, np.eye(3), (0.0, 0.0, v["l2"]), v["m3"], (0.0, -v["l3"] / 2, 0.0),
                ((j3, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, j3)), JOINT_NAMES[2]),
    )


def point_table(v: Mapping[str, Any]) -> dict[str, tuple[int, tuple]]:
    """The named points: the electrode tip G (eq. 6, 10) and the arm's centre of mass C, on body 3."""
    return {"G": (2, (0.0, -v["l3"], 0.0)), "C": (2, (0.0, -v["l3"] / 2, 0.0))}


def gravity(v: Mapping[str, Any]) -> tuple:
    """Gravity in T0, ``[0, 0, -g]``."""
    return (0.0, 0.0, -v["g"])


def ttr_robot(params: TTRParameters | None = None) -> Robot:
    """The TTR robot of eq. (1)-(3), (6) and (21), from :func:`body_table`.

    Examples
    --------
    >>> from serialdyn.robots.ttr import TTRParameters
    >>> robot = ttr_robot()
    >>> robot.n, robot.joint_names, robot.actuator_names
    (3, ('lambda10', 'lambda21', 'phi32'), ('f10', 'f21', 'm32'))
    >>> ttr_robot(TTRParameters(m3=3.0)).bodies[2].mass
    3.0
    """
    p = params or TTRParameters()
    v = {n: getattr(p, n) for n in DYNAMIC}
    bodies = tuple(Body(r.name, r.joint, rotation=r.rotation, offset=r.offset, mass=r.mass, com=r.com,
                        inertia=r.inertia, joint_name=r.joint_name) for r in body_table(v))
    points = tuple(BodyPoint(name, body, np.array(pos)) for name, (body, pos) in point_table(v).items())
    return Robot("ttr", bodies, gravity=np.array(gravity(v)), points=points, tip=TIP, actuators=FORCE_NAMES)


def _close(a, b, scale: float) -> bool:
    return bool(np.allclose(np.asarray(a, dtype=float), np.asarray(b, dtype=float), rtol=0.0,
                            atol=MATCH_RTOL * scale))


def recognize(robot: Robot) -> tuple[TTRParameters, bool] | None:
    """The TTR parameters of a robot built as the body table, or None for any other chain.

    A robot is a TTR robot when its joints and constant geometry are the table's (two prismatic
    joints along x0 and y0, then a revolute joint about y0); ``l1`` and ``l2`` are its offsets,
    which is all that eq. (9) needs. Returns the parameters and whether the whole table matches
    (masses, centre of mass and inertia of the arm, gravity as well): then every parameter of the
    robot is read from it, otherwise the others keep their defaults.

    Examples
    --------
    >>> from serialdyn.io import load_robot
    >>> from serialdyn.robots.ttr import TTRParameters
    >>> params, whole = recognize(ttr_robot(TTRParameters(l1=1.2)))
    >>> params.l1, whole
    (1.2, True)
    >>> recognize(load_robot("puma560")) is None
    True
    """
    b = robot.bodies
    if tuple(x.joint for x in b) != (JointType.PRISMATIC, JointType.PRISMATIC, JointType.REVOLUTE):
        return None
    if not (_close(b[0].rotation, A1, 1.0) and _close(b[1].rotation, A1 @ A2, 1.0)
            and _close(b[2].rotation, np.eye(3), 1.0)):
        return None
    size = max(float(np.abs(np.concatenate([x.offset for x in b])).max()), 1.0)
    if not (_close(b[0].offset, 0.0, size) and _close(b[1].offset[1:], 0.0, size)
            and _close(b[2].offset[:2], 0.0, size)):
        return None
    try:
        geometric = TTRParameters(l1=-float(b[1].offset[0]), l2=float(b[2].offset[2]))
    except ParameterError:
        return None
    try:
        full = geometric.replace(l3=-2.0 * float(b[2].com[1]), m1=b[0].mass, m2=b[1].mass, m3=b[2].mass,
                                 J3=float(b[2].inertia[0, 0]), g=-float(robot.gravity[2]))
    except ParameterError:
        return geometric, False
    return (full, True) if _same_table(ttr_robot(full), robot) else (geometric, False)


def _same_table(table: Robot, robot: Robot) -> bool:
    scale = max(1.0, *(float(np.abs(x.inertia).max()) + x.mass for x in table.bodies))
    for a, b in zip(table.bodies, robot.bodies, strict=True):
        for name in ("rotation", "offset", "com", "inertia"):
            if not _close(getattr(a, name), getattr(b, name), scale):
                return False
        if not _close(a.mass, b.mass, scale):
            return False
    return _close(table.gravity, robot.gravity, max(1.0, float(np.abs(table.gravity).max())))
