"""Rotations, rigid transforms and mass properties shared by the description loaders.

Matrices here are *orientations* (columns: the axes of the child frame in the parent frame), the
usual convention of URDF and DH tables; the loaders transpose them into the paper's ``a_k``.
Right angles give exact 0.0 and +-1.0 entries, so that the zeros of a description stay zeros.
"""

from __future__ import annotations

import math

import numpy as np

from serialdyn.model import inertia_about_origin

HALF_PI = 0.5 * math.pi


def cos_sin_degrees(angle: float) -> tuple[float, float]:
    """``(cos, sin)`` of an angle in degrees, exact for multiples of 90."""
    quarter, rest = divmod(float(angle), 90.0)
    if rest == 0.0:
        return _QUARTER_TURNS[int(quarter) % 4]
    rad = math.radians(angle)
    return math.cos(rad), math.sin(rad)


def cos_sin_radians(angle: float) -> tuple[float, float]:
    """``(cos, sin)`` of an angle in radians; the double nearest a multiple of pi/2 is taken as it.

    ``cos(math.pi / 2)`` is 6e-17 in floating point; a description that writes pi/2 to full
    precision means a right angle, and gets exact zeros.
    """
    angle = float(angle)
    quarter = round(angle / HALF_PI)
    if abs(angle - quarter * HALF_PI) <= 4.0 * math.ulp(max(abs(angle), HALF_PI)):
        return _QUARTER_TURNS[quarter % 4]
    return math.cos(angle), math.sin(angle)


_QUARTER_TURNS = ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))


def rot_x(c: float, s: float) -> np.ndarray:
    """Orientation of a frame turned by the angle (c = cos, s = sin) about x."""
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(c: float, s: float) -> np.ndarray:
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(c: float, s: float) -> np.ndarray:
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


ROTATIONS = {"x": rot_x, "y": rot_y, "z": rot_z}


def rpy_matrix(rpy) -> np.ndarray:
    """URDF ``rpy``: fixed-axis roll about x, then pitch about y, then yaw about z:
    ``R = Rz(yaw) Ry(pitch) Rx(roll)``."""
    roll, pitch, yaw = (cos_sin_radians(a) for a in rpy)
    return rot_z(*yaw) @ rot_y(*pitch) @ rot_x(*roll)


def rpy_matrices(rpy: np.ndarray) -> np.ndarray:
    """:func:`rpy_matrix` of each row of ``rpy`` (shape (N, 3), rad), shape (N, 3, 3), with the same
    exact right angles: one array operation for the thousands of origins of a large file."""
    rpy = np.asarray(rpy, dtype=float)
    quarter = np.round(rpy / HALF_PI)
    right = np.abs(rpy - quarter * HALF_PI) <= 4.0 * np.spacing(np.maximum(np.abs(rpy), HALF_PI))
    turns = quarter.astype(np.int64) % 4 if rpy.size else np.zeros(rpy.shape, dtype=np.int64)
    c = np.where(right, np.array([1.0, 0.0, -1.0, 0.0])[turns], np.cos(rpy))
    s = np.where(right, np.array([0.0, 1.0, 0.0, -1.0])[turns], np.sin(rpy))
    (cr, cp, cy), (sr, sp, sy) = c.T, s.T
    zero, one = np.zeros_like(cr), np.ones_like(cr)
    rz = np.stack([cy, -sy, zero, sy, cy, zero, zero, zero, one], axis=-1).reshape(-1, 3, 3)
    ry = np.stack([cp, zero, sp, zero, one, zero, -sp, zero, cp], axis=-1).reshape(-1, 3, 3)
    rx = np.stack([one, zero, zero, zero, cr, -sr, zero, sr, cr], axis=-1).reshape(-1, 3, 3)
    return rz @ ry @ rx


def axis_rotation(axis: np.ndarray, c: float, s: float) -> np.ndarray:
    """Rodrigues' rotation by the angle (c, s) about the unit vector ``axis``."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


def frame_on_axis(axis: np.ndarray) -> np.ndarray:
    """A constant orientation whose z column is the unit vector ``axis``.

    Exact (entries 0 and +-1) when the axis is a coordinate axis, which is the common case; the x
    column is then the next coordinate axis, so that the frame is a cyclic relabelling.
    """
    z = np.asarray(axis, dtype=float)
    nonzero = np.flatnonzero(z)
    if nonzero.size == 1:
        i = int(nonzero[0])
        x = np.zeros(3)
        x[(i + 1) % 3] = 1.0
    else:
        helper = np.zeros(3)
        helper[int(np.argmin(np.abs(z)))] = 1.0
        x = np.cross(helper, z)
        x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


_EYE = np.eye(3)
_EYE.flags.writeable = False
_ZERO = np.zeros(3)
_ZERO.flags.writeable = False


class Transform:
    """A rigid transform ``(R, p)``: child frame orientation and origin in the parent frame."""

    __slots__ = ("p", "rotation")

    def __init__(self, rotation: np.ndarray | None = None, p: np.ndarray | None = None):
        # Shared read-only defaults: a large file has tens of thousands of plain offsets.
        self.rotation = _EYE if rotation is None else np.asarray(rotation, dtype=float)
        self.p = _ZERO if p is None else np.asarray(p, dtype=float)

    def __matmul__(self, other: Transform) -> Transform:
        return Transform(self.rotation @ other.rotation, self.p + self.rotation @ other.p)


def combine_mass(parts: list[tuple[float, np.ndarray, np.ndarray]]) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, centre of mass and inertia about the frame origin of rigidly joined parts.

    Each part is ``(mass, com, inertia_about_com)`` in one common frame (kg, m, kg m^2).
    """
    mass = float(sum(m for m, _, _ in parts))
    inertia = np.zeros((3, 3))
    first = np.zeros(3)
    for m, c, i_com in parts:
        inertia += inertia_about_origin(m, c, i_com)
        first += m * np.asarray(c, dtype=float)
    com = first / mass if mass > 0 else np.zeros(3)
    return mass, com, inertia
