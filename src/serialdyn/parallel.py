"""Spreading independent work over the CPUs: chunks of samples over threads, figures over forked
processes."""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import sys
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from contextvars import ContextVar
from typing import TypeVar

T = TypeVar("T")
R = TypeVar("R")


_LIMIT: ContextVar[int | None] = ContextVar("serialdyn_threads", default=None)


def cpu_count() -> int:
    """The CPUs this process may run on, or fewer inside :func:`limit_threads`: the default number of
    threads of the library's chunked calls."""
    try:
        n = len(os.sched_getaffinity(0))
    except AttributeError:
        n = os.cpu_count() or 1
    limit = _LIMIT.get()
    return n if limit is None else max(1, min(n, limit))


@contextmanager
def limit_threads(n: int) -> Iterator[None]:
    """Run the library's chunked calls on at most ``n`` threads in this context (the calling thread
    and what it calls; other threads keep their own setting).

    A process that already runs one task per CPU, as a Dask worker or a process pool does, gains
    nothing from threads of its own: they only contend with the other processes for the CPUs.
    """
    token = _LIMIT.set(n)
    try:
        yield
    finally:
        _LIMIT.reset(token)


_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
_KEEP_BYTES = 32 << 20


def keep_freed_memory() -> bool:
    """Let this process reuse the memory it frees instead of returning it to the system (glibc only;
    elsewhere nothing changes). True when the setting took.

    Dask starts its workers with ``MALLOC_TRIM_THRESHOLD_`` set, which also pins glibc's threshold for
    serving an allocation straight from the system at 128 KiB: every array above it is then mapped
    and faulted in afresh, and a study that allocates the same arrays variant after variant spends as
    much time in the kernel as in NumPy. Raising both thresholds to 32 MiB keeps such arrays on the
    heap, at the price of holding up to that much freed memory.
    """
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None)
        return bool(libc.mallopt(_M_MMAP_THRESHOLD, _KEEP_BYTES)) and bool(libc.mallopt(_M_TRIM_THRESHOLD, _KEEP_BYTES))
    except (OSError, AttributeError):
        return False


def run_chunks(work: Callable[[int], None], starts: Sequence[int], threads: int) -> None:
    """Call ``work(start)`` for every chunk, on up to ``threads`` threads (NumPy releases the GIL in
    its ufuncs, so the chunks share the CPUs)."""
    workers = min(threads, len(starts))
    if workers <= 1:
        for start in starts:
            work(start)
    else:
        with ThreadPoolExecutor(workers) as pool:
            for _ in pool.map(work, starts):
                pass


def forked_map(fn: Callable[[T], R], items: Iterable[T]) -> list[R]:
    """``[fn(x) for x in items]``, in forked processes when there are several CPUs and jobs.

    Forked workers inherit the modules already imported, so they start in milliseconds; ``fn`` and
    the items must pickle. The results are the same, in the same order, either way.
    """
    items = list(items)
    workers = min(cpu_count(), len(items))
    if workers < 2 or "fork" not in multiprocessing.get_all_start_methods():
        return [fn(x) for x in items]
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork")) as pool:
        return list(pool.map(fn, items))
