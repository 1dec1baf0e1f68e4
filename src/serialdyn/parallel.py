"""Spreading independent work over the CPUs: chunks of samples over threads, figures over forked
processes."""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

T = TypeVar("T")
R = TypeVar("R")


def cpu_count() -> int:
    """The CPUs this process may run on: the default number of workers."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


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
