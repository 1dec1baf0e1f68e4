"""Denavit-Hartenberg tables, standard and modified, in TOML or CSV (see docs/formats.md).

Row k describes joint k and link k with ``theta, d, a, alpha``:

- ``standard`` (Denavit-Hartenberg; Paul; Corke's ``DHRobot``): the transform from frame k-1 to
  frame k is ``Rz(theta_k) Tz(d_k) Tx(a_k) Rx(alpha_k)``; joint k acts on z_{k-1}, and frame k
  sits at the far end of link k, on the axis of joint k+1.
- ``modified`` (Craig; Khalil-Kleinfinger, whose ``d_j, r_j`` are ``a, d`` here): the transform is
  ``Rx(alpha_{k-1}) Tx(a_{k-1}) Rz(theta_k) Tz(d_k)``, row k holding ``alpha_{k-1}`` and
  ``a_{k-1}``; frame k is on the axis of joint k.

The joint variable adds to ``theta`` (revolute) or to ``d`` (prismatic), so the table's value is
the joint's offset. Our body frame k has its z axis on joint k's axis and moves with link k, so
the modified frame k *is* our body frame, while for a standard table it is the frame
``DH_{k-1} Rz(theta_k) Tz(d_k)``, and link k's mass properties, given in DH frame k, are carried
into it through ``Tx(a_k) Rx(alpha_k)``. The constant rotation and offset of body k are then

    a_k = (Rx(alpha') Rz(theta_0))^T,   p_k = [a', -d_0 sin alpha', d_0 cos alpha'],

with ``(a', alpha')`` those of row k-1 (standard) or of row k (modified).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from serialdyn.io import _toml as T
from serialdyn.io._geometry import cos_sin_degrees, cos_sin_radians, rot_x, rot_z
from serialdyn.io._model import make_body, make_robot
from serialdyn.io.errors import DescriptionError
from serialdyn.model import STANDARD_GRAVITY, BodyPoint, JointType, Robot, inertia_about_com, inertia_about_origin

CONVENTIONS = ("standard", "modified")
ANGLE_UNITS = ("degrees", "radians")
FLANGE = "flange"
"""Name of the point at the origin of the last frame of a standard table (the tool flange)."""

Err = Callable[[str], DescriptionError]


@dataclass
class Row:
    """One row of a DH table, angles in radians, with located error reporting."""

    joint: JointType
    theta: float
    d: float
    a: float
    alpha: float
    mass: float
    com: np.ndarray
    inertia_com: np.ndarray
    name: str
    joint_name: str
    limits: dict[str, float]
    err: Err
    angle: Callable[[float], tuple[float, float]] = field(repr=False, default=cos_sin_radians)


def build_robot(name: str, convention: str, rows: list[Row], gravity: np.ndarray, robot_err: Err) -> Robot:
    """The serial chain of a DH table (the mapping of the module docstring)."""
    bodies = []
    for k, row in enumerate(rows):
        twist_row = row if convention == "modified" else (rows[k - 1] if k > 0 else None)
        a_prev = twist_row.a if twist_row else 0.0
        c_al, s_al = twist_row.angle(twist_row.alpha) if twist_row else (1.0, 0.0)
        c_th, s_th = row.angle(row.theta)
        orientation = rot_x(c_al, s_al) @ rot_z(c_th, s_th)
        offset = np.array([a_prev, -row.d * s_al, row.d * c_al]) + 0.0  # no -0.0
        if convention == "standard":
            # DH frame k in our body frame k: Tx(a_k) Rx(alpha_k).
            to_body = rot_x(*row.angle(row.alpha))
            com = np.array([row.a, 0.0, 0.0]) + to_body @ row.com
            inertia_com = to_body @ row.inertia_com @ to_body.T
        else:
            com, inertia_com = row.com, row.inertia_com
        bodies.append(make_body(row.err, name=row.name, joint=row.joint, rotation=orientation.T, offset=offset,
                                mass=row.mass, com=com, inertia=inertia_about_origin(row.mass, com, inertia_com),
                                joint_name=row.joint_name, **row.limits))
    points: tuple[BodyPoint, ...] = ()
    tip = ""
    if convention == "standard":
        points = (BodyPoint(FLANGE, len(rows) - 1, np.array([rows[-1].a, 0.0, 0.0])),)
        tip = FLANGE
    return make_robot(robot_err, name=name, bodies=tuple(bodies), gravity=gravity, points=points, tip=tip)


def _unique(rows: list[Row]) -> None:
    for key in ("name", "joint_name"):
        seen: set[str] = set()
        for row in rows:
            value = getattr(row, key)
            if value in seen:
                raise row.err(f"{key.replace('_', ' ')} {value!r} is used twice; names must be unique")
            seen.add(value)


def _angle_reader(unit: str) -> Callable[[float], tuple[float, float]]:
    return cos_sin_degrees if unit == "degrees" else cos_sin_radians


def _to_radians(unit: str) -> float:
    return math.pi / 180.0 if unit == "degrees" else 1.0


# ---------------------------------------------------------------------------------------------
# TOML


def load_dh_toml(path: str | Path, source: T.Document) -> Robot:
    """A DH table in TOML: top-level ``convention``, ``angles`` and ``[[link]]`` rows."""
    top = T.Table(source, source.data, (), None)
    name = top.get("name", T.string, default=Path(path).stem)
    convention = top.get("convention", T.choice(*CONVENTIONS), required=True)
    unit = top.get("angles", T.choice(*ANGLE_UNITS), required=True)
    gravity = top.get("gravity", T.vec3, default=np.array([0.0, 0.0, -STANDARD_GRAVITY]))
    top.has("link")
    top.finish()
    rows = []
    for k, table in enumerate(T.array_of_tables(source, source.data, "link", "link")):
        rows.append(_toml_row(table, k, unit))
    _unique(rows)
    return build_robot(name, convention, rows, gravity, lambda what: source.error((), None, what))


def _toml_row(table: T.Table, k: int, unit: str) -> Row:
    name = table.get("name", T.string, default=f"link{k + 1}")
    table.element = f"{table.element} ({name!r})"
    joint = JointType(table.get("joint", T.choice(*(j.value for j in JointType)), required=True))
    to_rad = _to_radians(unit)
    values = {key: table.get(key, T.number, required=True) for key in ("theta", "d", "a", "alpha")}
    mass = table.get("mass", T.number, required=True)
    com = table.get("com", T.vec3, default=np.zeros(3))
    inertia, inertia_key = T.read_inertia(table, mass, com)
    limits = {key: table.get(key, T.number) for key in ("q_min", "q_max", "dq_max", "effort_max")}
    joint_name = table.get("joint_name", T.string, default=f"q{k + 1}")
    table.finish()
    limits = _limits_si({k: v for k, v in limits.items() if v is not None}, joint, to_rad)

    def err(what: str):
        key = next((k for k in ("mass", "com", "inertia", *limits) if what.startswith(k)), None)
        return table.error_at(inertia_key if key == "inertia" else key, what)

    return Row(joint=joint, theta=values["theta"], d=values["d"], a=values["a"], alpha=values["alpha"], mass=mass,
               com=com, inertia_com=inertia_about_com(mass, com, inertia), name=name, joint_name=joint_name,
               limits=limits, err=err, angle=_angle_reader(unit))


def _limits_si(limits: dict[str, float], joint: JointType, to_rad: float) -> dict[str, float]:
    """Joint limits in SI: a revolute joint's stroke and rate are in the table's angle unit."""
    if joint is JointType.REVOLUTE:
        return {k: v * to_rad if k != "effort_max" else v for k, v in limits.items()}
    return limits


# ---------------------------------------------------------------------------------------------
# CSV

CSV_METADATA = ("name", "convention", "angles", "gravity", "inertia")
CSV_REQUIRED = ("joint", "theta", "d", "a", "alpha", "mass")
CSV_COM = ("cx", "cy", "cz")
CSV_INERTIA = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
CSV_OPTIONAL = ("name", "joint_name", *CSV_COM, *CSV_INERTIA, "q_min", "q_max", "dq_max", "effort_max")
JOINT_CODES = {"revolute": JointType.REVOLUTE, "r": JointType.REVOLUTE,
               "prismatic": JointType.PRISMATIC, "p": JointType.PRISMATIC}


def load_dh_csv(path: str | Path, text: str) -> Robot:
    """A DH table in CSV: ``# key = value`` metadata lines, a header row, one row per joint."""
    meta: dict[str, tuple[str, int]] = {}
    header: list[str] | None = None
    header_line = 0
    records: list[tuple[int, list[str]]] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            key, eq, value = line[1:].partition("=")
            key = key.strip().lower()
            if eq and key in CSV_METADATA:
                if header is not None:
                    raise DescriptionError(f"metadata '# {key} = ...' must come before the header row",
                                           file=path, line=number)
                meta[key] = (value.strip(), number)
            continue
        cells = [c.strip() for c in next(csv.reader([line]))]
        if header is None:
            header, header_line = [c.lower() for c in cells], number
        else:
            records.append((number, cells))

    def meta_error(key: str, what: str) -> DescriptionError:
        line = meta[key][1] if key in meta else None
        return DescriptionError(what, file=path, line=line, element=f"# {key}")

    def meta_choice(key: str, options: tuple[str, ...]) -> str:
        if key not in meta:
            raise DescriptionError(f"missing metadata line '# {key} = {' | '.join(options)}' before the header",
                                   file=path, line=1)
        value = meta[key][0].lower()
        if value not in options:
            raise meta_error(key, f"expected one of {', '.join(options)}, got {meta[key][0]!r}")
        return value

    convention = meta_choice("convention", CONVENTIONS)
    unit = meta_choice("angles", ANGLE_UNITS)
    name = meta["name"][0] if "name" in meta else Path(path).stem
    gravity = np.array([0.0, 0.0, -STANDARD_GRAVITY])
    if "gravity" in meta:
        parts = meta["gravity"][0].replace(",", " ").split()
        try:
            gravity = np.array([float(p) for p in parts])
        except ValueError:
            raise meta_error("gravity", f"expected 3 numbers, got {meta['gravity'][0]!r}") from None
        if gravity.shape != (3,) or not np.all(np.isfinite(gravity)):
            raise meta_error("gravity", f"expected 3 finite numbers, got {meta['gravity'][0]!r}")

    if header is None:
        raise DescriptionError(f"no header row; expected columns {', '.join(CSV_REQUIRED)} and optionally "
                               f"{', '.join(CSV_OPTIONAL)}", file=path)
    for column in header:
        if column not in CSV_REQUIRED + CSV_OPTIONAL:
            raise DescriptionError(f"unknown column; expected {', '.join(CSV_REQUIRED)} and optionally "
                                   f"{', '.join(CSV_OPTIONAL)}", file=path, line=header_line,
                                   element=f"column {column!r}")
        if header.count(column) > 1:
            raise DescriptionError("column given twice", file=path, line=header_line, element=f"column {column!r}")
    missing = [c for c in CSV_REQUIRED if c not in header]
    if missing:
        raise DescriptionError(f"missing column(s) {', '.join(missing)}", file=path, line=header_line)
    for group in (CSV_COM, CSV_INERTIA[:3]):
        present = [c for c in group if c in header]
        if present and len(present) < len(group):
            raise DescriptionError(f"columns {', '.join(group)} go together; missing "
                                   f"{', '.join(c for c in group if c not in header)}", file=path, line=header_line)
    if any(c in header for c in CSV_INERTIA):
        if "ixx" not in header:
            raise DescriptionError("products of inertia need the moments ixx, iyy, izz", file=path, line=header_line)
        inertia_about = meta_choice("inertia", ("com", "origin"))
    else:
        inertia_about = "com"
    if not records:
        raise DescriptionError("no rows after the header", file=path, line=header_line)

    rows = []
    for k, (number, cells) in enumerate(records):
        rows.append(_csv_row(path, number, k, dict(zip(header, cells, strict=False)), len(cells), len(header),
                             unit, inertia_about))
    _unique(rows)
    return build_robot(name, convention, rows, gravity, lambda what: DescriptionError(what, file=path))


def _csv_row(path, number: int, k: int, cells: dict[str, str], n_cells: int, n_header: int, unit: str,
             inertia_about: str) -> Row:
    element = f"row {k + 1}"

    def err(what: str) -> DescriptionError:
        return DescriptionError(what, file=path, line=number, element=element)

    if n_cells != n_header:
        raise err(f"{n_cells} cells, expected {n_header} as in the header")

    def num(column: str, default: float | None = None) -> float | None:
        text = cells.get(column, "")
        if text == "":
            if default is None and column in CSV_REQUIRED:
                raise err(f"{column}: empty cell, expected a number")
            return default
        try:
            value = float(text)
        except ValueError:
            raise err(f"{column}: expected a number, got {text!r}") from None
        if not math.isfinite(value):
            raise err(f"{column}: expected a finite number, got {text!r}")
        return value

    name = cells.get("name") or f"link{k + 1}"
    element = f"row {k + 1} ({name!r})"
    code = cells.get("joint", "").lower()
    if code not in JOINT_CODES:
        raise err(f"joint: expected revolute, prismatic, R or P, got {cells.get('joint', '')!r}")
    joint = JOINT_CODES[code]
    mass = num("mass")
    com = np.array([num(c, 0.0) for c in CSV_COM])
    v = {c: num(c, 0.0) for c in CSV_INERTIA}
    inertia = np.array([[v["ixx"], v["ixy"], v["ixz"]], [v["ixy"], v["iyy"], v["iyz"]], [v["ixz"], v["iyz"], v["izz"]]])
    if inertia_about == "origin":
        inertia = inertia_about_com(mass, com, inertia)
    limits = {c: num(c) for c in ("q_min", "q_max", "dq_max", "effort_max") if cells.get(c, "") != ""}
    return Row(joint=joint, theta=num("theta"), d=num("d"), a=num("a"), alpha=num("alpha"), mass=mass, com=com,
               inertia_com=inertia, name=name, joint_name=cells.get("joint_name") or f"q{k + 1}",
               limits=_limits_si(limits, joint, _to_radians(unit)), err=err, angle=_angle_reader(unit))
