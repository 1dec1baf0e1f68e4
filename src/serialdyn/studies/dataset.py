"""The Parquet dataset a sweep streams its rows into, one file per finished batch.

``DIR/variants/`` holds ``part-<first id>-<token>.parquet`` files, each written to a temporary name
and renamed when complete (a killed run leaves whole files only), and ``_study.json``, the fingerprint
of what the rows were computed from (robot, seam, weld settings and the design's variants). Readers
such as ``pyarrow.dataset.dataset(DIR / "variants")`` skip the files starting with ``_``.

A resumed sweep reads the ids already stored and computes the others; a fingerprint that differs
(another robot, seam or design) is an error rather than a table mixing two studies.
"""

from __future__ import annotations

import json
import os
import secrets
from pathlib import Path

import numpy as np

MANIFEST = "_study.json"


class DatasetError(OSError):
    """The dataset cannot be used or written: the message names the folder and what to do.

    Examples
    --------
    >>> err = DatasetError("out/variants: written for another study; choose another --out")
    >>> isinstance(err, OSError), str(err).split(":")[0]
    (True, 'out/variants')
    """


def schema(variables: dict[str, bool], metric_names: tuple[str, ...]):
    """The table's columns: ``variant`` (its id), the variables (string for a listed pattern, else
    float64), ``reachable``, ``failure``, ``samples`` and the metrics (float64).

    ``variables`` maps each variable's name to whether it is categorical.
    """
    import pyarrow as pa

    fields = [pa.field("variant", pa.int64())]
    fields += [pa.field(name, pa.string() if cat else pa.float64()) for name, cat in variables.items()]
    fields += [pa.field("reachable", pa.bool_()), pa.field("failure", pa.string()),
               pa.field("samples", pa.int64())]
    fields += [pa.field(name, pa.float64()) for name in metric_names]
    return pa.schema(fields)


class Dataset:
    """The rows of one sweep in ``folder`` (created on the first write)."""

    def __init__(self, folder: Path, schema, fingerprint: str, total: int):
        self.folder = Path(folder)
        self.schema = schema
        self.fingerprint = fingerprint
        self.total = total

    # -- reading ------------------------------------------------------------------------------------
    def parts(self) -> list[Path]:
        if not self.folder.is_dir():
            return []
        return sorted(p for p in self.folder.iterdir() if p.name.startswith("part-") and p.suffix == ".parquet")

    def exists(self) -> bool:
        return bool(self.parts()) or (self.folder / MANIFEST).exists()

    def check_fingerprint(self) -> None:
        """Raise :class:`DatasetError` when the stored rows belong to another study."""
        path = self.folder / MANIFEST
        if not path.exists():
            if self.parts():
                raise DatasetError(f"{self.folder}: Parquet parts without {MANIFEST}; not a sweep's dataset")
            return
        try:
            stored = json.loads(path.read_text())["fingerprint"]
        except (OSError, ValueError, KeyError) as exc:
            raise DatasetError(f"{path}: unreadable ({exc})") from None
        if stored != self.fingerprint:
            raise DatasetError(f"{self.folder}: the stored variants were computed from another robot, seam or "
                               "design (the study's fingerprint differs); --resume continues the same study only: "
                               "choose another --out")

    def read(self):
        """All stored rows as a ``pyarrow.Table`` sorted by variant id (the dataset's schema)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        tables = [pq.read_table(p, schema=self.schema) for p in self.parts()]
        if not tables:
            return self.schema.empty_table()
        table = pa.concat_tables(tables)
        return table.sort_by("variant")

    def stored_ids(self) -> np.ndarray:
        import pyarrow.parquet as pq

        ids = [pq.read_table(p, columns=["variant"]).column("variant").to_numpy() for p in self.parts()]
        return np.concatenate(ids) if ids else np.zeros(0, dtype=np.int64)

    # -- writing ------------------------------------------------------------------------------------
    def start(self) -> None:
        """Create the folder and its manifest (kept when it already holds this study)."""
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            if not (self.folder / MANIFEST).exists():
                self._atomic(MANIFEST, json.dumps({"fingerprint": self.fingerprint, "variants": self.total},
                                                  indent=1).encode(), sync=True)
        except OSError as exc:
            raise DatasetError(f"{self.folder}: cannot write the dataset ({exc})") from None

    def write(self, rows: list[dict]) -> Path:
        """One part file with ``rows`` (dicts holding every column), complete or not at all."""
        import io

        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pylist(rows, schema=self.schema)
        buf = io.BytesIO()
        pq.write_table(table, buf)
        first = int(rows[0]["variant"])
        name = f"part-{first:09d}-{secrets.token_hex(4)}.parquet"
        try:
            self._atomic(name, buf.getvalue())
        except OSError as exc:
            raise DatasetError(f"{self.folder}: cannot write {name} ({exc})") from None
        return self.folder / name

    def _atomic(self, name: str, content: bytes, sync: bool = False) -> None:
        """Write ``name`` through a temporary file renamed when complete: a killed process leaves the whole
        file or none. ``sync`` also survives a power failure; the parts go without it, since an fsync
        per batch would make the client, which stores one batch at a time, the limit of a large cluster."""
        tmp = self.folder / f".{name}.{secrets.token_hex(4)}.tmp"
        try:
            with open(tmp, "wb") as fh:
                fh.write(content)
                if sync:
                    fh.flush()
                    os.fsync(fh.fileno())
            os.replace(tmp, self.folder / name)
        finally:
            tmp.unlink(missing_ok=True)
