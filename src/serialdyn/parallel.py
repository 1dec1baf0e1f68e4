"""Spreading independent work over the CPUs: chunks of samples over threads, figures over forked
processes."""

from __future__ import annotations

import ctypes
import mmap
import multiprocessing
import os
import pickle
import sys
import threading
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass
from typing import Any, TypeVar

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
_KEPT: list[bool] = []


def keep_freed_memory() -> bool:
    """Let this process (and the processes it forks) reuse the memory it frees instead of returning
    it to the system (glibc only; elsewhere nothing changes). True when the setting took; a second
    call changes nothing.

    A run in chunks, or a study, allocates the same arrays again and again. With glibc's defaults,
    and more so under Dask's workers, which start with ``MALLOC_TRIM_THRESHOLD_`` set (this also pins
    the threshold for serving an allocation straight from the system at 128 KiB), every such array
    is mapped and faulted in afresh, and the page faults take as much time as the work. Arrays up to
    64 MiB then stay on the heap, which keeps up to 512 MiB of freed memory.

    Examples
    --------
    >>> from serialdyn.parallel import keep_freed_memory
    >>> keep_freed_memory() == keep_freed_memory()  # before a long run in chunks
    True
    """
    if not _KEPT:
        _KEPT.append(_mallopt(_M_MMAP_THRESHOLD, 64 << 20) and _mallopt(_M_TRIM_THRESHOLD, 512 << 20))
    return _KEPT[0]


@contextmanager
def small_pages() -> Iterator[None]:
    """The arrays allocated in this context take small pages (Linux): for a large result filled once
    and then handed back, such as the forces of a long streamed run.

    NumPy asks the kernel for huge pages for every array over 4 MiB. On a virtual machine whose free
    memory goes back to its host, such as the benchmarks' 2-CPU one, a huge page taken afresh is
    brought back page by page at its first touch: filling a new 240 MB array (the forces of 1e7
    samples of 3 joints) took 1.9-2.7 s in huge pages, 0.11 s in small ones, each in a new process.
    Huge pages pay where the same memory is swept again and again; small ones where it is touched once.

    Examples
    --------
    >>> import numpy as np
    >>> with small_pages():
    ...     forces = np.empty((1_000_000, 3))
    >>> forces.shape
    (1000000, 3)
    """
    from numpy._core import multiarray

    # NumPy's switch of its huge-page advice (NUMPY_MADVISE_HUGEPAGE sets it at import); it returns the
    # setting it replaces.
    switch = getattr(multiarray, "_set_madvise_hugepage", None)
    before = switch(False) if switch is not None else None
    try:
        yield
    finally:
        if switch is not None:
            switch(before)


def _mallopt(option: int, value: int) -> bool:
    if not sys.platform.startswith("linux"):
        return False
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes, mallopt.restype = [ctypes.c_int, ctypes.c_int], ctypes.c_int
    return bool(mallopt(option, value))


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


def ordered_map(fn: Callable[[T], R], items: Sequence[T], threads: int | None = None) -> Iterator[R]:
    """``fn(item)`` for every item, on up to ``threads`` threads (default: the CPUs), the results
    yielded in order with at most two per thread computed ahead: for chunks consumed in order
    (sums, a table written row after row, a search that stops at the first failure) whose work
    NumPy runs without the GIL. Closing the iterator early waits for the items started.

    Examples
    --------
    >>> list(ordered_map(lambda start: start * start, [0, 10, 20, 30], threads=2))
    [0, 100, 400, 900]
    """
    workers = min(cpu_count() if threads is None else threads, len(items))
    if workers <= 1:
        for item in items:
            yield fn(item)
        return
    with ThreadPoolExecutor(workers) as pool:
        pending: deque = deque()
        for item in items:
            pending.append(pool.submit(fn, item))
            if len(pending) > 2 * workers:
                yield pending.popleft().result()
        while pending:
            yield pending.popleft().result()


def forked_map(fn: Callable[[T], R], items: Iterable[T]) -> list[R]:
    """``[fn(x) for x in items]``, in forked processes when there are several CPUs and jobs.

    Forked workers inherit the modules already imported, so they start in milliseconds; ``fn`` and
    the items must pickle. The results are the same, in the same order, either way.
    """
    with forked_started(fn, items) as results:
        return results()


@contextmanager
def forked_started(fn: Callable[[T], R], items: Iterable[T]) -> Iterator[Callable[[], list[R]]]:
    """:func:`forked_map` started at once, the caller going on with other work meanwhile: yields a
    function that waits for ``[fn(x) for x in items]`` (and raises what ``fn`` raised). Leaving the
    context cancels the items not yet started and waits for the others. On one CPU, or with one
    item, the items run in this process when the results are asked for.

    Examples
    --------
    >>> with forked_started(abs, [-1, 2, -3]) as results:
    ...     other = sum(range(10))  # while the items run
    ...     print(results(), other)
    [1, 2, 3] 45
    """
    items = list(items)
    workers = min(cpu_count(), len(items))
    if workers < 2 or "fork" not in multiprocessing.get_all_start_methods():
        yield lambda: [fn(x) for x in items]
        return
    from concurrent.futures import ProcessPoolExecutor

    pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"))
    try:
        futures = [pool.submit(fn, x) for x in items]
        yield lambda: [f.result() for f in futures]
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


ARENA_BYTES = 1 << 30
"""Size of a :class:`SharedArena` by default: address space, taken up only as objects are packed."""


@dataclass(frozen=True)
class Packed:
    """An object packed into a :class:`SharedArena`: its pickle without the arrays' data, and where
    that data lies in the arena (offset and length of each out-of-band buffer, in bytes)."""

    pickle: bytes
    buffers: tuple[tuple[int, int], ...]


class SharedArena:
    """Memory shared by this process and the processes it forks afterwards, for handing them large
    objects: :meth:`pack` copies the arrays of an object into the arena once (pickle's out-of-band
    buffers, protocol 5), and :meth:`unpack`, in a forked process, rebuilds the object around them
    in place. Through a pipe the same data is copied three times: 0.16 s for the 42 MB of a
    50k-sample weld's result, against 0.03 s here.

    What does not fit in the rest of the arena, or is not contiguous, goes inside the pickle; so
    does everything when the system refuses the arena's address space.

    Examples
    --------
    >>> import numpy as np
    >>> arena = SharedArena(1 << 20)
    >>> packed = arena.pack({"q": np.arange(4.0)})
    >>> len(packed.pickle) < 200, packed.buffers  # the 32 bytes of q are in the arena
    (True, ((0, 32),))
    >>> arena.unpack(packed)["q"]  # as a forked process rebuilds it
    array([0., 1., 2., 3.])
    """

    ALIGN = 64

    def __init__(self, size: int = ARENA_BYTES) -> None:
        try:
            self._map = mmap.mmap(-1, size)
        except OSError:
            self._map = mmap.mmap(-1, mmap.PAGESIZE)
        self._used = 0
        self._lock = threading.Lock()

    def pack(self, obj: Any) -> Packed:
        """``obj`` with its array data copied into the arena; the data stays there for the arena's life."""
        placed: list[tuple[int, int]] = []

        def place(buffer: pickle.PickleBuffer) -> bool:
            try:
                raw = buffer.raw()
            except BufferError:
                return True
            n = raw.nbytes
            start = -(-self._used // self.ALIGN) * self.ALIGN
            if start + n > len(self._map):
                return True
            self._map[start: start + n] = raw
            self._used = start + n
            placed.append((start, n))
            return False

        with self._lock:
            head = pickle.dumps(obj, protocol=5, buffer_callback=place)
        return Packed(head, tuple(placed))

    def unpack(self, packed: Packed) -> Any:
        """The object of :meth:`pack`, its arrays views of the arena (in this process or one forked
        from the process that made the arena, after the object was packed)."""
        view = memoryview(self._map)
        return pickle.loads(packed.pickle, buffers=[view[a: a + n] for a, n in packed.buffers])
