"""``track``: a weld tracked in closed loop, from the programmed seam to the tool on the real one.

The programmed motion comes from the weld pipeline (the seam file's seam, time law and weave,
the inverse kinematics, sampled at the control rate). The real seam departs from it as the
scenario says; the controller (with serialdyn's model inside) drives the true robot, the seam
sensor sees the tool's offset from the real seam, and the seam-correction loop moves the joint
references. :func:`track` returns a :class:`TrackResult` with every tick's values.
"""

from __future__ import annotations

import dataclasses
import importlib
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from serialdyn.control.controllers import Controller
from serialdyn.control.loop import LoopInputs, MujocoPlant, Records, run_mujoco, run_rk4, run_solve_ivp
from serialdyn.control.plant import COULOMB_SMOOTHING, Actuators, Friction, Payload, true_robot
from serialdyn.control.scenario import DEFAULT, Direction, Integrator, Scenario
from serialdyn.control.sensors import draw_noise
from serialdyn.dynamics.kernel import Kernel, robot_tables
from serialdyn.finite import NonFiniteError, Source, guard, robot_sources
from serialdyn.model import Robot

SETTLING_BAND = 0.05
"""Settling after a seam shift: the tool's offset stays within this fraction of the shift."""

PSEUDO_INVERSE_RCOND = 1e-9
"""Singular values of the tracked point's Jacobian below this fraction of the largest are not
inverted by the seam correction (a direction the joints cannot move the point along)."""


class TrackError(ValueError):
    """A closed-loop run that cannot be built or that failed; the message says what and when.

    Examples
    --------
    >>> from serialdyn.control import DEFAULT, TrackError, track
    >>> try:
    ...     track("ttr", "paper", DEFAULT, point="X")
    ... except TrackError as exc:
    ...     print(exc)
    robot 'ttr' has no point 'X'; expected one of C, G, O1..O3
    """


def default_actuators(robot: Robot) -> Actuators:
    """The actuators assumed for ``robot``: its home module's ``actuators()`` when it has one
    (``serialdyn.robots.<name>.actuators``), else its bodies' ``effort_max`` with no lag.

    Examples
    --------
    >>> from serialdyn.control import default_actuators
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> default_actuators(ttr_robot()).limit.tolist()  # N, N, N m: serialdyn.robots.ttr.actuators
    [80.0, 200.0, 0.5]
    """
    try:
        module = importlib.import_module(f"serialdyn.robots.{robot.name}.actuators")
    except ImportError:
        module = None
    if module is not None and robot.n == len(module.actuators().limit):
        return module.actuators()
    limits = np.array([b.effort_max for b in robot.bodies])
    return Actuators(limits, np.zeros(robot.n), "the robot description's effort limits, no lag")


@dataclass(frozen=True)
class JointLimitCrossing:
    """A joint beyond its stroke: ``joint`` name, first time ``t`` (s), the value and the limit.

    Examples
    --------
    >>> from serialdyn.control.tracking import JointLimitCrossing
    >>> crossing = JointLimitCrossing("phi32", t=4.2, value=0.52, limit=0.5)
    >>> f"{crossing.joint} passes {crossing.limit} at t = {crossing.t} s"
    'phi32 passes 0.5 at t = 4.2 s'
    """

    joint: str
    t: float
    value: float
    limit: float


@dataclass(frozen=True)
class TrackResult:
    """One closed-loop weld; every array has time first, N ticks.

    Attributes
    ----------
    robot : Robot
        The controller's model.
    true_robot : Robot
        The plant's robot.
    scenario : Scenario
    point : str
        The tracked point (whose offset from the seam the sensor measures).
    t : ndarray, shape (N,)
        Tick times, s.
    q_prog, q_ref, q_meas, q, dq : ndarray, shape (N, n)
        Programmed, corrected reference, measured, true joint values (m or rad); true rates.
    command, ideal, applied : ndarray, shape (N, n)
        Commanded (saturated), ideal (model inverse dynamics of the reference) and applied
        (after the actuators' lag) forces, N or N m, held over each period.
    saturated : ndarray of bool, shape (N, n)
    deviation : ndarray, shape (N, 2)
        Offset of the tracked point from the real seam along the seam normal and binormal, m.
    correction : ndarray, shape (N, 3)
        The seam correction of the tool path, m, T0.
    tool, seam_programmed, seam_real : ndarray, shape (N, 3)
        The tracked point, the programmed and the real seam (where the point should be), m, T0.
    seam_normal, seam_binormal : ndarray, shape (N, 3)
        The programmed seam's normal (tangent x tool axis) and binormal (normal x tangent), unit, T0.
    shift_times : tuple of float
        When each seam deviation starts, s.
    limits : tuple of JointLimitCrossing
    actuators : Actuators
        The plant's actuators (limits, time constants).
    elapsed, cpu_time : float
        Wall-clock and CPU seconds of the loop.

    Examples
    --------
    >>> from serialdyn.control import DEFAULT, Controller, SeamSensor, track
    >>> at_100_hz = DEFAULT.replace(controller=Controller(rate=100.0), seam_sensor=SeamSensor(100.0))
    >>> result = track("ttr", "paper", at_100_hz)
    >>> result.t.shape, result.q.shape, result.deviation.shape
    ((801,), (801, 3), (801, 2))
    >>> round(result.peak_deviation * 1e3, 2), round(result.rms_deviation * 1e3, 3)  # mm
    (2.01, 0.181)
    >>> round(result.settling_time(), 2), round(result.designed_settling_time, 3)  # s
    (0.25, 0.21)
    """

    robot: Robot
    true_robot: Robot
    scenario: Scenario
    seam_title: str
    point: str
    t: np.ndarray
    q_prog: np.ndarray
    q_ref: np.ndarray
    q_meas: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    command: np.ndarray
    ideal: np.ndarray
    applied: np.ndarray
    saturated: np.ndarray
    deviation: np.ndarray
    correction: np.ndarray
    tool: np.ndarray
    seam_programmed: np.ndarray
    seam_real: np.ndarray
    seam_normal: np.ndarray
    seam_binormal: np.ndarray
    shift_times: tuple[float, ...]
    limits: tuple[JointLimitCrossing, ...]
    actuators: Actuators
    elapsed: float
    cpu_time: float

    # -- metrics ---------------------------------------------------------------------------------
    @property
    def dt(self) -> float:
        return float(self.t[1] - self.t[0]) if self.t.size > 1 else 0.0

    @property
    def deviation_norm(self) -> np.ndarray:
        """``|deviation|``, m, shape (N,)."""
        return np.hypot(self.deviation[:, 0], self.deviation[:, 1])

    @property
    def rms_deviation(self) -> float:
        """RMS of ``|deviation|`` over the weld, m."""
        return float(np.sqrt(np.mean(self.deviation_norm**2)))

    @property
    def peak_deviation(self) -> float:
        """Largest ``|deviation|``, m."""
        return float(self.deviation_norm.max())

    @property
    def designed_deviation(self) -> np.ndarray | None:
        """The deviation (N, 2), m, that the seam-correction loop is designed to give: the same
        sensor (rate, latency, filter), correction law and rate limit, tick by tick, around a joint
        loop that follows its reference exactly (the tool moves by the correction of the last tick),
        without noise. None when the loop is off."""
        sc = self.scenario
        if not sc.correction.on:
            return None
        # The sensor's ticks as the loop counted them: from the nominal rate, which the period of a
        # weld that is not a whole number of nominal periods long departs from by a fraction of one.
        every, lag = sc.seam_sensor.ticks(sc.controller.rate)
        ts = every * self.dt
        alpha = ts / (sc.seam_sensor.filter + ts)
        gain = 1.0 / sc.correction.time_constant
        # The real seam's offset from the programmed one, along the normal and the binormal.
        shift = self.seam_real - self.seam_programmed
        d = np.column_stack([np.einsum("ij,ij->i", shift, self.seam_normal),
                             np.einsum("ij,ij->i", shift, self.seam_binormal)])
        out = np.zeros_like(d)
        f = np.zeros(2)
        c = np.zeros(2)
        for i in range(d.shape[0]):
            out[i] = c - d[i]
            if i % every == 0:
                f += alpha * (out[max(i - lag, 0)] - f)
            rate = -gain * f
            speed = math.hypot(*rate)
            if speed > sc.correction.rate_limit:
                rate *= sc.correction.rate_limit / speed
            c = c + rate * self.dt
        return out

    def settling_time(self, band: float = SETTLING_BAND, deviation: np.ndarray | None = None) -> float | None:
        """Time after the first seam deviation until ``|deviation|`` stays within ``band`` times its
        amplitude, s (None without a deviation; inf if it never settles). ``deviation`` (N, 2)
        defaults to the run's."""
        devs = self.scenario.deviations
        if not devs:
            return None
        norm = self.deviation_norm if deviation is None else np.hypot(deviation[:, 0], deviation[:, 1])
        t0 = self.shift_times[0]
        limit = band * abs(devs[0].amplitude)
        outside = np.flatnonzero((self.t >= t0) & (norm > limit))
        if not outside.size:
            return 0.0
        last = outside[-1]
        return math.inf if last == self.t.size - 1 else float(self.t[last + 1] - t0)

    @property
    def designed_settling_time(self) -> float | None:
        """:meth:`settling_time` of :attr:`designed_deviation`, s (None if the loop is off)."""
        design = self.designed_deviation
        return None if design is None else self.settling_time(deviation=design)

    @property
    def saturation_time(self) -> np.ndarray:
        """Time each actuator spent at its limit, s, shape (n,)."""
        return self.saturated.sum(axis=0) * self.dt

    @property
    def energy(self) -> np.ndarray:
        """Work of each actuator on its joint, ``int u dq dt``, J, shape (n,) (trapezoids)."""
        power = self.applied * self.dq
        return np.trapezoid(power, self.t, axis=0) if self.t.size > 1 else np.zeros(self.robot.n)

    @property
    def driving_energy(self) -> np.ndarray:
        """Positive part of that work (what the actuators supply), J, shape (n,)."""
        power = np.maximum(self.applied * self.dq, 0.0)
        return np.trapezoid(power, self.t, axis=0) if self.t.size > 1 else np.zeros(self.robot.n)

    @property
    def unstable_design(self) -> str:
        """Why the joint loop as designed diverges at this control rate, with the options that cure
        it (:meth:`serialdyn.control.Controller.sampled_radius` above 1); empty for a stable design.
        A run can still end with finite values when the actuators' limits keep the state bounded."""
        return _unstable_design(self.scenario.controller)

    @property
    def realtime_ratio(self) -> float:
        """Simulated time over the wall-clock time of the loop."""
        return float(self.t[-1] / self.elapsed) if self.elapsed > 0 else math.inf

    # -- presentation ----------------------------------------------------------------------------
    def __repr__(self) -> str:
        settle = self.settling_time()
        s = "" if settle is None else f", settles in {settle:.3g} s"
        return (f"TrackResult({self.robot.name}, {self.t.size} ticks at {1 / self.dt:g} Hz, "
                f"{self.scenario.controller.kind.value}: rms {self.rms_deviation * 1e3:.3g} mm, "
                f"peak {self.peak_deviation * 1e3:.3g} mm{s})")

    def _repr_markdown_(self) -> str:
        from serialdyn.control.report import summary_markdown

        return summary_markdown(self)

    def table(self) -> tuple[list[str], np.ndarray]:
        """The CSV's columns (with units) and data (N, columns)."""
        from serialdyn.control.report import table

        return table(self)

    def files(self, figures: bool = True, formats: tuple[str, ...] = ("png", "svg"),
              html: bool = False) -> dict[str, bytes]:
        """Everything :meth:`write` writes, in memory: ``track.csv``, ``summary.md``, the figures in
        ``formats`` and, with ``html``, the self-contained report ``report.html`` (the robot in 3D
        along the tracked path, the plots with a time cursor) and its ``scene.json``."""
        from serialdyn.control.report import files

        return files(self, figures, tuple(formats), html)

    def write(self, out_dir: str | Path, figures: bool = True, formats: tuple[str, ...] = ("png", "svg"),
              html: bool = False) -> list[Path]:
        """Write the files into ``out_dir`` all at once (:func:`serialdyn.io.output.write_folder`)."""
        from serialdyn.io.output import write_folder

        return write_folder(Path(out_dir), self.files(figures, formats, html))

    def plot(self) -> dict:
        """The figures as matplotlib ``Figure`` objects: ``deviation``, ``forces``, ``path``."""
        from serialdyn.control.report import figures

        return figures(self)


# -- building the loop ---------------------------------------------------------------------------

def _unit(v: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(v, axis=1, keepdims=True)
    return np.divide(v, norm, out=np.zeros_like(v), where=norm > 0)


def _weld(robot, seam, rate: float, point: str | None):
    """The programmed weld sampled at the control rate (a :class:`serialdyn.weld.WeldResult`)."""
    from serialdyn.motion.seamfile import WeldSpec
    from serialdyn.weld import weld

    if isinstance(seam, WeldSpec):
        return weld(robot, dataclasses.replace(seam, sample_rate=float(rate)), point=point)
    return weld(robot, seam, point=point, time={"sample_rate": float(rate)})


@dataclass(frozen=True)
class Prepared:
    """A loop ready to run: its inputs, ticks and what the result needs besides the records."""

    inputs: LoopInputs
    ticks: int
    model: Robot
    plant_robot: Robot
    scenario: Scenario
    seam_title: str
    point: str
    t: np.ndarray
    q_prog: np.ndarray
    seam_programmed: np.ndarray
    seam_real: np.ndarray
    seam_normal: np.ndarray
    seam_binormal: np.ndarray
    shift_times: tuple[float, ...]
    actuators: Actuators
    friction: Friction


IMPLICIT_MAX_JOINTS = 32
"""Longest chain the implicit solve_ivp methods integrate: their Newton iterations on the 2n
states of a long chain, whose mass matrix spreads over many decades (a condition number of 4e6 at
100 joints), take hundreds of right-hand sides per tick (Radau 4 s, BDF and LSODA 0.4 s per tick
at 100 joints, against 12 ms for RK45); the plant is not stiff, and the explicit ones serve."""


def _sized(sc: Scenario, model: Robot) -> tuple:
    """The scenario's per-joint values for ``model`` (actuators, friction, encoder resolutions,
    sensor ticks), checked against its joints, and its integrator against its length."""
    from serialdyn.control.loop import IMPLICIT

    n = model.n
    if sc.integrator.value in IMPLICIT and n > IMPLICIT_MAX_JOINTS:
        raise TrackError(f"integrator {sc.integrator.value}: robot {model.name!r} has {n} joints; the implicit "
                         f"methods ({', '.join(IMPLICIT)}) are limited to {IMPLICIT_MAX_JOINTS} joints (their "
                         "Newton iterations take seconds per tick on long chains); use --integrator rk4 (the "
                         "compiled default), RK45 or DOP853")
    acts = (sc.actuators or default_actuators(model))
    try:
        acts = acts.checked(n)
        friction = (sc.friction or Friction.none(n)).checked(n)
        res = sc.encoders.arrays(n)[0]
        every, lag = sc.seam_sensor.ticks(sc.controller.rate)
    except ValueError as exc:
        raise TrackError(str(exc)) from None
    if sc.initial_offset and len(sc.initial_offset) != n:
        raise TrackError(f"initial_offset: expected {n} values (one per joint of {model.name}), "
                         f"got {len(sc.initial_offset)}")
    return acts, friction, res, every, lag


def prepare(robot: Robot | str, seam, scenario: Scenario = DEFAULT, point: str | None = None) -> Prepared:
    """Everything before the first tick: the programmed weld, the real seam, noise, gains, plant.

    Examples
    --------
    >>> from serialdyn.control import DEFAULT, Controller, SeamSensor, prepare
    >>> at_100_hz = DEFAULT.replace(controller=Controller(rate=100.0), seam_sensor=SeamSensor(100.0))
    >>> prepared = prepare("ttr", "paper", at_100_hz)
    >>> shift = prepared.seam_real[-1] - prepared.seam_programmed[-1]  # the default's 2 mm step, m
    >>> prepared.ticks, prepared.point, [round(float(x), 6) + 0.0 for x in shift]
    (801, 'O3', [-0.002, 0.0, 0.0])
    """
    from serialdyn.ik import IKError
    from serialdyn.model import PointError
    from serialdyn.progress import waiting
    from serialdyn.weld import WeldError

    sc = scenario
    ctrl: Controller = sc.controller
    if isinstance(robot, Robot):
        # What the robot's size alone decides is refused before the weld's inverse kinematics.
        _sized(sc, robot)
    try:
        with waiting(f"programming the weld at {ctrl.rate:g} Hz (inverse kinematics of every tick)"):
            run = _weld(robot, seam, ctrl.rate, point)
    except IKError as exc:
        raise TrackError(f"the programmed seam cannot be followed: {exc}") from None
    except (WeldError, PointError) as exc:
        raise TrackError(str(exc).strip("'\"")) from None
    model = run.robot
    n = model.n
    motion, path = run.motion, run.path
    t = motion.t
    ticks = t.size
    # A whole number of control periods spans the weld: the period is the weld's over their count.
    dt = float(t[1] - t[0])
    tangent = _unit(path.x_axis)
    z_tool = np.asarray(run.spec.tool.z_axis, dtype=float)
    normal = _unit(np.cross(tangent, z_tool))
    binormal = np.cross(normal, tangent)
    programmed = path.tool.position
    real = programmed.copy()
    for d in sc.deviations:
        axis = normal if d.direction is Direction.NORMAL else binormal
        real = real + d.value(t, float(t[-1]))[:, None] * axis
    shift_times = tuple(d.instant(float(t[-1])) for d in sc.deviations)

    pt = run.ik.point
    jac = np.zeros((ticks, 3, n))
    kern = Kernel(model)
    for i in range(ticks):
        jac[i] = kern.point_and_jacobian(motion.q[i], pt.body, pt.position)[1]
    # Only the joints the inverse kinematics moves carry the correction.
    mask = np.zeros(n, dtype=bool)
    mask[list(run.ik.active)] = True
    pinv = np.zeros((ticks, n, 3))
    pinv[:, mask, :] = np.linalg.pinv(jac[:, :, mask], rcond=PSEUDO_INVERSE_RCOND)

    acts, friction, res, every, lag = _sized(sc, model)
    tip = model.tip_point
    plant_robot = true_robot(model, sc.mismatch, Payload(sc.payload, tip.body, tip.position))
    noise = draw_noise(sc.seed, ticks, sc.encoders, sc.seam_sensor, n)

    m_diag = np.diag(kern.mass_and_bias(motion.q[0], np.zeros(n))[0])
    kp, kd, ki = ctrl.gains(m_diag)
    sensor_dt = every * dt
    alpha = sensor_dt / (sc.seam_sensor.filter + sensor_dt)
    gain = 1.0 / sc.correction.time_constant if sc.correction.on else 0.0

    force = np.zeros((ticks, 3))
    if sc.tool_force is not None:
        tf = sc.tool_force
        on = (t >= tf.start)[:, None]
        force = on * (np.asarray(tf.force, dtype=float)[None, :] + tf.along_seam * tangent)
    q0 = motion.q[0] + (np.asarray(sc.initial_offset) if sc.initial_offset else 0.0)
    u0 = kern.inverse_dynamics(motion.q[0], motion.dq[0], motion.ddq[0])
    y0 = np.concatenate([q0, motion.dq[0], u0])

    c = np.ascontiguousarray
    tick = (ctrl.kind.code, robot_tables(model), int(pt.body), c(pt.position, dtype=float), kp, kd, ki,
            c(acts.limit, dtype=float), c(motion.q), c(motion.dq), c(motion.ddq), c(pinv), c(real), c(normal),
            c(binormal), c(res), c(noise.encoder), c(noise.velocity), c(noise.seam), int(every), int(lag),
            float(alpha), float(gain), float(sc.correction.rate_limit))
    plant = (robot_tables(plant_robot), c(friction.viscous, dtype=float), c(friction.coulomb, dtype=float),
             COULOMB_SMOOTHING, c(acts.time_constant, dtype=float))
    fp = model.tip_point
    inputs = LoopInputs(dt, tick, plant, force, int(fp.body), c(fp.position, dtype=float), y0, n)
    title = run.spec.title or str(run.spec.source)
    return Prepared(inputs, ticks, model, plant_robot, sc, title, pt.name, t, motion.q, programmed, real, normal,
                    binormal, shift_times, acts, friction)


def _unstable_design(ctrl: Controller) -> str:
    """Why a loop of ``ctrl`` diverges when its sampled design does (:meth:`Controller.sampled_radius`
    above 1), with the options that make it stable; empty when the design is stable."""
    from serialdyn.control.controllers import UNSTABLE_MARGIN

    radius = ctrl.sampled_radius()
    if radius < 1.0 + UNSTABLE_MARGIN:
        return ""
    limit = ctrl.largest_stable_wn()
    cure = (f"lower --wn below {limit:.4g} rad/s or raise --rate above {ctrl.rate * ctrl.wn / limit:.4g} Hz"
            if limit > 0 else "raise --zeta above 0")
    return (f"the joint loop as designed is unstable at this control rate: wn = {ctrl.wn:g} rad/s, zeta = "
            f"{ctrl.zeta:g} at {ctrl.rate:g} Hz (wn T = {ctrl.wn / ctrl.rate:.4g}) samples into errors that grow "
            f"{radius:.4g}-fold per tick; {cure}")


def _divergence(p: Prepared, rec: Records, done: int, what: str) -> TrackError:
    """The error of a run whose state blew up at tick ``done``: when, which joint reached what, and
    the cause when it is the sampled design."""
    q = rec.q[:done + 1]
    finite = np.where(np.isfinite(q), np.abs(q), 0.0)
    i, j = np.unravel_index(int(np.argmax(finite)), q.shape)
    name = p.plant_robot.bodies[j].joint_name
    reached = f"joint {name!r} reached {q[i, j]:.4g} at t = {p.t[i]:.6g} s"
    cause = _unstable_design(p.scenario.controller)
    return TrackError(f"the closed loop diverged at t = {p.t[done]:.6g} s ({reached}): "
                      + (cause if cause else what) + "; no result was kept")


def _result(p: Prepared, rec: Records, done: int, elapsed: float, cpu_time: float) -> TrackResult:
    if not rec.ok[0]:
        raise _divergence(p, rec, done, "the plant's integrator did not converge or the mass matrix of the true "
                                        "robot became singular")
    limits = []
    for j, b in enumerate(p.plant_robot.bodies):
        low = rec.q[:, j] < b.q_min
        high = rec.q[:, j] > b.q_max
        bad = np.flatnonzero(low | high)
        if bad.size:
            i = int(bad[0])
            limits.append(JointLimitCrossing(b.joint_name, float(p.t[i]), float(rec.q[i, j]),
                                             b.q_min if low[i] else b.q_max))
    sc = p.scenario
    sources = [Source("control rate", np.array(sc.controller.rate), "Hz", "--rate, [controller] rate"),
               Source("natural frequency", np.array(sc.controller.wn), "rad/s", "--wn, [controller] wn"),
               Source("mass mismatch", np.array(sc.mismatch.mass), "", "--mass-mismatch, [mismatch] mass"),
               Source("payload", np.array(sc.payload), "kg", "payload"), *robot_sources(p.plant_robot)]
    try:
        guard(rec.q, "the closed loop diverged: joint value", t=p.t,
              columns=[f"joint {b.joint_name!r}" for b in p.plant_robot.bodies], sources=sources)
    except NonFiniteError as exc:
        if _unstable_design(sc.controller):
            raise _divergence(p, rec, exc.sample, "") from None
        raise TrackError(str(exc)) from None
    return TrackResult(
        robot=p.model, true_robot=p.plant_robot, scenario=p.scenario, seam_title=p.seam_title, point=p.point,
        t=p.t, q_prog=p.q_prog, q_ref=rec.q_ref, q_meas=rec.q_meas, q=rec.q, dq=rec.dq, command=rec.command,
        ideal=rec.ideal, applied=rec.applied, saturated=rec.saturated, deviation=rec.deviation,
        correction=rec.correction, tool=rec.tool, seam_programmed=p.seam_programmed, seam_real=p.seam_real,
        seam_normal=p.seam_normal, seam_binormal=p.seam_binormal,
        shift_times=p.shift_times, limits=tuple(limits), actuators=p.actuators, elapsed=elapsed, cpu_time=cpu_time,
    )


def simulate(p: Prepared, plant: str = "serialdyn") -> TrackResult:
    """Run a prepared loop with serialdyn's plant or with ``plant="mujoco"`` (ideal actuators, no
    friction and no tool force: MuJoCo then integrates the true robot's rigid-body dynamics alone).

    Examples
    --------
    >>> from serialdyn.control import DEFAULT, Controller, SeamSensor, prepare, simulate
    >>> at_100_hz = DEFAULT.replace(controller=Controller(rate=100.0), seam_sensor=SeamSensor(100.0))
    >>> result = simulate(prepare("ttr", "paper", at_100_hz))  # serialdyn's plant; plant="mujoco" for MuJoCo's
    >>> round(result.settling_time(), 2), result.limits
    (0.25, ())
    """
    import time

    sc = p.scenario
    start, cpu = time.perf_counter(), time.process_time()
    if plant == "mujoco":
        if p.friction.any or np.any(p.actuators.time_constant) or np.any(p.inputs.force):
            raise TrackError("the MuJoCo plant takes ideal actuators, no friction and no tool force")
        rec, done = run_mujoco(p.inputs, p.ticks, MujocoPlant(p.plant_robot, p.inputs.dt, sc.substeps))
    elif sc.integrator is Integrator.RK4:
        rec, done = run_rk4(p.inputs, p.ticks, sc.substeps)
    else:
        rec, done = run_solve_ivp(p.inputs, p.ticks, sc.integrator.value, sc.rtol, sc.atol)
    return _result(p, rec, done, time.perf_counter() - start, time.process_time() - cpu)


def track(robot: Robot | str, seam, scenario: Scenario | str | Path | None = None, *, point: str | None = None,
          plant: str = "serialdyn") -> TrackResult:
    """Track a weld in closed loop.

    Parameters
    ----------
    robot : Robot or str
        The controller's model: a Robot or a description for :func:`serialdyn.io.load_robot`.
    seam : WeldSpec or path
        The programmed weld: a seam file (``docs/welding.md``) or its parsed :class:`WeldSpec`;
        it is sampled at the control rate.
    scenario : Scenario, path of a scenario TOML file, or None
        Disturbances, sensors, controller, integrator (None: :data:`serialdyn.control.DEFAULT`).
    point : str, optional
        The tracked point (default: the seam file's, O3 for the TTR robot, the tip otherwise).
    plant : {"serialdyn", "mujoco"}
        Which engine integrates the true robot.

    Returns
    -------
    TrackResult

    Examples
    --------
    >>> from serialdyn.control import DEFAULT, track
    >>> r = track("ttr", "paper", DEFAULT)  # the shipped seam file paper.toml
    >>> r.q.shape, r.deviation.shape
    ((8001, 3), (8001, 2))
    >>> round(r.peak_deviation * 1e3, 1), round(r.settling_time(), 2)
    (2.0, 0.21)
    """
    from serialdyn.control.scenario import load_scenario

    if scenario is None:
        scenario = DEFAULT
    elif not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    return simulate(prepare(robot, seam, scenario, point), plant)

