"""The TTR case from time samples to actuator forces, through the library's stream or whole.

``stream`` is :func:`serialdyn.streaming.stream_inverse_dynamics` on the grid ``t_i = i * step``:
time samples, joint motion, kinematics and forces chunk by chunk (chunks shared among threads),
only the time samples and the forces held whole. ``whole`` makes each stage for all samples
before the next. Both give the same forces bit for bit: every stage is element-wise in the samples.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import re
from pathlib import Path

import numpy as np

from benchmarks.models import time_grid
from serialdyn.dynamics import virtual_powers
from serialdyn.model import Robot
from serialdyn.robots.ttr import TTRParameters, ttr_motion_at
from serialdyn.streaming import STREAM_CHUNK, stream_inverse_dynamics

README = Path(__file__).resolve().parents[1] / "README.md"


def stream(params: TTRParameters, robot: Robot, samples: int, step: float, chunk: int = STREAM_CHUNK,
           threads: int | None = None, method: str = "virtual-powers") -> np.ndarray:
    """Forces (N, 3) at ``t_i = i * step`` for ``i < samples``, chunk by chunk."""
    forces = stream_inverse_dynamics(robot, lambda t: ttr_motion_at(params, t), time_grid(0, samples, step),
                                     method, chunk=chunk, threads=threads)
    return forces.Q


def whole(params: TTRParameters, robot: Robot, samples: int, step: float) -> np.ndarray:
    """The same forces with every stage over all samples at once (one chunk of N samples)."""
    motion = ttr_motion_at(params, time_grid(0, samples, step))
    return virtual_powers(robot, motion, chunk=samples, threads=1).Q


def digest(forces: np.ndarray) -> str:
    """SHA-256 of the forces' bytes: equal digests mean equal results bit for bit."""
    return hashlib.sha256(np.ascontiguousarray(forces).tobytes()).hexdigest()


SNIPPET_SAMPLES = "10_000_000"
"""The sample count written in the README's long-motion snippet, replaced by the case's N."""


def readme_snippet(samples: int) -> str:
    """The README's "Long motions" Python block with ``samples`` samples instead of its own."""
    match = re.search(r"### Long motions.*?```python\n(.*?)```", README.read_text(), re.S)
    if match is None or SNIPPET_SAMPLES not in match.group(1):
        raise ValueError(f"{README}: no 'Long motions' Python block with {SNIPPET_SAMPLES} samples")
    return match.group(1).replace(SNIPPET_SAMPLES, str(samples))


def run_snippet(code: str) -> np.ndarray:
    """Run the snippet (its printing silenced); its ``forces.Q``."""
    scope: dict = {}
    with contextlib.redirect_stdout(io.StringIO()):
        exec(compile(code, "README.md", "exec"), scope)
    return scope["forces"].Q
