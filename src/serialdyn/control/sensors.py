"""Sensors: joint encoders and a seam sensor, with seeded noise so that a run is reproducible.

- Encoders quantise each joint position to their resolution (m or rad) and add white Gaussian
  noise; the drive's velocity estimate is the true rate plus white noise. A resolution of 0 is
  an ideal encoder.
- The seam sensor (a laser line scanner or through-arc tracking) measures the offset of the
  tracked tool point from the real seam along the seam normal and binormal (m). It samples at
  ``rate`` (Hz, a whole number of control periods), reports what it saw ``latency`` seconds
  earlier (a whole number of control periods), adds white noise, and its readings pass through a
  first-order low-pass filter of time constant ``filter`` (s) before the seam-correction loop.

All noise is drawn before the run from ``numpy.random.default_rng(seed)``, in a fixed order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Encoders:
    """Joint encoders: ``resolution`` (m or rad, 0: exact), position ``noise`` and velocity
    ``velocity_noise`` (standard deviations, m or rad and m/s or rad/s); each one number for every
    joint or one per joint.

    Examples
    --------
    >>> from serialdyn.control import Encoders
    >>> resolution, noise, velocity_noise = Encoders(resolution=1e-6, noise=(0.0, 0.0, 1e-5)).arrays(3)
    >>> resolution.tolist(), noise.tolist()  # m or rad, per joint
    ([1e-06, 1e-06, 1e-06], [0.0, 0.0, 1e-05])
    """

    resolution: float | tuple[float, ...] = 0.0
    noise: float | tuple[float, ...] = 0.0
    velocity_noise: float | tuple[float, ...] = 0.0

    def arrays(self, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        out = []
        for name in ("resolution", "noise", "velocity_noise"):
            value = np.asarray(getattr(self, name), dtype=float)
            arr = np.full(n, float(value)) if value.ndim == 0 else value
            if arr.shape != (n,) or not np.all(np.isfinite(arr)) or np.any(arr < 0):
                raise ValueError(f"encoders {name}: expected one number >= 0 or {n} (one per joint), "
                                 f"got {np.asarray(getattr(self, name)).tolist()}")
            out.append(arr)
        return tuple(out)


@dataclass(frozen=True)
class SeamSensor:
    """Seam sensor: ``rate`` (Hz), ``latency`` (s), ``noise`` (m, standard deviation on each of
    the two offsets), ``filter`` (s, time constant of the low-pass on its readings).

    Examples
    --------
    >>> from serialdyn.control import SeamSensor
    >>> SeamSensor(rate=200.0, latency=0.01).ticks(1000.0)  # every 5 ticks, 10 ticks late at 1 kHz
    (5, 10)
    """

    rate: float = 200.0
    latency: float = 0.01
    noise: float = 2e-5
    filter: float = 0.02

    def __post_init__(self) -> None:
        if not (np.isfinite(self.rate) and self.rate > 0):
            raise ValueError(f"seam sensor rate: expected a number of Hz > 0, got {self.rate!r}")
        for name in ("latency", "noise", "filter"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ValueError(f"seam sensor {name}: expected a number >= 0, got {v!r}")

    def ticks(self, control_rate: float) -> tuple[int, int]:
        """``(every, lag)``: the sensor samples every ``every`` control ticks and reports the offset of
        ``lag`` ticks before; raises when the rate does not divide the control rate."""
        every = control_rate / self.rate
        if abs(every - round(every)) > 1e-9 * every or round(every) < 1:
            raise ValueError(f"seam sensor rate {self.rate:g} Hz: expected the control rate ({control_rate:g} Hz) "
                             "divided by a whole number")
        return round(every), round(self.latency * control_rate)


@dataclass(frozen=True)
class Noise:
    """The noise of one run, drawn in advance: ``encoder`` and ``velocity`` (N, n), ``seam`` (N, 2).

    Examples
    --------
    >>> from serialdyn.control import Encoders, SeamSensor
    >>> from serialdyn.control.sensors import draw_noise
    >>> noise = draw_noise(0, 1000, Encoders(noise=1e-6), SeamSensor(noise=2e-5), 3)
    >>> noise.encoder.shape, noise.velocity.shape, noise.seam.shape
    ((1000, 3), (1000, 3), (1000, 2))
    """

    encoder: np.ndarray
    velocity: np.ndarray
    seam: np.ndarray


def draw_noise(seed: int, ticks: int, encoders: Encoders, sensor: SeamSensor, n: int) -> Noise:
    """White Gaussian noise for ``ticks`` control ticks from ``default_rng(seed)``.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.control import Encoders, SeamSensor
    >>> from serialdyn.control.sensors import draw_noise
    >>> a = draw_noise(7, 4000, Encoders(noise=1e-6), SeamSensor(noise=2e-5), 2)
    >>> b = draw_noise(7, 4000, Encoders(noise=1e-6), SeamSensor(noise=2e-5), 2)
    >>> bool(np.array_equal(a.seam, b.seam))  # one seed, one run
    True
    >>> round(float(a.seam.std() / 2e-5), 1)  # the standard deviation asked
    1.0
    >>> float(np.abs(a.velocity).max())  # no velocity noise asked
    0.0
    """
    rng = np.random.default_rng(seed)
    _, pos, vel = encoders.arrays(n)
    return Noise(rng.standard_normal((ticks, n)) * pos, rng.standard_normal((ticks, n)) * vel,
                 rng.standard_normal((ticks, 2)) * sensor.noise)
