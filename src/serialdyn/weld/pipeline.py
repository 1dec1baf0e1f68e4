"""The weld pipeline: seam file -> path -> inverse kinematics -> inverse dynamics -> diagnostics.

:func:`weld` follows a seam (``docs/welding.md``) with any robot: the tool path with its weave
(``serialdyn.motion.weaving``), the joint motion by inverse kinematics (the closed form of eq. 9
where the robot offers it, numerical otherwise), the actuator forces by inverse dynamics
(eq. 20-21), the actuator sizing, the joint limits, the manipulability of the task and tip
Jacobians, and the one-sided limits of every quantity at every breakpoint of the weld.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from serialdyn.diagnostics import (
    Channel,
    Continuity,
    Manipulability,
    continuity,
    joint_limits,
    manipulability,
    weld_events,
)
from serialdyn.dynamics import Method, inverse_dynamics
from serialdyn.finite import Source, guard
from serialdyn.ik import (
    IKSolution,
    NumericalIK,
    PointTarget,
    add_joint_weave,
    check_limits,
    task_jacobian_of,
)
from serialdyn.io import load_robot
from serialdyn.jacobians import jacobian_0_of
from serialdyn.kinematics import chain_state, joint_columns, point_kinematics_of
from serialdyn.model import BodyPoint, Robot, find_point, joint_units
from serialdyn.motion.core import Motion
from serialdyn.motion.seamfile import WeldSpec, load_weld
from serialdyn.motion.timelaws import sample_times
from serialdyn.motion.torch import torch_frames
from serialdyn.motion.weaving import WeaveError, WeaveMode, WeldPath, tool_positions, weld_path
from serialdyn.parallel import ordered_map
from serialdyn.robots import capabilities
from serialdyn.sizing import actuator_sizing
from serialdyn.weld.process import WeldProcess, process_of_weld
from serialdyn.weld.result import WeldResult
from serialdyn.weld.spin import spin_law

TCP = "TCP"
"""Name of the tool centre point: the tracked point moved by the seam file's tool ``offset``."""

IK_CHOICES = ("auto", "closed-form", "numerical")
"""Inverse-kinematics choices: the closed form where the robot offers it (``auto``), or one of them."""


_ALTERNATIVES = {"weave": (("width", "amplitude"), ("amplitude", "width"), ("frequency", "cycle"),
                           ("cycle", "frequency")),
                 "time": (("ramp_time", "acceleration"),)}
"""Keys of a seam file that say the same thing another way: giving one removes the other."""


class WeldError(ValueError):
    """A weld that cannot be set up as asked: a weave joint the robot does not have, a closed form
    asked where none applies, a weave the seam cannot carry. The message says what to change.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> try:
    ...     joint_index(ttr_robot(), "x")
    ... except WeldError as exc:
    ...     print(exc)
    weave joint 'x': expected one of lambda10, lambda21, phi32 or 1..3
    """


def joint_index(robot: Robot, joint: str | int) -> int:
    """The 0-based index of a joint given by name or 1-based index.

    Examples
    --------
    >>> from serialdyn.robots import ttr_robot
    >>> joint_index(ttr_robot(), "phi32"), joint_index(ttr_robot(), 2), joint_index(ttr_robot(), "1")
    (2, 1, 0)
    """
    if isinstance(joint, str) and joint in robot.joint_names:
        return robot.joint_names.index(joint)
    try:
        k = int(joint)
    except (TypeError, ValueError):
        k = None
    if k is not None and not isinstance(joint, bool) and 1 <= k <= robot.n and str(joint).strip() == str(k):
        return k - 1
    raise WeldError(f"weave joint {joint!r}: expected one of {', '.join(robot.joint_names)} or 1..{robot.n}")


def tool_point(robot: Robot, spec: WeldSpec, point: str | BodyPoint | None = None) -> BodyPoint:
    """The point that follows the seam: ``point``, else the seam file's ``[tool] point``, else the seam
    point of the robot's type (O3 for the TTR robot) and the robot's tip otherwise; moved by the seam
    file's tool ``offset``.

    Raises :class:`serialdyn.model.PointError` for a point the robot does not have.

    Examples
    --------
    >>> from serialdyn.motion import load_weld
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> tool_point(ttr_robot(), load_weld("examples/seams/paper.toml")).name
    'O3'
    >>> tool_point(ttr_robot(), load_weld("examples/seams/paper.toml"), "G").position
    array([ 0.  , -0.15,  0.  ])
    """
    offer = capabilities(robot)
    name = point or spec.tool.point or (offer.seam_point if offer else None)
    base = find_point(robot, name)
    if not np.any(spec.tool.offset):
        return base
    return BodyPoint(TCP, base.body, base.position + spec.tool.offset)


@dataclass(frozen=True)
class _Solver:
    """The inverse kinematics of one robot and tool: along a whole path, and at isolated instants
    from a guess (for the one-sided limits at breakpoints)."""

    solve: Callable[[PointTarget], IKSolution]
    at: Callable[[PointTarget, np.ndarray], Motion]


def _solver(robot: Robot, spec: WeldSpec, pt: BodyPoint, ik: str) -> _Solver:
    if ik not in IK_CHOICES:
        raise WeldError(f"ik={ik!r}: expected one of {', '.join(IK_CHOICES)}")
    offer = capabilities(robot)
    orientation = spec.tool.orientation is not None or spec.torch is not None
    closed = offer.ik_solver(pt, orientation) if offer is not None and ik != "numerical" else None
    if ik == "closed-form" and closed is None:
        scope = offer.closed_form_ik_scope if offer else f"robot {robot.name!r} has no closed-form inverse kinematics"
        raise WeldError(f"ik='closed-form': {scope}")
    if closed is not None:
        return _Solver(closed, lambda target, guess: closed(target).motion)
    try:
        free = spec.torch is not None and spec.torch.free_rotation
        numerical = NumericalIK(robot, pt, initial=spec.tool.initial, orientation=orientation, free_axis=free,
                                avoid=free, axis=spec.torch.axis_in_body if spec.torch is not None else (0, 0, 1))
    except ValueError as exc:
        raise WeldError(str(exc)) from None
    return _Solver(numerical.solve, numerical.at)


def seam_sources(spec: WeldSpec) -> list[Source]:
    """The seam file's numbers (:attr:`WeldSpec.inputs`) as inputs for :func:`serialdyn.finite.guard`,
    each named by its key and located at its line (or option); a list by its entries. A small
    number also enters as its inverse: a path overflows by dividing by a short time (a ramp, a
    blend, a dwell) as much as by multiplying large values.

    Examples
    --------
    >>> from serialdyn.motion import load_weld
    >>> spec = load_weld("examples/seams/ttr_line.toml", {"weave": {"ramp_in": (0.001, "--ramp-in")}})
    >>> [(s.name, float(s.values), s.where) for s in seam_sources(spec) if "ramp_in" in s.name]
    [('ramp_in', 0.001, '--ramp-in'), ('1 / ramp_in', 1000.0, '--ramp-in')]
    >>> next(s for s in seam_sources(spec) if s.name == "end[1]").where
    'examples/seams/ttr_line.toml:11: [seam]: end'
    """
    out = []
    for name, (value, where) in spec.inputs.items():
        key = name.split(".", 1)[1]
        values = np.asarray(value, dtype=float)
        if values.ndim == 0:
            out.append(Source(key, values, "", where))
            x = float(values)
            if 0.0 < abs(x) < 1.0:
                with np.errstate(over="ignore"):
                    out.append(Source(f"1 / {key}", np.array(1.0 / x), "", where))
            continue
        for index in np.ndindex(values.shape):
            label = "".join(f"[{i}]" for i in index)
            out.append(Source(f"{key}{label}", np.array(values[index]), "", where))
    return out


def guard_path(p: WeldPath, spec: WeldSpec, weave_unit: str = "m", what: str = "the weld's tool path") -> None:
    """Raise :class:`serialdyn.finite.NonFiniteError` where the tool path or the weave is not finite,
    naming the seam file's values that made it (:func:`seam_sources`).

    Examples
    --------
    >>> from serialdyn.finite import NonFiniteError
    >>> from serialdyn.motion import load_weld
    >>> spec = load_weld("ttr_line", {"weave": {"ramp_out": (1e-300, "--ramp-out")}})
    >>> t = np.array([0.0, spec.law.duration])
    >>> with np.errstate(all="ignore"):  # the weave's acceleration ~ amplitude / ramp_out^2 overflows
    ...     p = weld_path(spec.seam, spec.law, t, spec.weave.weave, spec.weave.mode)
    >>> try:
    ...     guard_path(p, spec, "rad")
    ... except NonFiniteError as exc:
    ...     print(exc.sample, exc.column, exc.culprits)
    1 weave acceleration [rad/s^2] ('1 / ramp_out = 1e+300 (--ramp-out)',)
    """
    xyz = ("x", "y", "z")
    arrays = [p.tool.position, p.tool.velocity, p.tool.acceleration]
    columns = [f"tool {pre}{c} [{u}]" for pre, u in (("", "m"), ("v_", "m/s"), ("a_", "m/s^2")) for c in xyz]
    weave = p.joint_weave if p.joint_weave is not None else p.across
    arrays += [weave.value[:, None], weave.rate[:, None], weave.acceleration[:, None]]
    columns += [f"weave{d} [{weave_unit}{u}]" for d, u in (("", ""), (" rate", "/s"), (" acceleration", "/s^2"))]
    values = np.concatenate(arrays, axis=1)
    if not np.isfinite(values).all():
        guard(values, f"{spec.source}: {what}", t=p.t, columns=columns,
              sources=lambda: seam_sources(spec))


def guard_motion(robot: Robot, motion: Motion, target: PointTarget, spec: WeldSpec) -> None:
    """Raise :class:`serialdyn.finite.NonFiniteError` where the inverse kinematics' joint values,
    rates or accelerations are not finite, naming the target and the seam file's values at fault."""
    values = np.concatenate([motion.q, motion.dq, motion.ddq], axis=1)
    if np.isfinite(values).all():
        return
    units = joint_units(robot)
    columns = [f"{pre}{name} [{u}]" for pre, us in (("", units.rate(0)), ("d", units.rate(1)), ("dd", units.rate(2)))
               for name, u in zip(robot.joint_names, us, strict=True)]

    def sources() -> list[Source]:
        xyz = ("x", "y", "z")
        out = [Source(f"target {pre}{c}", a[:, k], u) for pre, u, a in
               (("", "m", target.position), ("v_", "m/s", target.velocity), ("a_", "m/s^2", target.acceleration))
               for k, c in enumerate(xyz)]
        return out + seam_sources(spec)

    guard(values, f"{spec.source}: the weld's inverse kinematics", t=motion.t, columns=columns, sources=sources)


@dataclass(frozen=True)
class _Track:
    """The tool path of one weld at any instants, and the IK that follows it."""

    spec: WeldSpec
    solver: _Solver
    weave_joint: int | None

    def path(self, times: np.ndarray, side: str = "right") -> WeldPath:
        weave = self.spec.weave
        mode = weave.mode if weave is not None else WeaveMode.GEOMETRIC
        try:
            # An overflow shows as a non-finite path, which guard_path traces to the seam file's values.
            with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                return weld_path(self.spec.seam, self.spec.law, times, weave.weave if weave else None, mode,
                                 self.spec.tool.z_axis, side)
        except WeaveError as exc:
            raise WeldError(f"{self.spec.source}: {exc}") from None

    def positions(self, times: np.ndarray) -> np.ndarray:
        """``self.path(times).tool.position`` alone, (M, 3), m."""
        weave = self.spec.weave
        mode = weave.mode if weave is not None else WeaveMode.GEOMETRIC
        try:
            with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                return tool_positions(self.spec.seam, self.spec.law, times, weave.weave if weave else None, mode,
                                      self.spec.tool.z_axis)
        except WeaveError as exc:
            raise WeldError(f"{self.spec.source}: {exc}") from None

    def target(self, p: WeldPath) -> PointTarget:
        if self.spec.torch is not None:
            frames = torch_frames(self.spec.seam, p.travel, self.spec.torch)
            return PointTarget(p.t, p.tool.position, p.tool.velocity, p.tool.acceleration,
                               frames.rotation @ self.spec.torch.body_rotation.T, frames.angular_velocity,
                               frames.angular_acceleration)
        return PointTarget(p.t, p.tool.position, p.tool.velocity, p.tool.acceleration, self.spec.tool.orientation)

    def state(self, p: WeldPath, guess: np.ndarray) -> Motion:
        """The joint state at the instants of ``p``, with the joint weave added."""
        state = self.solver.at(self.target(p), guess)
        return state if self.weave_joint is None else add_joint_weave(state, self.weave_joint, p.joint_weave)


def weld(robot: Robot | str | Path, seam: WeldSpec | str | Path, *, point: str | BodyPoint | None = None,
         ik: str = "auto", method: Method | str = Method.VIRTUAL_POWERS, weave: Mapping | None = None,
         time: Mapping | None = None, tool: Mapping | None = None) -> WeldResult:
    """Follow a seam with a robot and size its actuators.

    Parameters
    ----------
    robot : Robot, str or path
        A robot, or a description for :func:`serialdyn.io.load_robot` (a built-in name such as
        ``"ttr"``, or a TOML, URDF or DH file).
    seam : WeldSpec, str or path
        A parsed seam file, or the path of one (``docs/welding.md``).
    point : str or BodyPoint, optional
        The point that follows the seam (a robot point or ``"O<k>"``); default the seam file's, else
        O3 for the TTR robot and the robot's tip otherwise.
    ik : {"auto", "closed-form", "numerical"}
        ``auto`` takes the robot's closed form (eq. 9) where it applies.
    method : Method or str
        Inverse-dynamics method (default virtual powers, eq. 20-21).
    weave, time, tool : mapping, optional
        Values that replace the seam file's ``[weave]``, ``[time]`` and ``[tool]`` keys, in the
        file's names and SI units (``weave={"pattern": "zigzag", "width": 0.004}``,
        ``time={"speed": 0.01}``); ``None`` removes a key, and a width replaces the file's amplitude
        (a frequency its cycle, a ramp time its acceleration). Only with a seam file's path: change a
        parsed :class:`WeldSpec` with :func:`dataclasses.replace`.

    Returns
    -------
    WeldResult
        Motion, forces, sizing, continuity, limits and manipulability over the N samples.

    Raises
    ------
    serialdyn.motion.seamfile.SeamFileError
        A seam file (or an override) that cannot be used, with its file and line.
    serialdyn.ik.IKError
        Where the robot cannot follow the seam (unreachable, joint limit, singular, jump).
    WeldError, serialdyn.model.PointError
        A weave joint, a tracked point or an IK choice the robot does not offer.

    Examples
    --------
    >>> from serialdyn.weld import weld
    >>> result = weld("ttr", "examples/seams/ttr_line.toml")
    >>> result.motion.q.shape == (result.motion.samples, 3)
    True
    >>> result.robot.actuator_names
    ('f10', 'f21', 'm32')
    """
    robot = robot if isinstance(robot, Robot) else load_robot(robot)
    overrides = {}
    for name, values in (("weave", weave), ("time", time), ("tool", tool)):
        if not values:
            continue
        table = {k: (v, f"{name}[{k!r}]") for k, v in values.items()}
        # A value replaces its alternative in the file, as the command-line options do.
        for key, other in _ALTERNATIVES.get(name, ()):
            if key in values and other not in values:
                table[other] = (None, f"{name}[{key!r}]")
        overrides[name] = table
    if isinstance(seam, WeldSpec):
        if overrides:
            raise WeldError("weave, time and tool overrides apply to a seam file's path; change a parsed WeldSpec "
                            "with dataclasses.replace")
        spec = seam
    else:
        spec = load_weld(seam, overrides)
    j_weave = None
    if spec.weave is not None and spec.weave.mode is WeaveMode.JOINT:
        try:
            j_weave = joint_index(robot, spec.weave.joint)
        except WeldError as exc:
            raise WeldError(f"{spec.locations.get('weave.joint', spec.source)}: {exc}") from None
    initial = spec.tool.initial
    if initial is not None and len(initial) != robot.n:
        raise WeldError(f"{spec.locations.get('tool.initial', spec.source)}: expected {robot.n} joint values "
                        f"({', '.join(robot.joint_names)}), got {len(initial)}")
    t = sample_times(spec.law.duration, spec.sample_rate, joints=robot.n)
    spin = None
    if spec.torch is not None and spec.torch.free_rotation:
        # A 5-axis task: the spin about the torch axis is chosen along the whole seam, then followed
        # as a 6-row task (serialdyn.weld.spin).
        free = _Track(spec, _solver(robot, spec, tool_point(robot, spec, point), ik), j_weave)
        spin = spin_law(robot, tool_point(robot, spec, point), spec.torch, free.path, spec.law.duration,
                        spec.tool.initial, spec.seam)
        spec = replace(spec, torch=replace(spec.torch, rotation=spin.law, free_rotation=False))
    track = _Track(spec, _solver(robot, spec, tool_point(robot, spec, point), ik), j_weave)
    path = track.path(t)
    weave_unit = "m" if j_weave is None else joint_units(robot).position[j_weave]
    guard_path(path, spec, weave_unit)
    target = track.target(path)
    solution = track.solver.solve(target)
    guard_motion(robot, solution.motion, target, spec)
    motion = solution.motion if j_weave is None else add_joint_weave(solution.motion, j_weave, path.joint_weave)
    check_limits(robot, motion, target.position)
    forces = inverse_dynamics(robot, motion, method)
    cont = weld_continuity(robot, track, ik_motion=solution.motion, motion=motion, forces=forces.Q, path=path,
                           method=method)
    # One recursion along the weld's motion for both points' kinematics and both Jacobians.
    motion.require_joints(robot)
    state = chain_state(robot.bodies, *joint_columns(motion))
    tip_point = find_point(robot, None)
    tracked, tip = point_kinematics_of(state, motion, solution.point), point_kinematics_of(state, motion, tip_point)

    def task() -> Manipulability:
        orientation = spec.tool.orientation is not None or spec.torch is not None
        return manipulability(task_jacobian_of(state, solution.point, solution.active, orientation, motion.samples), t)

    def tip_jacobian() -> Manipulability:
        return manipulability(jacobian_0_of(state, robot, motion.samples, tip_point)[:, :3], t)

    def process() -> WeldProcess:
        return process_of_weld(robot, spec, t, path, solution, j_weave, track.path, tracked, tip, TCP,
                               track.positions)

    # The SVDs of the Jacobians and the process metrics are independent: side by side on the CPUs.
    weld_process, task_m, tip_m = ordered_map(lambda part: part(), [process, task, tip_jacobian])
    return WeldResult(
        robot=robot, spec=spec, path=path, ik=solution, weave_joint=j_weave, motion=motion,
        tracked=tracked, tip=tip,
        forces=forces, sizing=actuator_sizing(forces, motion), continuity=cont,
        limits=joint_limits(robot, motion, forces.Q), task=task_m, tip_jacobian=tip_m,
        process=weld_process, spin=spin,
    )


def weld_continuity(robot: Robot, track: _Track, *, ik_motion: Motion, motion: Motion, forces: np.ndarray,
                    path: WeldPath, method: Method | str) -> Continuity:
    """One-sided limits at every event of the tool path, the weave, the joints and the forces.

    ``ik_motion`` is the IK's motion (before a joint weave is added), from which Newton starts at
    each event; ``motion`` and ``forces`` (N, n) are the weld's, which scale the steps.
    """
    spec = track.spec
    events = weld_events(spec.seam, spec.law, spec.weave.weave if spec.weave else None)
    te = np.array([e.t for e in events])
    i = np.clip(np.searchsorted(ik_motion.t, te), 0, ik_motion.samples - 1)
    dt = (te - ik_motion.t[i])[:, None]
    guess = ik_motion.q[i] + ik_motion.dq[i] * dt + 0.5 * ik_motion.ddq[i] * dt**2
    sides = {}
    wu = "m" if track.weave_joint is None else joint_units(robot).position[track.weave_joint]
    for side in ("left", "right"):
        p = track.path(te, side)
        # Indexed by breakpoint: the sample of the message is the breakpoint's.
        guard_path(p, spec, wu, f"the weld's tool path at its breakpoints, from the {side}")
        m = track.state(p, guess)
        w = p.joint_weave if p.joint_weave is not None else p.across
        sides[side] = {
            "tool point": [p.tool.position.copy(), p.tool.velocity.copy(), p.tool.acceleration.copy()],
            "seam point": [p.seam.position.copy(), p.seam.velocity.copy(), p.seam.acceleration.copy()],
            "joints": [m.q.copy(), m.dq.copy(), m.ddq.copy()],
            "weave": [w.value.copy(), w.rate.copy(), w.acceleration.copy()],
        }
    # Before the start and after the end the robot is at rest where the weld begins and ends.
    for e, ev in enumerate(events):
        rest, moving = {"start": ("left", "right"), "end": ("right", "left")}.get(ev.kind, (None, None))
        if rest is None:
            continue
        for channel, values in sides[rest].items():
            values[0][e] = sides[moving][channel][0][e]
            values[1][e] = 0.0
            values[2][e] = 0.0
    left, right = sides["left"], sides["right"]
    fl = inverse_dynamics(robot, Motion(te, *left["joints"]), method).Q
    fr = inverse_dynamics(robot, Motion(te, *right["joints"]), method).Q
    units = joint_units(robot)
    xyz = ("x", "y", "z")

    def scale(arrays) -> tuple[np.ndarray, ...]:
        return tuple(np.abs(a).max(axis=0) for a in arrays)

    weave_all = path.joint_weave if path.joint_weave is not None else path.across
    lengths = (("m",) * 3, ("m/s",) * 3, ("m/s^2",) * 3)
    channels = [
        Channel("tool point", xyz, lengths, tuple(left["tool point"]), tuple(right["tool point"]),
                scale((path.tool.position, path.tool.velocity, path.tool.acceleration))),
        Channel("seam point", xyz, lengths, tuple(left["seam point"]), tuple(right["seam point"]),
                scale((path.seam.position, path.seam.velocity, path.seam.acceleration))),
        Channel("joints", robot.joint_names, (units.position, units.rate(1), units.rate(2)),
                tuple(left["joints"]), tuple(right["joints"]), scale((motion.q, motion.dq, motion.ddq))),
        Channel("forces", robot.actuator_names, (units.force,), (fl,), (fr,), (np.abs(forces).max(axis=0),)),
        Channel("weave", ("weave",), ((wu,), (f"{wu}/s",), (f"{wu}/s^2",)),
                tuple(a[:, None] for a in left["weave"]), tuple(a[:, None] for a in right["weave"]),
                tuple(np.atleast_1d(np.abs(a).max()) for a in (weave_all.value, weave_all.rate,
                                                               weave_all.acceleration))),
    ]
    return continuity(events, channels)
