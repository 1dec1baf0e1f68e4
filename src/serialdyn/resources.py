"""Memory a run needs, estimated before anything is allocated, against what the machine has.

A run that cannot fit is refused at once with the option that reduces it, instead of failing with
a MemoryError minutes later (or driving the machine into swap).
"""

from __future__ import annotations

import os

BYTES_PER_SAMPLE = 1024
"""Memory per time sample of a run beside the joints' share: times, tip path, weave, summary tables."""

BYTES_PER_SAMPLE_JOINT = 1024
"""Memory per time sample and joint: q, dq, ddq, forces, kinematics of each body, Jacobians, powers,
the CSV text; measured about 600 B on ``serialdyn ttr`` and ``serialdyn weld`` (3 joints), doubled."""


SYMBOLIC_MAX_JOINTS = 32
"""Largest chain the symbolic paths derive (``serialdyn symbolic``, the generated kernel of
``--method generated`` and ``opcount``): about 30 s at 32 joints; the expressions of longer chains
grow past what SymPy handles in minutes and end in its recursion limit near 200 joints."""


class ResourceError(ValueError):
    """A run too large for the machine or the method (memory, joints of a symbolic derivation);
    the message says what reduces it or what to use instead.

    Examples
    --------
    >>> try:
    ...     check_memory(10**9, 6, "--samples", available=2**30)
    ... except ResourceError as exc:
    ...     print(str(exc).split(";")[0])
    1e+09 time samples need about 6.52 TB of memory, but 1 GB are available
    """


def check_symbolic_size(robot, what: str = "the symbolic derivation") -> None:
    """Refuse, at once, a chain longer than :data:`SYMBOLIC_MAX_JOINTS` for ``what``.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.robots.random import random_chain
    >>> check_symbolic_size(random_chain(np.random.default_rng(0), 6))
    >>> try:
    ...     check_symbolic_size(random_chain(np.random.default_rng(0), 40), "opcount")
    ... except ResourceError as exc:
    ...     print(str(exc).split(";")[1].strip())
    opcount is limited to 32 joints (the numeric methods virtual-powers and newton-euler have no limit)
    """
    if robot.n > SYMBOLIC_MAX_JOINTS:
        raise ResourceError(
            f"robot {robot.name!r} has {robot.n} joints; {what} is limited to {SYMBOLIC_MAX_JOINTS} joints "
            "(the numeric methods virtual-powers and newton-euler have no limit)")


def available_memory() -> int | None:
    """Bytes the system can give without swapping (``MemAvailable``), or None where unknown.

    Examples
    --------
    >>> available = available_memory()
    >>> available is None or available > 0
    True
    """
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def run_memory(samples: int, joints: int) -> int:
    """Estimated peak bytes of a run over ``samples`` time samples of a ``joints``-joint robot.

    Examples
    --------
    >>> run_memory(1000, 3)  # bytes: 1000 samples x (1024 + 3 x 1024)
    4096000
    """
    return int(samples) * (BYTES_PER_SAMPLE + BYTES_PER_SAMPLE_JOINT * max(int(joints), 1))


def _size(n: float) -> str:
    for unit in ("B", "KB", "MB", "GB", "TB", "PB"):
        if n < 1024 or unit == "PB":
            return f"{n:.3g} {unit}"
        n /= 1024
    return f"{n:.3g} PB"


def check_memory(samples: int, joints: int, reduce: str, available: int | None = None) -> None:
    """Raise ResourceError when ``samples`` samples of ``joints`` joints do not fit in memory.

    ``reduce`` names what lowers the number of samples (e.g. ``--samples``), for the message.

    Examples
    --------
    >>> check_memory(1000, 3, "--samples", available=2**30)  # 4 MB fit in 1 GiB: no error
    >>> try:
    ...     check_memory(10**7, 3, "--samples", available=2**30)
    ... except ResourceError as exc:
    ...     print(str(exc).split("; ")[1])
    reduce --samples (at most about 2.62e+05 samples fit)
    """
    available = available_memory() if available is None else available
    need = run_memory(samples, joints)
    if available is not None and need > available:
        fit = max(int(available // max(run_memory(1, joints), 1)), 1)
        raise ResourceError(
            f"{samples:.6g} time samples need about {_size(need)} of memory, but {_size(available)} are "
            f"available; reduce {reduce} (at most about {fit:.3g} samples fit)")
