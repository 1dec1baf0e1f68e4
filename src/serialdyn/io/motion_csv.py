"""Joint motions from CSV: ``t, q1..qn, dq1..dqn, ddq1..ddqn`` with a header row."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from serialdyn.io._cells import number as parse_number
from serialdyn.io._cells import split_row
from serialdyn.io.errors import DescriptionError
from serialdyn.model import Robot
from serialdyn.motion import Motion

_UNIT = re.compile(r"\s*[\[(].*[\])]\s*$")


def motion_columns(robot: Robot) -> list[str]:
    """The generic header of a motion of ``robot``: ``t, q1..qn, dq1..dqn, ddq1..ddqn``."""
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
    """Read a motion of ``robot`` from CSV.

    Lines starting with ``#`` and blank lines are skipped. The first other line is the header;
    every following line is one sample, in s and SI units (rad or m, and their rates).

    Raises
    ------
    DescriptionError
        With the line and column of a bad header, a short row, a non-numeric or non-finite cell,
        or a time that does not increase; a column count that does not match the robot says both.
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
    expected = len(generic)
    header: list[str] | None = None
    header_line = 0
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
            _check_header(path, number, header, robot, generic)
            continue
        if len(cells) != expected:
            raise DescriptionError(f"{len(cells)} cells, expected {expected} as in the header", file=path,
                                   line=number)
        values = []
        for column, cell in zip(header, cells, strict=True):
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
            raise DescriptionError(f"time {cells[0]} s does not increase (the previous row, line {lines[-1]}, has "
                                   f"t = {times[-1]!r} s)", file=path, line=number, element=f"column {header[0]!r}")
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
