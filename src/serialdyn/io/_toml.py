"""The one TOML reader of serialdyn: every input file in TOML (robot descriptions, seam files, and
any later scenario or study file) is read through it, and every error names the file, the line
and the key, with what was expected.

``tomllib`` parses; it returns plain dicts without positions, so :class:`TomlLines` finds the line
of each table and key by scanning the text, which is enough to send a user to the right place.

Use::

    doc = read_toml("cell.toml")                 # or parse_toml(text, "cell.toml")
    top = doc.root                               # the top-level table
    speed = top.number("speed", "the travel speed, m/s", minimum=0.0, strict=True)
    for body in doc.tables("body", "body"):      # [[body]] tables, named "body 1", "body 2", ...
        mass = body.get("mass", number, required=True)
        body.finish()                            # unknown keys are errors
    top.finish()

Every getter raises ``doc.error_type`` (a subclass of :class:`serialdyn.io.errors.InputError`,
chosen by the caller: :class:`~serialdyn.io.errors.DescriptionError` by default) with the message
``FILE:LINE: ELEMENT: KEY: WHAT``. Converters such as :func:`number`, :func:`vec3` and
:func:`rotation` take ``(value, err)`` and raise ``err(what)``; :meth:`Table.get` passes them an
``err`` located at the key.
"""

from __future__ import annotations

import math
import os
import re
import tomllib
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from serialdyn.io._geometry import ROTATIONS, cos_sin_degrees
from serialdyn.io.errors import DescriptionError, InputError
from serialdyn.model import MAX_NUMBER, inertia_about_origin

Path_ = tuple[str | int, ...]

MAX_COORDINATE = 1e6
"""Largest coordinate of a point or vector of a file, m (a seam longer than 1000 km is no weld)."""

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


def read_toml(path: str | os.PathLike, error_type: type[InputError] = DescriptionError) -> Document:
    """Read and parse a TOML file; a missing, unreadable or malformed file raises ``error_type``.

    Examples
    --------
    >>> doc = read_toml("examples/seams/paper.toml")
    >>> doc.data["seam"]["type"], doc.lines.line(("seam", "type"))
    ('ellipse', 12)
    >>> read_toml("no_such.toml")
    Traceback (most recent call last):
        ...
    serialdyn.io.errors.DescriptionError: no_such.toml: no such file
    """
    return Document(os.fspath(path), read_input_text(path, error_type), error_type)


def read_input_text(path: str | os.PathLike, error_type: type[InputError] = DescriptionError) -> str:
    """The text of an input file, UTF-8 with or without a byte-order mark; a missing, unreadable or
    undecodable file raises ``error_type`` naming it (what every reader of input files uses).

    Examples
    --------
    >>> read_input_text("examples/seams/paper.toml").splitlines()[0][:1]
    '#'
    >>> read_input_text("no_such.toml")
    Traceback (most recent call last):
        ...
    serialdyn.io.errors.DescriptionError: no_such.toml: no such file
    """
    text_path = os.fspath(path)
    try:
        return Path(text_path).read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise error_type("no such file", file=text_path) from None
    except UnicodeDecodeError as exc:
        raise error_type(f"not UTF-8 text (byte {exc.start})", file=text_path) from None
    except IsADirectoryError:
        raise error_type("is a folder, not a file", file=text_path) from None
    except OSError as exc:
        raise error_type(f"cannot read: {exc.strerror}", file=text_path) from None


def parse_toml(text: str, source: str | os.PathLike = "<text>",
               error_type: type[InputError] = DescriptionError) -> Document:
    """Parse TOML text; errors name ``source`` as the file.

    Examples
    --------
    >>> doc = parse_toml("[arm]\\nmass = 1.5\\n", "arm.toml")
    >>> doc.table("arm").number("mass", "the mass, kg", minimum=0.0)
    1.5
    >>> parse_toml("[arm\\n", "arm.toml")
    Traceback (most recent call last):
        ...
    serialdyn.io.errors.DescriptionError: arm.toml:1: invalid TOML: Expected ']' at the end of a table declaration
    """
    return Document(source, text, error_type)


class Document:
    """A parsed TOML file: its data, where its keys are, and the errors that point there.

    Attributes
    ----------
    path : str
        The file, as given (used in every error).
    data : dict
        What ``tomllib`` parsed.
    lines : TomlLines
    error_type : type
        The :class:`~serialdyn.io.errors.InputError` subclass raised for this file.

    Examples
    --------
    >>> doc = Document("cell.toml", 'title = "cell"\\n[[body]]\\nmass = 2.0\\n[[body]]\\nmass = "heavy"\\n')
    >>> [table.element for table in doc.tables("body", "body")]
    ['body 1', 'body 2']
    >>> print(doc.error(("body", 1, "mass"), "body 2", "mass: expected a number"))
    cell.toml:5: body 2: mass: expected a number
    """

    def __init__(self, path: str | os.PathLike, text: str, error_type: type[InputError] = DescriptionError):
        self.path = os.fspath(path)
        self.error_type = error_type
        try:
            self.data = toml_loads(text)
        except tomllib.TOMLDecodeError as exc:
            message = str(exc)
            found = _TOML_POSITION.search(message)
            line = int(found.group(1)) if found else None
            what = _TOML_POSITION.sub("", message).strip()
            raise error_type(f"invalid TOML: {what}", file=self.path, line=line) from None
        except RecursionError:
            raise error_type("invalid TOML: nested too deeply for the reader", file=self.path) from None
        self.lines = TomlLines(text)

    def error(self, path: Path_, element: str | None, what: str) -> InputError:
        """An error at the table or key ``path`` (``("body", 2, "mass")``) or the nearest enclosing one."""
        return self.error_type(what, file=self.path, line=self.lines.line(path), element=element)

    @property
    def root(self) -> Table:
        """The top-level table (its errors name the key alone)."""
        return Table(self, self.data, (), None)

    def table(self, key: str, element: str | None = None) -> Table | None:
        """The top-level table ``[key]`` (None when absent), named ``element`` (default ``[key]``)."""
        return self.root.subtable(key, element)

    def tables(self, key: str, element: str, required: bool = False) -> list[Table]:
        """The tables of ``[[key]]``, each named ``element N`` (see :func:`array_of_tables`)."""
        return array_of_tables(self, self.data, key, element, required)


_MISSING = object()


class Table:
    """Typed access to one TOML table, with errors located at its keys.

    :meth:`get` reads a key through a converter; :meth:`number`, :meth:`vec3`, :meth:`string` and
    :meth:`points` read with a description of what is expected (``"the travel speed, m/s"``).
    :meth:`finish` rejects the keys nobody asked for, :meth:`check_keys` the keys not in a list.
    :meth:`override` replaces a value by one from elsewhere (a command-line option), whose errors
    then name that origin instead of the file.

    Examples
    --------
    >>> table = parse_toml("speed = 0.02\\nstart = [0.1, 0.0, 0.2]\\n", "seam.toml").root
    >>> table.number("speed", "the travel speed, m/s", minimum=0.0, strict=True)
    0.02
    >>> table.vec3("start")
    array([0.1, 0. , 0.2])
    >>> table.number("end", "the end, m")
    Traceback (most recent call last):
        ...
    serialdyn.io.errors.DescriptionError: seam.toml: missing key 'end': expected the end, m
    """

    def __init__(self, source: Document, data: Any, path: Path_, element: str | None):
        self.source = source
        self.path = path
        self.element = element
        if not isinstance(data, dict):
            raise source.error(path, element, f"expected a table, got {_describe(data)}")
        self.data = dict(data)
        self._known: list[str] = []
        self._origin: dict[str, str] = {}

    def error(self, key: str | None, what: str) -> InputError:
        """An error located at ``key`` (or at the table) whose message starts with the key."""
        if key is not None and key in self._origin:
            return self.source.error_type(what, element=self._origin[key])
        return self.error_at(key, what if key is None else f"{key}: {what}")

    def error_at(self, key: str | None, what: str) -> InputError:
        """An error located at ``key`` if the table has it, else at the table itself."""
        path = self.path if key is None or key not in self.data else (*self.path, key)
        return self.source.error(path, self.element, what)

    def where(self, key: str) -> str:
        """Where ``key`` came from, for errors found later: ``FILE:LINE: [table]: key``, or the
        command-line option that gave its value."""
        if key in self._origin:
            return self._origin[key]
        return str(self.error_at(key, key))

    def has(self, key: str) -> bool:
        self._known.append(key)
        return key in self.data

    def get(self, key: str, convert: Callable[[Any, Callable[[str], InputError]], Any] | None = None,
            default: Any = None, required: bool = False) -> Any:
        """The value of ``key`` through ``convert(value, err)`` (the raw value without one)."""
        self._known.append(key)
        if key not in self.data:
            if required:
                raise self.error(None, f"missing key {key!r}")
            return default
        value = self.data[key]
        return value if convert is None else convert(value, lambda what: self.error(key, what))

    def override(self, key: str, value: Any, origin: str) -> None:
        """Replace ``key`` by ``value`` (None removes it), given by ``origin`` (``--speed``)."""
        if value is None:
            self.data.pop(key, None)
            self._origin.pop(key, None)
        else:
            self.data[key] = value
            self._origin[key] = origin

    def finish(self) -> None:
        unknown = [k for k in self.data if k not in self._known]
        if unknown:
            valid = ", ".join(dict.fromkeys(self._known))
            raise self.error(unknown[0], f"unknown key; expected one of: {valid}")

    def check_keys(self, allowed: Iterable[str]) -> None:
        """Reject the keys not in ``allowed`` (and count those as asked for)."""
        allowed = list(allowed)
        self._known.extend(allowed)
        for key in self.data:
            if key not in allowed:
                raise self.error(key, f"unknown key; expected one of: {', '.join(sorted(allowed))}")

    def _required(self, key: str, what: str, default: Any) -> bool:
        """Whether ``key`` is there; raises for a missing key without default."""
        self._known.append(key)
        if key in self.data:
            return True
        if default is _MISSING:
            raise self.error(None, f"missing key {key!r}: expected {what}")
        return False

    def number(self, key: str, what: str = "a number", default: Any = _MISSING, minimum: float | None = None,
               strict: bool = False, maximum: float | None = None) -> float | None:
        """A finite number (``> minimum`` when ``strict``, else ``>= minimum``; at most ``maximum``, and
        of magnitude at most :data:`serialdyn.model.MAX_NUMBER`); ``default`` when absent (None
        allowed: an optional key)."""
        if not self._required(key, what, default):
            return None if default is None else float(default)
        value = self.data[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(key, f"expected {what}, got {value!r}")
        x = float(value)
        if not math.isfinite(x) or (minimum is not None and (x <= minimum if strict else x < minimum)):
            bound = "" if minimum is None else f" {'>' if strict else '>='} {minimum:g}"
            raise self.error(key, f"expected {what}: a finite number{bound}, got {value!r}")
        if maximum is not None and x > maximum:
            raise self.error(key, f"expected {what}: at most {maximum:g}, got {value!r}")
        if abs(x) > MAX_NUMBER:
            raise self.error(key, f"expected {what}: a number of magnitude at most {MAX_NUMBER:g}, got {value!r}")
        return x

    def vec3(self, key: str, what: str = "3 numbers [x, y, z]", default: Any = _MISSING) -> np.ndarray | None:
        """Three finite numbers; ``default`` when absent."""
        if not self._required(key, what, default):
            return default
        value = self.data[key]
        if (not isinstance(value, list) or len(value) != 3
                or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)
                or not all(math.isfinite(float(v)) for v in value)):
            raise self.error(key, f"expected {what}, got {value!r}")
        if not all(abs(float(v)) <= MAX_COORDINATE for v in value):
            raise self.error(key, f"expected {what}, each |value| <= {MAX_COORDINATE:g}, got {value!r}")
        return np.array(value, dtype=float)

    def points(self, key: str, minimum: int, what: str = "points [x, y, z] in m") -> np.ndarray:
        """A list of at least ``minimum`` points of 3 numbers, shape (k, 3)."""
        self._required(key, f"a list of at least {minimum} {what}", _MISSING)
        value = self.data[key]
        if not isinstance(value, list) or len(value) < minimum:
            raise self.error(key, f"expected a list of at least {minimum} {what}, got {value!r}")
        for i, p in enumerate(value):
            if (not isinstance(p, list) or len(p) != 3
                    or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in p)
                    or not all(math.isfinite(float(v)) and abs(float(v)) <= MAX_COORDINATE for v in p)):
                raise self.error(key, f"point {i + 1}: expected [x, y, z] in m (finite, each |value| <= "
                                      f"{MAX_COORDINATE:g}), got {p!r}")
        return np.array(value, dtype=float)

    def string(self, key: str, choices: Sequence[str] | None = None, default: Any = _MISSING) -> str | None:
        """A string (one of ``choices`` when given); ``default`` when absent."""
        what = "one of " + ", ".join(choices) if choices else "a non-empty string"
        if not self._required(key, what, default):
            return default
        value = self.data[key]
        if not isinstance(value, str) or (choices and value not in choices) or not value:
            raise self.error(key, f"expected {what}, got {value!r}")
        return value

    def subtable(self, key: str, element: str | None = None) -> Table | None:
        """The table at ``key`` (None when absent), named ``element`` (default ``[dotted.path]``)."""
        self._known.append(key)
        path = (*self.path, key)
        name = element or f"[{table_name(path)}]"
        if key not in self.data:
            return None
        if not isinstance(self.data[key], dict):
            raise self.error(key, f"expected a table {name}, got {_describe(self.data[key])}")
        return Table(self.source, self.data[key], path, name)

    def empty(self, key: str, element: str | None = None) -> Table:
        """An empty table at ``key``, for values given elsewhere (:meth:`override`)."""
        path = (*self.path, key)
        return Table(self.source, {}, path, element or f"[{table_name(path)}]")

    def tables(self, key: str, required: bool = True) -> list[Table]:
        """The tables of an array of tables ``key``, each named ``[dotted.key[N]]``."""
        self._known.append(key)
        name = table_name((*self.path, key))
        if key not in self.data:
            if required:
                raise self.error(None, f"missing key {key!r}: expected [[{name}]] tables")
            return []
        value = self.data[key]
        if not isinstance(value, list) or not value or not all(isinstance(v, dict) for v in value):
            raise self.error(key, f"expected [[{name}]] tables, one or more")
        return [Table(self.source, v, (*self.path, key, i), f"[{table_name((*self.path, key, i))}]")
                for i, v in enumerate(value)]


def table_name(path: Path_) -> str:
    """``("seam", "segment", 1)`` -> ``seam.segment[2]`` (1-based, as a user counts)."""
    parts: list[str] = []
    for p in path:
        if isinstance(p, int):
            parts[-1] += f"[{p + 1}]"
        else:
            parts.append(str(p))
    return ".".join(parts)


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


Err = Callable[[str], InputError]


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


def array_of_tables(source: Document, data: dict, key: str, element: str, required: bool = True) -> list[Table]:
    """The tables of ``[[key]]``, each named ``element N``."""
    if key not in data:
        if required:
            raise source.error((), None, f"missing [[{key}]] tables")
        return []
    value = data[key]
    if not isinstance(value, list) or not value:
        raise source.error((key,), None, f"{key}: expected one or more [[{key}]] tables, got {_describe(value)}")
    return [Table(source, v, (key, i), f"{element} {i + 1}") for i, v in enumerate(value)]
