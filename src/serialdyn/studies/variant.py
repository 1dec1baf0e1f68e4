"""One variant of a study: its robot and weld, solved by the weld pipeline, reduced to one row of metrics.

The robot of a variant is the study's robot with

- the TTR parameters ``ttr.*`` replaced (when the robot is the built-in TTR robot, rebuilt by
  :func:`serialdyn.robots.ttr.ttr_robot`);
- each body's mass (``mass_scale.BODY``: mass and inertia together, as a denser body of the same shape)
  or inertia about its centre of mass (``inertia_scale.BODY``) scaled;
- a point mass ``payload.mass`` (a torch, a wire feeder) added to the body that carries the payload
  point, moving that body's centre of mass and adding ``m (|p|^2 I - p p^T)`` to its inertia about O_k;
- its base placed at ``base.x, base.y, base.z`` in the seam's frame T0, turned by ``base.yaw`` about
  z0. The placement is a constant transform before joint 1, folded into body 1 (the model has no base
  frame of its own): with ``R = a_z(yaw)^T`` (the base's axes in T0) and ``t`` its position, body 1's
  ``a_1`` becomes ``a_1 R^T`` and its offset ``p_1`` becomes ``t + R p_1`` (eq. 1-3: coordinates in
  T0 go to the base frame by ``R^T (x - t)``); gravity, given in the base frame, becomes ``R g``.

The weld is the seam file with the study's ``time.*`` and ``weave.*`` values in place of the file's.
A variant whose seam the robot cannot follow (out of reach, a joint limit, a singularity) is a row
with ``reachable = False``, the reason, and the fraction of the seam it followed; its other metrics
are NaN.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from serialdyn.ik import IKError
from serialdyn.model import Body, JointType, Robot, find_point, inertia_about_origin, joint_units
from serialdyn.motion.seamfile import WeldSpec, parse_weld
from serialdyn.motion.timelaws import sample_times
from serialdyn.robots import capabilities
from serialdyn.studies.study import BASE, SEAM_CHOICES, SEAM_NUMBERS, Study

EXCLUSIVE = {("weave", "amplitude"): "width", ("weave", "width"): "amplitude",
             ("weave", "frequency"): "cycle", ("weave", "cycle"): "frequency"}
"""Seam-file keys that replace another: the other is removed, as on the ``weld`` command line."""

INFINITE = math.inf

SPEC_CACHE = 256
"""Parsed welds kept per worker: a grid repeats few seam values, a random design none."""


@dataclass(frozen=True)
class Metric:
    """A column of the result table: what a variant's weld gives.

    ``low`` and ``high`` bound every possible value (a constraint outside them can never hold);
    ``better`` is ``"max"`` or ``"min"``, the direction of a better weld (used where no objective says).

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> peak = metrics(ttr_robot())["peak.m32"]
    >>> peak.unit, peak.low, peak.better, peak.doc
    ('N m', 0.0, 'min', 'largest |Q| of the actuator m32')
    """

    name: str
    unit: str
    low: float
    high: float
    doc: str
    better: str = "min"


def metrics(robot: Robot, process: bool = False) -> dict[str, Metric]:
    """The metrics of every variant of ``robot`` (its actuator names name the force columns); ``process``:
    the seam file has a ``[process]`` table, which gives the deposit per length along the seam.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> names = list(metrics(ttr_robot()))
    >>> names[:6]
    ['reached', 'min_manipulability', 'min_sigma_ratio', 'peak.f10', 'peak.f21', 'peak.m32']
    >>> "deposit_cv" in metrics(ttr_robot(), process=True)
    True
    """
    out = [
        Metric("reached", "1", 0.0, 1.0, "fraction of the seam's samples followed before the first failure "
                                          "(1: the whole weld)", "max"),
        Metric("min_manipulability", "m^k", 0.0, INFINITE, "smallest manipulability of the task Jacobian "
                                                           "along the weld", "max"),
        Metric("min_sigma_ratio", "1", 0.0, 1.0, "smallest sigma_min / sigma_max of the task Jacobian", "max"),
    ]
    if any(math.isfinite(b.q_min) and math.isfinite(b.q_max) for b in robot.bodies):
        out.append(Metric("joint_limit_margin", "1", 0.0, 0.5,
                          "smallest distance to a stroke limit along the weld, as a fraction of the joint's "
                          "range (0.5: every joint stays at the middle of its range)", "max"))
    units = joint_units(robot)[1]
    for name, unit in zip(robot.actuator_names, units, strict=True):
        out.append(Metric(f"peak.{name}", unit, 0.0, INFINITE, f"largest |Q| of the actuator {name}"))
    for name, unit in zip(robot.actuator_names, units, strict=True):
        out.append(Metric(f"rms.{name}", unit, 0.0, INFINITE, f"RMS of Q of the actuator {name}"))
    if any(math.isfinite(b.effort_max) for b in robot.bodies):
        out.append(Metric("effort_ratio", "1", 0.0, INFINITE,
                          "largest peak |Q| / effort_max over the joints with an effort limit (1: at a rating)"))
    out.append(Metric("energy", "J", 0.0, INFINITE, "work of the actuators' driving phases, summed over the "
                                                    "joints (integral of max(Q dq, 0))"))
    out.append(Metric("speed_cv", "1", 0.0, INFINITE, "coefficient of variation of the travel speed over equal "
                                                      "cells of seam (0: even; serialdyn.weld.process)"))
    out.append(Metric("deposit_across_cv", "1", 0.0, INFINITE, "coefficient of variation of the deposit map "
                                                               "across the bead, inside its band (0: even)"))
    if process:
        out.append(Metric("deposit_cv", "1", 0.0, INFINITE, "coefficient of variation of the deposit per length "
                                                            "along the seam (0: a uniform bead)"))
    return {m.name: m for m in out}


@dataclass(frozen=True)
class Context:
    """What every evaluation of a study needs, sent once to each worker.

    Attributes
    ----------
    robot : Robot
        The study's robot, unplaced.
    ttr : TTRParameters or None
        The parameters it was built from, when it is the built-in TTR robot (``ttr.*`` variables).
    seam_text, seam_source : str
        The seam file's text and name.
    study : Study
    """

    robot: Robot
    ttr: Any
    seam_text: str
    seam_source: str
    study: Study

    def __post_init__(self) -> None:
        object.__setattr__(self, "_specs", {})

    def spec(self, values: dict[str, Any]) -> WeldSpec:
        """The weld of a variant: the seam file with the study's time and weave values (cached by them)."""
        seam_values = tuple((name, values[name]) for name in self.study.names
                            if name.split(".", 1)[0] in ("time", "weave"))
        cache = self._specs
        if seam_values not in cache:
            if len(cache) >= SPEC_CACHE:
                cache.clear()
            cache[seam_values] = parse_weld(self.seam_text, self.seam_source, seam_overrides(self.study, values))
        return cache[seam_values]

    def metrics(self) -> dict[str, Metric]:
        """The metrics of this study's variants (with the deposit when the seam file has a process)."""
        return metrics(self.robot, _has_process(self.seam_text))

    def __getstate__(self):
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def __setstate__(self, state):
        for k, v in state.items():
            object.__setattr__(self, k, v)
        object.__setattr__(self, "_specs", {})


def _has_process(seam_text: str) -> bool:
    import tomllib

    return "process" in tomllib.loads(seam_text)


def seam_overrides(study: Study, values: dict[str, Any]) -> dict[str, dict]:
    """The study's values that replace the seam file's, as :func:`serialdyn.motion.seamfile.parse_weld`
    takes them; an error of the seam file names the study's key and value."""
    out: dict[str, dict] = {"time": {}, "weave": {}}
    for v in study.variables:
        pair = (v.group, v.key)
        if pair not in SEAM_NUMBERS and pair not in SEAM_CHOICES:
            continue
        value = values[v.name]
        label = f"{v.where[0]}:{v.where[1]}: variables.{v.name} = {value!r}"
        out[v.group][v.key] = (value, label)
        if pair in EXCLUSIVE:
            out[v.group][EXCLUSIVE[pair]] = (None, label)
    if study.weld.sample_rate is not None:
        where = study.where(("weld", "sample_rate"))
        out["time"]["sample_rate"] = (study.weld.sample_rate, f"{where[0]}:{where[1]}: weld.sample_rate")
    return out


def tracked_point(robot: Robot, study: Study, spec: WeldSpec) -> str | None:
    """The name of the point that follows the seam, fixed on the unplaced robot (placing the TTR robot
    makes its closed form, and so the default O3, no longer apply)."""
    name = study.weld.point or spec.tool.point
    offer = capabilities(robot)
    if name is None and offer is not None:
        name = offer.seam_point
    return name


def base_rotation(yaw: float) -> np.ndarray:
    """The base's axes in T0 for a turn ``yaw`` about z0: ``a_z(yaw)^T`` in the paper's notation."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def place(robot: Robot, position, yaw: float) -> Robot:
    """``robot`` with its base at ``position`` (m, T0) turned by ``yaw`` (rad) about z0 (see the module).

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.kinematics import kinematics
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> motion = ttr_motion(samples=3)
    >>> moved = place(ttr_robot(), [0.5, 0.0, 0.0], np.pi / 2)  # 0.5 m along x0, turned a quarter
    >>> before = kinematics(ttr_robot(), motion).origin_0[:, 2]
    >>> after = kinematics(moved, motion).origin_0[:, 2]
    >>> before[-1].round(4), (after[-1] - [0.5, 0.0, 0.0]).round(4)  # O3, m: (x, y) turned to (-y, x)
    (array([0.1, 0.3, 1. ]), array([-0.3,  0.1,  1. ]))
    """
    rot = base_rotation(yaw)
    b1 = robot.bodies[0]
    first = dataclasses.replace(b1, rotation=b1.rotation @ rot.T, offset=np.asarray(position, float) + rot @ b1.offset)
    return dataclasses.replace(robot, bodies=(first, *robot.bodies[1:]), gravity=rot @ robot.gravity)


def scale_body(body: Body, mass: float = 1.0, inertia: float = 1.0) -> Body:
    """``body`` with its mass (and inertia with it) scaled by ``mass``, then its inertia about the centre
    of mass by ``inertia``."""
    m = body.mass * mass
    about_com = body.inertia_com * mass * inertia
    return dataclasses.replace(body, mass=m, inertia=inertia_about_origin(m, body.com, about_com))


def add_point_mass(body: Body, mass: float, position) -> Body:
    """``body`` carrying a point mass ``mass`` (kg) at ``position`` (m, its frame)."""
    if mass == 0.0:
        return body
    p = np.asarray(position, dtype=float)
    total = body.mass + mass
    com = (body.mass * body.com + mass * p) / total
    inertia = body.inertia + mass * (p @ p * np.eye(3) - np.outer(p, p))
    return dataclasses.replace(body, mass=total, com=com, inertia=inertia)


def build(ctx: Context, values: dict[str, Any]) -> tuple[Robot, WeldSpec, str | None]:
    """The robot, the weld and the tracked point's name of one variant."""
    study = ctx.study
    spec = ctx.spec(values)
    robot = ctx.robot
    ttr_values = {v.key: values[v.name] for v in study.variables if v.group == "ttr"}
    if ttr_values:
        from serialdyn.robots.ttr import ttr_robot

        robot = ttr_robot(ctx.ttr.replace(**ttr_values))
    point = tracked_point(robot, study, spec)
    bodies = list(robot.bodies)
    index = {b.name: k for k, b in enumerate(bodies)}
    for v in study.variables:
        if v.group in ("mass_scale", "inertia_scale"):
            k = index[v.key]
            kw = {"mass": values[v.name]} if v.group == "mass_scale" else {"inertia": values[v.name]}
            bodies[k] = scale_body(bodies[k], **kw)
    robot = dataclasses.replace(robot, bodies=tuple(bodies))
    if "payload.mass" in values:
        where = payload_point(robot, spec, study.payload_point or point)
        bodies[where.body] = add_point_mass(bodies[where.body], float(values["payload.mass"]), where.position)
        robot = dataclasses.replace(robot, bodies=tuple(bodies))
    base = {k: float(values.get(f"base.{k}", 0.0)) for k in BASE}
    if any(base.values()):
        robot = place(robot, [base["x"], base["y"], base["z"]], base["yaw"])
        spec = _turn_initial(robot, spec, base["yaw"])
    return robot, spec, point


def payload_point(robot: Robot, spec: WeldSpec, name: str | None):
    """Where the payload sits: the named point, moved by the seam file's tool offset when it is the
    weld's tool point (the torch tip)."""
    from serialdyn.model import BodyPoint

    base = find_point(robot, name)
    if name == spec.tool.point or spec.tool.point is None:
        return BodyPoint("payload", base.body, base.position + spec.tool.offset)
    return base


def _turn_initial(robot: Robot, spec: WeldSpec, yaw: float) -> WeldSpec:
    """Turn joint 1 of the IK's starting guess with the base, when joint 1 turns about the vertical: the
    seam, seen from the turned base, has turned by ``-yaw``, and so has the solution branch."""
    b1 = robot.bodies[0]
    if yaw == 0.0 or b1.joint is not JointType.REVOLUTE:
        return spec
    axis_0 = b1.rotation.T @ np.array([0.0, 0.0, 1.0])
    if abs(abs(axis_0[2]) - 1.0) > 1e-12:
        return spec
    q0 = np.array(spec.tool.initial if spec.tool.initial is not None else np.zeros(robot.n), dtype=float)
    q0[0] -= math.copysign(1.0, axis_0[2]) * yaw
    tool = dataclasses.replace(spec.tool, initial=tuple(float(x) for x in q0))
    return dataclasses.replace(spec, tool=tool)


def evaluate(ctx: Context, values: dict[str, Any]) -> dict[str, Any]:
    """One row: ``reachable``, ``failure`` (the reason, empty when reachable) and every metric of
    :func:`metrics` (NaN where the robot could not follow the seam).

    Examples
    --------
    >>> from serialdyn.studies import parse_study
    >>> from serialdyn.studies.run import make_context
    >>> study = parse_study('[variables]\\nweave.frequency = [1.0]\\n[weld]\\nsample_rate = 10\\n'
    ...                     '[objectives]\\npeak.m32 = "min"\\n')
    >>> row = evaluate(make_context("ttr", "ttr_line", study), {"weave.frequency": 1.0})
    >>> row["reachable"], row["samples"], round(row["peak.m32"], 4)  # N m
    (True, 101, 0.0352)
    """
    from serialdyn.weld import weld

    robot, spec, point = build(ctx, values)
    names = ctx.metrics()
    row: dict[str, Any] = dict.fromkeys(names, math.nan)
    samples = sample_times(spec.law.duration, spec.sample_rate).shape[0]
    row["samples"] = samples
    try:
        run = weld(robot, spec, point=point, ik=ctx.study.weld.ik, method=ctx.study.weld.method)
    except IKError as exc:
        row.update(reachable=False, failure=exc.reason, reached=exc.sample / samples)
        return row
    row.update(reduce(run, names))
    return row


def reduce(run, names: dict[str, Metric]) -> dict[str, Any]:
    """The metrics of a solved weld (``serialdyn weld``'s result), with ``reachable`` and ``failure``."""
    sz, robot = run.sizing, run.robot
    row: dict[str, Any] = {"reachable": True, "failure": "", "reached": 1.0,
                           "min_manipulability": float(run.task.value.min()),
                           "min_sigma_ratio": float(run.task.singular.ratio.min())}
    if "joint_limit_margin" in names:
        margins = [min(j.q_low - j.q_min, j.q_max - j.q_high) / (j.q_max - j.q_min)
                   for j in run.limits.joints if math.isfinite(j.q_min) and math.isfinite(j.q_max)]
        row["joint_limit_margin"] = float(min(margins))
    for j, name in enumerate(robot.actuator_names):
        row[f"peak.{name}"] = float(sz.peak[j])
        row[f"rms.{name}"] = float(sz.rms[j])
    if "effort_ratio" in names:
        row["effort_ratio"] = float(max(sz.peak[j] / b.effort_max for j, b in enumerate(robot.bodies)
                                        if math.isfinite(b.effort_max)))
    row["energy"] = float(sz.positive_energy.sum())
    process = getattr(run, "process", None)
    if process is not None:
        row["speed_cv"] = float(process.metrics.speed_uniformity.cv)
        row["deposit_across_cv"] = float(process.deposit.across_uniformity.cv)
        if "deposit_cv" in names and process.metrics.deposit_uniformity is not None:
            row["deposit_cv"] = float(process.metrics.deposit_uniformity.cv)
    row["samples"] = run.motion.samples
    return row


def check(ctx: Context, values: list[dict[str, Any]]) -> None:
    """Reject, before any work, what no variant could use: a body, a TTR parameter or a payload point
    the robot does not have, a metric it has not, a seam value the seam file refuses. Every error names
    the study file and its key (:class:`serialdyn.studies.study.StudyError`)."""
    from serialdyn.motion.seamfile import SeamFileError
    from serialdyn.studies.study import StudyError, error_at

    study, robot = ctx.study, ctx.robot
    bodies = [b.name for b in robot.bodies]
    for v in study.variables:
        if v.group in ("mass_scale", "inertia_scale") and v.key not in bodies:
            raise v.error(f"robot {robot.name!r} has no body {v.key!r}; its bodies: {', '.join(bodies)}")
        if v.group == "ttr":
            if ctx.ttr is None:
                raise v.error(f"ttr.* variables rebuild the built-in TTR robot; the robot is {robot.name!r}")
            if v.key not in ctx.ttr.names():
                raise v.error(f"unknown TTR parameter {v.key!r}; expected one of {', '.join(ctx.ttr.names())}")
    study.check_metrics({m.name: (m.low, m.high, m.unit) for m in ctx.metrics().values()})
    from serialdyn.model import ModelError, PointError
    from serialdyn.motion.weaving import WeaveError
    from serialdyn.robots.ttr import ParameterError

    if study.payload_point is not None:
        try:
            find_point(robot, study.payload_point)
        except ValueError as exc:
            raise error_at(study.where(("payload", "point")), f"payload.point: {exc.args[0]}") from None
    if study.weld.point is not None:
        try:
            find_point(robot, study.weld.point)
        except ValueError as exc:
            raise error_at(study.where(("weld", "point")), f"weld.point: {exc.args[0]}") from None
    seen: set = set()
    for row in values:
        key = tuple((name, row[name]) for name in study.names if name.split(".", 1)[0] in ("time", "weave", "ttr"))
        if key in seen:
            continue
        seen.add(key)
        try:
            _, spec, _ = build(ctx, row)
            _check_weave(spec)
        except SeamFileError as exc:
            raise StudyError(str(exc)) from None
        except WeaveError as exc:
            first = next((v for v in study.variables if v.group in ("weave", "time")), None)
            if first is None:
                raise StudyError(f"{ctx.seam_source}: {exc}") from None
            names = ", ".join(f"variables.{k} = {v!r}" for k, v in key)
            raise error_at(first.where, f"{names}: {ctx.seam_source}: {exc}") from None
        except PointError as exc:
            raise StudyError(f"{ctx.seam_source}: [tool] point: {exc.args[0]}") from None
        except (ParameterError, ModelError) as exc:
            names = ", ".join(f"{k} = {v!r}" for k, v in key)
            raise error_at((study.source, None), f"variables {names}: {exc}") from None
        except ValueError as exc:
            raise StudyError(f"{ctx.seam_source}: [tool] point: {exc}") from None


def _check_weave(spec: WeldSpec) -> None:
    """The weave applied to the path at its ends, as the weld does: raises ``WeaveError`` for a pattern
    that cannot be applied in the seam file's mode."""
    from serialdyn.motion.weaving import WeaveMode, weld_path

    weave = spec.weave
    mode = weave.mode if weave is not None else WeaveMode.GEOMETRIC
    weld_path(spec.seam, spec.law, np.array([0.0, spec.law.duration]), weave.weave if weave else None, mode,
              spec.tool.z_axis)
