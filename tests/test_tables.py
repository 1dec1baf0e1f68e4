"""Table writers: every format reads back to the same doubles bit for bit (CSV: -0.0 as 0.0), CSV is
what np.savetxt-style readers expect, chunks and threads change no byte, errors name the problem."""

import numpy as np
import pytest

from serialdyn.io.tables import FORMATS, TableError, read_table, write_table

SPECIAL = np.array([0.1, 1.0, -0.0, 1e-20, 123456789.123456789, np.pi, 2.0**60, 5e-324, -1.5e300, 1 / 3])


def columns(rows: int = 1000):
    rng = np.random.default_rng(7)
    t = np.arange(rows) * 1e-3
    cols = [t, rng.normal(size=rows), rng.normal(size=rows) * 10.0 ** rng.integers(-300, 300, rows)]
    cols[1][: SPECIAL.size] = SPECIAL
    return ["t", "q1", "Q1"], cols


@pytest.mark.parametrize("fmt", FORMATS)
def test_round_trip_bit_for_bit(tmp_path, fmt):
    names, cols = columns()
    path = write_table(tmp_path / f"table.{fmt}", names, cols, fmt, units=["s", "m", "N"], chunk=333)
    back = read_table(path)
    assert list(back) == names
    for name, col in zip(names, cols, strict=True):
        np.testing.assert_array_equal(back[name], col, err_msg=name)
        # Text turns -0.0 into 0.0; the binary formats keep every bit.
        assert np.signbit(back[name][col == 0]).any() == (fmt != "csv" and np.signbit(col[col == 0]).any()), name


def test_csv_is_a_plain_table(tmp_path):
    names, cols = columns(50)
    path = write_table(tmp_path / "t.csv", names, cols)
    text = path.read_text()
    assert text.splitlines()[0] == "t,q1,Q1" and len(text.splitlines()) == 51
    np.testing.assert_array_equal(np.loadtxt(path, delimiter=",", skiprows=1), np.column_stack(cols) + 0.0)
    assert "0.1," in text and ",-0," not in text


def test_chunks_and_threads_change_no_byte(tmp_path):
    names, cols = columns(5000)
    one = write_table(tmp_path / "a.csv", names, cols, chunk=5000, threads=1).read_bytes()
    assert write_table(tmp_path / "b.csv", names, cols, chunk=77, threads=3).read_bytes() == one


def test_units_and_empty_tables(tmp_path):
    import pyarrow.parquet as pq

    write_table(tmp_path / "u.parquet", ["t", "Q1"], [np.arange(3.0), np.ones(3)], "parquet", units=["s", "N m"])
    schema = pq.read_schema(tmp_path / "u.parquet")
    assert schema.field("Q1").metadata == {b"unit": b"N m"}
    with np.load(write_table(tmp_path / "u.npz", ["t"], [np.arange(3.0)], "npz", units=["s"])) as data:
        assert list(data["__units__"]) == ["s"]
    for fmt in FORMATS:
        back = read_table(write_table(tmp_path / f"e.{fmt}", ["t", "x"], [np.zeros(0), np.zeros(0)], fmt))
        assert list(back) == ["t", "x"] and all(v.shape == (0,) for v in back.values()), fmt


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"fmt": "xlsx"}, "unknown table format 'xlsx'; expected one of csv, parquet, npz"),
    ({"names": ["t"]}, "1 column names for 2 columns"),
    ({"names": ["t", "t"]}, "column names repeat"),
    ({"units": ["s"]}, "1 units for 2 columns"),
    ({"columns": [np.zeros(3), np.zeros(4)]}, r"one length; got t \(3,\), x \(4,\)"),
    ({"names": ["t", "a,b"]}, "cannot be a CSV header cell"),
    ({"chunk": 0}, "chunk must be a positive"),
])
def test_errors(tmp_path, kwargs, message):
    args = {"names": ["t", "x"], "columns": [np.zeros(3), np.zeros(3)], "fmt": "csv", **kwargs}
    with pytest.raises(TableError, match=message):
        write_table(tmp_path / "bad.csv", args.pop("names"), args.pop("columns"), **args)


@pytest.mark.parametrize("fmt", FORMATS)
def test_bytes_are_the_file(tmp_path, fmt):
    from serialdyn.io.tables import table_bytes

    names, cols = columns(300)
    data = table_bytes(names, cols, fmt)
    if fmt != "npz":  # a zip archive stamps its members with the time
        assert data == write_table(tmp_path / f"f.{fmt}", names, cols, fmt).read_bytes()
    (tmp_path / f"g.{fmt}").write_bytes(data)
    np.testing.assert_array_equal(read_table(tmp_path / f"g.{fmt}")["q1"], cols[1])


def test_rows_formatted_in_processes_are_the_rows_formatted_in_one(tmp_path):
    """The forked writer hands its text back through shared slots sized by the chunks; a chunk longer
    than a slot (the last one here) comes back whole another way, with the same bytes."""
    import io

    from serialdyn.io.tables import write_rows

    names, cols = columns(5000)
    starts = [0, 100, 200, 300, 400]

    def rows(a: int):
        b = 5000 if a == starts[-1] else a + 100
        return [c[a:b] for c in cols]

    forked, even = io.BytesIO(), io.BytesIO()
    assert write_rows(forked, names, rows, starts, processes=2) == 5000
    assert write_rows(even, names, lambda a: [c[a:a + 100] for c in cols], range(0, 5000, 100), processes=2) == 5000
    assert forked.getvalue() == even.getvalue()
    np.testing.assert_array_equal(np.loadtxt(io.BytesIO(forked.getvalue()), delimiter=",", skiprows=1),
                                  np.column_stack(cols) + 0.0)


@pytest.mark.parametrize("fmt", FORMATS)
def test_a_streamed_table_goes_to_disk_while_written_and_reads_back(tmp_path, monkeypatch, fmt):
    """Through the output folder's write-behind file (flushed every few bytes here), every format,
    whose writers seek and tell on the file, reads back the same doubles."""
    from serialdyn.io import output
    from serialdyn.io.tables import write_chunks

    monkeypatch.setattr(output, "WRITE_BEHIND", 4096)
    synced = []
    monkeypatch.setattr(output.os, "fdatasync", synced.append)
    names, cols = columns(20000)
    chunks = [[c[a:a + 3000] for c in cols] for a in range(0, 20000, 3000)]
    output.write_folder(tmp_path / "out", {f"table.{fmt}": lambda fh: write_chunks(fh, names, chunks, fmt)})
    back = read_table(tmp_path / "out" / f"table.{fmt}")
    for name, col in zip(names, cols, strict=True):
        np.testing.assert_array_equal(back[name], col + (0.0 if fmt == "csv" else -0.0), err_msg=name)
    assert synced, "no data was sent to disk before the end"
