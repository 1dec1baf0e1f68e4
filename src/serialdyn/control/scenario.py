"""Scenarios: what goes wrong during a tracked weld, and how the loop is built.

A :class:`Scenario` gathers the disturbances (an initial joint offset, seam deviations, parameter
mismatch, a payload, friction, a tool force), the sensors, the controller, the seam-correction
loop and the integrator. :func:`load_scenario` reads one from a TOML file (``docs/control.md``
lists every key), with errors that name the file, the line and the key. The default,
:data:`DEFAULT`, is the documented case of ``serialdyn track``: the seam shifts sideways by 2 mm
at mid-weld, the true robot is 10 % heavier than the model, computed torque at 1 kHz.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path

import numpy as np

from serialdyn.control.controllers import Controller, ControllerKind, SeamCorrection
from serialdyn.control.plant import Actuators, Friction, Mismatch
from serialdyn.control.sensors import Encoders, SeamSensor
from serialdyn.io._toml import Document, Table, choice, number, read_toml, vec3
from serialdyn.io.errors import DescriptionError


class DeviationKind(StrEnum):
    """How a real seam departs from the programmed one: at once, linearly, or back and forth
    (:class:`Deviation`).

    Examples
    --------
    >>> from serialdyn.control import DeviationKind
    >>> [k.value for k in DeviationKind]
    ['step', 'ramp', 'sine']
    """

    STEP = "step"
    RAMP = "ramp"
    SINE = "sine"


class Direction(StrEnum):
    """Along which axis a seam deviation runs: the seam's normal (tangent x tool axis, sideways in the
    work plane) or its binormal (along the tool axis).

    Examples
    --------
    >>> from serialdyn.control import Direction
    >>> Direction("binormal") is Direction.BINORMAL
    True
    """

    NORMAL = "normal"
    BINORMAL = "binormal"


@dataclass(frozen=True)
class Deviation:
    """How the real seam departs from the programmed one, from ``start`` (s; None: mid-weld).

    - ``step``: by ``amplitude`` (m) at once;
    - ``ramp``: linearly to ``amplitude`` over ``duration`` (s), then held;
    - ``sine``: ``amplitude sin(2 pi frequency (t - start))``.

    ``direction`` is the seam's normal (sideways, in the work plane: tangent x tool axis) or its
    binormal (along the tool axis, orthogonal to the tangent).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.control import Deviation
    >>> ramp = Deviation("ramp", amplitude=0.002, start=1.0, duration=2.0)
    >>> print(ramp.value(np.array([0.0, 1.0, 2.0, 4.0]), duration=8.0) * 1e3)  # mm
    [0. 0. 1. 2.]
    >>> Deviation().describe(8.0)
    'the seam steps by 2 mm along its normal from t = 4 s'
    """

    kind: DeviationKind = DeviationKind.STEP
    amplitude: float = 0.002
    start: float | None = None
    direction: Direction = Direction.NORMAL
    duration: float = 1.0
    frequency: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", DeviationKind(self.kind))
        object.__setattr__(self, "direction", Direction(self.direction))
        if self.kind is DeviationKind.RAMP and not self.duration > 0:
            raise ValueError(f"ramp deviation: duration must be > 0 s, got {self.duration!r}")

    def instant(self, duration: float) -> float:
        """When the deviation starts, s."""
        return 0.5 * duration if self.start is None else self.start

    def value(self, t: np.ndarray, duration: float) -> np.ndarray:
        """The offset of the real seam at times ``t`` (N,), m."""
        tau = np.asarray(t, dtype=float) - self.instant(duration)
        on = tau >= 0
        if self.kind is DeviationKind.STEP:
            return np.where(on, self.amplitude, 0.0)
        if self.kind is DeviationKind.RAMP:
            return self.amplitude * np.clip(tau / self.duration, 0.0, 1.0)
        return np.where(on, self.amplitude * np.sin(2 * np.pi * self.frequency * tau), 0.0)

    def describe(self, duration: float) -> str:
        at = f"t = {self.instant(duration):g} s"
        what = {DeviationKind.STEP: f"steps by {self.amplitude * 1e3:g} mm",
                DeviationKind.RAMP: f"ramps to {self.amplitude * 1e3:g} mm over {self.duration:g} s",
                DeviationKind.SINE: f"wanders by {self.amplitude * 1e3:g} mm at {self.frequency:g} Hz"}[self.kind]
        return f"the seam {what} along its {self.direction.value} from {at}"


@dataclass(frozen=True)
class ToolForce:
    """A force at the tool from ``start`` (s): ``force`` (3,) N in T0, plus ``along_seam`` N along the
    seam's tangent (negative: a drag against the travel, as wire feed or a cable).

    Examples
    --------
    >>> from serialdyn.control import DEFAULT, ToolForce
    >>> drag = ToolForce(along_seam=-2.0, start=1.0)  # 2 N against the travel from t = 1 s
    >>> DEFAULT.replace(tool_force=drag).tool_force.along_seam
    -2.0
    """

    force: np.ndarray = field(default_factory=lambda: np.zeros(3))
    along_seam: float = 0.0
    start: float = 0.0


class Integrator(StrEnum):
    """The plant's integrator: fixed-step Runge-Kutta (compiled), or SciPy's ``solve_ivp`` methods.

    Examples
    --------
    >>> from serialdyn.control import DEFAULT, Integrator
    >>> Integrator("DOP853"), DEFAULT.replace(integrator="Radau").integrator.value
    (<Integrator.DOP853: 'DOP853'>, 'Radau')
    """

    RK4 = "rk4"
    RK45 = "RK45"
    RK23 = "RK23"
    DOP853 = "DOP853"
    RADAU = "Radau"
    BDF = "BDF"
    LSODA = "LSODA"


@dataclass(frozen=True)
class Scenario:
    """Everything a closed-loop run needs besides the robot and the seam.

    Attributes
    ----------
    controller : Controller
    correction : SeamCorrection
    encoders : Encoders
    seam_sensor : SeamSensor
    mismatch : Mismatch
        The true robot against the model (0.1: 10 % more).
    payload : float
        A point mass at the tool (the robot's tip) on the true robot, kg.
    friction : Friction or None
        Joint friction of the true robot (None: none).
    actuators : Actuators or None
        Limits and lags (None: the robot's defaults, see :func:`serialdyn.control.default_actuators`).
    deviations : tuple of Deviation
    tool_force : ToolForce or None
    initial_offset : tuple of float
        True minus programmed joint values at t = 0 (m or rad), empty for none.
    integrator : Integrator
    substeps : int
        Runge-Kutta steps per control period (``rk4``).
    rtol, atol : float
        Tolerances of ``solve_ivp`` (the other integrators).
    seed : int
        Of all the sensors' noise.
    title : str

    Examples
    --------
    >>> from serialdyn.control import DEFAULT, Controller, Mismatch
    >>> DEFAULT.controller.kind.value, DEFAULT.controller.rate, DEFAULT.mismatch.mass
    ('computed-torque', 1000.0, 0.1)
    >>> pid = DEFAULT.replace(controller=Controller("pid", rate=500.0), mismatch=Mismatch())
    >>> pid.controller.kind.value, pid.mismatch.mass, pid.deviations == DEFAULT.deviations
    ('pid', 0.0, True)
    """

    controller: Controller = field(default_factory=Controller)
    correction: SeamCorrection = field(default_factory=SeamCorrection)
    encoders: Encoders = field(default_factory=lambda: Encoders(resolution=1e-6))
    seam_sensor: SeamSensor = field(default_factory=SeamSensor)
    mismatch: Mismatch = field(default_factory=lambda: Mismatch(mass=0.1))
    payload: float = 0.0
    friction: Friction | None = None
    actuators: Actuators | None = None
    deviations: tuple[Deviation, ...] = field(default_factory=lambda: (Deviation(),))
    tool_force: ToolForce | None = None
    initial_offset: tuple[float, ...] = ()
    integrator: Integrator = Integrator.RK4
    substeps: int = 1
    rtol: float = 1e-9
    atol: float = 1e-12
    seed: int = 0
    title: str = "2 mm seam shift at mid-weld, 10 % mass mismatch, computed torque at 1 kHz"

    def __post_init__(self) -> None:
        object.__setattr__(self, "integrator", Integrator(self.integrator))
        object.__setattr__(self, "deviations", tuple(self.deviations))
        object.__setattr__(self, "initial_offset", tuple(float(x) for x in self.initial_offset))
        if not isinstance(self.substeps, int) or self.substeps < 1:
            raise ValueError(f"substeps: expected a whole number >= 1, got {self.substeps!r}")
        if not (math.isfinite(self.payload) and self.payload >= 0):
            raise ValueError(f"payload: expected a mass >= 0 kg, got {self.payload!r}")

    def replace(self, **changes) -> Scenario:
        return dataclasses.replace(self, **changes)


DEFAULT = Scenario()
"""The default of ``serialdyn track``: a 2 mm sideways seam shift at mid-weld, a true robot 10 %
heavier than the model, computed torque at 1 kHz (``wn`` = 60 rad/s, ``zeta`` = 1), a 200 Hz seam
sensor with 10 ms latency and 0.02 mm noise, seam correction with ``tau_c`` = 0.1 s, encoders
of 1e-6 m or rad resolution, the robot's default actuators, no friction."""


# -- TOML --------------------------------------------------------------------------------------------

def _per_joint(value, err) -> float | tuple[float, ...]:
    if isinstance(value, list):
        return tuple(number(v, lambda what, i=i: err(f"entry {i + 1}: {what}")) for i, v in enumerate(value))
    return number(value, err)


def _whole(value, err) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise err(f"expected a whole number, got {value!r}")
    return value


def _text(value, err) -> str:
    if not isinstance(value, str):
        raise err(f"expected a string, got {value!r}")
    return value


def _build(table: Table, make, key: str | None = None):
    """``make()`` with its ValueError reported at ``key`` (or the table) of the file."""
    try:
        return make()
    except (ValueError, TypeError) as exc:
        raise table.error_at(key, str(exc)) from None


def parse_scenario(source: Document, base: Scenario = DEFAULT) -> Scenario:
    """A scenario from a parsed TOML file; absent tables and keys keep ``base``'s values.

    Examples
    --------
    >>> from serialdyn.control import DEFAULT
    >>> from serialdyn.control.scenario import parse_scenario
    >>> from serialdyn.io import parse_toml
    >>> text = '[mismatch]\\nmass = 0.2\\n\\n[seam_sensor]\\nlatency = 0.02\\n'
    >>> scenario = parse_scenario(parse_toml(text, "drift.toml"))
    >>> scenario.mismatch.mass, scenario.seam_sensor.latency, scenario.controller == DEFAULT.controller
    (0.2, 0.02, True)
    >>> try:
    ...     parse_scenario(parse_toml('[mismatch]\\nmass = -2.0\\n', "bad.toml"))
    ... except ValueError as exc:
    ...     print(exc)
    bad.toml:1: [mismatch]: mismatch mass: expected a fraction > -1, got -2.0
    """
    data = source.data
    top = Table(source, data, (), None)
    changes: dict = {}
    for key, conv in (("title", _text), ("seed", _whole), ("payload", number)):
        if top.has(key):
            changes[key] = top.get(key, conv)
    if top.has("initial_offset"):
        changes["initial_offset"] = top.get("initial_offset", lambda v, e: _per_joint(v if isinstance(v, list)
                                                                                     else [v], e))

    def section(name: str, element: str):
        top.has(name)
        return Table(source, data[name], (name,), element) if name in data else None

    if (t := section("controller", "[controller]")) is not None:
        c = base.controller
        kind = t.get("type", choice(*(k.value for k in ControllerKind)), c.kind.value)
        rate, wn, zeta = (t.get(k, number, getattr(c, k)) for k in ("rate", "wn", "zeta"))
        t.finish()
        changes["controller"] = _build(t, lambda: Controller(kind, rate, wn, zeta))
    if (t := section("correction", "[correction]")) is not None:
        c = base.correction
        tc, rl = (t.get(k, number, getattr(c, k)) for k in ("time_constant", "rate_limit"))
        t.finish()
        changes["correction"] = _build(t, lambda: SeamCorrection(tc, rl))
    if (t := section("encoders", "[encoders]")) is not None:
        c = base.encoders
        vals = {k: t.get(k, _per_joint, getattr(c, k)) for k in ("resolution", "noise", "velocity_noise")}
        t.finish()
        changes["encoders"] = Encoders(**vals)
    if (t := section("seam_sensor", "[seam_sensor]")) is not None:
        c = base.seam_sensor
        vals = {k: t.get(k, number, getattr(c, k)) for k in ("rate", "latency", "noise", "filter")}
        t.finish()
        changes["seam_sensor"] = _build(t, lambda: SeamSensor(**vals))
    if (t := section("mismatch", "[mismatch]")) is not None:
        vals = {k: t.get(k, number, 0.0) for k in ("mass", "inertia", "com")}
        t.finish()
        changes["mismatch"] = _build(t, lambda: Mismatch(**vals))
    if (t := section("friction", "[friction]")) is not None:
        vals = {k: t.get(k, _per_joint, 0.0) for k in ("viscous", "coulomb")}
        t.finish()
        changes["friction"] = Friction(np.asarray(vals["viscous"], float), np.asarray(vals["coulomb"], float))
    if (t := section("actuators", "[actuators]")) is not None:
        lim = t.get("limit", _per_joint, math.inf)
        tau = t.get("time_constant", _per_joint, 0.0)
        note = t.get("assumption", _text, "from the scenario file")
        t.finish()
        changes["actuators"] = Actuators(np.asarray(lim, float), np.asarray(tau, float), note)
    if (t := section("plant", "[plant]")) is not None:
        integ = t.get("integrator", choice(*(k.value for k in Integrator)), base.integrator.value)
        sub = t.get("substeps", _whole, base.substeps)
        rtol, atol = (t.get(k, number, getattr(base, k)) for k in ("rtol", "atol"))
        t.finish()
        if sub < 1:
            raise t.error("substeps", f"expected a whole number >= 1, got {sub}")
        for k, v in (("rtol", rtol), ("atol", atol)):
            if not v > 0:
                raise t.error(k, f"expected a tolerance > 0, got {v}")
        changes.update(integrator=Integrator(integ), substeps=sub, rtol=rtol, atol=atol)
    if (t := section("tool_force", "[tool_force]")) is not None:
        force = t.get("force", vec3, np.zeros(3))
        along = t.get("along_seam", number, 0.0)
        start = t.get("start", number, 0.0)
        t.finish()
        changes["tool_force"] = ToolForce(force, along, start)
    top.has("deviation")
    if "deviation" in data:
        value = data["deviation"]
        if not isinstance(value, list):
            raise source.error(("deviation",), None, "deviation: expected [[deviation]] tables")
        devs = []
        for i, item in enumerate(value):
            t = Table(source, item, ("deviation", i), f"[[deviation]] {i + 1}")
            kind = t.get("kind", choice(*(k.value for k in DeviationKind)), required=True)
            vals = dict(
                amplitude=t.get("amplitude", number, required=True),
                start=t.get("start", number, None),
                direction=t.get("direction", choice(*(k.value for k in Direction)), "normal"),
                duration=t.get("duration", number, 1.0),
                frequency=t.get("frequency", number, 1.0),
            )
            t.finish()
            devs.append(_build(t, lambda kind=kind, vals=vals: Deviation(kind, **vals), "duration"))
        changes["deviations"] = tuple(devs)
    top.finish()
    return _build(top, lambda: base.replace(**changes))


def load_scenario(path: str | Path, base: Scenario = DEFAULT) -> Scenario:
    """A scenario from a TOML file (``docs/control.md``); raises :class:`DescriptionError` naming the
    file, the line and the key of anything wrong. A bare name (``"ttr_disturbed"``) that is no file
    is a scenario shipped with serialdyn (:func:`serialdyn.data.names`).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from serialdyn.control import load_scenario
    >>> folder = tempfile.TemporaryDirectory()
    >>> path = Path(folder.name) / "pid.toml"
    >>> text = '[controller]\\ntype = "pid"\\nwn = 40.0\\n\\n[[deviation]]\\nkind = "sine"\\namplitude = 0.001\\n'
    >>> _ = path.write_text(text)
    >>> scenario = load_scenario(path)
    >>> scenario.controller.kind.value, scenario.controller.wn, scenario.deviations[0].kind.value
    ('pid', 40.0, 'sine')
    >>> scenario.mismatch.mass  # absent keys keep the default's
    0.1
    >>> folder.cleanup()
    """
    from serialdyn import data

    found = data.find("scenarios", path)
    if found is None:
        raise DescriptionError(f"no such file and no scenario of that name; scenarios: "
                               f"{', '.join(data.names('scenarios'))}", file=path)
    return parse_scenario(read_toml(found), base)
