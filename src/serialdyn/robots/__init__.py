"""Robots by name, and the robot types that general code asks for capabilities.

A name on the command line or in :func:`serialdyn.io.load_robot` is, in this order: a built-in
model (:data:`BUILTIN`), a description shipped with serialdyn (``serialdyn.data``, such as
``puma560``), or a robot of the ``example-robot-data`` package when it is installed
(:data:`EXAMPLE_ROBOT_DATA`: ``ur5``, ``panda``, ...), with a tip and locked joints that make a
serial arm of it. :func:`robot_names` lists them all.

:data:`ROBOT_TYPES` maps a robot type to its recogniser (see :mod:`serialdyn.robots.registry`);
:func:`capabilities` returns what a robot offers, whatever its source.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from serialdyn.model import Robot
from serialdyn.robots.registry import Capabilities
from serialdyn.robots.ttr import ttr_capabilities, ttr_robot

BUILTIN: dict[str, Callable[[], Robot]] = {"ttr": ttr_robot}
"""Robots built in code, by name (``serialdyn invdyn ttr ...``)."""

ROBOT_TYPES: dict[str, Callable[[Robot], Capabilities | None]] = {"ttr": ttr_capabilities}
"""Recognisers of the robot types, by type name; each returns the capabilities or None."""


@dataclass(frozen=True)
class RobotData:
    """A robot of the ``example-robot-data`` package, and how to make a serial arm of its URDF.

    Attributes
    ----------
    urdf : str
        The URDF file, relative to the package's ``robots/`` folder.
    tip : str or None
        The link that ends the chain by default (``--tip`` replaces it).
    lock : mapping of str to float
        Joints held by default (rad or m; ``--lock`` replaces them): a gripper's fingers.

    Examples
    --------
    >>> EXAMPLE_ROBOT_DATA["panda"].tip, sorted(EXAMPLE_ROBOT_DATA["panda"].lock)
    ('panda_hand_tcp', ['panda_finger_joint1', 'panda_finger_joint2'])
    >>> RobotData("ur_description/urdf/ur5_robot.urdf", tip="tool0").lock
    {}
    """

    urdf: str
    tip: str | None = None
    lock: Mapping[str, float] = field(default_factory=dict)


EXAMPLE_ROBOT_DATA: dict[str, RobotData] = {
    "ur3": RobotData("ur_description/urdf/ur3_robot.urdf", tip="tool0"),
    "ur5": RobotData("ur_description/urdf/ur5_robot.urdf", tip="tool0"),
    "ur10": RobotData("ur_description/urdf/ur10_robot.urdf", tip="tool0"),
    # The hand's tool centre point, between the fingers, which stay closed: the arm is 7-DOF serial.
    "panda": RobotData("panda_description/urdf/panda.urdf", tip="panda_hand_tcp",
                       lock={"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}),
}
"""Robots of ``example-robot-data`` available by name (``pip install serialdyn[robots]``)."""


def example_robot_data_file(relative: str) -> Path | None:
    """A file of ``example-robot-data`` (relative to its ``robots/`` folder), or None when the package
    is not installed. The wheel installs its ``share/`` folder under a ``cmeel.prefix`` on sys.path.

    Examples
    --------
    >>> path = example_robot_data_file(EXAMPLE_ROBOT_DATA["ur5"].urdf)
    >>> path is None or path.name == "ur5_robot.urdf"  # None without example-robot-data
    True
    """
    for entry in sys.path:
        parts = Path(entry).parts
        if "cmeel.prefix" in parts:
            prefix = Path(*parts[: parts.index("cmeel.prefix") + 1])
            candidate = prefix / "share" / "example-robot-data" / "robots" / relative
            if candidate.is_file():
                return candidate
    return None


def robot_names() -> tuple[str, ...]:
    """Every robot name: built in, shipped descriptions, then ``example-robot-data`` robots.

    Examples
    --------
    >>> robot_names()[:2], "ur5" in robot_names()
    (('ttr', 'puma560'), True)
    """
    from serialdyn import data

    shipped = [n for n in data.names("robots") if n not in BUILTIN]
    return (*BUILTIN, *shipped, *EXAMPLE_ROBOT_DATA)


def capabilities(robot: Robot) -> Capabilities | None:
    """What ``robot`` offers beyond the general algorithms (closed-form IK, its own notation, ...),
    from the first robot type that recognises it; None for a general chain.

    Examples
    --------
    >>> from serialdyn.io import load_robot
    >>> offer = capabilities(ttr_robot())
    >>> offer.kind, offer.actuator_names
    ('ttr', ('f10', 'f21', 'm32'))
    >>> capabilities(load_robot("puma560")) is None  # a general chain
    True
    """
    for recognise in ROBOT_TYPES.values():
        found = recognise(robot)
        if found is not None:
            return found
    return None


__all__ = ["BUILTIN", "EXAMPLE_ROBOT_DATA", "ROBOT_TYPES", "Capabilities", "RobotData", "capabilities",
           "example_robot_data_file", "robot_names", "ttr_robot"]
