"""Built-in robot models, by name, and the robot types that general code asks for capabilities.

:data:`BUILTIN` maps the names accepted on the command line to their builders. :data:`ROBOT_TYPES`
maps a robot type to its recogniser (see :mod:`serialdyn.robots.capabilities`);
:func:`capabilities` returns what a robot offers, whatever its source.
"""

from __future__ import annotations

from collections.abc import Callable

from serialdyn.model import Robot
from serialdyn.robots.capabilities import Capabilities
from serialdyn.robots.ttr import ttr_capabilities, ttr_robot

BUILTIN: dict[str, Callable[[], Robot]] = {"ttr": ttr_robot}
"""Robots available by name on the command line (``serialdyn invdyn ttr ...``)."""

ROBOT_TYPES: dict[str, Callable[[Robot], Capabilities | None]] = {"ttr": ttr_capabilities}
"""Recognisers of the robot types, by type name; each returns the capabilities or None."""


def capabilities(robot: Robot) -> Capabilities | None:
    """What ``robot`` offers beyond the general algorithms (closed-form IK, its own notation, ...),
    from the first robot type that recognises it; None for a general chain."""
    for recognise in ROBOT_TYPES.values():
        found = recognise(robot)
        if found is not None:
            return found
    return None


__all__ = ["BUILTIN", "ROBOT_TYPES", "Capabilities", "capabilities"]
