"""Inverse dynamics by the compiled recursion: eq. (3)-(7), (11)-(14) and (20)-(21) of the seed
paper as one numba kernel, generic in the robot.

The recursion is the one of :mod:`serialdyn.dynamics.powers` (same equations, same
order of the bodies), in the batch form of :mod:`serialdyn.dynamics.kernel`, the one home of the
compiled recursion: the robot enters as its tables of numbers (joint types, constant rotations and
offsets, masses, centres of mass, inertias about the frame origins, gravity), so a new robot needs
no symbolic work and no compilation. The kernel is compiled once per machine and kept in numba's
cache; it runs on all CPUs (``numba.prange`` over blocks of samples). It needs numba, the optional
``jit`` extra.

Two rewrites, exact in real arithmetic, make it cheaper than the literal recursion: the base
moves with acceleration ``-g_0``, so that ``gamma_k0`` already includes the weight term
``-a_k0 g_0`` of eq. (21) (as in Newton-Euler codes), and the body wrenches use the first moment
``m_k r_k^C``. The results agree with the recursion to rounding error (tests allow 1e-12 of the
largest force).
"""

from __future__ import annotations

import numpy as np

from serialdyn.dynamics.common import JointForces, Method, check_finite
from serialdyn.model import Robot
from serialdyn.motion.core import Motion
from serialdyn.parallel import cpu_count
from serialdyn.progress import waiting


class JitUnavailableError(ImportError):
    """The compiled recursion was asked for but numba (the ``jit`` extra) is not installed.

    Examples
    --------
    >>> issubclass(JitUnavailableError, ImportError)  # so ``except ImportError`` catches it
    True
    """


def _kernel():
    import importlib.util

    if importlib.util.find_spec("numba") is None:
        raise JitUnavailableError(
            "the compiled recursion needs numba, the optional 'jit' extra (pip install 'serialdyn[jit]'); "
            "method 'virtual-powers' computes the same forces without it")
    from serialdyn.dynamics import kernel

    return kernel


def available() -> bool:
    """Whether numba is installed, so that :func:`compiled_inverse_dynamics` can run.

    Examples
    --------
    >>> isinstance(available(), bool)
    True
    """
    import importlib.util

    return importlib.util.find_spec("numba") is not None


def compiled_forces(robot: Robot, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray,
                    threads: int | None = None) -> np.ndarray:
    """Actuator forces (N, n) of the samples ``q, dq, ddq`` (each (N, n), time first), N or N m.

    ``threads`` defaults to the CPUs available to the process. With one thread (or one block of
    samples) the kernel runs on the calling thread without holding the GIL, so that threads of the
    caller's own can share chunks of a long motion (see :mod:`serialdyn.streaming`).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.robots import ttr_robot
    >>> q = np.array([[0.1, 0.2, 0.3]])
    >>> Q = compiled_forces(ttr_robot(), q, np.zeros((1, 3)), np.zeros((1, 3)))  # holding the arm at rest
    >>> Q.shape, round(float(Q[0, 2]), 4)
    ((1, 3), 0.3261)
    """
    kernel = _kernel()
    if threads is not None and threads < 1:
        raise ValueError(f"threads must be a positive number, got {threads}")
    n = robot.n
    arrays = []
    for name, x in (("q", q), ("dq", dq), ("ddq", ddq)):
        x = np.ascontiguousarray(x, dtype=float)
        if x.ndim != 2 or x.shape[1] != n:
            raise ValueError(f"{robot.name}: {name} must have shape (N, {n}) (time first), got {x.shape}")
        # Read-only views: one compiled signature, whether or not the caller's arrays are writeable.
        x = x.view()
        x.flags.writeable = False
        arrays.append(x)
    if not arrays[0].shape == arrays[1].shape == arrays[2].shape:
        raise ValueError(f"{robot.name}: q, dq and ddq must have the same shape, got "
                         f"{arrays[0].shape}, {arrays[1].shape} and {arrays[2].shape}")
    out = np.empty(arrays[0].shape)
    workers = cpu_count() if threads is None else threads
    serial = workers == 1 or out.shape[0] <= kernel.BLOCK
    if out.size:
        function = kernel.forces_serial if serial else kernel.forces
        args = (*arrays, kernel.robot_tables(robot), out) + (() if serial else (workers,))
        if function.signatures:
            function(*args)
        else:
            # First call in this process: loaded from numba's cache, or compiled once per machine.
            with waiting("loading or compiling the compiled recursion (numba; once per machine)"):
                function(*args)
    return out


def compiled_inverse_dynamics(robot: Robot, motion: Motion, threads: int | None = None) -> JointForces:
    """Actuator forces and torques along ``motion`` by the compiled recursion (eq. 3-21).

    Parameters
    ----------
    robot : Robot
    motion : Motion
        With ``motion.n == robot.n``.
    threads : int, optional
        Threads that share the samples (default: the CPUs available to the process); the result
        does not depend on it.

    Returns
    -------
    JointForces
        ``Q`` of shape (N, n), in N or N m; ``method`` is ``"compiled"``.

    Raises
    ------
    JitUnavailableError
        Without numba (the ``jit`` extra).

    Examples
    --------
    >>> from serialdyn.dynamics import virtual_powers
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> robot, motion = ttr_robot(), ttr_motion(samples=101)
    >>> forces = compiled_inverse_dynamics(robot, motion)
    >>> forces.method, bool(abs(forces.Q - virtual_powers(robot, motion).Q).max() < 1e-12)
    ('compiled', True)
    """
    motion.require_joints(robot)
    out = compiled_forces(robot, motion.q, motion.dq, motion.ddq, threads)
    check_finite(out, robot.joint_names, motion.t, f"{robot.name}: compiled force", robot=robot,
                 motion=motion)
    return JointForces.of(robot, motion.t, out, Method.COMPILED.value)


__all__ = ["JitUnavailableError", "available", "compiled_forces", "compiled_inverse_dynamics"]
