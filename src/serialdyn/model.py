"""The robot model: a frozen serial chain of prismatic and revolute joints in the paper's notation.

Body k carries frame T_k with origin O_k. Its joint acts along (prismatic) or about (revolute) the
local z axis ``u3`` of T_k. The matrix ``a_{k,k-1}`` maps coordinates in frame k-1 to coordinates
in frame k (eq. 1-2 of the seed paper):

- revolute:  ``a_{k,k-1} = a^phi(q_k) a_k`` and ``r_{k,k-1} = p_k``;
- prismatic: ``a_{k,k-1} = a_k`` and ``r_{k,k-1} = p_k + q_k a_k^T u3`` (eq. 3),

where ``a_k`` is the body's constant ``rotation`` and ``p_k`` its ``offset`` (the position of
O_k in frame k-1 at ``q_k = 0``). All quantities are in SI units.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from enum import StrEnum
from typing import NamedTuple

import numpy as np

ORTHONORMAL_ATOL = 1e-9
"""Largest entry of ``a a^T - I`` accepted for a constant rotation."""

INERTIA_RTOL = 1e-9
"""Inertia checks (symmetry, positivity, triangle inequality) are relative to the body's scale
(see :func:`inertia_tolerance`)."""

INERTIA_SIZE_FLOOR = 1e-3
"""Smallest body size, m, in the scale of an inertia's tolerance: a body is at least a millimetre."""

INERTIA_ATOL = 1e-30
"""Absolute floor of an inertia's tolerance, kg m^2: for massless links carrying rounding only."""

MAX_NUMBER = 1e12
"""Largest magnitude of a number in a robot description (SI units); the loaders refuse larger ones,
whose squares and products in the dynamics would overflow or lose all precision."""

MAX_LENGTH = 1e6
"""Largest offset or centre-of-mass distance of a body, m."""

MAX_MASS = 1e9
"""Largest mass of a body, kg."""

STANDARD_GRAVITY = 9.81
"""The seed paper's g, in m/s^2."""


class ModelError(ValueError):
    """A robot description that is not a valid serial chain; the message names the element.

    Examples
    --------
    >>> from serialdyn.model import Body, ModelError
    >>> try:
    ...     Body("link", "revolute", mass=-1.0)
    ... except ModelError as exc:
    ...     print(exc)
    body 'link': mass must be a finite number >= 0 kg, got -1.0
    """


class PointError(ModelError, KeyError):
    """A point name that the robot does not have; the message lists the names it has.

    A :class:`KeyError` too, so that ``robot.point(name)`` behaves as a lookup.

    Examples
    --------
    >>> from serialdyn.model import PointError
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> try:
    ...     ttr_robot().point("tool")
    ... except PointError as exc:
    ...     print(exc)
    robot 'ttr' has no point 'tool'; expected one of C, G, O1..O3
    """

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class JointType(StrEnum):
    """The joints of a serial chain: a prismatic joint translates along, a revolute joint turns about,
    the local z axis ``u3`` of its body's frame.

    Examples
    --------
    >>> from serialdyn.model import JointType
    >>> JointType("revolute") is JointType.REVOLUTE, [j.value for j in JointType]
    (True, ['prismatic', 'revolute'])
    """

    PRISMATIC = "prismatic"
    REVOLUTE = "revolute"


def _frozen_array(value, shape: tuple[int, ...], what: str, limit: float | None = None,
                  unit: str = "") -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ModelError(f"{what}: expected numbers of shape {shape}, got {value!r}") from exc
    if arr.shape != shape:
        raise ModelError(f"{what}: expected shape {shape}, got {arr.shape}")
    # The array's own all(), not np.all(): a large URDF builds tens of thousands of points.
    if not np.isfinite(arr).all():
        raise ModelError(f"{what}: expected finite numbers, got {arr.tolist()}")
    if limit is not None and arr.size and float(np.abs(arr).max()) > limit:
        raise ModelError(f"{what}: {arr.tolist()} is out of the valid range: each |value| <= {limit:g}{unit}")
    arr.flags.writeable = False
    return arr


def skew(u: np.ndarray) -> np.ndarray:
    """The paper's ``u~``: the matrix with ``u~ v = u x v``.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.model import skew
    >>> u, v = np.array([1.0, 2.0, 3.0]), np.array([0.0, 1.0, 0.0])
    >>> print(skew(u) @ v, np.cross(u, v))
    [-3.  0.  1.] [-3.  0.  1.]
    """
    return np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])


def inertia_about_origin(mass: float, com, inertia_com) -> np.ndarray:
    """Inertia about the frame origin from the inertia about the centre of mass (parallel axes).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.model import inertia_about_origin
    >>> rod = np.diag([1.0, 0.0, 1.0]) / 12  # a 1 m rod of 1 kg along y, about its centre, kg m^2
    >>> print(inertia_about_origin(1.0, [0.0, -0.5, 0.0], rod).round(6))  # about its end: m l^2 / 3
    [[0.333333 0.       0.      ]
     [0.       0.       0.      ]
     [0.       0.       0.333333]]
    """
    c = np.asarray(com, dtype=float)
    return np.asarray(inertia_com, dtype=float) + mass * (c @ c * np.eye(3) - np.outer(c, c))


def inertia_about_com(mass: float, com, inertia_origin) -> np.ndarray:
    """Inertia about the centre of mass from the inertia about the frame origin.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.model import inertia_about_com
    >>> end = np.diag([1.0, 0.0, 1.0]) / 3  # the rod of inertia_about_origin, about its end
    >>> print(np.diag(inertia_about_com(1.0, [0.0, -0.5, 0.0], end)).round(6))
    [0.083333 0.       0.083333]
    """
    c = np.asarray(com, dtype=float)
    return np.asarray(inertia_origin, dtype=float) - mass * (c @ c * np.eye(3) - np.outer(c, c))


@dataclass(frozen=True)
class Body:
    """One moving body and the joint that carries it.

    Attributes
    ----------
    name : str
        Name of the body (link).
    joint : JointType
        Prismatic joints translate along, revolute joints turn about, the local z axis ``u3``.
    rotation : ndarray, shape (3, 3)
        Constant rotation ``a_k`` (frame k-1 coordinates to frame k coordinates at ``q_k = 0``).
    offset : ndarray, shape (3,)
        ``p_k``, position of O_k in frame k-1 at ``q_k = 0``, in m.
    mass : float
        In kg.
    com : ndarray, shape (3,)
        Centre of mass in frame k, in m.
    inertia : ndarray, shape (3, 3)
        Inertia tensor about O_k (not the centre of mass) in frame k, in kg m^2: the paper's J^_k.
    joint_name : str
        Name of the joint variable (``lambda10``, ``phi32``, ...).
    q_min, q_max : float
        Joint stroke limits, in m or rad (infinite when unknown).
    dq_max, effort_max : float
        Rate limit (m/s or rad/s) and force or torque limit (N or N m), infinite when unknown.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.model import Body, JointType, inertia_about_origin
    >>> rod = np.diag([1.0, 0.0, 1.0]) * 2.0 * 0.5**2 / 12  # 2 kg, 0.5 m along y, about its centre
    >>> arm = Body("arm", JointType.REVOLUTE, offset=[0.0, 0.0, 0.1], mass=2.0, com=[0.0, -0.25, 0.0],
    ...            inertia=inertia_about_origin(2.0, [0.0, -0.25, 0.0], rod), joint_name="phi32",
    ...            q_min=-1.0, q_max=1.0)
    >>> arm.joint.value, arm.joint_name, arm.mass
    ('revolute', 'phi32', 2.0)
    >>> print(np.diag(arm.inertia).round(6), np.diag(arm.inertia_com).round(6))  # about O_k and C, kg m^2
    [0.166667 0.       0.166667] [0.041667 0.       0.041667]
    """

    name: str
    joint: JointType
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    joint_name: str = ""
    q_min: float = -math.inf
    q_max: float = math.inf
    dq_max: float = math.inf
    effort_max: float = math.inf

    def __post_init__(self) -> None:
        what = f"body {self.name!r}"
        try:
            object.__setattr__(self, "joint", JointType(self.joint))
        except ValueError:
            valid = ", ".join(j.value for j in JointType)
            raise ModelError(f"{what}: unknown joint type {self.joint!r}; expected one of {valid}") from None
        if not self.joint_name:
            object.__setattr__(self, "joint_name", f"q_{self.name}")
        rot = _frozen_array(self.rotation, (3, 3), f"{what}: rotation")
        err = np.abs(rot @ rot.T - np.eye(3)).max()
        if err > ORTHONORMAL_ATOL:
            raise ModelError(f"{what}: rotation is not orthonormal (|a a^T - I| = {err:.3g}): {rot.tolist()}")
        det = np.linalg.det(rot)
        if det < 0:
            raise ModelError(f"{what}: rotation has determinant {det:.6g}, expected +1 (a reflection)")
        object.__setattr__(self, "rotation", rot)
        object.__setattr__(self, "offset", _frozen_array(self.offset, (3,), f"{what}: offset", MAX_LENGTH, " m"))
        object.__setattr__(self, "com", _frozen_array(self.com, (3,), f"{what}: com", MAX_LENGTH, " m"))
        mass = float(self.mass)
        if not math.isfinite(mass) or mass < 0:
            raise ModelError(f"{what}: mass must be a finite number >= 0 kg, got {self.mass!r}")
        if mass > MAX_MASS:
            raise ModelError(f"{what}: mass {mass:g} kg is out of the valid range [0, {MAX_MASS:g}] kg")
        object.__setattr__(self, "mass", mass)
        inertia = _frozen_array(self.inertia, (3, 3), f"{what}: inertia", MAX_MASS * MAX_LENGTH**2, " kg m^2")
        _check_inertia(what, mass, self.com, inertia)
        object.__setattr__(self, "inertia", inertia)
        for name in ("q_min", "q_max", "dq_max", "effort_max"):
            value = float(getattr(self, name))
            if math.isnan(value):
                raise ModelError(f"{what}: {name} is NaN")
            object.__setattr__(self, name, value)
        if self.q_min > self.q_max:
            raise ModelError(f"{what}: q_min {self.q_min} exceeds q_max {self.q_max}")
        if self.dq_max <= 0 or self.effort_max <= 0:
            raise ModelError(f"{what}: dq_max and effort_max must be > 0")

    @property
    def inertia_com(self) -> np.ndarray:
        """Inertia about the centre of mass in frame k, kg m^2, shape (3, 3)."""
        return inertia_about_com(self.mass, self.com, self.inertia)


def inertia_tolerance(mass: float, com, inertia_com) -> float:
    """Rounding allowed in an inertia's checks, kg m^2: :data:`INERTIA_RTOL` of the body's own scale,
    its trace or its mass times its size squared (the distance of the centre of mass, at least
    :data:`INERTIA_SIZE_FLOOR`), whichever is larger, plus :data:`INERTIA_ATOL`.

    An exported inertia of all zeros but a product of 2.4e-35 kg m^2 on a 1.3 kg link is rounding,
    not a fault; a tolerance relative to a zero trace alone would call it one.

    Examples
    --------
    >>> from serialdyn.model import inertia_tolerance
    >>> float(f"{inertia_tolerance(1.3, [0.0, 0.0, 0.0], [[0.0] * 3] * 3):.6g}")  # 1e-9 of 1.3 kg (1 mm)^2
    1.3e-15
    """
    c = np.asarray(com, dtype=float)
    size2 = max(float(c @ c), INERTIA_SIZE_FLOOR**2)
    scale = max(float(np.trace(np.asarray(inertia_com, dtype=float))), float(mass) * size2, 0.0)
    return INERTIA_RTOL * scale + INERTIA_ATOL


def inertia_fault(mass: float, com, inertia_com) -> str | None:
    """What makes an inertia about the centre of mass non-physical, or None: asymmetry, a negative
    principal moment, or a violated triangle inequality (each moment <= the sum of the other two),
    named as it is, beyond :func:`inertia_tolerance`.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.model import inertia_fault
    >>> inertia_fault(1.0, [0, 0, 0], np.diag([0.1, 0.1, 0.1])) is None
    True
    >>> print(inertia_fault(1.0, [0, 0, 0], np.diag([0.1, 0.1, 0.3])))  # doctest: +ELLIPSIS
    principal moments ... 0.1, 0.1, 0.3 kg m^2 violate the triangle inequality 0.3 <= 0.1 + 0.1 (...)
    """
    inertia_com = np.asarray(inertia_com, dtype=float)
    tol = inertia_tolerance(mass, com, inertia_com)
    asym = float(np.abs(inertia_com - inertia_com.T).max())
    if asym > tol:
        return f"it is not symmetric (|I - I^T| = {asym:.3g} kg m^2)"
    if not (inertia_com[0, 1] or inertia_com[0, 2] or inertia_com[1, 2]):
        principal = np.sort(np.diag(inertia_com))
    else:
        principal = np.linalg.eigvalsh(0.5 * (inertia_com + inertia_com.T))
    moments = ", ".join(f"{x:.6g}" for x in principal)
    if principal.min() < -tol:
        return (f"principal moments {moments} kg m^2 about the centre of mass: {principal.min():.6g} is negative "
                f"(beyond the rounding {tol:.3g} kg m^2 of this body)")
    a, b, c = np.sort(principal)
    if c > a + b + tol:
        return (f"principal moments about the centre of mass {moments} kg m^2 violate the triangle inequality "
                f"{c:.6g} <= {a:.6g} + {b:.6g} (no rigid body has them)")
    return None


def _check_inertia(what: str, mass: float, com: np.ndarray, inertia: np.ndarray) -> None:
    scale = max(float(np.trace(inertia)), mass * float(com @ com), 0.0)
    asym = np.abs(inertia - inertia.T).max()
    if asym > INERTIA_RTOL * scale + INERTIA_ATOL:
        raise ModelError(f"{what}: inertia is not symmetric (|I - I^T| = {asym:.3g}): {inertia.tolist()}")
    about_com = inertia_about_com(mass, com, 0.5 * (inertia + inertia.T))
    fault = inertia_fault(mass, com, about_com)
    if fault is None:
        return
    if "negative" in fault:
        raise ModelError(
            f"{what}: inertia about the centre of mass is not positive semi-definite ({fault}; Body.inertia "
            f"is about the origin O_k: an inertia about the centre of mass must first be moved with "
            f"inertia_about_origin)"
        )
    raise ModelError(f"{what}: inertia is not physically realisable: {fault}")


@dataclass(frozen=True)
class BodyPoint:
    """A point fixed on a body: ``position`` is in frame ``body`` (0-based body index), in m.

    Examples
    --------
    >>> from serialdyn.model import BodyPoint
    >>> tip = BodyPoint("G", 2, [0.0, -0.5, 0.0])  # on body 3, in its frame, m
    >>> tip.body, tip.position.tolist()
    (2, [0.0, -0.5, 0.0])
    """

    name: str
    body: int
    position: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _frozen_array(self.position, (3,), f"point {self.name!r}"))


@dataclass(frozen=True)
class Robot:
    """A serial chain: bodies from the base outwards, named points, and gravity in T0.

    Attributes
    ----------
    name : str
    bodies : tuple of Body
        Body 1 to n; ``bodies[k - 1]`` is the paper's body k.
    gravity : ndarray, shape (3,)
        Acceleration of gravity in T0, m/s^2 (the paper's ``[0, 0, -g]``).
    points : tuple of BodyPoint
        Named points (the tool tip ``G`` of the TTR robot).
    tip : str
        Name of the point taken as the end effector; defaults to the origin of the last body.
    actuators : tuple of str
        Names of the actuator outputs, one per joint (the TTR robot's ``f10, f21, m32``); empty
        for the joint names. Read them through :attr:`actuator_names`.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.model import Body, BodyPoint, Robot
    >>> bodies = (Body("slide", "prismatic", mass=1.0, joint_name="x1"),
    ...           Body("arm", "revolute", offset=[0.0, 0.0, 0.1], mass=0.5, com=[0.2, 0.0, 0.0],
    ...                inertia=np.diag([0.0, 0.02, 0.02]), joint_name="phi2"))
    >>> robot = Robot("two", bodies, points=(BodyPoint("tip", 1, [0.4, 0.0, 0.0]),), tip="tip")
    >>> robot.n, robot.joint_names, robot.actuator_names, robot.tip_point.name
    (2, ('x1', 'phi2'), ('x1', 'phi2'), 'tip')
    >>> Robot("two", bodies, actuators=("f1", "m2")).actuator_names
    ('f1', 'm2')
    """

    name: str
    bodies: tuple[Body, ...]
    gravity: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, -STANDARD_GRAVITY]))
    points: tuple[BodyPoint, ...] = ()
    tip: str = ""
    actuators: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        bodies = tuple(self.bodies)
        if not bodies:
            raise ModelError(f"robot {self.name!r}: a serial chain needs at least one body")
        for b in bodies:
            if not isinstance(b, Body):
                raise ModelError(f"robot {self.name!r}: expected Body objects, got {type(b).__name__}")
        object.__setattr__(self, "bodies", bodies)
        _unique(self.name, "body", [b.name for b in bodies])
        _unique(self.name, "joint", [b.joint_name for b in bodies])
        object.__setattr__(self, "gravity", _frozen_array(self.gravity, (3,), f"robot {self.name!r}: gravity"))
        points = tuple(self.points)
        _unique(self.name, "point", [p.name for p in points])
        for p in points:
            if not 0 <= p.body < len(bodies):
                raise ModelError(
                    f"robot {self.name!r}: point {p.name!r} is on body index {p.body}, "
                    f"expected 0..{len(bodies) - 1}"
                )
        object.__setattr__(self, "points", points)
        if self.tip and self.tip not in {p.name for p in points}:
            raise ModelError(f"robot {self.name!r}: tip {self.tip!r} is not one of its points")
        actuators = tuple(self.actuators)
        if actuators:
            if len(actuators) != len(bodies):
                raise ModelError(f"robot {self.name!r}: {len(actuators)} actuator names for {len(bodies)} joints")
            _unique(self.name, "actuator", list(actuators))
        object.__setattr__(self, "actuators", actuators)

    @property
    def n(self) -> int:
        """Number of joints (degrees of freedom)."""
        return len(self.bodies)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(b.joint_name for b in self.bodies)

    @property
    def actuator_names(self) -> tuple[str, ...]:
        """Names of the actuator outputs, in joint order: ``actuators`` if given, else the joint names."""
        return self.actuators or self.joint_names

    def point(self, name: str) -> BodyPoint:
        """A point by name (see :func:`find_point`); raises :class:`PointError`."""
        return find_point(self, name)

    @property
    def tip_point(self) -> BodyPoint:
        """The end-effector point: ``tip`` if set, else the origin of the last body."""
        return find_point(self, None)


_ORIGIN = re.compile(r"O(\d+)")


def find_point(robot: Robot, point: BodyPoint | str | None = None) -> BodyPoint:
    """A point of ``robot``: one of its named points, ``"O<k>"`` for the origin of body k (1-based,
    the paper's O_k), a :class:`BodyPoint` as given, or the robot's tip for None or ``""``.

    This is the one lookup of points by name; every function that takes a point calls it.

    Raises
    ------
    PointError
        For a name the robot does not have; the message lists the names it has.

    Examples
    --------
    >>> from serialdyn.robots import ttr_robot
    >>> find_point(ttr_robot(), "G").body
    2
    >>> find_point(ttr_robot(), "O2").name
    'O2'
    >>> find_point(ttr_robot(), "X")
    Traceback (most recent call last):
    ...
    serialdyn.model.PointError: robot 'ttr' has no point 'X'; expected one of C, G, O1..O3
    """
    if isinstance(point, BodyPoint):
        return point
    if point is None or point == "":
        if robot.tip:
            return find_point(robot, robot.tip)
        return BodyPoint("tip", robot.n - 1, np.zeros(3))
    for p in robot.points:
        if p.name == point:
            return p
    m = _ORIGIN.fullmatch(str(point))
    if m and 1 <= int(m.group(1)) <= robot.n:
        return BodyPoint(str(point), int(m.group(1)) - 1, np.zeros(3))
    if point == "tip" and not robot.tip:
        # The name given to the default tip above: a result that records it can look it up again.
        return find_point(robot, None)
    valid = ", ".join([*sorted(p.name for p in robot.points), f"O1..O{robot.n}"])
    raise PointError(f"robot {robot.name!r} has no point {point!r}; expected one of {valid}")


class JointUnits(NamedTuple):
    """Units of a robot's joint variables and of its actuator outputs, one entry per joint.

    Examples
    --------
    >>> from serialdyn.model import joint_units
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> units = joint_units(ttr_robot())
    >>> units.position, units.force, units.rate(1)
    (('m', 'm', 'rad'), ('N', 'N', 'N m'), ('m/s', 'm/s', 'rad/s'))
    """

    position: tuple[str, ...]
    """``m`` for a prismatic joint, ``rad`` for a revolute one."""
    force: tuple[str, ...]
    """``N`` for a prismatic joint, ``N m`` for a revolute one."""

    def rate(self, order: int = 1) -> tuple[str, ...]:
        """Units of the joint rates (``order`` 1: m/s, rad/s) or accelerations (2: m/s^2, rad/s^2)."""
        suffix = {0: "", 1: "/s", 2: "/s^2"}[order]
        return tuple(u + suffix for u in self.position)


def joint_units(robot: Robot) -> JointUnits:
    """Units of the joint variables and of the generalised forces of ``robot``, SI.

    The one place that turns joint types into units; tables, summaries and messages read it.

    Examples
    --------
    >>> from serialdyn.robots import ttr_robot
    >>> joint_units(ttr_robot())
    JointUnits(position=('m', 'm', 'rad'), force=('N', 'N', 'N m'))
    >>> joint_units(ttr_robot()).rate(2)
    ('m/s^2', 'm/s^2', 'rad/s^2')
    """
    prismatic = [b.joint is JointType.PRISMATIC for b in robot.bodies]
    return JointUnits(tuple("m" if p else "rad" for p in prismatic), tuple("N" if p else "N m" for p in prismatic))


def _unique(robot: str, kind: str, names: list[str]) -> None:
    seen: set[str] = set()
    for name in names:
        if name in seen:
            raise ModelError(f"robot {robot!r}: two {kind}s are named {name!r}")
        seen.add(name)
