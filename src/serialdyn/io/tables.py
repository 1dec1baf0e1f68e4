"""Tables of samples written fast and in chunks: CSV, Parquet or NumPy's npz.

A table is a sequence of named columns, each an array (N,) with time first. The writers take
the columns as they are (no (N, columns) copy is made) and write them ``chunk`` rows at a time,
so a table of 5e6 rows and 26 columns is written with a few MB beside its columns:

- ``csv``: a header row of the column names, then one row per sample, each value as the shortest
  decimal that reads back to the same double (orjson's formatting, about 10 times faster than
  ``np.savetxt`` with ``%.17g`` and 3 times faster than pyarrow's CSV writer, which serves
  tables holding a NaN or an infinity, and the streamed chunks of :func:`write_chunks`).
  ``-0.0`` is written as ``0.0``.
- ``parquet``: one row group per chunk (pyarrow), column units in the field metadata; what
  pandas (``pd.read_parquet``) and polars (``pl.read_parquet``) load directly.
- ``npz``: one array per column (``np.load(path)[name]``), plus ``__units__`` where units are given.

Every format reads back to the same doubles bit for bit (in CSV, -0.0 as 0.0).

:func:`write_chunks` writes a table whose rows come in chunks as they are computed (a run too long
to hold its table), holding a few chunks at a time; :func:`write_rows` computes and formats the
chunks of a CSV in forked processes, with orjson's shortest round-trip formatting (which writes
``0.0`` and ``1e-5`` for pyarrow's ``0`` and ``0.00001``, the same doubles).
"""

from __future__ import annotations

import io
import itertools
import os
import shutil
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import BinaryIO

import numpy as np

from serialdyn.parallel import cpu_count

FORMATS = ("csv", "parquet", "npz")
"""The table formats, also the file suffixes."""

TABLE_CHUNK = 65536
"""Rows formatted or written together."""



class TableError(ValueError):
    """A table whose columns do not fit together, or an unknown format.

    Examples
    --------
    >>> try:
    ...     table_bytes(["t", "f10"], [[0.0, 0.1], [1.0]])
    ... except TableError as exc:
    ...     print(exc)
    table: every column must be an array (N,) of one length; got t (2,), f10 (1,)
    """


def _columns(names: Sequence[str], columns: Sequence[np.ndarray], units: Sequence[str] | None) -> list[np.ndarray]:
    if len(names) != len(columns):
        raise TableError(f"table: {len(names)} column names for {len(columns)} columns")
    if len(set(names)) != len(names):
        raise TableError(f"table: column names repeat: {list(names)}")
    if units is not None and len(units) != len(names):
        raise TableError(f"table: {len(units)} units for {len(names)} columns")
    arrays = [np.asarray(c, dtype=float) for c in columns]
    rows = {a.shape for a in arrays}
    if any(a.ndim != 1 for a in arrays) or len(rows) > 1:
        shapes = ", ".join(f"{n} {a.shape}" for n, a in zip(names, arrays, strict=True))
        raise TableError(f"table: every column must be an array (N,) of one length; got {shapes}")
    return arrays


def check_format(fmt: str) -> str:
    """``fmt`` if it is one of :data:`FORMATS`, else a :class:`TableError` naming them.

    Examples
    --------
    >>> check_format("parquet")
    'parquet'
    >>> check_format("xlsx")
    Traceback (most recent call last):
        ...
    serialdyn.io.tables.TableError: unknown table format 'xlsx'; expected one of csv, parquet, npz
    """
    if fmt not in FORMATS:
        raise TableError(f"unknown table format {fmt!r}; expected one of {', '.join(FORMATS)}")
    return fmt


def table_bytes(names: Sequence[str], columns: Sequence[np.ndarray], fmt: str = "csv",
                units: Sequence[str] | None = None, chunk: int = TABLE_CHUNK, threads: int | None = None) -> bytes:
    """The table of :func:`write_table` as bytes, for an output folder written all at once.

    Examples
    --------
    >>> print(table_bytes(["t [s]", "m32 [N m]"], [[0.0, 0.5], [0.25, -0.125]]).decode(), end="")
    t [s],m32 [N m]
    0.0,0.25
    0.5,-0.125
    """
    sink = io.BytesIO()
    _write(sink, names, columns, fmt, units, chunk, threads)
    return sink.getvalue()


def write_table(path: str | os.PathLike, names: Sequence[str], columns: Sequence[np.ndarray], fmt: str = "csv",
                units: Sequence[str] | None = None, chunk: int = TABLE_CHUNK, threads: int | None = None) -> Path:
    """Write the columns to ``path`` as a table.

    Parameters
    ----------
    path : path
        The file (its suffix is not changed).
    names : sequence of str
        Column names, as in the header row.
    columns : sequence of arrays (N,)
        The values, SI units.
    fmt : {"csv", "parquet", "npz"}
    units : sequence of str, optional
        Unit of each column (Parquet field metadata, npz ``__units__``; CSV headers are ``names``).
    chunk : int
        Rows per chunk.
    threads : int, optional
        Threads that format CSV chunks (default: the CPUs available).

    Returns
    -------
    Path

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> path = Path(tempfile.mkdtemp()) / "forces.npz"
    >>> write_table(path, ["t", "f10"], [[0.0, 0.5], [1.5, 2.5]], "npz", units=["s", "N"]).name
    'forces.npz'
    >>> read_table(path)["f10"]
    array([1.5, 2.5])
    """
    path = Path(path)
    with open(path, "wb") as fh:
        _write(fh, names, columns, fmt, units, chunk, threads)
    return path


def _write(fh: BinaryIO, names, columns, fmt, units, chunk, threads) -> None:
    check_format(fmt)
    if chunk < 1:
        raise TableError(f"chunk must be a positive number of rows, got {chunk}")
    arrays = _columns(names, columns, units)
    if fmt == "npz":
        payload = dict(zip(names, arrays, strict=True))
        if units is not None:
            payload["__units__"] = np.array(list(units))
        np.savez(fh, **payload)
        return
    rows = arrays[0].shape[0] if arrays else 0
    if fmt == "csv" and all(np.isfinite(a).all() for a in arrays):
        fh.write((",".join(_csv_name(n) for n in names) + "\n").encode())
        for start in range(0, rows, chunk):
            fh.write(_csv_text([a[start:start + chunk] for a in arrays]))
        return
    import pyarrow as pa

    schema = _schema(pa, names, units)

    def batch(start: int, text: bool = False):
        # In text, adding 0.0 turns -0.0 into 0.0, which readers of the table would take for a sign.
        return pa.record_batch([a[start:start + chunk] + 0.0 if text else a[start:start + chunk] for a in arrays],
                               schema=schema)

    starts = range(0, rows, chunk)
    if fmt == "parquet":
        import pyarrow.parquet as pq

        with pq.ParquetWriter(fh, schema, use_dictionary=False, compression="snappy") as writer:
            for start in starts:
                writer.write_batch(batch(start))
            if not rows:
                writer.write_table(schema.empty_table())
        return
    import pyarrow.csv as pcsv

    header = (",".join(_csv_name(n) for n in names) + "\n").encode()
    options = pcsv.WriteOptions(include_header=False, quoting_style="none")

    def text(start: int) -> bytes:
        sink = pa.BufferOutputStream()
        pcsv.write_csv(pa.Table.from_batches([batch(start, text=True)]), sink, options)
        return sink.getvalue().to_pybytes()

    workers = max(1, min(cpu_count() if threads is None else threads, len(starts)))
    fh.write(header)
    if workers == 1:
        for start in starts:
            fh.write(text(start))
        return
    # pyarrow formats without the GIL; the chunks are written in order, a few formatted ahead at most.
    with ThreadPoolExecutor(workers) as pool:
        pending = []
        for start in starts:
            pending.append(pool.submit(text, start))
            if len(pending) > 2 * workers:
                fh.write(pending.pop(0).result())
        for future in pending:
            fh.write(future.result())


def write_chunks(fh: BinaryIO, names: Sequence[str], chunks: Iterable[Sequence[np.ndarray]], fmt: str = "csv",
                 units: Sequence[str] | None = None, threads: int | None = None) -> int:
    """Write a table whose rows come in chunks, each chunk formatted and written as it comes.

    For tables too long to hold whole: only a few chunks are held at a time (npz: its columns go
    through temporary files, since each column is stored whole). The values read back as with
    :func:`write_table`; a CSV is formatted by pyarrow whatever its size.

    Parameters
    ----------
    fh : binary file
    names : sequence of str
        Column names, as in the header row.
    chunks : iterable of sequences of arrays (k,)
        The rows in order, each chunk one array per column, of one length ``k`` (which may vary
        from chunk to chunk).
    fmt : {"csv", "parquet", "npz"}
    units : sequence of str, optional
        Unit of each column (Parquet field metadata, npz ``__units__``).
    threads : int, optional
        Threads that format CSV chunks (default: the CPUs available).

    Returns
    -------
    int
        The rows written.

    Examples
    --------
    >>> import io
    >>> import numpy as np
    >>> sink = io.BytesIO()
    >>> chunks = ([np.arange(a, a + 3.0), np.arange(a, a + 3.0) ** 2] for a in (0, 3))
    >>> write_chunks(sink, ["t", "y"], chunks, "csv")
    6
    >>> sink.getvalue().decode().splitlines()[:3]
    ['t,y', '0,0', '1,1']
    """
    check_format(fmt)
    names = list(names)
    for name in names:
        _csv_name(name)

    def checked() -> Iterator[list[np.ndarray]]:
        for columns in chunks:
            yield _columns(names, list(columns), units)

    if fmt == "npz":
        return _npz_chunks(fh, names, checked(), units)
    import pyarrow as pa

    schema = _schema(pa, names, units)
    rows = 0
    if fmt == "parquet":
        import pyarrow.parquet as pq

        with pq.ParquetWriter(fh, schema, use_dictionary=False, compression="snappy") as writer:
            for arrays in checked():
                writer.write_batch(pa.record_batch(arrays, schema=schema))
                rows += len(arrays[0])
            if not rows:
                writer.write_table(schema.empty_table())
        return rows
    import pyarrow.csv as pcsv

    options = pcsv.WriteOptions(include_header=False, quoting_style="none")

    def text(arrays: list[np.ndarray]) -> bytes:
        sink = pa.BufferOutputStream()
        # Adding 0.0 turns -0.0 into 0.0, which readers of the table would take for a sign.
        batch = pa.record_batch([a + 0.0 for a in arrays], schema=schema)
        pcsv.write_csv(pa.Table.from_batches([batch]), sink, options)
        return sink.getvalue().to_pybytes()

    fh.write((",".join(names) + "\n").encode())
    workers = max(1, cpu_count() if threads is None else threads)
    # pyarrow formats without the GIL while the next chunks are computed; written in order.
    with ThreadPoolExecutor(workers) as pool:
        pending = []
        for arrays in checked():
            rows += len(arrays[0])
            pending.append(pool.submit(text, arrays))
            while len(pending) > workers:
                fh.write(pending.pop(0).result())
        for future in pending:
            fh.write(future.result())
    return rows


def write_rows(fh: BinaryIO, names: Sequence[str], rows: Callable[[int], Sequence[np.ndarray]],
               starts: Sequence[int], fmt: str = "csv", units: Sequence[str] | None = None,
               processes: int | None = None, done: Callable[[int], object] | None = None) -> int:
    """Write a table whose rows ``rows(start)`` (one array (k,) per column) are computed for each of
    ``starts`` in order: as :func:`write_chunks`, but a CSV is computed and formatted in forked
    processes (``processes``, default the CPUs), each chunk's text made by orjson's shortest
    round-trip formatting (three times faster than pyarrow's); the text is written in order.

    ``rows`` must not use threads of its own that a fork would leave behind (a numba parallel
    loop): then ``processes=1`` computes and formats in threads. ``done(k)`` is called as each chunk
    of ``k`` rows is written. Returns the rows written.

    Examples
    --------
    >>> import io
    >>> import numpy as np
    >>> sink = io.BytesIO()
    >>> write_rows(sink, ["t", "y"], lambda a: [np.arange(a, a + 2.0), -np.zeros(2)], [0, 2], processes=1)
    4
    >>> sink.getvalue().decode().splitlines()
    ['t,y', '0,0', '1,0', '2,0', '3,0']
    """
    import multiprocessing

    workers = max(1, cpu_count() if processes is None else processes)
    if fmt != "csv" or workers < 2 or len(starts) < 2 or "fork" not in multiprocessing.get_all_start_methods():
        from serialdyn.parallel import ordered_map

        def computed() -> Iterator[Sequence[np.ndarray]]:
            for columns in ordered_map(rows, starts, 1 if processes == 1 else None):
                yield columns
                if done is not None:
                    done(len(columns[0]))

        return write_chunks(fh, names, computed(), fmt, units)
    import mmap
    from concurrent.futures import ProcessPoolExecutor

    names = list(names)
    for name in names:
        _csv_name(name)
    # The text comes back through memory shared with the workers, one slot per chunk in flight:
    # through the pool's pipe it would be pickled and copied four times more.
    longest = max((b - a for a, b in itertools.pairwise(starts)), default=0)
    capacity = CSV_CELL_BYTES * len(names) * longest + 64
    slots = 2 * workers + 2
    shared = mmap.mmap(-1, capacity * slots)
    _ROWS[:] = [names, units, rows, shared, capacity]
    fh.write((",".join(names) + "\n").encode())
    total = 0

    def put(future, slot: int) -> int:
        count, text = future.result()
        fh.write(memoryview(shared)[slot * capacity:slot * capacity + text] if isinstance(text, int) else text)
        if done is not None:
            done(count)
        return count

    try:
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork")) as pool:
            pending: deque = deque()
            for i, start in enumerate(starts):
                pending.append((pool.submit(_csv_rows, start, i % slots), i % slots))
                while len(pending) > 2 * workers:
                    total += put(*pending.popleft())
            while pending:
                total += put(*pending.popleft())
    finally:
        _ROWS.clear()
        shared.close()
    return total


CSV_CELL_BYTES = 25
"""The longest cell of a CSV row as orjson formats a double, with its separator
(``-1.2345678901234567e-308,``)."""

_ROWS: list = []
# Forked workers read the rows function and the shared slots from this list, inherited at the fork.


def _csv_lines(arrays: Sequence[np.ndarray]) -> bytes:
    """The rows of finite columns as orjson writes a (k, columns) array: ``[[a,b],[c,d]]`` with each
    row's brackets and commas in place of the CSV's line ends (``b"[["`` + rows + ``b"]]"``)."""
    import orjson

    # Adding 0.0 turns -0.0 into 0.0, which readers of the table would take for a sign.
    block = np.ascontiguousarray(np.column_stack(arrays) + 0.0)
    return orjson.dumps(block, option=orjson.OPT_SERIALIZE_NUMPY).replace(b"],[", b"\n")


def _csv_text(arrays: Sequence[np.ndarray]) -> bytes:
    """CSV rows of finite columns (k,), each value the shortest decimal that reads back to it."""
    if not len(arrays[0]):
        return b""
    return _csv_lines(arrays)[2:-2] + b"\n"


def _csv_rows(start: int, slot: int) -> tuple[int, bytes | int]:
    """The rows from ``start`` as CSV text, put in shared slot ``slot`` (then its length is returned)
    or, when longer than a slot, returned."""
    names, units, rows, shared, capacity = _ROWS
    arrays = _columns(names, list(rows(start)), units)
    if not len(arrays[0]):
        return 0, b""
    text = _csv_lines(arrays)
    size = len(text) - 3
    if size > capacity:
        return len(arrays[0]), text[2:-2] + b"\n"
    at = slot * capacity
    shared[at:at + size - 1] = memoryview(text)[2:-2]
    shared[at + size - 1] = 10
    return len(arrays[0]), size


def _npz_chunks(fh: BinaryIO, names: list[str], chunks: Iterator[list[np.ndarray]],
                units: Sequence[str] | None) -> int:
    import tempfile
    import zipfile

    rows = 0
    with tempfile.TemporaryDirectory(prefix="serialdyn-npz-") as tmp:
        raw = [open(Path(tmp) / f"{k}.raw", "wb") for k in range(len(names))]
        try:
            for arrays in chunks:
                rows += len(arrays[0])
                for out, a in zip(raw, arrays, strict=True):
                    out.write(np.ascontiguousarray(a, dtype="<f8").tobytes())
        finally:
            for out in raw:
                out.close()
        with zipfile.ZipFile(fh, "w", zipfile.ZIP_STORED, allowZip64=True) as zf:
            for k, name in enumerate(names):
                with zf.open(f"{name}.npy", "w", force_zip64=True) as entry:
                    np.lib.format.write_array_header_1_0(
                        entry, {"descr": "<f8", "fortran_order": False, "shape": (rows,)})
                    with open(Path(tmp) / f"{k}.raw", "rb") as src:
                        shutil.copyfileobj(src, entry, 1 << 20)
            if units is not None:
                with zf.open("__units__.npy", "w") as entry:
                    np.lib.format.write_array(entry, np.array(list(units)))
    return rows


def _schema(pa, names: Sequence[str], units: Sequence[str] | None):
    return pa.schema([pa.field(n, pa.float64(), metadata=None if units is None else {"unit": u})
                      for n, u in zip(names, units if units is not None else [None] * len(names), strict=True)])


def _csv_name(name: str) -> str:
    if any(c in name for c in ',"\n\r'):
        raise TableError(f"table: column name {name!r} cannot be a CSV header cell (comma, quote or newline)")
    return name


def read_table(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """The columns of a table written by :func:`write_table`, by name (format from the suffix).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> path = write_table(Path(tempfile.mkdtemp()) / "q.csv", ["t", "q1"], [[0.0, 0.1], [0.0, 0.25]])
    >>> {name: column.tolist() for name, column in read_table(path).items()}
    {'t': [0.0, 0.1], 'q1': [0.0, 0.25]}
    """
    path = Path(path)
    fmt = check_format(path.suffix.lstrip("."))
    if fmt == "npz":
        with np.load(path) as data:
            return {k: data[k] for k in data.files if k != "__units__"}
    if fmt == "parquet":
        import pyarrow.parquet as pq

        table = pq.read_table(path)
    else:
        import pyarrow as pa
        import pyarrow.csv as pcsv

        with open(path, "rb") as fh:
            names = fh.readline().decode().strip().split(",")
        convert = pcsv.ConvertOptions(column_types=dict.fromkeys(names, pa.float64()))
        table = pcsv.read_csv(path, convert_options=convert)
    return {n: table.column(n).to_numpy() for n in table.column_names}


__all__ = ["FORMATS", "TABLE_CHUNK", "TableError", "check_format", "read_table", "table_bytes", "write_chunks",
           "write_rows", "write_table"]
