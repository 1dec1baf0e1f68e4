"""Memory a run needs, estimated before anything is allocated, against what the machine has.

A run that cannot fit is refused at once with the option that reduces it, instead of failing with
a MemoryError minutes later (or driving the machine into swap).
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

BYTES_PER_SAMPLE = 1024
"""Memory per time sample of a run beside the joints' share: times, tip path, weave, summary tables."""

BYTES_PER_SAMPLE_JOINT = 1024
"""Memory per time sample and joint: q, dq, ddq, forces, kinematics of each body, Jacobians, powers,
the CSV text; measured about 600 B on ``serialdyn ttr`` and ``serialdyn weld`` (3 joints), doubled."""


TABLE_BYTES_PER_VALUE = {"csv": 24, "parquet": 8, "npz": 8}
"""Bytes per value of a written table, at most: a CSV cell of 17 significant digits, sign, exponent
and comma (``serialdyn ttr`` measures 21 B); Parquet and npz store float64, which compression only
makes smaller."""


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


def free_disk(folder: str | Path) -> int | None:
    """Bytes free for a file written into ``folder`` (or the nearest of its parents that exists),
    or None where unknown.

    Examples
    --------
    >>> import tempfile
    >>> free = free_disk(Path(tempfile.gettempdir()) / "not" / "made" / "yet")
    >>> free is None or free > 0
    True
    """
    path = Path(folder).absolute()
    while not path.exists() and path != path.parent:
        path = path.parent
    try:
        return shutil.disk_usage(path).free
    except OSError:
        return None


def check_disk(samples: int, columns: int, table_format: str, folder: str | Path, reduce: str,
               available: int | None = None) -> None:
    """Raise ResourceError when a table of ``samples`` rows and ``columns`` columns, written as
    ``table_format`` (csv, parquet or npz), does not fit on the disk of ``folder``.

    Examples
    --------
    >>> check_disk(1000, 26, "csv", ".", "--samples", available=2**30)  # 624 kB: no error
    >>> try:
    ...     check_disk(10**12, 26, "csv", ".", "--samples", available=2**40)
    ... except ResourceError as exc:
    ...     print(str(exc).split("; ")[1])
    reduce --samples (at most about 1.76e+09 rows fit)
    """
    available = free_disk(folder) if available is None else available
    row = int(columns) * TABLE_BYTES_PER_VALUE[table_format]
    need = int(samples) * row
    if available is not None and need > available:
        raise ResourceError(
            f"a table of {samples:.6g} rows takes about {_size(need)} as {table_format}, but {_size(available)} are "
            f"free in {folder}; reduce {reduce} (at most about {max(available // row, 1):.3g} rows fit)")
