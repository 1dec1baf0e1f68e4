"""Long motions in chunks: from time samples to actuator forces without holding the whole motion.

A motion of 1e7 samples of a 3-joint robot takes 0.7 GiB as q, dq and ddq, and the kinematics
of the recursion several times that. :func:`stream_inverse_dynamics` instead takes a function
that evaluates the motion at given times (a seam with its time law, a spline, the paper's
``ttr_motion_at``) and runs it chunk by chunk, the chunks shared among threads: only the time
samples and the forces, shape (N, n), are ever held whole. Every stage is element-wise in the
samples, so the forces are the same bit for bit whatever the chunk and the threads (for a method
whose value at a sample depends only on that sample, as all of serialdyn's do).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from serialdyn.dynamics import AUTO, Method, recursion_tier
from serialdyn.dynamics.common import JointForces, check_finite
from serialdyn.model import Robot
from serialdyn.motion.core import Motion
from serialdyn.parallel import cpu_count, run_chunks
from serialdyn.progress import bar

STREAM_CHUNK = 16384
"""Time samples per chunk: a chunk's motion and kinematics stay within a few MB (cache-sized),
and the per-chunk Python overhead (about 20 µs) stays below 2 ns per sample."""


def _chunk_forces(robot: Robot, method: Method) -> Callable[[Motion], np.ndarray]:
    """The forces of one chunk by ``method``, on the calling thread only."""
    if method is Method.COMPILED:
        from serialdyn.dynamics.compiled import compiled_forces

        return lambda m: compiled_forces(robot, m.q, m.dq, m.ddq, threads=1)
    if method is Method.GENERATED:
        from serialdyn.codegen import inverse_dynamics_kernel

        # The NumPy variant: the numba one is a parallel loop of its own, not to be launched from
        # several threads at once.
        kernel = inverse_dynamics_kernel(robot)
        return lambda m: kernel(m.q, m.dq, m.ddq, backend="numpy")
    if method is Method.VIRTUAL_POWERS:
        from serialdyn.dynamics.virtual_powers import virtual_powers

        return lambda m: virtual_powers(robot, m, threads=1).Q
    from serialdyn.dynamics import METHODS

    return lambda m: METHODS[method](robot, m).Q


def stream_inverse_dynamics(robot: Robot, motion_at: Callable[[np.ndarray], Motion], t: np.ndarray,
                            method: Method | str = AUTO, chunk: int = STREAM_CHUNK,
                            threads: int | None = None) -> JointForces:
    """Actuator forces and torques at the times ``t``, the motion evaluated chunk by chunk.

    Parameters
    ----------
    robot : Robot
    motion_at : callable
        ``motion_at(t_chunk) -> Motion`` with ``robot.n`` joints, for any slice ``t_chunk`` of ``t``.
    t : array_like, shape (N,)
        Time, s, strictly increasing.
    method : Method or str
        As in :func:`serialdyn.dynamics.inverse_dynamics`; ``"auto"`` (the default) takes the
        faster recursion (:func:`serialdyn.dynamics.recursion_tier`). The generated kernels run
        with their NumPy variant here.
    chunk : int
        Time samples per chunk; the result does not depend on it.
    threads : int, optional
        Threads that share the chunks (default: the CPUs available to the process); the result
        does not depend on it.

    Returns
    -------
    JointForces
        ``Q`` of shape (N, n), N or N m; ``method`` names the method that ran.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.dynamics import inverse_dynamics
    >>> from serialdyn.robots.ttr import ttr_motion_at, ttr_robot
    >>> robot, t = ttr_robot(), np.linspace(0.0, 8.0, 801)
    >>> from serialdyn.robots.ttr import TTRParameters
    >>> def motion_at(t_chunk):
    ...     return ttr_motion_at(TTRParameters(), t_chunk)
    >>> streamed = stream_inverse_dynamics(robot, motion_at, t, method="virtual-powers", chunk=100)
    >>> streamed.Q.shape
    (801, 3)
    >>> bool(np.allclose(streamed.Q, inverse_dynamics(robot, motion_at(t), "virtual-powers").Q))
    True
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.shape[0] < 1:
        raise ValueError(f"t: expected the time samples as an array (N,) with N >= 1, got shape {t.shape}")
    if chunk < 1:
        raise ValueError(f"chunk must be a positive number of samples, got {chunk}")
    if threads is not None and threads < 1:
        raise ValueError(f"threads must be a positive number, got {threads}")
    samples = t.shape[0]
    key = recursion_tier(robot) if method == AUTO else Method(method)
    forces = _chunk_forces(robot, key)
    out = np.empty((samples, robot.n))

    with bar(samples, f"{robot.name}: inverse dynamics") as progress:
        def work(start: int) -> None:
            stop = min(start + chunk, samples)
            motion = motion_at(t[start:stop])
            motion.require_joints(robot)
            if motion.samples != stop - start:
                raise ValueError(f"motion_at gave {motion.samples} samples for {stop - start} times")
            out[start:stop] = forces(motion)
            progress.update(stop - start)

        run_chunks(work, range(0, samples, chunk), cpu_count() if threads is None else threads)
    check_finite(out, robot.joint_names, t, f"{robot.name}: {key.value} force")
    return JointForces.of(robot, t, out, key.value)


__all__ = ["STREAM_CHUNK", "stream_inverse_dynamics"]
