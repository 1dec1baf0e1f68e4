"""Joint-space motions: time samples with positions, rates and accelerations."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


class MotionError(ValueError):
    """A motion that cannot be used: wrong shape, non-finite value, time not increasing.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import Motion, MotionError
    >>> try:
    ...     Motion(np.array([0.0, 0.0]), np.zeros((2, 1)), np.zeros((2, 1)), np.zeros((2, 1)))
    ... except MotionError as exc:
    ...     print(exc)
    t: time must increase strictly; t[0] = 0.0 >= t[1] = 0.0
    """


@dataclass(frozen=True)
class Motion:
    """Joint motion sampled in time.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Time in s, strictly increasing.
    q : ndarray, shape (N, n)
        Joint variables, m (prismatic) or rad (revolute).
    dq : ndarray, shape (N, n)
        Joint rates, m/s or rad/s.
    ddq : ndarray, shape (N, n)
        Joint accelerations, m/s^2 or rad/s^2.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import Motion
    >>> t = np.linspace(0.0, 1.0, 5)
    >>> q = np.column_stack([0.1 * t, t**2])
    >>> dq = np.column_stack([np.full(5, 0.1), 2 * t])
    >>> ddq = np.column_stack([np.zeros(5), np.full(5, 2.0)])
    >>> motion = Motion(t, q, dq, ddq)
    >>> motion.samples, motion.n
    (5, 2)
    >>> print(motion.slice(1, 3).q)
    [[0.025  0.0625]
     [0.05   0.25  ]]
    """

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray

    def __post_init__(self) -> None:
        t = _array("t", self.t, 1)
        if t.shape[0] < 1:
            raise MotionError("t: a motion needs at least one sample")
        if t.shape[0] > 1:
            steps = np.diff(t)
            bad = np.flatnonzero(steps <= 0)
            if bad.size:
                i = int(bad[0])
                raise MotionError(
                    f"t: time must increase strictly; t[{i}] = {float(t[i])} >= t[{i + 1}] = {float(t[i + 1])}"
                )
        object.__setattr__(self, "t", t)
        q = _array("q", self.q, 2)
        if q.shape[0] != t.shape[0]:
            raise MotionError(f"q: expected {t.shape[0]} samples (as t), got {q.shape[0]}")
        object.__setattr__(self, "q", q)
        for name in ("dq", "ddq"):
            arr = _array(name, getattr(self, name), 2)
            if arr.shape != q.shape:
                raise MotionError(f"{name}: expected shape {q.shape} (as q), got {arr.shape}")
            object.__setattr__(self, name, arr)

    @property
    def n(self) -> int:
        """Number of joints."""
        return self.q.shape[1]

    @property
    def samples(self) -> int:
        """Number of time samples N."""
        return self.t.shape[0]

    def require_joints(self, robot) -> None:
        """Refuse a motion whose joint count is not the robot's (``robot`` has ``n`` and ``name``)."""
        if self.n != robot.n:
            raise MotionError(f"motion has {self.n} joint columns, robot {robot.name!r} has {robot.n} joints")

    def slice(self, start: int, stop: int) -> Motion:
        """The samples ``start:stop`` as a motion of their own."""
        return Motion(self.t[start:stop], self.q[start:stop], self.dq[start:stop], self.ddq[start:stop])


def _array(name: str, value, ndim: int) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise MotionError(f"{name}: expected an array of numbers, got {type(value).__name__}") from exc
    if arr.ndim != ndim:
        raise MotionError(f"{name}: expected {ndim} dimension(s) with time first, got shape {arr.shape}")
    finite = np.isfinite(arr)
    if not finite.all():
        index = tuple(int(i) for i in np.argwhere(~finite)[0])
        raise MotionError(f"{name}: non-finite value {float(arr[index])} at sample {index[0]} (index {index})")
    arr.flags.writeable = False
    return arr
