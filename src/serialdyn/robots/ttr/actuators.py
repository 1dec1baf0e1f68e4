"""Actuators assumed for the TTR robot in closed loop (the paper gives none).

- ``lambda10``: a pneumatic cylinder with a proportional servo valve, as the paper's figure 1
  suggests; 80 N available (a 25 mm bore at 1.6 bar of pressure difference) and a 5 ms force
  lag (a valve and chamber bandwidth of about 30 Hz);
- ``lambda21``: an electric slide (servo motor and ball screw), 200 N, 1 ms;
- ``phi32``: the small weave motor (a gear motor), 0.5 N m, 1 ms.

The paper's weld needs at most about 0.03 N and 0.002 N m (``serialdyn ttr``): the margins are for
correcting the seam and for the disturbances of a scenario.
"""

from __future__ import annotations

import numpy as np

from serialdyn.control.plant import Actuators


def actuators() -> Actuators:
    """Force limits (N, N, N m) and time constants (s) of lambda10, lambda21, phi32."""
    return Actuators(np.array([80.0, 200.0, 0.5]), np.array([0.005, 0.001, 0.001]),
                     "TTR: pneumatic lambda10 (80 N, 5 ms lag), electric slide lambda21 (200 N, 1 ms), "
                     "small weave motor phi32 (0.5 N m, 1 ms)")
