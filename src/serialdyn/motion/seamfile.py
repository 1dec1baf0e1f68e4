"""Seam files: a weld (seam, time law, weave, tool) described in TOML.

The format is documented in ``docs/welding.md``; examples are in ``examples/seams/``. Every error
names the file, the line of the offending key (found by scanning the text, since ``tomllib`` gives
no positions) and what was expected. All values are in SI units: m, s, rad, m/s, 1/s.
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from serialdyn.motion.seams import (
    ArcSeam,
    ChainSeam,
    EllipseSeam,
    LineSeam,
    Seam,
    SeamError,
    SplineSeam,
    rounded_polyline,
)
from serialdyn.motion.timelaws import PaperLaw, Ramp, TimeLawError, TravelLaw
from serialdyn.motion.weaving import Pattern, Weave, WeaveError, WeaveMode

if TYPE_CHECKING:
    from serialdyn.motion.torch import Torch
    from serialdyn.weld.process import Process

DEFAULT_SAMPLE_RATE = 100.0
"""Samples per second of weld, as ``serialdyn ttr``."""

DEFAULT_TOOL_AXIS = (0.0, 0.0, -1.0)
"""The tool's axis in T0 when none is given: pointing down, onto a horizontal workpiece."""


class SeamFileError(ValueError):
    """A seam file that cannot be used: ``file:line: [table] key: what was expected``."""


@dataclass(frozen=True)
class ToolSpec:
    """What follows the seam.

    Attributes
    ----------
    point : str or None
        A robot point name or ``O<k>`` (origin of body k); None for the robot's default.
    z_axis : ndarray, shape (3,)
        The tool's axis in T0 (unit), which sets the weave frame ``y = x cross z_tool``.
    x_axis : ndarray, shape (3,), or None
        When given, the orientation is held too (6-row IK): the point's body frame has its z axis on
        ``z_axis`` and its x axis on ``x_axis``.
    initial : tuple of float or None
        Joint values where the IK search starts (selects the solution branch).
    offset : ndarray, shape (3,)
        The tool centre point relative to ``point``, in the frame of its body (m): a torch beyond a
        robot's flange.
    """

    point: str | None = None
    z_axis: np.ndarray = field(default_factory=lambda: np.array(DEFAULT_TOOL_AXIS))
    x_axis: np.ndarray | None = None
    initial: tuple[float, ...] | None = None
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def orientation(self) -> np.ndarray | None:
        """The held orientation: columns x, y = z cross x, z in T0; None if free."""
        if self.x_axis is None:
            return None
        z, x = self.z_axis, self.x_axis
        return np.column_stack([x, np.cross(z, x), z])


@dataclass(frozen=True)
class WeaveSpec:
    """A weave and how it is applied: on a joint (``joint``, a name or 1-based index) or geometric."""

    weave: Weave
    mode: WeaveMode
    joint: str | int | None = None


@dataclass(frozen=True)
class WeldSpec:
    """A weld read from a seam file."""

    source: str
    title: str
    seam: Seam
    law: TravelLaw | PaperLaw
    weave: WeaveSpec | None
    tool: ToolSpec
    sample_rate: float
    process: Process | None = None
    torch: Torch | None = None


class _Locator:
    """Line numbers of tables and keys in a TOML text."""

    _HEADER = re.compile(r"^\s*(\[\[?)\s*([A-Za-z0-9_.\-\"' ]+?)\s*\]\]?\s*(#.*)?$")
    _KEY = re.compile(r"^\s*(\"[^\"]*\"|'[^']*'|[A-Za-z0-9_.-]+)\s*=")
    _STRING = re.compile(r"\"(?:[^\"\\]|\\.)*\"|'[^']*'")

    def __init__(self, text: str):
        self.tables: list[tuple[tuple, int]] = []
        self.keys: dict[tuple, int] = {}
        counts: dict[tuple, int] = {}
        current: tuple = ()
        in_string = False
        depth = 0
        for lineno, line in enumerate(text.splitlines(), start=1):
            if line.count('"""') % 2 or line.count("'''") % 2:
                in_string = not in_string
                continue
            if in_string:
                continue
            bare = self._STRING.sub('""', line).split("#", 1)[0]
            if depth > 0:
                depth = max(depth + bare.count("[") - bare.count("]"), 0)
                continue
            m = self._HEADER.match(line)
            if m and not self._KEY.match(line):
                name = tuple(part.strip().strip("\"'") for part in m.group(2).split("."))
                if m.group(1) == "[[":
                    k = counts.get(name, 0)
                    counts[name] = k + 1
                    current = (*name, k)
                else:
                    current = name
                self.tables.append((current, lineno))
                continue
            m = self._KEY.match(line)
            if m:
                key = tuple(part.strip().strip("\"'") for part in m.group(1).split("."))
                self.keys.setdefault((*current, *key), lineno)
                depth = max(bare.count("[") - bare.count("]"), 0)

    def line(self, path: tuple) -> int | None:
        if path in self.keys:
            return self.keys[path]
        for p, lineno in self.tables:
            if p == path:
                return lineno
        return self.line(path[:-1]) if len(path) > 1 else None


def _table_name(path: tuple) -> str:
    parts = []
    for p in path:
        if isinstance(p, int):
            parts[-1] += f"[{p + 1}]"
        else:
            parts.append(str(p))
    return ".".join(parts)


class _Table:
    """One table of the file, with errors that point at its lines."""

    def __init__(self, data: Mapping, path: tuple, file: str, locator: _Locator, cli: Mapping[str, str] | None = None):
        self.data = dict(data)
        self.path = path
        self.file = file
        self.locator = locator
        self.cli = dict(cli or {})

    def error(self, key: str | None, msg: str) -> SeamFileError:
        if key is not None and key in self.cli:
            return SeamFileError(f"{self.cli[key]}: {msg}")
        path = (*self.path, key) if key is not None else self.path
        line = self.locator.line(path)
        where = f"{self.file}:{line}" if line is not None else self.file
        name = f"[{_table_name(self.path)}]" if self.path else "top level"
        return SeamFileError(f"{where}: {name}{' ' + key if key else ''}: {msg}")

    def check_keys(self, allowed) -> None:
        allowed = set(allowed)
        for key in self.data:
            if key not in allowed:
                raise self.error(key, f"unknown key; expected one of {', '.join(sorted(allowed))}")

    def has(self, key: str) -> bool:
        return key in self.data

    def get(self, key: str, default=None):
        return self.data.get(key, default)

    def required(self, key: str, what: str):
        if key not in self.data:
            raise self.error(None, f"missing key {key!r}: expected {what}")
        return self.data[key]

    def number(self, key: str, what: str, default=None, minimum: float | None = None, strict: bool = False):
        if key not in self.data:
            if default is None:
                raise self.error(None, f"missing key {key!r}: expected {what}")
            return float(default)
        value = self.data[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(key, f"expected {what}, got {value!r}")
        x = float(value)
        if not math.isfinite(x) or (minimum is not None and (x <= minimum if strict else x < minimum)):
            bound = "" if minimum is None else f" {'>' if strict else '>='} {minimum:g}"
            raise self.error(key, f"expected {what}: a finite number{bound}, got {value!r}")
        return x

    def optional_number(self, key: str, what: str, minimum: float | None = None, strict: bool = False):
        return self.number(key, what, minimum=minimum, strict=strict) if key in self.data else None

    def vec3(self, key: str, what: str = "3 numbers [x, y, z] in m, T0", required: bool = True):
        if key not in self.data:
            if required:
                raise self.error(None, f"missing key {key!r}: expected {what}")
            return None
        value = self.data[key]
        if (not isinstance(value, list) or len(value) != 3
                or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)
                or not all(math.isfinite(float(v)) for v in value)):
            raise self.error(key, f"expected {what}, got {value!r}")
        return np.array(value, dtype=float)

    def points(self, key: str, minimum: int):
        value = self.required(key, f"a list of at least {minimum} points [x, y, z] in m")
        if not isinstance(value, list) or len(value) < minimum:
            raise self.error(key, f"expected a list of at least {minimum} points [x, y, z] in m, got {value!r}")
        for i, p in enumerate(value):
            if (not isinstance(p, list) or len(p) != 3
                    or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in p)):
                raise self.error(key, f"point {i + 1}: expected [x, y, z] in m, got {p!r}")
        return np.array(value, dtype=float)

    def string(self, key: str, choices, default=None) -> str:
        value = self.data.get(key, default)
        if value is None:
            raise self.error(None, f"missing key {key!r}: expected one of {', '.join(choices)}")
        if not isinstance(value, str) or value not in choices:
            raise self.error(key, f"expected one of {', '.join(choices)}, got {value!r}")
        return value

    def subtable(self, key: str) -> _Table | None:
        if key not in self.data:
            return None
        value = self.data[key]
        if not isinstance(value, dict):
            raise self.error(key, f"expected a table [{_table_name((*self.path, key))}], got {value!r}")
        return _Table(value, (*self.path, key), self.file, self.locator)


SEAM_KEYS = {
    "line": ("start", "end"),
    "arc": ("center", "start", "normal", "sweep", "via", "end"),
    "ellipse": ("center", "axis_a", "axis_b", "start", "end"),
    "polyline": ("points", "radius"),
    "spline": ("points", "bc"),
    "chain": ("segment",),
}


def _seam(t: _Table, chain_allowed: bool = True) -> Seam:
    kinds = tuple(SEAM_KEYS) if chain_allowed else tuple(k for k in SEAM_KEYS if k != "chain")
    kind = t.string("type", kinds)
    t.check_keys(("type", *SEAM_KEYS[kind]))
    try:
        if kind == "line":
            return LineSeam(t.vec3("start"), t.vec3("end"))
        if kind == "arc":
            if t.has("via"):
                for key in ("center", "normal", "sweep"):
                    if t.has(key):
                        raise t.error(key, "an arc is given either by start, via, end or by center, start, "
                                           "normal, sweep; not both")
                return ArcSeam.through(t.vec3("start"), t.vec3("via"), t.vec3("end"))
            if t.has("end"):
                raise t.error("end", "an arc given by its center turns by 'sweep' (rad); 'end' goes with 'via'")
            return ArcSeam(t.vec3("center"), t.vec3("start"), t.vec3("normal", "3 numbers: the arc's axis in T0"),
                           t.number("sweep", "the angle turned about the normal, rad", minimum=0.0, strict=True))
        if kind == "ellipse":
            return EllipseSeam(t.vec3("center"), t.vec3("axis_a", "3 numbers: the semi-axis at parameter 0, m"),
                               t.vec3("axis_b", "3 numbers: the semi-axis at parameter pi/2, m"),
                               t.number("start", "the start parameter, rad", default=0.0),
                               t.number("end", "the end parameter, rad"))
        if kind == "polyline":
            return rounded_polyline(t.points("points", 2),
                                    t.number("radius", "the corner radius, m", default=0.0, minimum=0.0))
        if kind == "spline":
            return SplineSeam(t.points("points", 3), t.string("bc", ("not-a-knot", "natural"), default="not-a-knot"))
        segs = t.required("segment", "[[seam.segment]] tables, one per segment")
        if not isinstance(segs, list) or not segs or not all(isinstance(s, dict) for s in segs):
            raise t.error("segment", "expected [[seam.segment]] tables, one per segment")
        seams = [_seam(_Table(s, (*t.path, "segment", i), t.file, t.locator), chain_allowed=False)
                 for i, s in enumerate(segs)]
        return ChainSeam(seams)
    except SeamError as exc:
        raise t.error(None, str(exc)) from None


def _law(t: _Table, seam: Seam) -> TravelLaw | PaperLaw:
    law = t.string("law", ("travel", "paper", "uniform"), default="travel")
    if law == "uniform":
        # The uniform-filling law (serialdyn.weld.process): constant speed over the whole seam, the
        # weave laid by length; it takes the duration of the paper's law or of a given speed.
        t.check_keys(("law", "speed", "period", "sample_rate"))
        if t.has("speed") == t.has("period"):
            raise t.error("law", "the uniform law needs either its speed (m/s) or, on an ellipse, the period T (s) "
                                 "of the paper's law whose duration it keeps")
        if t.has("speed"):
            return TravelLaw(seam.length, t.number("speed", "the travel speed, m/s", minimum=0.0, strict=True))
        if not isinstance(seam, EllipseSeam):
            raise t.error("period", f"a period (the paper's law, eq. 8) needs an ellipse seam; the seam is a "
                                    f"{seam.kind}: give the speed")
        return PaperLaw(t.number("period", "T, the time of a full ellipse, s", minimum=0.0, strict=True),
                        seam.theta0, seam.theta1)
    if law == "paper":
        t.check_keys(("law", "period", "sample_rate"))
        if not isinstance(seam, EllipseSeam):
            raise t.error("law", f"the paper's law (eq. 8) drives an ellipse's parameter; the seam is a {seam.kind}")
        period = t.number("period", "T, the time of a full ellipse, s", minimum=0.0, strict=True)
        return PaperLaw(period, seam.theta0, seam.theta1)
    t.check_keys(("law", "speed", "ramp", "ramp_time", "acceleration", "dwell_start", "dwell_end", "sample_rate"))
    speed = t.number("speed", "the travel speed, m/s", minimum=0.0, strict=True)
    ramp = t.string("ramp", tuple(r.value for r in Ramp), default=Ramp.QUINTIC.value)
    dwell0 = t.number("dwell_start", "the wait at the start, s", default=0.0, minimum=0.0)
    dwell1 = t.number("dwell_end", "the wait at the end, s", default=0.0, minimum=0.0)
    try:
        if t.has("acceleration"):
            if t.has("ramp_time"):
                raise t.error("acceleration", "give either ramp_time or acceleration, not both")
            acc = t.number("acceleration", "the peak acceleration of the ramps, m/s^2", minimum=0.0, strict=True)
            return TravelLaw.with_acceleration(seam.length, speed, acc, ramp, dwell0, dwell1)
        ramp_time = t.number("ramp_time", "the time to reach the speed, s", default=0.0, minimum=0.0)
        return TravelLaw(seam.length, speed, ramp_time, Ramp(ramp), dwell0, dwell1)
    except TimeLawError as exc:
        raise t.error(None, str(exc)) from None


WEAVE_KEYS = ("pattern", "mode", "width", "amplitude", "frequency", "cycle", "dwell", "smoothing", "ramp_in",
              "ramp_out", "joint")


def _weave(t: _Table) -> WeaveSpec | None:
    t.check_keys(WEAVE_KEYS)
    choices = (*(p.value for p in Pattern), "none")
    pattern = t.string("pattern", choices)
    if pattern == "none":
        return None
    mode = WeaveMode(t.string("mode", tuple(m.value for m in WeaveMode),
                              default="joint" if t.has("joint") else "geometric"))
    if t.has("width") and t.has("amplitude"):
        raise t.error("width", "give either width (edge to edge) or amplitude (half the width), not both")
    if t.has("width"):
        amplitude = 0.5 * t.number("width", "the weave's width, edge to edge (m, or rad on a revolute joint)",
                                   minimum=0.0, strict=True)
    else:
        amplitude = t.number("amplitude", "the weave's amplitude, half its width (m, or rad on a revolute joint)",
                             minimum=0.0, strict=True)
    if t.has("frequency") == t.has("cycle"):
        raise t.error(None, "expected exactly one of 'frequency' (cycles per second) and 'cycle' "
                            "(m of seam per cycle)")
    joint = t.get("joint")
    if mode is WeaveMode.JOINT:
        if joint is None:
            raise t.error(None, "missing key 'joint': a joint weave needs the joint's name or 1-based index")
        if isinstance(joint, bool) or not isinstance(joint, (str, int)):
            raise t.error("joint", f"expected a joint name or a 1-based index, got {joint!r}")
    elif joint is not None:
        raise t.error("joint", "a geometric weave moves the tool point, not a joint; expected no 'joint' "
                               "(or mode = \"joint\")")
    try:
        weave = Weave(
            Pattern(pattern), amplitude,
            frequency=t.optional_number("frequency", "cycles per second", minimum=0.0, strict=True),
            cycle=t.optional_number("cycle", "m of seam per cycle", minimum=0.0, strict=True),
            dwell=t.number("dwell", "the time at each edge, s", default=0.0, minimum=0.0),
            smoothing=t.number("smoothing", "the blended fraction of each transfer, 0 to 0.5", default=0.0,
                               minimum=0.0),
            ramp_in=t.number("ramp_in", "the time to grow the amplitude from 0, s", default=0.0, minimum=0.0),
            ramp_out=t.number("ramp_out", "the time to bring the amplitude back to 0, s", default=0.0, minimum=0.0),
        )
    except WeaveError as exc:
        raise t.error(None, str(exc)) from None
    return WeaveSpec(weave, mode, joint)


def _tool(t: _Table | None) -> ToolSpec:
    if t is None:
        return ToolSpec()
    t.check_keys(("point", "offset", "z_axis", "x_axis", "initial"))
    point = t.get("point")
    if point is not None and not isinstance(point, str):
        raise t.error("point", f"expected the name of a robot point or O<k>, got {point!r}")
    z = t.vec3("z_axis", "3 numbers: the tool's axis in T0", required=False)
    z = np.array(DEFAULT_TOOL_AXIS) if z is None else z
    if not np.linalg.norm(z) > 0:
        raise t.error("z_axis", "expected a non-zero vector")
    z = z / np.linalg.norm(z)
    x = t.vec3("x_axis", "3 numbers: the tool frame's x axis in T0", required=False)
    if x is not None:
        if not np.linalg.norm(x) > 0:
            raise t.error("x_axis", "expected a non-zero vector")
        x = x / np.linalg.norm(x)
        if abs(float(x @ z)) > 1e-9:
            raise t.error("x_axis", f"expected a direction perpendicular to z_axis {z.tolist()} "
                                    f"(x . z = {float(x @ z):.3g})")
    initial = t.get("initial")
    if initial is not None:
        if (not isinstance(initial, list)
                or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in initial)):
            raise t.error("initial", f"expected a list of joint values (m or rad), got {initial!r}")
        initial = tuple(float(v) for v in initial)
    offset = t.vec3("offset", "3 numbers: the tool centre point from 'point', in its body's frame, m",
                    required=False)
    return ToolSpec(point, z, x, initial, np.zeros(3) if offset is None else offset)


def parse_weld(text: str, source: str = "<text>", overrides: Mapping[str, Mapping] | None = None) -> WeldSpec:
    """A weld from the text of a seam file.

    ``overrides`` maps a table name (``"time"``, ``"weave"``, ``"tool"``) to values that replace the
    file's, as ``{key: (value, option)}`` where ``option`` names the command-line option in errors;
    a ``None`` value removes the key.
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = re.search(r"\(at line (\d+), column (\d+)\)", msg)
        where = f"{source}:{m.group(1)}" if m else source
        raise SeamFileError(f"{where}: not valid TOML: {msg}") from None
    loc = _Locator(text)
    root = _Table(data, (), source, loc)
    root.check_keys(("title", "seam", "time", "weave", "tool", "process", "torch"))
    title = root.get("title", "")
    if not isinstance(title, str):
        raise root.error("title", f"expected a string, got {title!r}")
    tables: dict[str, _Table | None] = {}
    for name in ("seam", "time", "weave", "tool", "process", "torch"):
        tables[name] = root.subtable(name)
    for name, values in (overrides or {}).items():
        if not values:
            continue
        table = tables[name] or _Table({}, (name,), source, loc)
        for key, (value, option) in values.items():
            if value is None:
                table.data.pop(key, None)
            else:
                table.data[key] = value
                table.cli[key] = option
        tables[name] = table
    if tables["seam"] is None:
        raise root.error(None, "missing table [seam]: expected the seam's type and geometry")
    seam = _seam(tables["seam"])
    time = tables["time"]
    if time is None:
        raise root.error(None, "missing table [time]: expected the time law (law = \"travel\" with a speed, "
                               "or law = \"paper\" with a period)")
    law = _law(time, seam)
    rate = time.number("sample_rate", "samples per second", default=DEFAULT_SAMPLE_RATE, minimum=0.0, strict=True)
    # The process belongs to the weld package, which reads seam files itself: imported here, not above.
    from serialdyn.weld.process import process_from_table, uniform_filling_law

    weave = _weave(tables["weave"]) if tables["weave"] is not None else None
    if time.get("law") == "uniform":
        filling = uniform_filling_law(seam, law, weave.weave if weave else None)
        law = filling.law
        weave = WeaveSpec(filling.weave, weave.mode, weave.joint) if weave else None
    process = process_from_table(tables["process"]) if tables["process"] is not None else None
    tool = _tool(tables["tool"])
    torch = None
    if tables["torch"] is not None:
        from serialdyn.motion.torch import torch_from_table

        if tool.x_axis is not None:
            raise tables["tool"].error("x_axis", "a [torch] sets the orientation along the seam; expected no "
                                                 "x_axis in [tool]")
        torch = torch_from_table(tables["torch"], seam, -tool.z_axis)
    return WeldSpec(source, title, seam, law, weave, tool, rate, process, torch)


def load_weld(path, overrides: Mapping[str, Mapping] | None = None) -> WeldSpec:
    """A weld from a seam file (see :func:`parse_weld`)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SeamFileError(f"{path}: no such seam file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SeamFileError(f"{path}: cannot read the seam file ({exc})") from None
    return parse_weld(text, str(path), overrides)
