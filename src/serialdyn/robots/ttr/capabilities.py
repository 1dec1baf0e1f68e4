"""What the TTR robot offers to general code: eq. (9) for O3, the paper's notation and kernels."""

from __future__ import annotations

import numpy as np

from serialdyn.model import Robot
from serialdyn.robots.registry import Capabilities
from serialdyn.robots.ttr.model import FORCE_NAMES, SEAM_POINT, recognize
from serialdyn.robots.ttr.parameters import DYNAMIC, MOTION

TIP_SINGULARITY = ("For the TTR robot det J = -l3 sin phi32 (erratum 4 of the paper): the tip's Jacobian is "
                   "singular wherever the arm hangs vertically (phi32 = 0), as the paper's weave does at the "
                   "start of every cycle; the closed-form IK follows O3 and is not affected.")


def ttr_capabilities(robot: Robot) -> Capabilities | None:
    """The capabilities of a robot built as the TTR body table, or None for any other chain.

    Eq. (9) needs only the geometry; the symbolic document and the time kernel need the whole
    table (masses and inertia as the paper's), since they are written in its parameters.

    Examples
    --------
    >>> from serialdyn.io import load_robot
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> offer = ttr_capabilities(ttr_robot())
    >>> offer.kind, offer.seam_point, offer.closed_form_ik is not None
    ('ttr', 'O3', True)
    >>> ttr_capabilities(load_robot("puma560")) is None
    True
    """
    found = recognize(robot)
    if found is None:
        return None
    params, whole = found

    def closed_form_ik(point, orientation: bool = False):
        if orientation or point.body != 2 or np.any(point.position):
            return None
        from serialdyn.robots.ttr.ik import ttr_inverse_kinematics

        return lambda target: ttr_inverse_kinematics(params, target, robot)

    def symbolic_documents(symbols=None, digits: int | None = 6, formats=("markdown", "latex", "python")):
        from serialdyn.robots.ttr.symbolic import ttr_documents

        return ttr_documents(symbols, digits, params, formats)

    def time_kernel(weaving: bool = True, directory=None):
        from serialdyn.robots.ttr.kernel import ttr_time_kernel

        return ttr_time_kernel(params, weaving, directory)

    return Capabilities(
        kind="ttr", parameters=params, seam_point=SEAM_POINT, actuator_names=FORCE_NAMES,
        closed_form_ik=closed_form_ik,
        closed_form_ik_scope="the closed form (eq. 9) is for the TTR robot following O3 without a held orientation",
        symbolic_documents=symbolic_documents if whole else None,
        symbolic_parameters=DYNAMIC + MOTION if whole else (),
        time_kernel=time_kernel if whole else None,
        notes={"tip_singularity": TIP_SINGULARITY},
    )
