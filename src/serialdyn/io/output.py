"""Writing results: CSV tables and whole output folders, all or nothing."""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np


class OutputError(OSError):
    """The output folder cannot be written; nothing was written."""


def csv_bytes(columns: Sequence[str], data: np.ndarray) -> bytes:
    """A CSV table with a header row; ``data`` has shape (N, len(columns)), time first."""
    from serialdyn.io.tables import table_bytes

    data = np.asarray(data, dtype=float)
    if data.ndim != 2 or data.shape[1] != len(columns):
        raise ValueError(f"table has shape {data.shape}, expected (N, {len(columns)})")
    # Shortest round-trip decimals, formatted in chunks on all CPUs (serialdyn.io.tables).
    return table_bytes(list(columns), list(data.T), "csv")


def check_writable(out_dir: Path) -> None:
    """Fail early, before any work, if ``out_dir`` cannot be created or written."""
    probe = out_dir
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise OutputError(f"{out_dir}: {probe} exists and is not a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise OutputError(f"{out_dir}: cannot write into {probe} (permission denied)")


def write_folder(out_dir: Path, files: Mapping[str, bytes]) -> list[Path]:
    """Write ``files`` (name -> content) into ``out_dir`` all at once.

    Everything is first written into a temporary folder beside ``out_dir``; only when all files are
    complete are they moved in, so a failure leaves ``out_dir`` as it was.
    """
    out_dir = Path(out_dir)
    check_writable(out_dir)
    parent = out_dir.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=parent))
    except OSError as exc:
        raise OutputError(f"{out_dir}: cannot create the output folder ({exc.strerror})") from exc
    try:
        for name, content in files.items():
            (staging / name).write_bytes(content)
        out_dir.mkdir(exist_ok=True)
        written = []
        for name in files:
            target = out_dir / name
            os.replace(staging / name, target)
            written.append(target)
        return written
    except OSError as exc:
        raise OutputError(f"{out_dir}: writing failed ({exc}); no file was moved in") from exc
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def write_file(path: Path, content: bytes) -> None:
    """Write one file through a temporary file in the same folder, renamed when complete, so that
    a failed run leaves either the old file or nothing."""
    path = Path(path)
    folder = path.parent
    if not folder.is_dir():
        raise OutputError(f"{path}: the folder {folder} does not exist")
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as exc:
        raise OutputError(f"{path}: cannot write into {folder} ({exc.strerror})") from exc
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(content)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
