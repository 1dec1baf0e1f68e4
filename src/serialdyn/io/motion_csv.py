"""Joint motions and forces as CSV, with the column names and units of ``docs/formats.md``.

A header cell is a name and its unit in brackets: ``t [s]``, ``lambda10 [m]``, ``dphi32 [rad/s]``,
``ddphi32 [rad/s^2]``, ``f10 [N]``, ``m32 [N m]``. Joint columns take the robot's joint names
(``q1`` for the generic first joint is read too), force columns its actuator names.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from serialdyn.io._cells import number as parse_number
from serialdyn.io._cells import split_row
from serialdyn.io.errors import DescriptionError
from serialdyn.model import Robot, joint_units
from serialdyn.motion import Motion

_UNIT = re.compile(r"\s*[\[(].*[\])]\s*$")


def joint_header(robot: Robot) -> list[str]:
    """Header cells of the joint values, rates and accelerations of ``robot``, with units.

    Examples
    --------
    >>> from serialdyn.robots import ttr_robot
    >>> joint_header(ttr_robot())[2:5]
    ['phi32 [rad]', 'dlambda10 [m/s]', 'dlambda21 [m/s]']
    """
    units = joint_units(robot)
    return [f"{prefix}{name} [{unit}]" for prefix, order in (("", 0), ("d", 1), ("dd", 2))
            for name, unit in zip(robot.joint_names, units.rate(order), strict=True)]


def force_header(robot: Robot) -> list[str]:
    """Header cells of the actuator forces and torques of ``robot``, named by its actuators, with units.

    Examples
    --------
    >>> from serialdyn.robots import ttr_robot
    >>> force_header(ttr_robot())
    ['f10 [N]', 'f21 [N]', 'm32 [N m]']
    """
    units = joint_units(robot).force
    return [f"{name} [{unit}]" for name, unit in zip(robot.actuator_names, units, strict=True)]


def motion_columns(robot: Robot) -> list[str]:
    """The generic header of a motion of ``robot``: ``t, q1..qn, dq1..dqn, ddq1..ddqn``.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> motion_columns(ttr_robot())
    ['t', 'q1', 'q2', 'q3', 'dq1', 'dq2', 'dq3', 'ddq1', 'ddq2', 'ddq3']
    """
    n = robot.n
    return ["t"] + [f"{p}q{j + 1}" for p in ("", "d", "dd") for j in range(n)]


def _accepted(robot: Robot) -> list[set[str]]:
    """Names accepted for each column: generic (``q2``) or the robot's joint name (``phi32``,
    ``dphi32``, ``ddphi32``); a unit in brackets after the name is ignored."""
    generic = motion_columns(robot)
    accepted = [{"t", "time"}]
    for i, name in enumerate(generic[1:]):
        prefix = ("", "d", "dd")[i // robot.n]
        accepted.append({name, prefix + robot.joint_names[i % robot.n]})
    return accepted


def read_motion_csv(path: str | Path, robot: Robot) -> Motion:
    r"""Read a motion of ``robot`` from CSV.

    Lines starting with ``#`` and blank lines are skipped. The first other line is the header;
    every following line is one sample, in s and SI units (rad or m, and their rates). A header of
    exactly ``1 + 3 n`` columns is read in order (``t, q1..qn, dq1..dqn, ddq1..ddqn`` or the joint
    names); a wider table, such as the ``ttr.csv`` of ``serialdyn ttr`` or the ``joints.csv`` of
    ``serialdyn weld``, is read by the names of its columns (``t``, ``lambda10``, ``dlambda10``,
    ``ddlambda10``, ...; units in brackets are ignored) and its other columns are skipped.

    Raises
    ------
    DescriptionError
        With the line and column of a bad header, a short row, a non-numeric or non-finite cell,
        or a time that does not increase; a column count that does not match the robot says both.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "m.csv"
    >>> robot = ttr_robot()
    >>> rows = [["t [s]", *joint_header(robot), "f10 [N]"], ["0", "0.1", "0.2", *["0"] * 7, "7.5"]]
    >>> _ = path.write_text("\n".join(",".join(r) for r in rows))
    >>> read_motion_csv(path, robot).q
    array([[0.1, 0.2, 0. ]])
    """
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise DescriptionError("no such file", file=path) from None
    except UnicodeDecodeError as exc:
        raise DescriptionError(f"not UTF-8 text (byte {exc.start})", file=path) from None
    except OSError as exc:
        raise DescriptionError(f"cannot read: {exc.strerror}", file=path) from None
    generic = motion_columns(robot)
    header: list[str] | None = None
    header_line = 0
    picked: list[int] = []
    times: list[float] = []
    rows: list[list[float]] = []
    lines: list[int] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        cells = split_row(line, path, number)
        if header is None:
            header, header_line = cells, number
            picked = _pick_columns(path, number, header, robot, generic)
            continue
        if len(cells) != len(header):
            raise DescriptionError(f"{len(cells)} cells, expected {len(header)} as in the header", file=path,
                                   line=number)
        values = []
        for i in picked:
            column, cell = header[i], cells[i]
            try:
                value = parse_number(cell)
            except ValueError:
                raise DescriptionError(f"expected a number, got {cell!r}", file=path, line=number,
                                       element=f"column {column!r}") from None
            if not math.isfinite(value):
                raise DescriptionError(f"expected a finite number, got {cell!r}", file=path, line=number,
                                       element=f"column {column!r}")
            values.append(value)
        if times and not values[0] > times[-1]:
            raise DescriptionError(f"time {cells[picked[0]]} s does not increase (the previous row, line "
                                   f"{lines[-1]}, has t = {times[-1]!r} s)", file=path, line=number,
                                   element=f"column {header[picked[0]]!r}")
        times.append(values[0])
        rows.append(values[1:])
        lines.append(number)
    if header is None:
        raise DescriptionError(f"empty file; expected a header {', '.join(generic)} and one row per sample",
                               file=path)
    if not rows:
        raise DescriptionError("no samples after the header", file=path, line=header_line)
    data = np.array(rows)
    n = robot.n
    return Motion(np.array(times), data[:, :n], data[:, n:2 * n], data[:, 2 * n:])


def sample_line(path: str | Path, sample: int) -> int | None:
    r"""The line of ``path`` that holds sample ``sample`` (0-based) of :func:`read_motion_csv`, or None.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "m.csv"
    >>> _ = path.write_text("# comment\nt,q1,dq1,ddq1\n0,0,0,0\n\n0.1,0,0,0\n")
    >>> sample_line(path, 1), sample_line(path, 2)
    (5, None)
    """
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError):
        return None
    rows = [number for number, raw in enumerate(text.splitlines(), start=1)
            if raw.strip() and not raw.strip().startswith("#")]
    return rows[sample + 1] if 0 <= sample < len(rows) - 1 else None


def _pick_columns(path, number: int, header: list[str], robot: Robot, generic: list[str]) -> list[int]:
    """The header's columns of t, q, dq and ddq, in that order: all of them, in order, for a header
    of ``1 + 3 n`` columns; found by name in a wider one."""
    expected = len(generic)
    if len(header) == expected:
        _check_header(path, number, header, robot, generic)
        return list(range(expected))
    names = [_UNIT.sub("", c) for c in header]
    index: dict[str, int] = {}
    for i, name in enumerate(names):
        index.setdefault(name, i)
        index.setdefault(name.lower(), i)
    picked, missing = [], []
    for accepted in _accepted(robot):
        found = [index[a] for a in sorted(accepted) if a in index]
        if found:
            picked.append(min(found))
        else:
            missing.append(" or ".join(sorted(accepted)))
    if len(header) < expected or missing:
        wider = (f"; a wider table needs columns named t and, for each joint, its name, d<name> and dd<name> "
                 f"(missing: {', '.join(missing)})" if len(header) > expected else "")
        raise DescriptionError(
            f"{len(header)} columns, but robot {robot.name!r} has {robot.n} joints and needs 1 + 3 x {robot.n} = "
            f"{expected} columns: {_columns_text(robot)}{wider}", file=path, line=number)
    return picked


def _check_header(path, number: int, header: list[str], robot: Robot, generic: list[str]) -> None:
    expected = len(generic)
    if len(header) != expected:
        raise DescriptionError(
            f"{len(header)} columns, but robot {robot.name!r} has {robot.n} joints and needs 1 + 3 x {robot.n} = "
            f"{expected} columns: {_columns_text(robot)}", file=path, line=number)
    for i, (cell, accepted) in enumerate(zip(header, _accepted(robot), strict=True)):
        name = _UNIT.sub("", cell)
        if name not in accepted and name.lower() not in accepted:
            raise DescriptionError(f"column {i + 1} is {cell!r}, expected {' or '.join(sorted(accepted))} "
                                   f"(columns: {_columns_text(robot)})", file=path, line=number)


def _columns_text(robot: Robot) -> str:
    n = robot.n
    if n == 1:
        return "t, q1, dq1, ddq1"
    return f"t, q1..q{n}, dq1..dq{n}, ddq1..ddq{n}"
