"""The TTR welding robot of the seed paper.

S. Staicu, M. Popescu, C. Cretu, "Dynamique du robot seriel TTR pour soudage curviligne",
University Politehnica of Bucharest. Two prismatic joints (lambda10 along x0, lambda21 along y0)
and one revolute joint (phi32 about the horizontal axis O3 z3, parallel to y0) that swings the
electrode O3 G. All parameters are in SI units; the defaults are the paper's numerical
application (section 2).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from enum import StrEnum
from typing import ClassVar

import numpy as np

from serialdyn.dynamics.common import JointForces
from serialdyn.jacobians import point_jacobian_body
from serialdyn.kinematics import kinematics
from serialdyn.model import STANDARD_GRAVITY, Body, BodyPoint, JointType, Robot
from serialdyn.motion import Motion, elliptic_seam, raised_cosine_weave

A1 = np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
"""``a_1 = a_y^{pi/2}`` of eq. (2)."""

A2 = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
"""``a_2 = a_z^{pi/2}`` of eq. (2)."""

JOINT_NAMES = ("lambda10", "lambda21", "phi32")
FORCE_NAMES = ("f10", "f21", "m32")


class Span(StrEnum):
    """How much of the elliptic seam is welded: the paper's figures show a quarter (0..T/4);
    eq. (8) describes a half ellipse (0..T/2)."""

    QUARTER = "quarter"
    HALF = "half"

    @property
    def fraction(self) -> float:
        return 0.25 if self is Span.QUARTER else 0.5


class ParameterError(ValueError):
    """An unknown parameter name or an invalid value; the message lists what is valid."""


@dataclass(frozen=True)
class TTRParameters:
    """Parameters of the TTR robot and of its weld, SI units (paper, section 2).

    Attributes
    ----------
    l1 : float
        Height of the bent bar (body 1), m.
    l2 : float
        Length O2 O3 of the slide (body 2), m.
    l3 : float
        Length O3 G of the electrode arm (body 3), m.
    r : float
        Semi-axis of the elliptic seam along x0 (2r along y0), m.
    m1, m2, m3 : float
        Masses of the three bodies, kg.
    J3 : float or None
        Inertia of the arm about the joint axis O3 z3, kg m^2; None gives the paper's
        thin rod about its end, ``m3 l3^2 / 3``.
    T : float
        Time of a full ellipse, s.
    nu : float
        Weaving frequency, 1/s.
    phi_star : float
        Weaving amplitude phi32*, rad.
    g : float
        Acceleration of gravity, m/s^2.
    """

    l1: float = 1.0
    l2: float = 0.1
    l3: float = 0.15
    r: float = 0.1
    m1: float = 3.5
    m2: float = 2.5
    m3: float = 1.5
    J3: float | None = None
    T: float = 32.0
    nu: float = 0.5
    phi_star: float = 0.02
    g: float = STANDARD_GRAVITY

    _POSITIVE = ("l3", "T")
    _NON_NEGATIVE = ("l1", "l2", "r", "m1", "m2", "m3", "nu", "g")
    _RANGES: ClassVar[dict[str, tuple[float, float, str]]] = {
               "l1": (0.0, 1e3, "m"), "l2": (0.0, 1e3, "m"), "l3": (1e-6, 1e3, "m"), "r": (0.0, 1e3, "m"),
               "m1": (0.0, 1e6, "kg"), "m2": (0.0, 1e6, "kg"), "m3": (0.0, 1e6, "kg"), "J3": (0.0, 1e12, "kg m^2"),
               "T": (1e-3, 1e7, "s"), "nu": (0.0, 1e4, "1/s"), "phi_star": (-math.pi, math.pi, "rad"),
               "g": (0.0, 1e3, "m/s^2")}
    """Valid ranges: beyond them no robot is meant, and products such as l3^2 m3 nu^2 overflow."""

    def __post_init__(self) -> None:
        for name, (low, high, unit) in self._RANGES.items():
            value = getattr(self, name)
            # Signs and non-finite values get the checks below; this catches what overflows later.
            if (isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
                    and value > 0 and not low <= value <= high):
                raise ParameterError(f"parameter {name}: {value:g} {unit} is out of the valid range "
                                     f"[{low:g}, {high:g}] {unit}")
        if self.J3 is None:
            object.__setattr__(self, "J3", self.m3 * self.l3**2 / 3.0)
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, (int, float)) or isinstance(value, bool):
                raise ParameterError(f"parameter {f.name}: expected a number, got {value!r}")
            object.__setattr__(self, f.name, float(value))
        for name in self._POSITIVE:
            if not getattr(self, name) > 0:
                raise ParameterError(f"parameter {name}: expected a finite value > 0, got {getattr(self, name)}")
        for name in self._NON_NEGATIVE:
            if not getattr(self, name) >= 0:
                raise ParameterError(f"parameter {name}: expected a finite value >= 0, got {getattr(self, name)}")
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if not math.isfinite(value):
                raise ParameterError(f"parameter {f.name}: expected a finite number, got {value}")
        minimum = self.m3 * self.l3**2 / 4.0
        if self.J3 < minimum * (1.0 - 1e-12):
            raise ParameterError(
                f"parameter J3: {self.J3} kg m^2 is below m3 l3^2 / 4 = {minimum} kg m^2, the inertia "
                f"about O3 of the mass m3 at the centre C = O3 + r3G / 2; no body is lighter in rotation"
            )

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(cls))

    def replace(self, **overrides: float) -> TTRParameters:
        """A copy with some parameters changed by name; ``J3`` follows ``m3`` and ``l3`` unless given."""
        unknown = sorted(set(overrides) - set(self.names()))
        if unknown:
            raise ParameterError(f"unknown parameter {', '.join(unknown)}; valid names: {', '.join(self.names())}")
        values = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        if "J3" not in overrides and ({"m3", "l3"} & set(overrides)):
            values["J3"] = None
        values.update(overrides)
        return TTRParameters(**values)


def ttr_robot(params: TTRParameters | None = None) -> Robot:
    """The TTR robot of eq. (1)-(3), (6) and (21).

    Body 1 (bent bar) translates along O1 z1 = x0, body 2 (slide) along O2 z2 = y0, body 3
    (electrode arm) turns about O3 z3 = y0. Bodies 1 and 2 carry their mass at O1 and O2, which does
    not change the results since they only translate (paper, section 2). The arm is a thin rod along
    ``r3G = [0, -l3, 0]`` with its centre of mass at ``r3C = r3G / 2`` and inertia ``J3`` about its
    axes x3 and z3 through O3 (eq. 6, 21).
    """
    p = params or TTRParameters()
    arm_inertia = np.diag([p.J3, 0.0, p.J3])
    bodies = (
        Body("bar", JointType.PRISMATIC, rotation=A1, offset=np.zeros(3), mass=p.m1, joint_name="lambda10"),
        Body("slide", JointType.PRISMATIC, rotation=A1 @ A2, offset=[-p.l1, 0.0, 0.0], mass=p.m2,
             joint_name="lambda21"),
        Body("arm", JointType.REVOLUTE, rotation=np.eye(3), offset=[0.0, 0.0, p.l2], mass=p.m3,
             com=[0.0, -p.l3 / 2.0, 0.0], inertia=arm_inertia, joint_name="phi32"),
    )
    points = (
        BodyPoint("G", 2, np.array([0.0, -p.l3, 0.0])),
        BodyPoint("C", 2, np.array([0.0, -p.l3 / 2.0, 0.0])),
    )
    return Robot("ttr", bodies, gravity=np.array([0.0, 0.0, -p.g]), points=points, tip="G",
                 actuators=FORCE_NAMES)


SAMPLES_PER_SECOND = 100
"""Default sampling of a weld: 801 samples over the paper's quarter ellipse (8 s)."""


def default_samples(params: TTRParameters, span: Span | str) -> int:
    """``SAMPLES_PER_SECOND`` samples per second of weld plus the end point."""
    return round(params.T * Span(span).fraction * SAMPLES_PER_SECOND) + 1


def ttr_motion(params: TTRParameters | None = None, span: Span | str = Span.QUARTER,
               samples: int | None = None, weaving: bool = True) -> Motion:
    """Joint motion along the paper's seam: eq. (8) with erratum 1, inverse kinematics eq. (9).

    ``lambda10 = x30``, ``lambda21 = y30 - l2``; the electrode weaves with
    ``phi32 = phi32* (1 - cos 2 pi nu t)``, or stays at 0 when ``weaving`` is False (the paper's
    automatic welding). Time runs evenly from 0 to ``T/4`` (quarter) or ``T/2`` (half), both ends
    included; every derivative is analytic.
    """
    p = params or TTRParameters()
    span = Span(span)
    n = default_samples(p, span) if samples is None else samples
    if not isinstance(n, int) or n < 1:
        raise ValueError(f"samples: expected a whole number >= 1, got {samples!r}")
    return ttr_motion_at(p, np.linspace(0.0, p.T * span.fraction, n), weaving)


def ttr_motion_at(params: TTRParameters, t: np.ndarray, weaving: bool = True) -> Motion:
    """The joint motion of :func:`ttr_motion` at the given times ``t`` (s, shape (N,), increasing):
    seam eq. (8), inverse kinematics eq. (9), weaving ``phi32* (1 - cos 2 pi nu t)``."""
    p = params
    o3 = elliptic_seam(t, p.r, p.T, p.l1, p.l2)
    weave = raised_cosine_weave(t, p.phi_star if weaving else 0.0, p.nu)
    q = np.column_stack([o3.position[:, 0], o3.position[:, 1] - p.l2, weave.value])
    dq = np.column_stack([o3.velocity[:, 0], o3.velocity[:, 1], weave.rate])
    ddq = np.column_stack([o3.acceleration[:, 0], o3.acceleration[:, 1], weave.acceleration])
    return Motion(t, q, dq, ddq)


def ttr_tip_closed_form(params: TTRParameters, q: np.ndarray) -> np.ndarray:
    """Electrode tip G in T0, eq. (10): ``[lambda10 - l3 sin phi32, lambda21 + l2, l1 - l3 cos phi32]``.

    ``q`` has shape (N, 3); the result has shape (N, 3), in m.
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
