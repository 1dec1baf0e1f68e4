"""The TTR robot's forces as one generated kernel of time (no SymPy when it is cached)."""

from __future__ import annotations

import dataclasses

from serialdyn.robots.ttr.model import ttr_robot
from serialdyn.robots.ttr.parameters import TTRParameters


def ttr_time_kernel(params: TTRParameters | None = None, weaving: bool = True, directory=None):
    """The TTR robot's forces as one closed form of time: the seam of eq. (8)-(9), the weaving
    law and eq. (20)-(21) fused, compiled by :func:`serialdyn.codegen.motion_law_kernel`.
    ``kernel(t) -> [f10, f21, m32]``, shape (N, 3), N and N m; ``directory`` is the kernel cache.

    The cache key is made of the parameters' values, so a cached kernel loads without SymPy.
    """
    from serialdyn.codegen import motion_law_kernel

    p = params or TTRParameters()

    def law():
        from serialdyn.robots.ttr.symbolic import ttr_motion_law

        return ttr_motion_law(p, symbols="none", weaving=weaving)

    return motion_law_kernel("ttr-t" if weaving else "ttr-t-noweave", ttr_robot(p), law,
                             {"ttr-motion": dataclasses.asdict(p), "weaving": weaving}, directory)
