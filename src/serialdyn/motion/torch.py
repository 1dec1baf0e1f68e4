"""Torch frames along a seam: the seam frame from its tangent and the surface normal, and the torch
set in it by its work angle, travel angle and rotation about its axis, with exact rates.

The *seam frame* at arc length ``s`` has ``x`` the seam's unit tangent, ``z`` the surface normal
``n(s)`` made perpendicular to ``x`` (``z = (n - (n.x) x) / |...|``) and ``y = z cross x`` (across
the seam, to the left of the travel). The *torch frame* (columns: its axes in T0, the orientation of
the body that carries the torch tip) is

.. math::
    R = [x\\ y\\ z]\\; R_x(\\alpha)\\, R_y(-\\tau)\\, F\\, R_z(\\gamma),\\qquad F = \\mathrm{diag}(1, -1, -1),

so that at zero angles the torch's ``z`` axis points into the work (``-z``) and its ``x`` axis
along the travel. The torch axis (from its tip up the torch) is then
``a = (-sin tau, -sin alpha cos tau, cos alpha cos tau)`` in the seam frame:

- the *work angle* ``alpha`` tilts the torch across the seam, in the plane normal to the seam,
  away from the normal (positive towards ``-y``, the right of the travel);
- the *travel angle* ``tau`` tilts it along the seam: ``tau > 0`` leans the torch back so that it
  points forward along the travel (push), ``tau < 0`` drags it (pull); ``asin(a . x) = -tau``;
- ``gamma`` turns the torch about its own axis.

Each angle is a :class:`AngleLaw` of arc length, constant or blended between given values by the
quintic step ``10x^3 - 15x^4 + 6x^5``, so that it is twice continuously differentiable along the
seam: with a time law that is (quintic or cubic ramps), the torch's angular acceleration is
continuous in time.

Rates follow by the chain rule, nothing is differentiated numerically: with ``R_s = dR/ds``, the
angular velocity is ``omega = vee(R_s R^T) ds/dt`` and the angular acceleration
``epsilon = vee(R_ss R^T) (ds/dt)^2 + vee(R_s R^T) d2s/dt2`` (the antisymmetric part of
``R_ss R^T``; ``R_s R_s^T`` is symmetric), all in T0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import pairwise

import numpy as np

from serialdyn.motion.paper import ScalarLaw
from serialdyn.motion.seams import ChainSeam, Seam, Side, SplineSeam, locate, unit_derivatives


class TorchError(ValueError):
    """A torch or surface normal that cannot be used; the message says which value and what was expected.

    Examples
    --------
    >>> from serialdyn.motion.torch import AngleLaw, TorchError
    >>> try:
    ...     AngleLaw((0.1, 0.0), (0.0, 0.2))
    ... except TorchError as exc:
    ...     print(exc)
    angle law: the arc lengths must increase, got [0.1, 0.0]
    """


def _quintic(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return (x**3 * (10.0 - 15.0 * x + 6.0 * x**2), 30.0 * x**2 * (1.0 - x) ** 2,
            60.0 * x * (1.0 - x) * (1.0 - 2.0 * x))


@dataclass(frozen=True)
class AngleLaw:
    """An angle along the seam (rad): ``values[k]`` at arc length ``s[k]`` (m), blended between
    consecutive ones by the quintic step (zero slope and curvature at both ends of each blend), held
    before the first and after the last. One value: a constant.

    Examples
    --------
    >>> law = AngleLaw((0.0, 0.1), (0.2, 0.4))
    >>> [round(float(v), 12) for v in law.evaluate(np.array([0.0, 0.05, 0.2]))[0]]
    [0.2, 0.3, 0.4]
    """

    s: tuple[float, ...] = (0.0,)
    values: tuple[float, ...] = (0.0,)

    def __post_init__(self) -> None:
        s = tuple(float(x) for x in self.s)
        v = tuple(float(x) for x in self.values)
        if len(s) != len(v) or not s:
            raise TorchError(f"angle law: expected as many arc lengths as values, got {len(s)} and {len(v)}")
        if not all(math.isfinite(x) for x in (*s, *v)):
            raise TorchError("angle law: expected finite arc lengths (m) and angles (rad)")
        if any(b <= a for a, b in pairwise(s)):
            raise TorchError(f"angle law: the arc lengths must increase, got {list(s)}")
        object.__setattr__(self, "s", s)
        object.__setattr__(self, "values", v)

    @classmethod
    def constant(cls, value: float) -> AngleLaw:
        return cls((0.0,), (float(value),))

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Arc lengths where a blend starts or ends (m)."""
        return self.s if len(self.s) > 1 else ()

    def evaluate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The angle and its first two derivatives by arc length (rad, rad/m, rad/m^2), each (N,)."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        a = np.full_like(s, self.values[0])
        a1, a2 = np.zeros_like(s), np.zeros_like(s)
        for k in range(len(self.s) - 1):
            s0, s1 = self.s[k], self.s[k + 1]
            v0, v1 = self.values[k], self.values[k + 1]
            inside = (s > s0) & (s <= s1)
            beyond = s > s1
            x = (s[inside] - s0) / (s1 - s0)
            h, h1, h2 = _quintic(x)
            a[inside] = v0 + (v1 - v0) * h
            a1[inside] = (v1 - v0) * h1 / (s1 - s0)
            a2[inside] = (v1 - v0) * h2 / (s1 - s0) ** 2
            a[beyond] = v1
        return a, a1, a2


class SurfaceNormal:
    """The surface normal along a seam: :meth:`at` gives ``n(s)`` and its derivatives by arc length,
    each (N, 3); ``n`` need be neither unit nor perpendicular to the seam.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import LineSeam
    >>> from serialdyn.motion.torch import ConstantNormal, SurfaceNormal
    >>> normal = ConstantNormal([0, 0, 2.0])
    >>> isinstance(normal, SurfaceNormal)
    True
    >>> n, n_s, n_ss = normal.at(LineSeam([0, 0, 0], [0.1, 0, 0]), np.array([0.0, 0.05]))
    >>> print(n)
    [[0. 0. 1.]
     [0. 0. 1.]]
    """

    def at(self, seam: Seam, s: np.ndarray, side: Side = "right") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        raise NotImplementedError


def _unit3(value, what: str) -> np.ndarray:
    try:
        v = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise TorchError(f"{what}: expected 3 numbers (a direction in T0), got {value!r}") from None
    if v.shape != (3,) or not np.all(np.isfinite(v)) or not np.linalg.norm(v) > 0:
        raise TorchError(f"{what}: expected 3 finite numbers, not all zero (a direction in T0), got {value!r}")
    return v / np.linalg.norm(v)


@dataclass(frozen=True)
class ConstantNormal(SurfaceNormal):
    """One normal for the whole seam (a flat plate, or the bisector of a fillet's two plates).

    Examples
    --------
    >>> from serialdyn.motion.torch import ConstantNormal
    >>> print(ConstantNormal([0, 1, 1]).normal.round(6))  # made unit: a fillet's bisector
    [0.       0.707107 0.707107]
    """

    normal: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))

    def __post_init__(self) -> None:
        object.__setattr__(self, "normal", _unit3(self.normal, "surface normal"))

    def at(self, seam, s, side="right"):
        n = np.atleast_1d(np.asarray(s, dtype=float)).shape[0]
        zero = np.zeros((n, 3))
        return np.tile(self.normal, (n, 1)), zero, zero.copy()


@dataclass(frozen=True)
class SegmentNormals(SurfaceNormal):
    """One normal per segment of a :class:`~serialdyn.motion.seams.ChainSeam` (where two segments
    with different normals meet, the torch turns at once: the orientation steps).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import rounded_polyline
    >>> from serialdyn.motion.torch import SegmentNormals
    >>> seam = rounded_polyline([[0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0]], radius=0.0)
    >>> normals = SegmentNormals(([0, 0, 1], [1, 0, 1]))
    >>> print(normals.at(seam, np.array([0.05, 0.15]))[0].round(6))
    [[0.       0.       1.      ]
     [0.707107 0.       0.707107]]
    """

    normals: tuple[np.ndarray, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "normals", tuple(_unit3(n, f"segment {i + 1} normal")
                                                  for i, n in enumerate(self.normals)))

    def at(self, seam, s, side="right"):
        if not isinstance(seam, ChainSeam) or len(seam.segments) != len(self.normals):
            raise TorchError(f"segment normals: expected a chain of {len(self.normals)} segments, got a {seam.kind}")
        s = np.atleast_1d(np.asarray(s, dtype=float))
        k = locate(seam.offsets, s, side)
        zero = np.zeros((s.shape[0], 3))
        return np.array(self.normals)[k], zero, zero.copy()


@dataclass(frozen=True)
class PointNormals(SurfaceNormal):
    """Normals given at the points of a :class:`~serialdyn.motion.seams.SplineSeam`, interpolated by
    a cubic spline in the same chord-length parameter (not-a-knot), so that the normal is twice
    continuously differentiable along the seam, as the seam is.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import SplineSeam
    >>> from serialdyn.motion.torch import PointNormals
    >>> seam = SplineSeam([[0, 0, 0], [0.1, 0.02, 0], [0.2, 0, 0]])
    >>> normals = PointNormals([[0, 0, 1], [0, 0, 1], [0, 0, 1]])
    >>> print(normals.at(seam, np.array([0.0, 0.1]))[0].round(6) + 0.0)
    [[0. 0. 1.]
     [0. 0. 1.]]
    """

    normals: np.ndarray

    def __post_init__(self) -> None:
        arr = np.array(self.normals, dtype=float)
        if arr.ndim != 2 or arr.shape[1] != 3 or not np.all(np.isfinite(arr)):
            raise TorchError(f"normals: expected one direction [x, y, z] per point, got shape {arr.shape}")
        norms = np.linalg.norm(arr, axis=1)
        if not np.all(norms > 0):
            raise TorchError(f"normals: normal {int(np.argmin(norms)) + 1} is zero; expected directions")
        object.__setattr__(self, "normals", arr / norms[:, None])

    def at(self, seam, s, side="right"):
        if not isinstance(seam, SplineSeam) or seam.points.shape[0] != self.normals.shape[0]:
            raise TorchError(f"normals: expected one normal per point of a spline seam "
                             f"({self.normals.shape[0]} given, the seam is a {seam.kind})")
        from scipy.interpolate import CubicSpline

        spline = CubicSpline(seam.knots, self.normals)
        u = seam.parameter_of(s)
        _, p1, p2, _ = seam.native(u, side)
        su = np.linalg.norm(p1, axis=1)
        suu = np.einsum("ij,ij->i", p1 / su[:, None], p2)
        n, nu, nuu = spline(u), spline(u, 1), spline(u, 2)
        ns = nu / su[:, None]
        return n, ns, (nuu - ns * suu[:, None]) / (su**2)[:, None]


@dataclass(frozen=True)
class Torch:
    """How the torch is held relative to the seam.

    Attributes
    ----------
    work, travel, rotation : AngleLaw
        Work angle ``alpha``, travel angle ``tau`` (push > 0) and rotation ``gamma`` about the torch
        axis, rad, along the seam.
    normal : SurfaceNormal
        The surface normal that, with the tangent, sets the seam frame.
    free_rotation : bool
        A 5-axis task: the rotation about the torch axis is left to the inverse kinematics, which uses
        it to keep away from joint limits and singular poses (``rotation`` is then where it starts).
    bend : float
        Angle of a bent (swan-neck) torch, rad: its axis is the flange body's z axis turned by ``bend``
        about the body's x axis, so the body's orientation is the torch frame's times ``R_x(bend)^T``
        (:attr:`body_rotation`). 0: a straight torch along the flange's axis.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion.torch import AngleLaw, Torch
    >>> torch = Torch(work=AngleLaw.constant(np.radians(45)), travel=AngleLaw.constant(np.radians(10)))
    >>> torch.describe()
    'work angle 45 deg, travel angle 10 deg (push > 0), rotation about the torch axis 0 deg'
    >>> print(Torch(bend=np.radians(22)).axis_in_body.round(6))
    [ 0.       -0.374607  0.927184]
    """

    work: AngleLaw = field(default_factory=AngleLaw)
    travel: AngleLaw = field(default_factory=AngleLaw)
    rotation: AngleLaw = field(default_factory=AngleLaw)
    normal: SurfaceNormal = field(default_factory=ConstantNormal)
    free_rotation: bool = False
    bend: float = 0.0

    @property
    def body_rotation(self) -> np.ndarray:
        """``R_x(bend)``: the torch frame in the frame of the body that carries it (3, 3)."""
        c, s = math.cos(self.bend), math.sin(self.bend)
        return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])

    @property
    def axis_in_body(self) -> np.ndarray:
        """The torch axis pointing into the work, in the body's frame (3,)."""
        return self.body_rotation[:, 2]

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Arc lengths where an angle's blend starts or ends, m."""
        return tuple(sorted({*self.work.breakpoints, *self.travel.breakpoints, *self.rotation.breakpoints}))

    def describe(self) -> str:
        def angle(law: AngleLaw) -> str:
            if len(law.values) == 1:
                return f"{math.degrees(law.values[0]):.4g} deg"
            return " -> ".join(f"{math.degrees(v):.4g} deg at {s:.4g} m" for s, v in zip(law.s, law.values,
                                                                                        strict=True))
        text = (f"work angle {angle(self.work)}, travel angle {angle(self.travel)} (push > 0), rotation about "
                f"the torch axis {angle(self.rotation)}")
        if self.bend:
            text += f"; torch bent by {math.degrees(self.bend):.4g} deg from the flange axis"
        return text + ("; the rotation about the torch axis is free (5-axis task)" if self.free_rotation else "")


@dataclass(frozen=True)
class TorchFrames:
    """Torch frames at N instants.

    Attributes
    ----------
    rotation : ndarray, shape (N, 3, 3)
        Columns: the torch frame's x, y, z axes in T0 (its z axis points into the work).
    angular_velocity, angular_acceleration : ndarray, shape (N, 3)
        ``omega`` (rad/s) and ``epsilon`` (rad/s^2) of the torch frame, in T0.
    seam_frame : ndarray, shape (N, 3, 3)
        Columns: the seam frame's x (tangent), y (across), z (surface normal) in T0.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import LineSeam, ScalarLaw
    >>> from serialdyn.motion.torch import Torch, torch_frames
    >>> seam = LineSeam([0, 0, 0], [0.1, 0, 0])
    >>> travel = ScalarLaw(np.array([0.0, 0.05]), np.full(2, 0.01), np.zeros(2))
    >>> frames = torch_frames(seam, travel, Torch())
    >>> frames.rotation.shape, frames.angular_velocity.shape, frames.seam_frame.shape
    ((2, 3, 3), (2, 3), (2, 3, 3))
    """

    rotation: np.ndarray
    angular_velocity: np.ndarray
    angular_acceleration: np.ndarray
    seam_frame: np.ndarray


def _axis_rotation(axis: int, angle: tuple[np.ndarray, np.ndarray, np.ndarray], sign: float = 1.0):
    """``R_axis(sign * a(s))`` and its first two derivatives by s, each (N, 3, 3) (active rotations)."""
    a, a1, a2 = (sign * x for x in angle)
    n = a.shape[0]
    c, s = np.cos(a), np.sin(a)
    i, j = (axis + 1) % 3, (axis + 2) % 3
    r = np.zeros((n, 3, 3))
    r[:, axis, axis] = 1.0
    r[:, i, i], r[:, i, j], r[:, j, i], r[:, j, j] = c, -s, s, c
    k = np.zeros((3, 3))
    k[j, i], k[i, j] = 1.0, -1.0
    rk = r @ k
    return r, rk * a1[:, None, None], (rk @ k) * (a1**2)[:, None, None] + rk * a2[:, None, None]


def _product(factors) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A product of matrices with their first two derivatives (each (N, 3, 3)), and its own."""
    p, p1, p2 = factors[0]
    for f, f1, f2 in factors[1:]:
        p, p1, p2 = p @ f, p1 @ f + p @ f1, p2 @ f + 2.0 * p1 @ f1 + p @ f2
    return p, p1, p2


def _vee(m: np.ndarray) -> np.ndarray:
    """The vector of the antisymmetric part of matrices (N, 3, 3)."""
    return 0.5 * np.stack([m[:, 2, 1] - m[:, 1, 2], m[:, 0, 2] - m[:, 2, 0], m[:, 1, 0] - m[:, 0, 1]], axis=-1)


def seam_frames(seam: Seam, normal: SurfaceNormal, s: np.ndarray, side: Side = "right"):
    """The seam frame ``[x y z]`` at arc lengths ``s`` and its first two derivatives by s, each (N, 3, 3).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import ArcSeam
    >>> from serialdyn.motion.torch import ConstantNormal, seam_frames
    >>> arc = ArcSeam([0, 0, 0], [0.1, 0, 0], [0, 0, 1], np.pi / 2)
    >>> frame, frame_s, frame_ss = seam_frames(arc, ConstantNormal(), np.array([0.0]))
    >>> print(frame[0].round(6) + 0.0)  # columns: tangent, across (to the left), normal
    [[ 0. -1.  0.]
     [ 1.  0.  0.]
     [ 0.  0.  1.]]
    """
    g = seam.at_arc_length(s, side)
    x, x1, x2 = g.tangent, g.curvature, g.d3
    n, n1, n2 = normal.at(seam, g.s, side)

    def dot(a, b):
        return np.einsum("ij,ij->i", a, b)[:, None]

    d, d1 = dot(n, x), dot(n1, x) + dot(n, x1)
    d2 = dot(n2, x) + 2.0 * dot(n1, x1) + dot(n, x2)
    c = n - d * x
    if np.any(np.linalg.norm(c, axis=1) <= 1e-9):
        i = int(np.argmax(np.linalg.norm(c, axis=1) <= 1e-9))
        raise TorchError(f"at s = {g.s[i]:.6g} m the surface normal runs along the seam; expected a normal "
                         f"across the seam")
    z, z1, z2 = unit_derivatives(c, n1 - d1 * x - d * x1, n2 - d2 * x - 2.0 * d1 * x1 - d * x2)
    y, y1 = np.cross(z, x), np.cross(z1, x) + np.cross(z, x1)
    y2 = np.cross(z2, x) + 2.0 * np.cross(z1, x1) + np.cross(z, x2)
    return (np.stack([x, y, z], axis=-1), np.stack([x1, y1, z1], axis=-1), np.stack([x2, y2, z2], axis=-1))


FLIP = np.diag([1.0, -1.0, -1.0])
"""The torch frame at zero angles in the seam frame: x along the travel, z into the work."""


def torch_frames(seam: Seam, travel: ScalarLaw, torch: Torch, side: Side = "right",
                 rotation: AngleLaw | None = None) -> TorchFrames:
    """Torch frames where the law puts the torch: ``travel`` is the arc length ``s(t)`` (m) with its
    rates. ``rotation`` replaces the torch's rotation law (the 5-axis solver's choice).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import ArcSeam, ScalarLaw
    >>> from serialdyn.motion.torch import Torch, torch_frames
    >>> arc = ArcSeam([0, 0, 0], [0.1, 0, 0], [0, 0, 1], np.pi / 2)
    >>> travel = ScalarLaw(np.array([0.0]), np.array([0.01]), np.array([0.0]))  # 10 mm/s
    >>> frames = torch_frames(arc, travel, Torch())
    >>> print(frames.rotation[0][:, 2].round(6) + 0.0)  # the torch axis points into the work
    [ 0.  0. -1.]
    >>> print(frames.angular_velocity[0].round(6) + 0.0)  # v / R about z0, rad/s
    [0.  0.  0.1]
    """
    s = travel.value
    frame, frame1, frame2 = seam_frames(seam, torch.normal, s, side)
    n = s.shape[0]
    flip = (np.broadcast_to(FLIP, (n, 3, 3)), np.zeros((n, 3, 3)), np.zeros((n, 3, 3)))
    r, r1, r2 = _product([(frame, frame1, frame2), _axis_rotation(0, torch.work.evaluate(s)),
                          _axis_rotation(1, torch.travel.evaluate(s), -1.0), flip,
                          _axis_rotation(2, (rotation or torch.rotation).evaluate(s))])
    rt = np.swapaxes(r, 1, 2)
    w_s, w_ss = _vee(r1 @ rt), _vee(r2 @ rt)
    v, a = travel.rate[:, None], travel.acceleration[:, None]
    return TorchFrames(r, w_s * v, w_ss * v**2 + w_s * a, frame)


def torch_angles(rotation: np.ndarray, seam_frame: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Work angle, travel angle (push > 0) and rotation about the axis (rad, each (N,)) of torch frames
    ``rotation`` (N, 3, 3) in seam frames ``seam_frame`` (N, 3, 3): the inverse of :func:`torch_frames`.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import LineSeam, ScalarLaw
    >>> from serialdyn.motion.torch import AngleLaw, Torch, torch_angles, torch_frames
    >>> torch = Torch(work=AngleLaw.constant(0.3), travel=AngleLaw.constant(-0.1), rotation=AngleLaw.constant(0.2))
    >>> travel = ScalarLaw(np.array([0.02]), np.array([0.01]), np.array([0.0]))
    >>> frames = torch_frames(LineSeam([0, 0, 0], [0.1, 0, 0]), travel, torch)
    >>> [round(float(a[0]), 9) for a in torch_angles(frames.rotation, frames.seam_frame)]
    [0.3, -0.1, 0.2]
    """
    # F Rz(g) = Rz(-g) F (F turns by pi about x), so S^T R F = Rx(a) Ry(-t) Rz(-g), whose last column is
    # (-sin t, -sin a cos t, cos a cos t) and first row (cos t cos g, cos t sin g, -sin t).
    k = np.swapaxes(seam_frame, 1, 2) @ rotation @ FLIP
    tau = -np.arcsin(np.clip(k[:, 0, 2], -1.0, 1.0))
    alpha = np.arctan2(-k[:, 1, 2], k[:, 2, 2])
    gamma = -np.arctan2(-k[:, 0, 1], k[:, 0, 0])
    return alpha, tau, gamma




TORCH_KEYS = ("work_angle", "travel_angle", "rotation", "normal", "normals", "free_rotation", "bend")


def _angle_law(t, key: str, what: str) -> AngleLaw:
    if not t.has(key):
        return AngleLaw()
    value = t.get(key)
    if isinstance(value, bool):
        raise t.error(key, f"expected {what}: an angle in rad or a list of [s, angle] pairs, got {value!r}")
    if isinstance(value, (int, float)):
        return AngleLaw.constant(t.number(key, what))
    if (not isinstance(value, list) or not value
            or not all(isinstance(p, list) and len(p) == 2 and all(isinstance(x, (int, float))
                                                                   and not isinstance(x, bool) for x in p)
                       for p in value)):
        raise t.error(key, f"expected {what}: an angle in rad or a list of [s (m), angle (rad)] pairs, got {value!r}")
    try:
        return AngleLaw(tuple(p[0] for p in value), tuple(p[1] for p in value))
    except TorchError as exc:
        raise t.error(key, str(exc)) from None


def torch_from_table(t, seam: Seam, default_normal) -> Torch:
    """A :class:`Torch` from a seam file's ``[torch]`` table ``t`` (a table of
    :mod:`serialdyn.motion.seamfile`, whose errors name the file and the line); ``default_normal``
    is the surface normal when none is given (the opposite of the tool axis).

    Examples
    --------
    >>> from serialdyn.io import parse_toml
    >>> from serialdyn.motion import LineSeam
    >>> from serialdyn.motion.torch import torch_from_table
    >>> table = parse_toml("[torch]\\nwork_angle = 0.785398\\nfree_rotation = true").root.subtable("torch")
    >>> torch = torch_from_table(table, LineSeam([0, 0, 0], [0.1, 0, 0]), [0, 0, 1])
    >>> torch.free_rotation, round(torch.work.values[0], 6), torch.travel.values
    (True, 0.785398, (0.0,))
    """
    t.check_keys(TORCH_KEYS)
    free = t.get("free_rotation", default=False)
    if not isinstance(free, bool):
        raise t.error("free_rotation", f"expected true or false, got {free!r}")
    if t.has("normal") and t.has("normals"):
        raise t.error("normals", "give either one normal for the seam or normals (per point or segment), not both")
    try:
        if t.has("normals"):
            value = t.get("normals")
            if isinstance(seam, SplineSeam):
                normal = PointNormals(np.array(t.points("normals", seam.points.shape[0])))
                if normal.normals.shape[0] != seam.points.shape[0]:
                    raise t.error("normals", f"expected one normal per point of the spline "
                                             f"({seam.points.shape[0]}), got {normal.normals.shape[0]}")
            elif isinstance(seam, ChainSeam):
                if not isinstance(value, list) or len(value) != len(seam.segments):
                    raise t.error("normals", f"expected one normal per segment of the chain ({len(seam.segments)}), "
                                             f"got {value!r}")
                normal = SegmentNormals(tuple(t.points("normals", len(seam.segments))))
            else:
                raise t.error("normals", f"normals go with a spline (one per point) or a chain (one per segment); "
                                         f"the seam is a {seam.kind}: give one normal")
        else:
            normal = ConstantNormal(t.vec3("normal", "3 numbers: the surface normal in T0")
                                    if t.has("normal") else default_normal)
    except TorchError as exc:
        raise t.error("normals" if t.has("normals") else "normal", str(exc)) from None
    bend = t.number("bend", "the bend of the torch from the flange axis, rad", default=0.0)
    return Torch(_angle_law(t, "work_angle", "the work angle"), _angle_law(t, "travel_angle", "the travel angle"),
                 _angle_law(t, "rotation", "the rotation about the torch axis"), normal, free, bend)


__all__ = [
    "AngleLaw", "ConstantNormal", "PointNormals", "SegmentNormals", "SurfaceNormal", "Torch", "TorchError",
    "TorchFrames", "seam_frames", "torch_angles", "torch_frames", "torch_from_table",
]
