"""Seam files: a weld (seam, time law, weave, tool) described in TOML.

The format is documented in ``docs/welding.md``; the examples ship with the package
(``serialdyn.data``, ``examples/seams/`` in the repository) and load by name (``paper``). The file is
read by the one TOML reader, :func:`serialdyn.io.read_toml`: every error names the file, the line of
the offending key, the table and key, and what was expected. All values are in SI units: m, s, rad,
m/s, 1/s.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from serialdyn.io._toml import Document, Table, parse_toml, read_toml
from serialdyn.io.errors import InputError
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

POINT = "3 numbers [x, y, z] in m, T0"
"""What a point of a seam is."""

DEFAULT_TOOL_AXIS = (0.0, 0.0, -1.0)
"""The tool's axis in T0 when none is given: pointing down, onto a horizontal workpiece."""


class SeamFileError(InputError):
    """A seam file that cannot be used: ``file:line: [table]: key: what was expected``.

    Examples
    --------
    >>> from serialdyn.motion import SeamFileError, parse_weld
    >>> try:
    ...     parse_weld('[seam]\\ntype = "line"\\nstart = [0, 0, 0]\\n', source="weld.toml")
    ... except SeamFileError as exc:
    ...     print(exc)
    weld.toml:1: [seam]: missing key 'end': expected 3 numbers [x, y, z] in m, T0
    """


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

    Examples
    --------
    >>> from serialdyn.motion import load_weld
    >>> tool = load_weld("paper").tool
    >>> tool.point, tool.z_axis.tolist(), tool.orientation is None
    ('O3', [0.0, 0.0, -1.0], True)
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
    """A weave and how it is applied: on a joint (``joint``, a name or 1-based index) or geometric.

    Examples
    --------
    >>> from serialdyn.motion import load_weld
    >>> spec = load_weld("paper").weave
    >>> spec.mode.value, spec.joint, spec.weave.amplitude, spec.weave.frequency
    ('joint', 'phi32', 0.02, 0.5)
    """

    weave: Weave
    mode: WeaveMode
    joint: str | int | None = None


@dataclass(frozen=True)
class WeldSpec:
    """A weld read from a seam file.

    Examples
    --------
    >>> from serialdyn.motion import load_weld
    >>> spec = load_weld("paper")
    >>> spec.title
    "TTR robot, the paper's quarter ellipse with its weave"
    >>> spec.seam.kind, spec.law.duration, spec.sample_rate
    ('ellipse', 8.0, 100.0)
    """

    source: str
    title: str
    seam: Seam
    law: TravelLaw | PaperLaw
    weave: WeaveSpec | None
    tool: ToolSpec
    sample_rate: float
    process: Process | None = None
    torch: Torch | None = None
    locations: Mapping[str, str] = field(default_factory=dict, compare=False)
    """Where values checked only against a robot came from: ``"weave.joint"``, ``"tool.initial"`` ->
    ``FILE:LINE: [table]: key`` or the command-line option, for errors found later."""
    inputs: Mapping[str, tuple[Any, str]] = field(default_factory=dict, compare=False)
    """Every number and list of numbers of the file's tables, after overrides: ``"weave.ramp_in"`` ->
    ``(value, where)``, ``where`` as in :attr:`locations`; what a non-finite result is traced back to."""


SEAM_KEYS = {
    "line": ("start", "end"),
    "arc": ("center", "start", "normal", "sweep", "via", "end"),
    "ellipse": ("center", "axis_a", "axis_b", "start", "end"),
    "polyline": ("points", "radius"),
    "spline": ("points", "bc"),
    "chain": ("segment",),
}


def _seam(t: Table, chain_allowed: bool = True) -> Seam:
    kinds = tuple(SEAM_KEYS) if chain_allowed else tuple(k for k in SEAM_KEYS if k != "chain")
    kind = t.string("type", kinds)
    t.check_keys(("type", *SEAM_KEYS[kind]))
    try:
        if kind == "line":
            return LineSeam(t.vec3("start", POINT), t.vec3("end", POINT))
        if kind == "arc":
            if t.has("via"):
                for key in ("center", "normal", "sweep"):
                    if t.has(key):
                        raise t.error(key, "an arc is given either by start, via, end or by center, start, "
                                           "normal, sweep; not both")
                return ArcSeam.through(t.vec3("start", POINT), t.vec3("via", POINT), t.vec3("end", POINT))
            if t.has("end"):
                raise t.error("end", "an arc given by its center turns by 'sweep' (rad); 'end' goes with 'via'")
            return ArcSeam(t.vec3("center", POINT), t.vec3("start", POINT),
                           t.vec3("normal", "3 numbers: the arc's axis in T0"),
                           t.number("sweep", "the angle turned about the normal, rad", minimum=0.0, strict=True))
        if kind == "ellipse":
            return EllipseSeam(t.vec3("center", POINT), t.vec3("axis_a", "3 numbers: the semi-axis at parameter 0, m"),
                               t.vec3("axis_b", "3 numbers: the semi-axis at parameter pi/2, m"),
                               t.number("start", "the start parameter, rad", default=0.0),
                               t.number("end", "the end parameter, rad"))
        if kind == "polyline":
            return rounded_polyline(t.points("points", 2),
                                    t.number("radius", "the corner radius, m", default=0.0, minimum=0.0))
        if kind == "spline":
            return SplineSeam(t.points("points", 3), t.string("bc", ("not-a-knot", "natural"), default="not-a-knot"))
        return ChainSeam([_seam(s, chain_allowed=False) for s in t.tables("segment")])
    except SeamError as exc:
        raise t.error(None, str(exc)) from None


def _law(t: Table, seam: Seam) -> TravelLaw | PaperLaw:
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


def _weave(t: Table) -> WeaveSpec | None:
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
                                   minimum=0.0, strict=True, maximum=2 * MAX_AMPLITUDE)
    else:
        amplitude = t.number("amplitude", "the weave's amplitude, half its width (m, or rad on a revolute joint)",
                             minimum=0.0, strict=True, maximum=MAX_AMPLITUDE)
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
            frequency=t.number("frequency", "cycles per second", default=None, minimum=0.0, strict=True,
                               maximum=MAX_FREQUENCY),
            cycle=t.number("cycle", "m of seam per cycle", default=None, minimum=MIN_CYCLE),
            dwell=t.number("dwell", "the time at each edge, s", default=0.0, minimum=0.0),
            smoothing=t.number("smoothing", "the blended fraction of each transfer, 0 to 0.5", default=0.0,
                               minimum=0.0),
            ramp_in=t.number("ramp_in", "the time to grow the amplitude from 0, s", default=0.0, minimum=0.0),
            ramp_out=t.number("ramp_out", "the time to bring the amplitude back to 0, s", default=0.0, minimum=0.0),
        )
    except WeaveError as exc:
        raise t.error(None, str(exc)) from None
    return WeaveSpec(weave, mode, joint)


MAX_AMPLITUDE = 1e3
"""Largest weave amplitude, m or rad: beyond it the weave's accelerations overflow."""

MAX_FREQUENCY = 1e4
"""Largest weave frequency, 1/s (a weld torch weaves at a few Hz; (2 pi f)^2 overflows near 1e154)."""

MIN_CYCLE = 1e-6
"""Shortest weave cycle along the seam, m."""


def _tool(t: Table | None) -> ToolSpec:
    if t is None:
        return ToolSpec()
    t.check_keys(("point", "offset", "z_axis", "x_axis", "initial"))
    point = t.get("point")
    if point is not None and not isinstance(point, str):
        raise t.error("point", f"expected the name of a robot point or O<k>, got {point!r}")
    z = t.vec3("z_axis", "3 numbers: the tool's axis in T0", default=None)
    z = np.array(DEFAULT_TOOL_AXIS) if z is None else z
    if not np.linalg.norm(z) > 0:
        raise t.error("z_axis", "expected a non-zero vector")
    z = z / np.linalg.norm(z)
    x = t.vec3("x_axis", "3 numbers: the tool frame's x axis in T0", default=None)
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
                    default=None)
    return ToolSpec(point, z, x, initial, np.zeros(3) if offset is None else offset)


def parse_weld(text: str, source: str = "<text>", overrides: Mapping[str, Mapping] | None = None) -> WeldSpec:
    """A weld from the text of a seam file.

    ``overrides`` maps a table name (``"time"``, ``"weave"``, ``"tool"``) to values that replace the
    file's, as ``{key: (value, option)}`` where ``option`` names the command-line option in errors;
    a ``None`` value removes the key.

    Examples
    --------
    >>> from serialdyn.motion import parse_weld
    >>> text = '[seam]\\ntype = "line"\\nstart = [0, 0, 0]\\nend = [0.1, 0, 0]\\n[time]\\nspeed = 0.01\\n'
    >>> spec = parse_weld(text)
    >>> spec.seam.describe(), spec.law.duration
    ('line, length 0.1 m', 10.0)
    >>> spec = parse_weld(text, overrides={"time": {"speed": (0.02, "--speed")}})
    >>> spec.law.duration
    5.0
    """
    return _weld(parse_toml(text, source, SeamFileError), overrides)


def load_weld(path, overrides: Mapping[str, Mapping] | None = None) -> WeldSpec:
    """A weld from a seam file (see :func:`parse_weld`), or from a seam shipped with serialdyn by its
    name (``"paper"``, see :func:`serialdyn.data.names`) when no such file exists.

    Examples
    --------
    >>> from serialdyn.motion import load_weld
    >>> spec = load_weld("line_zigzag")
    >>> spec.seam.kind, spec.weave.weave.pattern.value, spec.weave.mode.value
    ('line', 'zigzag', 'geometric')
    """
    return _weld(read_toml(seam_file(path), SeamFileError), overrides)


def seam_file(spec) -> Path:
    """The seam file that ``spec`` names: a path, else, for a bare name, the shipped seam of that name
    (``paper`` or ``paper.toml``); :class:`SeamFileError` lists the shipped seams when neither exists.
    A folder of that name (an output folder ``--out paper``, say) does not hide the shipped seam.

    Examples
    --------
    >>> from serialdyn.motion.seamfile import seam_file
    >>> seam_file("paper").name
    'paper.toml'
    """
    from serialdyn import data

    path = Path(spec)
    if path.is_file() or path.parent != Path("."):
        return path
    shipped = data.path("seams", str(spec))
    if shipped is not None:
        return shipped
    raise SeamFileError(f"no such file and no seam of that name; seams: {', '.join(data.names('seams'))}",
                        file=path)


def _weld(doc: Document, overrides: Mapping[str, Mapping] | None) -> WeldSpec:
    root = doc.root
    root.check_keys(("title", "seam", "time", "weave", "tool", "process", "torch"))
    title = root.get("title", default="")
    if not isinstance(title, str):
        raise root.error("title", f"expected a string, got {title!r}")
    tables: dict[str, Table | None] = {}
    for name in ("seam", "time", "weave", "tool", "process", "torch"):
        tables[name] = root.subtable(name)
    for name, values in (overrides or {}).items():
        if not values:
            continue
        table = tables[name] or root.empty(name)
        for key, (value, option) in values.items():
            table.override(key, value, option)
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
    locations = {f"{name}.{key}": tables[name].where(key) for name, key in (("weave", "joint"), ("tool", "initial"))
                 if tables[name] is not None and key in tables[name].data}
    inputs = {f"{name}.{key}": (value, table.where(key)) for name, table in tables.items() if table is not None
              for key, value in table.data.items() if _numbers(value)}
    return WeldSpec(doc.path, title, seam, law, weave, tool, rate, process, torch, locations, inputs)


def _numbers(value: Any) -> bool:
    """A number or a (nested) list of numbers, as a seam file writes its values."""
    if isinstance(value, list):
        return bool(value) and all(_numbers(x) for x in value)
    return isinstance(value, int | float) and not isinstance(value, bool)

