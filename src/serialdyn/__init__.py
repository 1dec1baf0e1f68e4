"""serialdyn: kinematics and dynamics of serial robots by the recursive matrix method.

The kinematics of every body along a motion is ``serialdyn.body_kinematics``
(:func:`serialdyn.kinematics.kinematics`): the package attribute ``serialdyn.kinematics`` stays the
module, so ``import serialdyn.kinematics as K`` gives the module and not a function.
"""

from serialdyn.dynamics import (
    JointForces,
    Method,
    bias_forces,
    forward_dynamics,
    inverse_dynamics,
    jacobian,
    mass_matrix,
    tip_pose,
    virtual_powers,
)
from serialdyn.jacobians import Singularities, point_jacobian_0, point_jacobian_body, singularities
from serialdyn.kinematics import Kinematics, PointKinematics, point_kinematics
from serialdyn.kinematics import kinematics as body_kinematics
from serialdyn.model import Body, BodyPoint, JointType, ModelError, PointError, Robot, find_point, joint_units
from serialdyn.motion import Motion, MotionError

__version__ = "0.1.0"

__all__ = [
    "Body", "BodyPoint", "JointForces", "JointType", "Kinematics", "Method", "ModelError", "Motion",
    "MotionError", "PointError", "PointKinematics", "Robot", "Singularities", "bias_forces",
    "body_kinematics", "find_point", "forward_dynamics", "inverse_dynamics", "jacobian", "joint_units",
    "mass_matrix", "point_jacobian_0", "point_jacobian_body", "point_kinematics", "singularities", "tip_pose",
    "virtual_powers",
]
