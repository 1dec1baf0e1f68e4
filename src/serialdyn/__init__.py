"""serialdyn: kinematics and dynamics of serial robots by the recursive matrix method."""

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
from serialdyn.kinematics import Kinematics, PointKinematics, kinematics, point_kinematics
from serialdyn.model import Body, BodyPoint, JointType, ModelError, PointError, Robot, find_point, joint_units
from serialdyn.motion import Motion, MotionError

__version__ = "0.1.0"

__all__ = [
    "Body", "BodyPoint", "JointForces", "JointType", "Kinematics", "Method", "ModelError", "Motion",
    "MotionError", "PointError", "PointKinematics", "Robot", "Singularities", "bias_forces", "find_point",
    "forward_dynamics", "inverse_dynamics", "jacobian", "joint_units", "kinematics", "mass_matrix",
    "point_jacobian_0", "point_jacobian_body", "point_kinematics", "singularities", "tip_pose", "virtual_powers",
]
