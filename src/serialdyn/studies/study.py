"""Study files: the variables of a design study, their ranges, the design, objectives and constraints.

A study file is TOML (format in ``docs/sweeps.md``)::

    title = "UR5 placement"

    [design]
    type = "grid"                  # "grid", "random" (seeded) or "lhs" (Latin hypercube, seeded)

    [variables]
    base.x = { min = -0.1, max = 0.1, num = 5 }     # m: the robot's base in the seam's frame
    base.y = [-0.05, 0.0, 0.05]                     # a list of values
    weave.pattern = ["zigzag", "sine"]

    [objectives]
    peak.shoulder_lift_joint = "min"

    [constraints]
    reached = { min = 1.0 }

Every error names the file, the line of the key and the key (``study.toml:7: variables.base.q:
unknown variable ...``). The robot is not known when the file is read: names that depend on it (a
body, a joint, a TTR parameter) are checked by :meth:`Study.check_robot`, with the same location.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Any

from serialdyn.io import _toml as T
from serialdyn.io.errors import DescriptionError
from serialdyn.motion.weaving import Pattern


class StudyError(DescriptionError):
    """A study file that cannot be used: ``FILE:LINE: KEY: what was expected``.

    Without a file the message is ``what`` alone (it already says where, as the seam file's errors do).

    Examples
    --------
    >>> try:
    ...     parse_study('[variables]\\nbase.x = { min = 0.2, max = 0.1, num = 3 }\\n', "place.toml")
    ... except StudyError as exc:
    ...     print(exc.file, exc.line)
    place.toml 2
    """

    def __init__(self, what: str, *, file=None, line: int | None = None, element: str | None = None):
        if file is not None:
            super().__init__(what, file=file, line=line, element=element)
        else:
            self.what, self.file, self.line, self.element = what, None, None, element
            ValueError.__init__(self, what)


class Design(StrEnum):
    GRID = "grid"
    RANDOM = "random"
    LHS = "lhs"


class Goal(StrEnum):
    MIN = "min"
    MAX = "max"


# -- variables ---------------------------------------------------------------------------------------

BASE = {"x": "m", "y": "m", "z": "m", "yaw": "rad"}
"""The base placement: position of the robot's base frame in the seam's frame T0, and its turn about z0."""

SEAM_NUMBERS = {
    ("time", "speed"): "m/s",
    ("time", "ramp_time"): "s",
    ("weave", "amplitude"): "m or rad",
    ("weave", "width"): "m or rad",
    ("weave", "frequency"): "1/s",
    ("weave", "cycle"): "m",
    ("weave", "dwell"): "s",
    ("weave", "smoothing"): "1",
}
"""Seam-file values a study may vary, by [table] and key; they replace the seam file's."""

SEAM_CHOICES = {("weave", "pattern"): tuple(p.value for p in Pattern)}

GROUPS = ("base", "time", "weave", "payload", "mass_scale", "inertia_scale", "ttr")

VARIABLE_HELP = (
    "base.x, base.y, base.z (m), base.yaw (rad); time.speed, time.ramp_time; weave.amplitude, weave.width, "
    "weave.frequency, weave.cycle, weave.dwell, weave.smoothing, weave.pattern; payload.mass (kg); "
    "mass_scale.BODY, inertia_scale.BODY; ttr.PARAMETER (the built-in TTR robot)"
)


@dataclass(frozen=True)
class Variable:
    """One variable of a study.

    Attributes
    ----------
    name : str
        Dotted name, ``base.x``, ``weave.pattern``, ``mass_scale.link3``, ...
    values : tuple or None
        The listed values (numbers, or strings for ``weave.pattern``); None for a range.
    low, high : float or None
        A continuous range ``[low, high]`` (random and Latin-hypercube designs draw from it).
    num : int or None
        Points of a range on a grid design, ``low`` and ``high`` included.
    where : tuple of (str, int or None)
        The file and the line of its key, for errors found later.

    Examples
    --------
    >>> study = parse_study('[variables]\\nbase.x = { min = -0.1, max = 0.1, num = 3 }\\n'
    ...                     'weave.pattern = ["sine", "zigzag"]\\n[objectives]\\nenergy = "min"\\n')
    >>> x, pattern = study.variables
    >>> x.group, x.key, x.grid()
    ('base', 'x', (-0.1, 0.0, 0.1))
    >>> pattern.categorical, pattern.grid()
    (True, ('sine', 'zigzag'))
    """

    name: str
    values: tuple | None
    low: float | None
    high: float | None
    num: int | None
    where: tuple[str, int | None]

    @property
    def group(self) -> str:
        return self.name.split(".", 1)[0]

    @property
    def key(self) -> str:
        return self.name.split(".", 1)[1] if "." in self.name else ""

    @property
    def categorical(self) -> bool:
        return self.values is not None and any(isinstance(v, str) for v in self.values)

    def grid(self) -> tuple:
        """The values of a grid design."""
        if self.values is not None:
            return self.values
        if self.num == 1:
            return (self.low,)
        step = (self.high - self.low) / (self.num - 1)
        return tuple(self.high if i == self.num - 1 else self.low + i * step for i in range(self.num))

    def error(self, what: str) -> StudyError:
        return error_at(self.where, f"variables.{self.name}: {what}")


def error_at(where: tuple[str, int | None], what: str) -> StudyError:
    return StudyError(what, file=where[0], line=where[1])


@dataclass(frozen=True)
class Objective:
    metric: str
    goal: Goal
    where: tuple[str, int | None]


@dataclass(frozen=True)
class Constraint:
    """``low <= metric <= high`` (either bound may be None)."""

    metric: str
    low: float | None
    high: float | None
    where: tuple[str, int | None]

    def holds(self, value: float) -> bool:
        if not math.isfinite(value):
            return False
        return (self.low is None or value >= self.low) and (self.high is None or value <= self.high)

    def describe(self) -> str:
        if self.low is not None and self.high is not None:
            return f"{self.low:g} <= {self.metric} <= {self.high:g}"
        if self.low is not None:
            return f"{self.metric} >= {self.low:g}"
        return f"{self.metric} <= {self.high:g}"


@dataclass(frozen=True)
class WeldSettings:
    """How each variant's weld is solved: replacements of the seam file's sampling, the tracked point,
    the inverse kinematics and the inverse-dynamics method (None keeps the weld's defaults)."""

    sample_rate: float | None = None
    point: str | None = None
    ik: str = "auto"
    method: str = "virtual-powers"


@dataclass(frozen=True)
class Study:
    """A design study read from a study file.

    Attributes
    ----------
    source : str
        The file (or ``<text>``).
    title : str
    design : Design
    samples : int or None
        Number of variants of a random or Latin-hypercube design.
    seed : int
        Seed of a random or Latin-hypercube design.
    variables : tuple of Variable
        In the file's order; a grid varies the last one fastest.
    objectives : tuple of Objective
    constraints : tuple of Constraint
    payload_point : str or None
        Where ``payload.mass`` sits: a robot point or ``O<k>``; None for the weld's tool centre point.
    weld : WeldSettings
    pareto : tuple of str
        Two objectives' metrics for the Pareto front (empty when fewer than two objectives).
    map : tuple of str
        Two numeric variables for the heat maps (empty when fewer than two).
    map_metrics : tuple of str
        Metrics shown on the heat maps.
    lines : TomlLines or None
        Where the file's keys are, for errors found once the robot is known.

    Examples
    --------
    >>> study = load_study("ttr_weave_frequency")  # shipped with serialdyn: examples/studies/
    >>> study.title, study.names, study.design.value
    ('TTR weave frequency and arm mass', ('weave.frequency', 'ttr.m3'), 'grid')
    >>> [(o.metric, o.goal.value) for o in study.objectives]
    [('peak.m32', 'min'), ('energy', 'min')]
    """

    source: str
    title: str
    design: Design
    samples: int | None
    seed: int
    variables: tuple[Variable, ...]
    objectives: tuple[Objective, ...]
    constraints: tuple[Constraint, ...]
    payload_point: str | None
    weld: WeldSettings
    pareto: tuple[str, ...]
    map: tuple[str, ...]
    map_metrics: tuple[str, ...]
    lines: Any = None

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.variables)

    def variable(self, name: str) -> Variable:
        for v in self.variables:
            if v.name == name:
                return v
        raise KeyError(name)

    def check_metrics(self, metrics: dict[str, tuple[float, float, str]]) -> None:
        """Reject objectives, constraints and figure settings naming a metric the robot does not have,
        and constraints no variant can meet (outside the metric's range ``metrics[name][:2]``)."""
        known = ", ".join(metrics)
        for o in self.objectives:
            if o.metric not in metrics:
                raise error_at(o.where, f"objectives.{o.metric}: unknown metric; expected one of {known}")
        for c in self.constraints:
            if c.metric not in metrics:
                raise error_at(c.where, f"constraints.{c.metric}: unknown metric; expected one of {known}")
            lo, hi, _ = metrics[c.metric]
            if c.low is not None and c.low > hi:
                raise error_at(c.where, f"constraints.{c.metric}: min = {c.low:g} can never hold: "
                                             f"{c.metric} lies in [{lo:g}, {hi:g}]")
            if c.high is not None and c.high < lo:
                raise error_at(c.where, f"constraints.{c.metric}: max = {c.high:g} can never hold: "
                                             f"{c.metric} lies in [{lo:g}, {hi:g}]")
        for m in self.map_metrics:
            if m not in metrics:
                raise error_at(self.where(("figures", "map_metrics")),
                                    f"figures.map_metrics: unknown metric {m!r}; expected one of {known}")

    def where(self, path: tuple) -> tuple[str, int | None]:
        """The file and the line of a key of the study file."""
        return self.source, self.lines.line(path) if self.lines is not None else None


# -- reading -----------------------------------------------------------------------------------------

def _flatten(data: dict, leaf, prefix: tuple = ()) -> list[tuple[tuple, Any]]:
    """``(path, value)`` of the leaves of nested tables (dotted keys), a table being a leaf when
    ``leaf(value)`` says so."""
    out = []
    for key, value in data.items():
        path = (*prefix, key)
        if isinstance(value, dict) and not leaf(value):
            if not value:
                out.append((path, value))
            out += _flatten(value, leaf, path)
        else:
            out.append((path, value))
    return out


RANGE_KEYS = ("min", "max", "num")
BOUND_KEYS = ("min", "max")


class _Reader:
    def __init__(self, source: T.Document):
        self.source = source

    def where(self, path: tuple) -> tuple[str, int | None]:
        return str(self.source.path), self.source.lines.line(path)

    def error(self, path: tuple, what: str) -> StudyError:
        name = ".".join(str(p) for p in path)
        return StudyError(f"{name}: {what}" if name else what, file=self.source.path,
                          line=self.source.lines.line(path))

    def table(self, data: dict, key: str, allowed: tuple[str, ...] | None = None) -> dict:
        value = data.get(key, {})
        if not isinstance(value, dict):
            raise self.error((key,), f"expected a table [{key}], got {T._describe(value)}")
        for k in value if allowed is not None else ():
            if k not in allowed:
                raise self.error((key, k), f"unknown key; expected one of {', '.join(allowed)}")
        return value


def _number(reader: _Reader, path: tuple, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
        raise reader.error(path, f"expected a finite number, got {T._describe(value)}")
    return float(value)


def _count(reader: _Reader, path: tuple, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise reader.error(path, f"expected a whole number >= {minimum}, got {T._describe(value)}")
    return value


def _variable_name(reader: _Reader, path: tuple) -> str:
    parts = path[1:]
    name = ".".join(parts)
    group = parts[0]
    if group not in GROUPS:
        raise reader.error(path, f"unknown variable; expected one of {VARIABLE_HELP}")
    if group == "payload":
        if parts != ("payload", "mass"):
            raise reader.error(path, "unknown variable; the payload's variable is payload.mass (kg)")
        return name
    if len(parts) != 2:
        raise reader.error(path, f"unknown variable; expected {group}.NAME ({VARIABLE_HELP})")
    key = parts[1]
    if group == "base" and key not in BASE:
        raise reader.error(path, f"unknown variable; the base placement is base.{', base.'.join(BASE)}")
    if group in ("time", "weave") and (group, key) not in SEAM_NUMBERS and (group, key) not in SEAM_CHOICES:
        known = [f"{g}.{k}" for g, k in (*SEAM_NUMBERS, *SEAM_CHOICES) if g == group]
        raise reader.error(path, f"unknown variable; expected one of {', '.join(known)}")
    return name


def _variable(reader: _Reader, path: tuple, value: Any, design: Design) -> Variable:
    name = _variable_name(reader, path)
    where = reader.where(path)
    choices = SEAM_CHOICES.get(tuple(path[1:]))
    if isinstance(value, (int, float, str)) and not isinstance(value, bool):
        value = [value]
    if isinstance(value, list):
        if not value:
            raise reader.error(path, "empty list of values: expected at least one value")
        if choices is not None:
            for v in value:
                if not isinstance(v, str) or v not in choices:
                    raise reader.error(path, f"expected values among {', '.join(choices)}, got {T._describe(v)}")
            values = tuple(value)
        else:
            values = tuple(_number(reader, path, v) for v in value)
        if len(set(values)) != len(values):
            raise reader.error(path, f"a value is listed twice: {list(values)}")
        variable = Variable(name, values, None, None, None, where)
    elif isinstance(value, dict):
        if choices is not None:
            raise reader.error(path, f"expected a list of values among {', '.join(choices)}")
        for k in value:
            if k not in RANGE_KEYS:
                raise reader.error((*path, k), f"unknown key; a range has {', '.join(RANGE_KEYS)}")
        for k in BOUND_KEYS:
            if k not in value:
                raise reader.error(path, f"a range needs 'min' and 'max' (and 'num' on a grid); {k!r} is missing")
        low = _number(reader, (*path, "min"), value["min"])
        high = _number(reader, (*path, "max"), value["max"])
        if not low < high:
            raise reader.error(path, f"empty range: min = {low:g} is not below max = {high:g}; a single value "
                                     "is given as a list of one")
        num = None
        if design is Design.GRID:
            if "num" not in value:
                raise reader.error(path, "a range on a grid design needs 'num', the number of points")
            num = _count(reader, (*path, "num"), value["num"], 2)
        elif "num" in value:
            raise reader.error((*path, "num"), f"'num' applies to grid designs; a {design} design draws "
                                               "[design] samples from the range")
        variable = Variable(name, None, low, high, num, where)
    else:
        raise reader.error(path, f"expected a list of values or a range {{min, max, num}}, got {T._describe(value)}")
    _check_domain(reader, path, variable)
    return variable


def _check_domain(reader: _Reader, path: tuple, v: Variable) -> None:
    """Values that no variant could use (a negative mass, a speed of zero)."""
    if v.categorical:
        return
    nums = v.values if v.values is not None else (v.low, v.high)
    smallest = min(nums)
    positive = v.group in ("mass_scale", "inertia_scale") or (v.group == "time" and v.key == "speed") or (
        v.group == "weave" and v.key in ("amplitude", "width", "frequency", "cycle"))
    if positive and not smallest > 0:
        raise reader.error(path, f"expected values > 0, got {smallest:g}")
    if v.group in ("payload", "time", "weave") and not smallest >= 0:
        raise reader.error(path, f"expected values >= 0, got {smallest:g}")


def _metric_tables(value: Any) -> bool:
    """A constraint's table of bounds (a table holding tables is a group of metrics, ``peak.q2``)."""
    return isinstance(value, dict) and bool(value) and not any(isinstance(v, dict) for v in value.values())


def parse_study(text: str, source: str | Path = "<text>") -> Study:
    """A study from the text of a study file; raises :class:`StudyError` naming the file and the key.

    Examples
    --------
    >>> study = parse_study('[design]\\ntype = "lhs"\\nsamples = 8\\nseed = 1\\n'
    ...                     '[variables]\\npayload.mass = { min = 0.0, max = 2.0 }\\n'
    ...                     '[objectives]\\nenergy = "min"\\n', "payload.toml")
    >>> study.design.value, study.samples, study.variables[0].low, study.variables[0].high
    ('lhs', 8, 0.0, 2.0)
    """
    try:
        src = T.parse_toml(text, source)
    except DescriptionError as exc:
        raise StudyError(exc.what, file=exc.file, line=exc.line) from None
    reader = _Reader(src)
    data = src.data
    allowed = ("title", "design", "variables", "objectives", "constraints", "payload", "weld", "figures")
    for key in data:
        if key not in allowed:
            raise reader.error((key,), f"unknown key; expected one of {', '.join(allowed)}")
    title = data.get("title", "")
    if not isinstance(title, str):
        raise reader.error(("title",), f"expected a string, got {T._describe(title)}")

    d = reader.table(data, "design", ("type", "samples", "seed"))
    kind = d.get("type", Design.GRID.value)
    if kind not in tuple(x.value for x in Design):
        raise reader.error(("design", "type"), f"expected one of {', '.join(x.value for x in Design)}, "
                                               f"got {T._describe(kind)}")
    design = Design(kind)
    samples = None
    seed = 0
    if design is Design.GRID:
        for k in ("samples", "seed"):
            if k in d:
                raise reader.error(("design", k), f"'{k}' applies to random and lhs designs; a grid takes "
                                                  "every combination of the variables' values")
    else:
        if "samples" not in d:
            raise reader.error(("design",), f"a {design} design needs 'samples', the number of variants")
        samples = _count(reader, ("design", "samples"), d["samples"], 1)
        seed = _count(reader, ("design", "seed"), d.get("seed", 0), 0)

    raw = data.get("variables")
    if not isinstance(raw, dict) or not raw:
        raise reader.error(("variables",) if raw is not None else (),
                           "missing [variables]: expected at least one variable, e.g. base.x = "
                           "{ min = -0.1, max = 0.1, num = 5 }")
    variables = tuple(_variable(reader, ("variables", *path), value, design)
                      for path, value in _flatten(raw, lambda v: bool(set(v) & set(RANGE_KEYS))))
    _check_exclusive(reader, variables)

    objectives = []
    for path, goal in _flatten(reader.table(data, "objectives"),
                               lambda v: False):
        full = ("objectives", *path)
        if goal not in tuple(g.value for g in Goal):
            raise reader.error(full, f"expected \"min\" or \"max\", got {T._describe(goal)}")
        objectives.append(Objective(".".join(path), Goal(goal), reader.where(full)))
    constraints = []
    for path, bounds in _flatten(reader.table(data, "constraints"),
                                 _metric_tables):
        full = ("constraints", *path)
        name = ".".join(path)
        if not _metric_tables(bounds):
            raise reader.error(full, f"expected a table {{min = ..., max = ...}} with one or both bounds, got "
                                     f"{T._describe(bounds)}")
        for k in bounds:
            if k not in BOUND_KEYS:
                raise reader.error((*full, k), "unknown key; a constraint has min, max or both")
        low = _number(reader, full, bounds["min"]) if "min" in bounds else None
        high = _number(reader, full, bounds["max"]) if "max" in bounds else None
        if low is not None and high is not None and low > high:
            raise reader.error(full, f"infeasible constraint: min = {low:g} is above max = {high:g}")
        constraints.append(Constraint(name, low, high, reader.where(full)))

    p = reader.table(data, "payload", ("point",))
    point = p.get("point")
    if point is not None and (not isinstance(point, str) or not point):
        raise reader.error(("payload", "point"), f"expected a robot point name or O<k>, got {T._describe(point)}")

    w = reader.table(data, "weld", ("sample_rate", "point", "ik", "method"))
    rate = None
    if "sample_rate" in w:
        rate = _number(reader, ("weld", "sample_rate"), w["sample_rate"])
        if not rate > 0:
            raise reader.error(("weld", "sample_rate"), f"expected samples per second > 0, got {rate:g}")
    weld_point = w.get("point")
    if weld_point is not None and (not isinstance(weld_point, str) or not weld_point):
        raise reader.error(("weld", "point"), f"expected a robot point name or O<k>, got {T._describe(weld_point)}")
    ik = w.get("ik", "auto")
    if ik not in ("auto", "closed-form", "numerical"):
        raise reader.error(("weld", "ik"), f"expected one of auto, closed-form, numerical, got {T._describe(ik)}")
    from serialdyn.dynamics import METHODS

    methods = tuple(m.value for m in METHODS)
    method = w.get("method", "virtual-powers")
    if method not in methods:
        raise reader.error(("weld", "method"), f"expected one of {', '.join(methods)}, got {T._describe(method)}")

    f = reader.table(data, "figures", ("pareto", "map", "map_metrics"))
    obj_names = tuple(o.metric for o in objectives)
    pareto = _pair(reader, f, "pareto", obj_names[:2] if len(obj_names) >= 2 else (), obj_names, "objective")
    numeric = tuple(v.name for v in variables if not v.categorical)
    map_vars = _pair(reader, f, "map", numeric[:2] if len(numeric) >= 2 else (), numeric, "numeric variable")
    metrics = f.get("map_metrics")
    if metrics is None:
        map_metrics = ("reached", *obj_names[:1])
    elif not isinstance(metrics, list) or not metrics or not all(isinstance(m, str) for m in metrics):
        raise reader.error(("figures", "map_metrics"), f"expected a list of metric names, got {T._describe(metrics)}")
    else:
        map_metrics = tuple(metrics)

    return Study(str(source), title, design, samples, seed, variables, tuple(objectives), tuple(constraints),
                 point, WeldSettings(rate, weld_point, ik, method), pareto, map_vars, map_metrics, src.lines)


def _pair(reader: _Reader, table: dict, key: str, default: tuple, valid: tuple, what: str) -> tuple[str, ...]:
    if key not in table:
        return default
    value = table[key]
    path = ("figures", key)
    if not isinstance(value, list) or len(value) != 2 or not all(isinstance(v, str) for v in value):
        raise reader.error(path, f"expected two names, got {T._describe(value)}")
    if value[0] == value[1]:
        raise reader.error(path, f"expected two different names, got {value[0]!r} twice")
    for v in value:
        if v not in valid:
            raise reader.error(path, f"{v!r} is not a {what} of the study; expected one of "
                                     f"{', '.join(valid) or 'none'}")
    return tuple(value)


def _check_exclusive(reader: _Reader, variables: tuple[Variable, ...]) -> None:
    names = {v.name for v in variables}
    for a, b in (("weave.amplitude", "weave.width"), ("weave.frequency", "weave.cycle")):
        if a in names and b in names:
            v = next(x for x in variables if x.name == b)
            raise v.error(f"{a} and {b} set the same thing; vary one of them")


def load_study(path: str | Path) -> Study:
    """A study from a study file (see :func:`parse_study`), or from a study shipped with serialdyn by
    its name (``"ttr_weave_frequency"``, see :func:`serialdyn.data.names`) when no such file exists.

    Examples
    --------
    >>> load_study("ur5_placement").names  # a shipped study by name, or any study file by its path
    ('base.x', 'base.y')
    >>> try:
    ...     load_study("no_such_study")
    ... except StudyError as exc:
    ...     print(exc)
    no_such_study: no such study file and no study of that name; studies: ttr_weave_frequency, ur5_placement
    """
    from serialdyn import data

    found = data.find("studies", path)
    if found is None:
        raise StudyError(f"no such study file and no study of that name; studies: "
                         f"{', '.join(data.names('studies'))}", file=path)
    from serialdyn.io import read_input_text

    return parse_study(read_input_text(found, StudyError), found)


TTR_UNITS = {"l1": "m", "l2": "m", "l3": "m", "r": "m", "m1": "kg", "m2": "kg", "m3": "kg", "J3": "kg m^2",
             "T": "s", "nu": "1/s", "phi_star": "rad", "g": "m/s^2"}


def variable_unit(name: str) -> str:
    """The unit of a variable's values ("1" for scale factors and patterns)."""
    group, _, key = name.partition(".")
    if group == "base":
        return BASE[key]
    if (group, key) in SEAM_NUMBERS:
        return SEAM_NUMBERS[(group, key)]
    if group == "payload":
        return "kg"
    if group == "ttr":
        return TTR_UNITS.get(key, "")
    return "1"
