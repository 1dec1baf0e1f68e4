"""The seed paper's weld motion: the elliptic seam of eq. (8) and the weaving law of the electrode.

Both are given with their analytic first and second time derivatives.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PointPath:
    """A point moving in T0.

    Attributes
    ----------
    position, velocity, acceleration : ndarray, shape (N, 3)
        In m, m/s and m/s^2, coordinates in T0.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import elliptic_seam
    >>> path = elliptic_seam(np.array([0.0, 8.0]), r=0.1, period=32.0, l1=1.0, l2=0.1)
    >>> path.position.shape, path.velocity.shape, path.acceleration.shape
    ((2, 3), (2, 3), (2, 3))
    """

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


@dataclass(frozen=True)
class ScalarLaw:
    """A scalar function of time with its derivatives, each of shape (N,).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import ScalarLaw
    >>> t = np.linspace(0.0, 1.0, 3)
    >>> law = ScalarLaw(t**2, 2 * t, np.full(3, 2.0))
    >>> print(law.value, law.rate)
    [0.   0.25 1.  ] [0. 1. 2.]
    """

    value: np.ndarray
    rate: np.ndarray
    acceleration: np.ndarray


def elliptic_seam(t: np.ndarray, r: float, period: float, l1: float, l2: float) -> PointPath:
    """Path of the joint centre O_3 along the seam, eq. (8) of the seed paper.

    .. math::
        x_{30} = r \\sin(2\\pi t / T),\\quad y_{30} = l_2 + 2r(1 - \\cos(2\\pi t / T)),\\quad z_{30} = l_1

    The printed eq. (8) has lost the ``t`` in ``cos(2 pi t / T)`` (erratum 1). The ellipse has
    semi-axes r along x0 and 2r along y0; a half ellipse takes ``T / 2``.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Time in s.
    r : float
        Semi-axis along x0, m.
    period : float
        T, the time of a full ellipse, s.
    l1, l2 : float
        Height of O_3 and length O_2 O_3, m.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import elliptic_seam
    >>> path = elliptic_seam(np.array([0.0, 8.0]), r=0.1, period=32.0, l1=1.0, l2=0.1)
    >>> print(np.round(path.position, 6))  # O3 at t = 0 and at the end of the quarter ellipse, m
    [[0.  0.1 1. ]
     [0.1 0.3 1. ]]
    >>> print(np.round(path.velocity[0], 6))  # m/s
    [0.019635 0.       0.      ]
    """
    t = np.asarray(t, dtype=float)
    w = 2.0 * np.pi / period
    s, c = np.sin(w * t), np.cos(w * t)
    n = t.shape[0]
    position = np.column_stack([r * s, l2 + 2.0 * r * (1.0 - c), np.full(n, float(l1))])
    velocity = np.column_stack([r * w * c, 2.0 * r * w * s, np.zeros(n)])
    acceleration = np.column_stack([-r * w * w * s, 2.0 * r * w * w * c, np.zeros(n)])
    return PointPath(position, velocity, acceleration)


def raised_cosine_weave(t: np.ndarray, amplitude: float, frequency: float) -> ScalarLaw:
    """The paper's weaving law ``phi32 = phi32* (1 - cos 2 pi nu t)`` (section 1).

    Parameters
    ----------
    t : ndarray, shape (N,)
        Time in s.
    amplitude : float
        phi32*, rad; the swing goes from 0 to ``2 phi32*``.
    frequency : float
        nu, in 1/s.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.motion import raised_cosine_weave
    >>> weave = raised_cosine_weave(np.array([0.0, 0.5, 1.0]), amplitude=0.02, frequency=0.5)
    >>> print(np.round(weave.value, 6))  # phi32, rad: from 0 up to 2 phi32*
    [0.   0.02 0.04]
    >>> round(float(weave.acceleration[0]), 6)  # phi32* (2 pi nu)^2, rad/s^2
    0.197392
    """
    t = np.asarray(t, dtype=float)
    w = 2.0 * np.pi * frequency
    c, s = np.cos(w * t), np.sin(w * t)
    return ScalarLaw(amplitude * (1.0 - c), amplitude * w * s, amplitude * w * w * c)
