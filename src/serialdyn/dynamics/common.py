"""Result objects shared by the inverse-dynamics methods."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np


class Method(StrEnum):
    """Inverse-dynamics methods; the paper states that all give the same results (section 2)."""

    VIRTUAL_POWERS = "virtual-powers"
    NEWTON_EULER = "newton-euler"
    LAGRANGE = "lagrange"
    GENERATED = "generated"
    COMPILED = "compiled"


@dataclass(frozen=True)
class JointForces:
    """Actuator forces and torques along a motion.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Time, s.
    Q : ndarray, shape (N, n)
        Generalised force of each joint: N for a prismatic joint, N m for a revolute joint.
        A positive value drives its joint variable positive.
    method : str
        The method that computed Q (a :class:`Method` value).
    joint_names : tuple of str
        Names of the n joints, in the order of the columns of Q.
    """

    t: np.ndarray
    Q: np.ndarray
    method: str
    joint_names: tuple[str, ...]


def check_finite(values: np.ndarray, joint_names: tuple[str, ...], t: np.ndarray, what: str) -> None:
    """Refuse a non-finite result computed from finite inputs, naming the joint and the sample.

    ``values`` has shape (N, n), one column per joint; ``what`` names the robot and quantity.
    """
    bad = ~np.isfinite(values)
    if bad.any():
        i, j = (int(x) for x in np.argwhere(bad)[0])
        raise FloatingPointError(
            f"{what}: non-finite value for joint {joint_names[j]!r} at sample {i} (t = {float(t[i])!r} s) "
            f"from finite inputs; the state overflows the model's arithmetic"
        )
