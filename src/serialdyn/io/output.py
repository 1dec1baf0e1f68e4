"""Writing results: CSV tables, whole output folders and single files, all or nothing.

An output folder DIR is replaced whole. The complete result is written into a staging folder beside
DIR (``.DIR.staging-XXXX``) and swapped in with directory renames, so that DIR is at every instant
the complete old result or the complete new one, also when the process is killed:

* on Linux the swap is one ``renameat2(RENAME_EXCHANGE)``; the old result is then removed;
* elsewhere (or when the kernel or file system refuses the exchange) DIR is renamed to
  ``.DIR.old-XXXX`` and the staging folder to DIR. A kill between the two renames leaves no DIR but
  a complete old one; the next run renames it back before anything else.

A lock on ``.DIR.lock`` (``fcntl.flock``) keeps concurrent runs apart: the second waits for the
first, then replaces its result whole. Under the lock, leftovers of killed runs (staging and old
folders, temporary files) are removed. DIR gets a marker file, :data:`MARKER`; a non-empty folder
without it was not written by serialdyn and is never replaced.

For tests of these promises, :data:`HOOK_ENV` names stages at which the process pauses, fails or
kills itself (see :func:`_hook`).
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import errno
import os
import secrets
import shutil
import signal
import sys
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import BinaryIO

import numpy as np

MARKER = ".serialdyn"
"""The file that marks a folder written by serialdyn, and so replaceable by the next run."""

HOOK_ENV = "SERIALDYN_TEST_HOOK"
"""Test hook: ``STAGE=ACTION[,STAGE=ACTION...]`` with ACTION ``pause`` (print ``serialdyn-hook: STAGE``
to stderr and sleep until killed), ``fail`` (an OSError at that point) or ``kill`` (SIGKILL itself).
Stages: ``locked`` (lock held, leftovers recovered), ``staging`` (after the first file), ``staged``,
``swap`` (just before the swap), ``window`` (between the two renames of the fallback), ``swapped``
(before the old result is removed)."""

RENAME_ENV = "SERIALDYN_RENAME"
"""``two-step`` forces the two-rename swap even where ``renameat2`` is available (for tests)."""

LOCK_TIMEOUT_ENV = "SERIALDYN_LOCK_TIMEOUT"
"""Seconds a run waits for another run writing the same output (default 600)."""

_replaced: set[str] = set()
"""Outputs this process has already replaced: an interruption after the swap leaves the new result."""


class OutputError(OSError):
    """The output folder or file cannot be written; nothing was written.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> foreign = Path(tempfile.mkdtemp()) / "notes"
    >>> foreign.mkdir()
    >>> _ = (foreign / "mine.txt").write_text("not serialdyn's")
    >>> try:
    ...     write_folder(foreign, {"a.csv": b"t\\n0\\n"})
    ... except OutputError as exc:
    ...     print(str(exc).split(": ", 1)[1].split(";")[0])
    the folder is not empty and was not written by serialdyn (no .serialdyn file)
    """


def csv_bytes(columns: Sequence[str], data: np.ndarray) -> bytes:
    """A CSV table with a header row; ``data`` has shape (N, len(columns)), time first.

    Examples
    --------
    >>> print(csv_bytes(["t [s]", "f10 [N]"], [[0.0, 1.5], [0.01, 1.25]]).decode(), end="")
    t [s],f10 [N]
    0.0,1.5
    0.01,1.25
    """
    from serialdyn.io.tables import table_bytes

    data = np.asarray(data, dtype=float)
    if data.ndim != 2 or data.shape[1] != len(columns):
        raise ValueError(f"table has shape {data.shape}, expected (N, {len(columns)})")
    # Shortest round-trip decimals, formatted in chunks on all CPUs (serialdyn.io.tables).
    return table_bytes(list(columns), list(data.T), "csv")


def output_path(text: str) -> Path:
    """The ``--out`` argument: a path that names a folder or file other than the current one.

    Raises ValueError (argparse turns it into a usage error) for an empty value, ``.`` or ``..``.

    Examples
    --------
    >>> output_path("out/ttr")
    PosixPath('out/ttr')
    >>> output_path("..")
    Traceback (most recent call last):
        ...
    ValueError: '..' names the current or a parent folder, which cannot be replaced
    """
    if not text.strip():
        raise ValueError("empty")
    path = Path(text)
    if path.name in ("", ".", ".."):
        raise ValueError(f"{text!r} names the current or a parent folder, which cannot be replaced")
    return path


output_path.__name__ = "path"  # argparse prints "invalid path value: ..."


def was_replaced(path: Path | str) -> bool:
    """Whether this process has already swapped its new result into ``path``.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> out = Path(tempfile.mkdtemp()) / "run"
    >>> was_replaced(out)
    False
    >>> _ = write_folder(out, {"summary.md": b"# run\\n"})
    >>> was_replaced(out)
    True
    """
    return os.path.abspath(os.fspath(path)) in _replaced


def check_writable(out_dir: Path) -> None:
    """Fail early, before any work, if ``out_dir`` cannot be created, written, or replaced.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> check_writable(Path(tempfile.mkdtemp()) / "new" / "out")  # may be created: no error
    >>> check_writable(Path("."))
    Traceback (most recent call last):
        ...
    serialdyn.io.output.OutputError: .: the current or a parent folder cannot be replaced; name a new folder
    """
    out_dir = Path(out_dir)
    if out_dir.name in ("", ".", ".."):
        raise OutputError(f"{out_dir}: the current or a parent folder cannot be replaced; name a new folder")
    probe = out_dir.parent
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise OutputError(f"{out_dir}: {probe} exists and is not a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise OutputError(f"{out_dir}: cannot write into {probe} (permission denied)")
    if out_dir.is_dir():
        _check_ours(out_dir)
    elif out_dir.exists() or out_dir.is_symlink():
        raise OutputError(f"{out_dir}: exists and is not a folder; choose another --out")


def _check_ours(out_dir: Path) -> None:
    if out_dir.is_symlink():
        raise OutputError(f"{out_dir}: is a symbolic link; serialdyn replaces only folders it wrote")
    try:
        entries = os.listdir(out_dir)
    except OSError as exc:
        raise OutputError(f"{out_dir}: cannot read the folder ({exc.strerror})") from exc
    if entries and MARKER not in entries:
        raise OutputError(
            f"{out_dir}: the folder is not empty and was not written by serialdyn (no {MARKER} file); "
            "serialdyn replaces an output folder whole, so choose another --out or empty it")


# -- test hook ----------------------------------------------------------------------------------------

def _hook(stage: str) -> None:
    spec = os.environ.get(HOOK_ENV)
    if not spec:
        return
    for item in spec.split(","):
        name, _, action = item.strip().partition("=")
        if name != stage:
            continue
        action = action or "pause"
        if action == "kill":
            os.kill(os.getpid(), signal.SIGKILL)
        elif action == "fail":
            raise OSError(errno.EIO, f"test hook: failure at stage {stage}")
        elif action == "pause":
            print(f"serialdyn-hook: {stage}", file=sys.stderr, flush=True)
            with _signals_unblocked():
                time.sleep(120)


@contextlib.contextmanager
def _signals_unblocked() -> Iterator[None]:
    # A pause inside the swap (signals blocked) must still be killable by SIGINT/SIGTERM in tests.
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_UNBLOCK, _DEFERRED)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


_DEFERRED = {signal.SIGINT, signal.SIGTERM} | ({signal.SIGHUP} if hasattr(signal, "SIGHUP") else set())


@contextlib.contextmanager
def _signals_deferred() -> Iterator[None]:
    """Hold SIGINT/SIGTERM back while renames and their bookkeeping must run to the end."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _DEFERRED)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


# -- lock ---------------------------------------------------------------------------------------------

@contextlib.contextmanager
def _locked(target: Path) -> Iterator[None]:
    """Hold ``.NAME.lock`` beside ``target`` exclusively; wait (with a message) for another run."""
    import fcntl

    lock_path = target.parent / f".{target.name}.lock"
    timeout = float(os.environ.get(LOCK_TIMEOUT_ENV, "600"))
    deadline = time.monotonic() + timeout
    told = False
    while True:
        try:
            fd = os.open(lock_path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise OutputError(f"{target}: cannot create the lock file {lock_path} ({exc.strerror})") from exc
        try:
            while True:
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                    break
                except BlockingIOError:
                    if time.monotonic() > deadline:
                        raise OutputError(
                            f"{target}: another serialdyn run is writing it (lock {lock_path}); waited "
                            f"{timeout:g} s. Try again when it has finished, or choose another --out") from None
                    if not told:
                        print(f"serialdyn: waiting for another run writing {target}", file=sys.stderr, flush=True)
                        told = True
                    time.sleep(0.05)
            # The previous holder may have removed the lock file after we opened it: lock the live one.
            try:
                same = os.path.samestat(os.fstat(fd), os.stat(lock_path))
            except FileNotFoundError:
                same = False
            if same:
                break
        except BaseException:
            os.close(fd)
            raise
        os.close(fd)
    try:
        yield
    finally:
        with contextlib.suppress(OSError):
            os.unlink(lock_path)
        os.close(fd)


# -- swap ---------------------------------------------------------------------------------------------

_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _renameat2():
    if not sys.platform.startswith("linux") or os.environ.get(RENAME_ENV) == "two-step":
        return None
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return None
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    fn.restype = ctypes.c_int
    return fn


def _exchange(a: Path, b: Path) -> bool:
    """Swap ``a`` and ``b`` in one step; False where the system cannot."""
    fn = _renameat2()
    if fn is None:
        return False
    if fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EPERM):
        return False
    raise OSError(err, os.strerror(err), os.fspath(a))


def _leftovers(target: Path) -> list[Path]:
    prefix = f".{target.name}."
    try:
        names = os.listdir(target.parent)
    except FileNotFoundError:
        return []
    return [target.parent / n for n in names
            if n.startswith(prefix) and (n[len(prefix):].startswith(("staging-", "old-"))
                                         or n.endswith(".tmp"))]


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        with contextlib.suppress(FileNotFoundError):
            path.unlink()


def recover(target: Path) -> None:
    """Finish what a killed run left beside ``target`` (call under the lock).

    A two-rename swap killed between its renames left no ``target`` but ``.NAME.old-XXXX``, the
    complete old result: it is renamed back. Every other leftover (staging folders, old results
    already replaced, temporary files) is removed.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> base = Path(tempfile.mkdtemp())
    >>> (base / ".run.staging-0000").mkdir()  # what a killed run left
    >>> recover(base / "run")
    >>> sorted(p.name for p in base.iterdir())
    []
    """
    leftovers = _leftovers(target)
    if not target.exists() and not target.is_symlink():
        olds = sorted((p for p in leftovers if p.name[len(target.name) + 2:].startswith("old-")),
                      key=lambda p: p.stat().st_mtime)
        if olds:
            os.rename(olds[-1], target)
            leftovers.remove(olds[-1])
    for path in leftovers:
        _remove(path)


def _fsync_path(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):
        _fsync_path(path)


WRITE_BEHIND = 64 << 20
"""Bytes of a streamed file after which its data starts going to disk while the rest is written."""


class _WriteBehind:
    """An open binary file whose written data a thread keeps sending to disk (``fdatasync``) while
    the writer goes on, so that the fsync before the swap finds little left to do: a kernel lets a
    few GB of a new file wait in memory, and writes them out only then, after the computing is done.

    Everything but ``write`` goes to the file itself (pyarrow and zipfile seek and tell on it)."""

    def __init__(self, fh: BinaryIO) -> None:
        import threading

        self._fh = fh
        self._unsynced = 0
        self._requested = False
        self._due = threading.Event()
        self._stop = False
        self._thread = threading.Thread(target=self._sync, name="serialdyn-write-behind", daemon=True)
        self._thread.start()

    def write(self, data) -> int:
        count = self._fh.write(data)
        self._unsynced += count
        if self._unsynced >= WRITE_BEHIND:
            self._unsynced = 0
            self._fh.flush()
            self._requested = True
            self._due.set()
        return count

    def __getattr__(self, name: str):
        return getattr(self._fh, name)

    def _sync(self) -> None:
        fd = self._fh.fileno()
        while True:
            self._due.wait()
            self._due.clear()
            if self._requested:
                self._requested = False
                with contextlib.suppress(OSError, AttributeError):
                    os.fdatasync(fd)
                    # On disk now: its pages can leave the cache, and the next writes take them
                    # again instead of fresh memory (a virtual machine's first touch of a page is dear).
                    os.posix_fadvise(fd, 0, 0, os.POSIX_FADV_DONTNEED)
            if self._stop:
                return

    def close(self) -> None:
        """Stop the thread (before the file's descriptor can be closed and reused)."""
        self._stop = True
        self._due.set()
        self._thread.join()


WRITE_THROUGH = 4 << 20
"""Bytes of a file held in memory that are written, sent to disk and dropped from the cache at a
time: the next piece takes the same pages again. On a virtual machine whose free memory goes back
to its host, a page of cache touched for the first time costs far more than the write itself: the
56 MB of a 50k-sample weld's tables took 0.45 s of CPU written at once, 0.03 s in pieces, on the
benchmarks' 2-CPU virtual machine."""


def _write_through(fh: BinaryIO, content: bytes) -> None:
    data = memoryview(content)
    fd = fh.fileno()
    for start in range(0, len(data), WRITE_THROUGH):
        fh.write(data[start: start + WRITE_THROUGH])
        fh.flush()
        try:
            os.fdatasync(fd)
            os.posix_fadvise(fd, start, WRITE_THROUGH, os.POSIX_FADV_DONTNEED)
        except (OSError, AttributeError):
            # A file system without the calls (or a system): the rest goes in one write.
            fh.write(data[start + WRITE_THROUGH:])
            return


def _write(path: Path, content: bytes | Callable[[BinaryIO], object], sync: bool = True) -> None:
    """Write ``content`` into the new file ``path``; with ``sync``, onto the disk before returning."""
    with open(path, "wb") as fh:
        if callable(content):
            behind = _WriteBehind(fh)
            try:
                content(behind)
            finally:
                behind.close()
        elif len(content) > WRITE_THROUGH:
            _write_through(fh, content)
        else:
            fh.write(content)
        fh.flush()
        if sync:
            os.fsync(fh.fileno())


def _sync_files(paths: Sequence[Path]) -> None:
    """fsync every file of ``paths``, several at once: one after the other, each waits for the
    disk in turn (some 20 ms per file here), while the disk can take them together."""
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(min(SYNC_THREADS, max(1, len(paths)))) as pool:
        for future in [pool.submit(_fsync_path, p) for p in paths]:
            future.result()


SYNC_THREADS = 8
"""Files an output folder's fsyncs wait for at once."""


def claim_folder(out_dir: Path) -> None:
    """Create ``out_dir`` with its marker, or check that an existing one is serialdyn's, before a
    command streams files into it (a sweep's dataset) that a later :func:`write_folder` keeps.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> out = Path(tempfile.mkdtemp()) / "sweep"
    >>> claim_folder(out)
    >>> sorted(p.name for p in out.iterdir())
    ['.serialdyn']
    """
    out_dir = Path(out_dir)
    check_writable(out_dir)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        if not (out_dir / MARKER).exists():
            from serialdyn import __version__
            _write(out_dir / MARKER, f"written by serialdyn {__version__}; the next run into this "
                                     "folder replaces it whole\n".encode())
    except OSError as exc:
        raise OutputError(f"{out_dir}: cannot create the folder ({exc.strerror or exc})") from exc


def _link_tree(source: Path, dest: Path) -> None:
    """``dest`` holding the files of ``source`` as hard links (copies where links are refused), so that
    the old folder keeps its own until the swap."""
    dest.mkdir()
    for entry in os.scandir(source):
        if entry.is_dir(follow_symlinks=False):
            _link_tree(Path(entry.path), dest / entry.name)
        elif entry.is_file(follow_symlinks=False):
            try:
                os.link(entry.path, dest / entry.name)
            except OSError:
                shutil.copy2(entry.path, dest / entry.name)


def write_folder(out_dir: Path, files: Mapping[str, bytes | Callable[[BinaryIO], object]],
                 keep: Sequence[str] = (), then: Callable[[], Mapping[str, bytes]] | None = None) -> list[Path]:
    """Replace the folder ``out_dir`` whole by one holding ``files`` (name -> content).

    A content is the file's bytes, or a function that writes them into the open binary file it
    is given (a table too long to hold in memory, written as it is computed).

    ``keep`` names sub-folders of the old ``out_dir`` that the new one takes over as they are (a
    sweep's streamed dataset). ``then``, when given, is called once ``files`` are written, and the
    files it returns are added: files still being made while the first are written (figures drawn
    in other processes). Returns the paths of the files written (the marker :data:`MARKER` is
    added and not listed). Raises OutputError, leaving ``out_dir`` as it was, when it cannot be
    written or is a folder serialdyn did not write.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> out = Path(tempfile.mkdtemp()) / "run"
    >>> [p.name for p in write_folder(out, {"a.csv": b"t\\n0\\n", "summary.md": b"# run\\n"})]
    ['a.csv', 'summary.md']
    >>> _ = write_folder(out, {"b.csv": b"t\\n1\\n"})  # the next run replaces the folder whole
    >>> sorted(p.name for p in out.iterdir())
    ['.serialdyn', 'b.csv']
    >>> [p.name for p in write_folder(out, {"b.csv": b"t\\n1\\n"}, then=lambda: {"b.png": b"drawn meanwhile"})]
    ['b.csv', 'b.png']
    """
    out_dir = Path(out_dir)
    _check_names((*files, *keep))
    check_writable(out_dir)
    try:
        out_dir.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{out_dir}: cannot create the folder {out_dir.parent} ({exc.strerror})") from exc
    target = Path(os.path.abspath(out_dir))
    try:
        with _locked(target):
            with _signals_deferred():
                recover(target)
            _hook("locked")
            if target.is_dir():
                _check_ours(target)
            elif target.exists() or target.is_symlink():
                raise OutputError(f"{out_dir}: exists and is not a folder; choose another --out")
            staging = target.parent / f".{target.name}.staging-{secrets.token_hex(4)}"
            try:
                staging.mkdir()
                for i, (name, content) in enumerate(files.items()):
                    _write(staging / name, content, sync=False)
                    if i == 0:
                        _hook("staging")
                for name in keep:
                    if (target / name).is_dir() and name not in files:
                        _link_tree(target / name, staging / name)
                names = list(files)
                if then is not None:
                    more = then()
                    _check_names(more, taken=(*files, *keep))
                    for name, content in more.items():
                        _write(staging / name, content, sync=False)
                    names += more
                from serialdyn import __version__
                _write(staging / MARKER, f"written by serialdyn {__version__}; the next run into this "
                                         "folder replaces it whole\n".encode(), sync=False)
                _sync_files([staging / name for name in (*names, MARKER)])
                _fsync_dir(staging)
                _hook("staged")
                _swap(staging, target)
            finally:
                if staging.exists():
                    _remove(staging)
    except OutputError:
        raise
    except OSError as exc:
        raise OutputError(f"{out_dir}: writing failed ({exc.strerror or exc}); the folder is unchanged") from exc
    return [out_dir / name for name in names]


def _check_names(names, taken: Sequence[str] = ()) -> None:
    for name in names:
        if not name or name == MARKER or Path(name).name != name or name in (".", ".."):
            raise ValueError(f"output file name {name!r}: expected a plain file name")
        if name in taken:
            raise ValueError(f"output file name {name!r}: given twice")


def _swap(staging: Path, target: Path) -> None:
    """Put ``staging`` in the place of ``target``; afterwards ``staging`` holds nothing of value."""
    with _signals_deferred():
        _hook("swap")
        if not target.exists():
            os.rename(staging, target)
        elif _exchange(staging, target):
            pass
        else:
            old = target.parent / f".{target.name}.old-{secrets.token_hex(4)}"
            os.rename(target, old)
            try:
                _hook("window")
                os.rename(staging, target)
            except BaseException:
                os.rename(old, target)
                raise
            os.rename(old, staging)
        _replaced.add(os.fspath(target))
        _fsync_dir(target.parent)
    _hook("swapped")


def serialdyn_table(head: bytes) -> bool:
    """Whether an existing file, by its first bytes, is one serialdyn may replace: empty, a CSV table
    whose first column is the time ``t`` (as every table serialdyn writes), or a Parquet or npz table
    (``--format``).

    Examples
    --------
    >>> serialdyn_table(b"t [s],f10 [N]\\n0,1\\n"), serialdyn_table(b"my notes")
    (True, False)
    """
    return not head.strip() or head.startswith((b"t,", b"t [s],", b"PAR1", b"PK\x03\x04"))


def write_file(path: Path, content: bytes, *, replaces: Callable[[bytes], bool] | None = None) -> None:
    """Replace the file ``path`` by ``content`` in one rename, so that it is the old file or the new.

    ``replaces``, when given, is asked about the first 4 KiB of an existing file: an existing file
    it does not accept (one serialdyn did not write) is left alone and OutputError raised. The same
    lock as for folders keeps concurrent runs apart, and temporary files of killed runs are removed.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> path = Path(tempfile.mkdtemp()) / "forces.csv"
    >>> write_file(path, b"t [s],f10 [N]\\n0,1\\n", replaces=serialdyn_table)
    >>> path.read_text().splitlines()[0]
    't [s],f10 [N]'
    """
    path = Path(path)
    if path.name in ("", ".", ".."):
        raise OutputError(f"{path}: names a folder, expected a file name")
    folder = path.parent
    if not folder.is_dir():
        raise OutputError(f"{path}: the folder {folder} does not exist")
    target = Path(os.path.abspath(path))
    try:
        with _locked(target):
            recover(target)
            if target.is_dir():
                raise OutputError(f"{path}: is a folder, expected a file name")
            if replaces is not None and target.exists():
                with open(target, "rb") as fh:
                    head = fh.read(4096)
                if not replaces(head):
                    raise OutputError(f"{path}: exists and was not written by serialdyn; choose another "
                                      "file name or remove it")
            tmp = target.parent / f".{target.name}.{secrets.token_hex(4)}.tmp"
            try:
                _write(tmp, content)
                _hook("staged")
                with _signals_deferred():
                    os.replace(tmp, target)
                    _replaced.add(os.fspath(target))
            finally:
                with contextlib.suppress(FileNotFoundError):
                    tmp.unlink()
    except OutputError:
        raise
    except OSError as exc:
        raise OutputError(f"{path}: cannot write into {folder} ({exc.strerror or exc})") from exc
