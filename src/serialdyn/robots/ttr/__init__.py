"""The TTR welding robot of the seed paper, defined once.

S. Staicu, M. Popescu, C. Cretu, "Dynamique du robot seriel TTR pour soudage curviligne",
University Politehnica of Bucharest. Two prismatic joints (lambda10 along x0, lambda21 along y0)
and one revolute joint (phi32 about the horizontal axis O3 z3, parallel to y0) that swings the
electrode O3 G. All parameters are in SI units; the defaults are the paper's numerical
application (section 2).

One body table (:mod:`~serialdyn.robots.ttr.model`) gives the numeric robot and its symbolic
model (:mod:`~serialdyn.robots.ttr.symbolic`, imported on use since it needs SymPy). Beside them:
the parameters (:mod:`~.parameters`), the paper's motion (:mod:`~.motion`), the closed forms of
eq. (10), (15)-(21) (:mod:`~.closed_forms`), the inverse kinematics of eq. (9) (:mod:`~.ik`) and
what the robot offers to general code (:mod:`~.capabilities`).
"""

from serialdyn.robots.ttr.capabilities import ttr_capabilities
from serialdyn.robots.ttr.closed_forms import ttr_closed_form_forces, ttr_paper_jacobians, ttr_tip_closed_form
from serialdyn.robots.ttr.model import (
    A1,
    A2,
    FORCE_NAMES,
    JOINT_NAMES,
    SEAM_POINT,
    body_table,
    recognize,
    ttr_robot,
)
from serialdyn.robots.ttr.motion import SAMPLES_PER_SECOND, default_samples, ttr_motion, ttr_motion_at
from serialdyn.robots.ttr.parameters import PARAMETERS, ParameterError, Span, TTRParameters

__all__ = [
    "A1", "A2", "FORCE_NAMES", "JOINT_NAMES", "PARAMETERS", "SAMPLES_PER_SECOND", "SEAM_POINT", "ParameterError",
    "Span", "TTRParameters", "body_table", "default_samples", "recognize", "ttr_capabilities",
    "ttr_closed_form_forces", "ttr_motion", "ttr_motion_at", "ttr_paper_jacobians", "ttr_robot",
    "ttr_tip_closed_form",
]
