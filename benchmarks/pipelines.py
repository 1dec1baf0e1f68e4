"""The TTR case from time samples to actuator forces, whole or in chunks.

``stream`` never holds more than a few chunks of motion at once: time samples, joint motion,
kinematics and forces are made chunk by chunk (chunks shared among threads) and only the forces
(N, 3) are kept. ``whole`` makes each stage for all samples before the next. Both give the same
forces bit for bit: every stage is element-wise in the samples.
"""

from __future__ import annotations

import hashlib

import numpy as np

from benchmarks.models import time_grid
from serialdyn.dynamics import virtual_powers
from serialdyn.model import Robot
from serialdyn.parallel import run_chunks
from serialdyn.robots.ttr import TTRParameters, ttr_motion_at

STREAM_CHUNK = 16384
"""Samples of time per chunk of the stream; each is evaluated in ``virtual_powers``'s own chunks."""


def stream(params: TTRParameters, robot: Robot, samples: int, step: float, chunk: int = STREAM_CHUNK,
           threads: int = 1) -> np.ndarray:
    """Forces (N, 3) at ``t_i = i * step`` for ``i < samples``, chunk by chunk."""
    out = np.empty((samples, robot.n))

    def work(start: int) -> None:
        stop = min(start + chunk, samples)
        motion = ttr_motion_at(params, time_grid(start, stop, step))
        out[start:stop] = virtual_powers(robot, motion, threads=1).Q

    run_chunks(work, range(0, samples, chunk), threads)
    return out


def whole(params: TTRParameters, robot: Robot, samples: int, step: float) -> np.ndarray:
    """The same forces with every stage over all samples at once (one chunk of N samples)."""
    motion = ttr_motion_at(params, time_grid(0, samples, step))
    return virtual_powers(robot, motion, chunk=samples, threads=1).Q


def digest(forces: np.ndarray) -> str:
    """SHA-256 of the forces' bytes: equal digests mean equal results bit for bit."""
    return hashlib.sha256(np.ascontiguousarray(forces).tobytes()).hexdigest()
