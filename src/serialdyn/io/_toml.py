"""Reading TOML descriptions with located errors.

``tomllib`` returns plain dicts without positions; :class:`TomlLines` finds the line of a table
or key by scanning the text, which is enough to send a user to the right place. :class:`Table`
reads one table's keys with type checks and reports unknown keys.
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from serialdyn.io._geometry import ROTATIONS, cos_sin_degrees
from serialdyn.io.errors import DescriptionError
from serialdyn.model import MAX_NUMBER, inertia_about_origin

Path_ = tuple[str | int, ...]

_ARRAY_HEADER = re.compile(r"^\[\[\s*(.+?)\s*\]\]")
_TABLE_HEADER = re.compile(r"^\[\s*([^\[\]]+?)\s*\]")
_KEY = re.compile(r"""^((?:[A-Za-z0-9_\-]+|"[^"]*"|'[^']*')(?:\s*\.\s*(?:[A-Za-z0-9_\-]+|"[^"]*"|'[^']*'))*)\s*=""")
_TOML_POSITION = re.compile(r"\(at line (\d+), column (\d+)\)")


def _key_parts(dotted: str) -> tuple[str, ...]:
    parts = re.findall(r"""[A-Za-z0-9_\-]+|"[^"]*"|'[^']*'""", dotted)
    return tuple(p[1:-1] if p[0] in "\"'" else p for p in parts)


def _depth_change(text: str) -> int:
    """Net count of opening brackets and braces outside strings and comments."""
    depth = 0
    quote = ""
    i = 0
    while i < len(text):
        ch = text[i]
        if quote:
            if ch == "\\" and quote == '"':
                i += 1
            elif ch == quote:
                quote = ""
        elif ch in "\"'":
            quote = ch
        elif ch == "#":
            break
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        i += 1
    return depth


class TomlLines:
    """Line numbers of the tables and keys of a TOML text.

    Paths follow the parsed data: ``("body", 2, "mass")`` is the key ``mass`` of the third
    ``[[body]]`` table. :meth:`line` falls back to the nearest enclosing table or key.
    """

    def __init__(self, text: str):
        self._lines: dict[Path_, int] = {}
        counters: dict[Path_, int] = {}
        table: Path_ = ()
        depth = 0
        multiline = ""
        for number, raw in enumerate(text.splitlines(), start=1):
            line = raw.strip()
            if multiline:
                if line.count(multiline) % 2 == 1:
                    multiline = ""
                continue
            if depth > 0:
                depth += _depth_change(line)
                continue
            if not line or line.startswith("#"):
                continue
            array = _ARRAY_HEADER.match(line)
            header = None if array else _TABLE_HEADER.match(line)
            if array or header:
                parts = _key_parts((array or header).group(1))
                resolved = (*self._resolve(parts[:-1], counters), parts[-1])
                if array:
                    index = counters.get(resolved, -1) + 1
                    counters[resolved] = index
                    self._lines.setdefault(resolved, number)
                    resolved = (*resolved, index)
                table = resolved
                self._lines.setdefault(table, number)
                continue
            key = _KEY.match(line)
            if key:
                self._lines.setdefault(table + _key_parts(key.group(1)), number)
                rest = line[key.end():]
                for quote in ('"""', "'''"):
                    if rest.count(quote) % 2 == 1:
                        multiline = quote
                depth = _depth_change(rest)

    @staticmethod
    def _resolve(parts: tuple[str, ...], counters: dict[Path_, int]) -> Path_:
        resolved: Path_ = ()
        for part in parts:
            resolved = (*resolved, part)
            if resolved in counters:
                resolved = (*resolved, counters[resolved])
        return resolved

    def line(self, path: Path_) -> int | None:
        for end in range(len(path), 0, -1):
            found = self._lines.get(tuple(path[:end]))
            if found is not None:
                return found
        return None


class Source:
    """A parsed TOML file: its data and where its keys are."""

    def __init__(self, path: str | Path, text: str):
        self.path = path
        try:
            self.data = toml_loads(text)
        except tomllib.TOMLDecodeError as exc:
            message = str(exc)
            found = _TOML_POSITION.search(message)
            line = int(found.group(1)) if found else None
            what = _TOML_POSITION.sub("", message).strip()
            raise DescriptionError(f"invalid TOML: {what}", file=path, line=line) from None
        except RecursionError:
            raise DescriptionError("invalid TOML: nested too deeply for the reader", file=path) from None
        self.lines = TomlLines(text)

    def error(self, path: Path_, element: str | None, what: str) -> DescriptionError:
        return DescriptionError(what, file=self.path, line=self.lines.line(path), element=element)


class Table:
    """Typed access to one TOML table; :meth:`finish` rejects the keys nobody asked for."""

    def __init__(self, source: Source, data: Any, path: Path_, element: str | None):
        self.source = source
        self.path = path
        self.element = element
        if not isinstance(data, dict):
            raise source.error(path, element, f"expected a table, got {_describe(data)}")
        self.data = data
        self._known: list[str] = []

    def error(self, key: str | None, what: str) -> DescriptionError:
        """An error located at ``key`` (or at the table) whose message starts with the key."""
        return self.error_at(key, what if key is None else f"{key}: {what}")

    def error_at(self, key: str | None, what: str) -> DescriptionError:
        """An error located at ``key`` if the table has it, else at the table itself."""
        path = self.path if key is None or key not in self.data else (*self.path, key)
        return self.source.error(path, self.element, what)

    def has(self, key: str) -> bool:
        self._known.append(key)
        return key in self.data

    def get(self, key: str, convert: Callable[[Any, Callable[[str], DescriptionError]], Any], default: Any = None,
            required: bool = False) -> Any:
        self._known.append(key)
        if key not in self.data:
            if required:
                raise self.error(None, f"missing key {key!r}")
            return default
        return convert(self.data[key], lambda what: self.error(key, what))

    def finish(self) -> None:
        unknown = [k for k in self.data if k not in self._known]
        if unknown:
            valid = ", ".join(dict.fromkeys(self._known))
            raise self.error(unknown[0], f"unknown key; expected one of: {valid}")


def _describe(value: Any) -> str:
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return f"an array of {len(value)}"
    if isinstance(value, str):
        return f"the string {value!r}"
    return repr(value)


Err = Callable[[str], DescriptionError]


TOML_INT_MAX = 2**63 - 1
"""TOML integers are 64-bit; Python's reader returns larger ones, which no float can hold."""


def _tame(value: Any) -> Any:
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > TOML_INT_MAX:
        return math.inf if value > 0 else -math.inf
    if isinstance(value, dict):
        return {k: _tame(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_tame(v) for v in value]
    return value


def toml_loads(text: str) -> dict:
    """``tomllib.loads``, with integers beyond TOML's 64 bits made infinite, so that the checks of
    finite numbers refuse them by name rather than an OverflowError deep in the model."""
    return _tame(tomllib.loads(text))


def number(value: Any, err: Err) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise err(f"expected a number, got {_describe(value)}")
    value = float(value)
    if not math.isfinite(value):
        raise err(f"expected a finite number, got {value}")
    if abs(value) > MAX_NUMBER:
        raise err(f"{value:g} is out of the valid range: |value| <= {MAX_NUMBER:g} (SI units)")
    return value


def string(value: Any, err: Err) -> str:
    if not isinstance(value, str) or not value:
        raise err(f"expected a non-empty string, got {_describe(value)}")
    return value


def choice(*options: str) -> Callable[[Any, Err], str]:
    def convert(value: Any, err: Err) -> str:
        text = string(value, err)
        if text not in options:
            raise err(f"expected one of {', '.join(repr(o) for o in options)}, got {text!r}")
        return text
    return convert


def vec3(value: Any, err: Err) -> np.ndarray:
    if not isinstance(value, list) or len(value) != 3:
        raise err(f"expected an array of 3 numbers, got {_describe(value)}")
    return np.array([number(v, lambda what, i=i: err(f"entry {i + 1}: {what}")) for i, v in enumerate(value)])


def matrix3(value: Any, err: Err) -> np.ndarray:
    if not isinstance(value, list) or len(value) != 3 or not all(isinstance(r, list) for r in value):
        raise err(f"expected a 3x3 matrix (an array of 3 rows of 3 numbers), got {_describe(value)}")
    return np.array([vec3(row, lambda what, i=i: err(f"row {i + 1}: {what}")) for i, row in enumerate(value)])


def rotation(value: Any, err: Err) -> np.ndarray:
    """The paper's constant rotation ``a_k``: a 3x3 matrix, or a product of elementary rotations.

    ``[["y", 90], ["z", 90]]`` is ``a_y^{90} a_z^{90}``, where ``a_z^theta`` is the paper's
    ``[[c, s, 0], [-s, c, 0], [0, 0, 1]]`` (coordinates in the turned frame), angles in degrees.
    """
    if isinstance(value, list) and value and all(isinstance(v, list) and v and isinstance(v[0], str)
                                                  for v in value):
        result = np.eye(3)
        for i, step in enumerate(value):
            if len(step) != 2 or step[0] not in ROTATIONS:
                raise err(f"step {i + 1}: expected [axis, degrees] with axis 'x', 'y' or 'z', got {step!r}")
            c, s = cos_sin_degrees(number(step[1], lambda what, i=i: err(f"step {i + 1}: angle: {what}")))
            result = result @ ROTATIONS[step[0]](c, s).T
        return result
    if isinstance(value, list) and len(value) == 3 and all(isinstance(r, list) for r in value):
        return matrix3(value, err)
    raise err("expected a 3x3 matrix or a list of elementary rotations such as [[\"y\", 90], [\"z\", 90]] "
              f"(degrees), got {_describe(value)}")


_INERTIA_KEYS = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")


def inertia_matrix(value: Any, err: Err) -> np.ndarray:
    """A 3x3 matrix, or a table ``{ixx, iyy, izz, ixy, ixz, iyz}`` (products default to 0)."""
    if isinstance(value, dict):
        unknown = [k for k in value if k not in _INERTIA_KEYS]
        if unknown:
            raise err(f"unknown key {unknown[0]!r}; expected {', '.join(_INERTIA_KEYS)}")
        for k in _INERTIA_KEYS[:3]:
            if k not in value:
                raise err(f"missing key {k!r} (the moments ixx, iyy, izz are required)")
        v = {k: number(value.get(k, 0.0), lambda what, k=k: err(f"{k}: {what}")) for k in _INERTIA_KEYS}
        return np.array([[v["ixx"], v["ixy"], v["ixz"]], [v["ixy"], v["iyy"], v["iyz"]],
                         [v["ixz"], v["iyz"], v["izz"]]])
    if isinstance(value, list):
        return matrix3(value, err)
    raise err(f"expected a 3x3 matrix or a table {{ixx, iyy, izz, ixy, ixz, iyz}}, got {_describe(value)}")


def read_inertia(table: Table, mass: float, com: np.ndarray) -> tuple[np.ndarray, str | None]:
    """The inertia about the frame origin from ``inertia_origin`` or ``inertia_com`` (kg m^2).

    Returns the matrix and the key it came from (None: no inertia given, a point mass).
    """
    about_origin = table.get("inertia_origin", inertia_matrix)
    about_com = table.get("inertia_com", inertia_matrix)
    if about_origin is not None and about_com is not None:
        raise table.error("inertia_com", "give the inertia about the origin (inertia_origin) or about the "
                                         "centre of mass (inertia_com), not both")
    if about_origin is not None:
        return about_origin, "inertia_origin"
    return inertia_about_origin(mass, com, np.zeros((3, 3)) if about_com is None else about_com), (
        None if about_com is None else "inertia_com")


def array_of_tables(source: Source, data: dict, key: str, element: str, required: bool = True) -> list[Table]:
    """The tables of ``[[key]]``, each named ``element N``."""
    if key not in data:
        if required:
            raise source.error((), None, f"missing [[{key}]] tables")
        return []
    value = data[key]
    if not isinstance(value, list) or not value:
        raise source.error((key,), None, f"{key}: expected one or more [[{key}]] tables, got {_describe(value)}")
    return [Table(source, v, (key, i), f"{element} {i + 1}") for i, v in enumerate(value)]
