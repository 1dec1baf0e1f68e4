"""Progress of long work on standard error: bars (tqdm) for work in steps, a line for a wait.

Both appear only after :data:`DELAY` seconds, so short work prints nothing, and only where
standard error is a terminal: nothing reaches a log, a pipe or a notebook cell unless asked.
``serialdyn --quiet`` (or :func:`set_quiet`, or ``SERIALDYN_QUIET=1``) silences them all.
"""

from __future__ import annotations

import os
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager

DELAY = 2.0
"""Seconds of work before anything is shown."""

_quiet = False


def set_quiet(quiet: bool = True) -> None:
    """Silence (or allow again) every progress bar and wait message of this process.

    Examples
    --------
    >>> set_quiet()
    >>> enabled()
    False
    >>> set_quiet(False)
    """
    global _quiet
    _quiet = quiet


def enabled() -> bool:
    """Whether progress is shown: standard error is a terminal and nothing silenced it.

    Examples
    --------
    >>> enabled()  # standard error is no terminal under the doctests
    False
    """
    if _quiet or os.environ.get("SERIALDYN_QUIET", "") not in ("", "0"):
        return False
    stream = sys.stderr
    return stream is not None and hasattr(stream, "isatty") and stream.isatty()


class _Silent:
    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass


@contextmanager
def bar(total: int, what: str, unit: str = "sample") -> Iterator:
    """A progress bar of ``total`` steps: ``with bar(n, "forces") as b: ... b.update(k)``.

    ``update`` may be called from several threads.

    Examples
    --------
    >>> done = 0
    >>> with bar(3, "forces") as progress:
    ...     for step in range(3):
    ...         done += 1
    ...         progress.update()
    >>> done
    3
    """
    if not enabled():
        yield _Silent()
        return
    from tqdm import tqdm

    progress = tqdm(total=total, desc=what, unit=unit, unit_scale=True, delay=DELAY, leave=False,
                    file=sys.stderr, dynamic_ncols=True)
    lock = threading.Lock()

    class _Shared:
        def update(self, n: int = 1) -> None:
            with lock:
                progress.update(n)

    try:
        yield _Shared()
    finally:
        progress.close()


@contextmanager
def waiting(what: str) -> Iterator[None]:
    """Say ``what`` is being done if it takes longer than :data:`DELAY`, and how long it took.

    For work without steps to count (generating or compiling a kernel).

    Examples
    --------
    >>> with waiting("generating the kernel"):
    ...     total = sum(range(10))
    >>> total
    45
    """
    if not enabled():
        yield
        return
    start = time.perf_counter()
    shown = threading.Event()

    def show() -> None:
        shown.set()
        print(f"serialdyn: {what} ...", file=sys.stderr, flush=True)

    timer = threading.Timer(DELAY, show)
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        timer.cancel()
        if shown.is_set():
            print(f"serialdyn: {what}: done in {time.perf_counter() - start:.1f} s", file=sys.stderr, flush=True)


__all__ = ["DELAY", "bar", "enabled", "set_quiet", "waiting"]
