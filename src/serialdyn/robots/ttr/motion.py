"""The paper's weld motion of the TTR robot: the elliptic seam of eq. (8), the inverse kinematics of
eq. (9) and the weaving law ``phi32 = phi32* (1 - cos 2 pi nu t)``, all derivatives analytic."""

from __future__ import annotations

import numpy as np

from serialdyn.motion import Motion, elliptic_seam, raised_cosine_weave
from serialdyn.robots.ttr.parameters import Span, TTRParameters

SAMPLES_PER_SECOND = 100
"""Default sampling of a weld: 801 samples over the paper's quarter ellipse (8 s)."""


def default_samples(params: TTRParameters, span: Span | str) -> int:
    """``SAMPLES_PER_SECOND`` samples per second of weld plus the end point.

    Examples
    --------
    >>> from serialdyn.robots.ttr import TTRParameters
    >>> default_samples(TTRParameters(), "quarter"), default_samples(TTRParameters(), "half")
    (801, 1601)
    """
    return round(params.T * Span(span).fraction * SAMPLES_PER_SECOND) + 1


def ttr_motion(params: TTRParameters | None = None, span: Span | str = Span.QUARTER,
               samples: int | None = None, weaving: bool = True) -> Motion:
    """Joint motion along the paper's seam: eq. (8) with erratum 1, inverse kinematics eq. (9).

    ``lambda10 = x30``, ``lambda21 = y30 - l2``; the electrode weaves with
    ``phi32 = phi32* (1 - cos 2 pi nu t)``, or stays at 0 when ``weaving`` is False (the paper's
    automatic welding). Time runs evenly from 0 to ``T/4`` (quarter) or ``T/2`` (half), both ends
    included; every derivative is analytic.

    Examples
    --------
    >>> motion = ttr_motion(samples=5)
    >>> motion.t
    array([0., 2., 4., 6., 8.])
    >>> motion.q.shape, motion.q[-1].round(4)
    ((5, 3), array([0.1, 0.2, 0. ]))
    """
    p = params or TTRParameters()
    span = Span(span)
    n = default_samples(p, span) if samples is None else samples
    if not isinstance(n, int) or n < 1:
        raise ValueError(f"samples: expected a whole number >= 1, got {samples!r}")
    return ttr_motion_at(p, np.linspace(0.0, p.T * span.fraction, n), weaving)


def ttr_motion_at(params: TTRParameters, t: np.ndarray, weaving: bool = True) -> Motion:
    """The joint motion of :func:`ttr_motion` at the given times ``t`` (s, shape (N,), increasing):
    seam eq. (8), inverse kinematics eq. (9), weaving ``phi32* (1 - cos 2 pi nu t)``.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.robots.ttr import TTRParameters
    >>> motion = ttr_motion_at(TTRParameters(), np.array([0.0, 4.0]))
    >>> motion.q.round(4)  # m, m, rad at t = 0 and 4 s
    array([[0.    , 0.    , 0.    ],
           [0.0707, 0.0586, 0.    ]])
    """
    p = params
    o3 = elliptic_seam(t, p.r, p.T, p.l1, p.l2)
    weave = raised_cosine_weave(t, p.phi_star if weaving else 0.0, p.nu)
    q = np.column_stack([o3.position[:, 0], o3.position[:, 1] - p.l2, weave.value])
    dq = np.column_stack([o3.velocity[:, 0], o3.velocity[:, 1], weave.rate])
    ddq = np.column_stack([o3.acceleration[:, 0], o3.acceleration[:, 1], weave.acceleration])
    return Motion(t, q, dq, ddq)
