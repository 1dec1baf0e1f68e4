"""The TTR robot's closed forms, expanded by hand from the paper: the tip (eq. 10), the actuator
forces (eq. 20-21) and the paper's Jacobians (eq. 15-19). They check the general recursion."""

from __future__ import annotations

import numpy as np

from serialdyn.dynamics.common import JointForces
from serialdyn.jacobians import point_jacobian_body
from serialdyn.kinematics import kinematics
from serialdyn.motion import Motion
from serialdyn.robots.ttr.model import ttr_robot
from serialdyn.robots.ttr.parameters import TTRParameters


def ttr_tip_closed_form(params: TTRParameters, q: np.ndarray) -> np.ndarray:
    """Electrode tip G in T0, eq. (10): ``[lambda10 - l3 sin phi32, lambda21 + l2, l1 - l3 cos phi32]``.

    ``q`` has shape (N, 3); the result has shape (N, 3), in m.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.robots.ttr import TTRParameters
    >>> ttr_tip_closed_form(TTRParameters(), np.array([[0.1, 0.0, 0.0], [0.0, 0.0, np.pi / 2]])).round(3)
    array([[ 0.1 ,  0.1 ,  0.85],
           [-0.15,  0.1 ,  1.  ]])
    """
    lam10, lam21, phi = q[:, 0], q[:, 1], q[:, 2]
    return np.column_stack([lam10 - params.l3 * np.sin(phi), lam21 + params.l2, params.l1 - params.l3 * np.cos(phi)])


def ttr_closed_form_forces(params: TTRParameters, motion: Motion) -> JointForces:
    """Eq. (20)-(21) expanded by hand for the TTR robot:

    .. math::
        f_{10} = (m_1 + m_2 + m_3)\\ddot\\lambda_{10}
            - \\tfrac12 m_3 l_3 (\\ddot\\varphi_{32}\\cos\\varphi_{32} - \\dot\\varphi_{32}^2\\sin\\varphi_{32}),
        \\quad f_{21} = (m_2 + m_3)\\ddot\\lambda_{21},

        m_{32} = J_3\\ddot\\varphi_{32}
            + \\tfrac12 m_3 l_3 (g\\sin\\varphi_{32} - \\ddot\\lambda_{10}\\cos\\varphi_{32}).

    Returns the forces ``f10, f21`` (N) and torque ``m32`` (N m), shape (N, 3).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn import virtual_powers
    >>> from serialdyn.robots.ttr import TTRParameters, ttr_motion, ttr_robot
    >>> motion = ttr_motion(samples=81)
    >>> closed = ttr_closed_form_forces(TTRParameters(), motion)
    >>> closed.Q.shape, bool(np.allclose(closed.Q, virtual_powers(ttr_robot(), motion).Q))
    ((81, 3), True)
    """
    p = params
    _, _, phi = motion.q.T
    _, _, dphi = motion.dq.T
    dd10, dd21, ddphi = motion.ddq.T
    c, s = np.cos(phi), np.sin(phi)
    half = 0.5 * p.m3 * p.l3
    f10 = (p.m1 + p.m2 + p.m3) * dd10 - half * (ddphi * c - dphi**2 * s)
    f21 = (p.m2 + p.m3) * dd21
    m32 = p.J3 * ddphi + half * (p.g * s - dd10 * c)
    return JointForces.of(ttr_robot(p), motion.t, np.column_stack([f10, f21, m32]), "closed-form")


def ttr_paper_jacobians(params: TTRParameters, motion: Motion) -> tuple[np.ndarray, np.ndarray]:
    """The paper's Jacobians ``[J]`` (eq. 15-16) and ``[J*]`` (eq. 18-19), each of shape (N, 4, 4).

    Both act on ``[dlambda10, dlambda21, 0, dphi32]``. ``[J]`` gives ``[v_G; omega_30 . u3]`` in
    frame 3, ``[J*]`` gives ``[dr_0^G; omega_0 . y0]`` in T0 (eq. 17 with erratum 3: ``a30^T``).
    The third column pads the 3-DOF problem to a square matrix; its 1 sits in the angular row.
    Built from the general body Jacobian of G, so that they check it against eq. (16) and (19).

    Examples
    --------
    >>> from serialdyn.robots.ttr import TTRParameters, ttr_motion
    >>> J, J_star = ttr_paper_jacobians(TTRParameters(), ttr_motion(samples=5))
    >>> J.shape, J_star.shape
    ((5, 4, 4), (5, 4, 4))
    """
    robot = ttr_robot(params)
    jb = point_jacobian_body(robot, motion, "G")
    a30_t = np.swapaxes(kinematics(robot, motion).a_k0[:, 2], -1, -2)
    n = jb.shape[0]
    jac = np.zeros((n, 4, 4))
    jac[:, :3, [0, 1, 3]] = jb[:, :3, :]
    jac[:, 3, [0, 1, 3]] = jb[:, 5, :]
    jac[:, 3, 2] = 1.0
    jac_star = np.zeros_like(jac)
    jac_star[:, :3] = a30_t @ jac[:, :3]
    jac_star[:, 3, [0, 1, 3]] = (a30_t @ jb[:, 3:])[:, 1, :]
    jac_star[:, 3, 2] = 1.0
    return jac, jac_star

