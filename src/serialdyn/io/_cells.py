"""Cells of the CSV files (DH tables, motions): split and read as numbers with located errors."""

from __future__ import annotations

import csv
import os

from serialdyn.io.errors import DescriptionError


def split_row(line: str, path: str | os.PathLike, number: int) -> list[str]:
    """The stripped cells of one CSV line; an unreadable line (a cell over the csv module's field
    limit of 131,072 characters, a stray quote) is a located DescriptionError."""
    try:
        return [c.strip() for c in next(csv.reader([line]))]
    except csv.Error as exc:
        raise DescriptionError(f"cannot split the line into cells ({exc}; {len(line)} characters)", file=path,
                               line=number) from None


def number(text: str) -> float:
    """``float(text)`` for a number as written in a data file: no digit separators (``1_000`` is
    Python syntax, not CSV), no inner spaces. Raises ValueError otherwise."""
    if "_" in text or any(c.isspace() for c in text.strip()):
        raise ValueError(text)
    return float(text)
