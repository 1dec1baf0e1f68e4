"""Diagnostics along a motion: continuity at breakpoints, joint limits, manipulability.

Continuity is judged on exact one-sided limits, not on samples: at each breakpoint (a join of seam
segments, the end of a ramp or a dwell, an edge of the weave, the start and the end of the weld) the
caller evaluates every quantity on both sides (``side="left"``/``"right"`` of the seams, time laws
and weaves) and :func:`continuity` reports every step larger than :data:`CONTINUITY_RTOL` of that
quantity's scale. At the start the motion leaves rest (zero rate and acceleration before it), at
the end it returns to rest: the seed paper's weave ``phi32 = phi32* (1 - cos 2 pi nu t)`` starts
with ``d2phi32/dt2 = phi32* (2 pi nu)^2``, so its acceleration, and the torque m32, step at
``t = 0``; an amplitude ramp-in (``Weave.ramp_in``) removes that step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from serialdyn.jacobians import SINGULAR_RTOL, Singularities
from serialdyn.model import Robot, joint_units
from serialdyn.motion.core import Motion

CONTINUITY_RTOL = 1e-8
"""A one-sided difference counts as a step above this fraction of the quantity's scale (its largest
magnitude along the motion and at the breakpoint): far above rounding and Newton's error (1e-13),
far below any step that matters to an actuator."""

CHANNEL_FLOOR = 1e-6
"""A component whose scale is below this fraction of the largest in its channel (an idle joint, a
torque that is rounding noise) is measured against that fraction instead."""

ORDER_NAMES = ("value", "rate", "acceleration")


@dataclass(frozen=True)
class Event:
    """A breakpoint of the motion: time (s), a label for reports, and its kind (``"start"``,
    ``"end"``, ``"seam join"``, ``"time law"``, ``"weave"``, ``"weave ramp"``).

    Examples
    --------
    >>> Event(1.0, "end of the ramp", "time law").kind
    'time law'
    """

    t: float
    label: str
    kind: str


@dataclass(frozen=True)
class Channel:
    """One quantity evaluated on both sides of every event.

    Attributes
    ----------
    name : str
        ``"tool point"``, ``"joints"``, ``"forces"``, ...
    components : tuple of str
        Names of the k components (``x``, ``y``, ``z``; joint names).
    units : tuple of tuple of str
        Unit of each component for each order present (value, rate, acceleration).
    left, right : tuple of ndarray, each of shape (E, k)
        Value, and where present rate and acceleration, just before and just after each event.
    scale : tuple of ndarray, each of shape (k,)
        Magnitude of each order over the whole motion, the yardstick for a step.

    Examples
    --------
    >>> import numpy as np
    >>> zero, half, one = np.zeros((1, 1)), np.full((1, 1), 0.5), np.ones(1)
    >>> channel = Channel("joints", ("q1",), (("m",), ("m/s",)), (zero, zero), (zero, half), (one, one))
    >>> continuity([Event(1.0, "ramp", "time law")], [channel])
    Continuity(1 events, 1 steps above 1e-08 in joints)
    """

    name: str
    components: tuple[str, ...]
    units: tuple[tuple[str, ...], ...]
    left: tuple[np.ndarray, ...]
    right: tuple[np.ndarray, ...]
    scale: tuple[np.ndarray, ...]


@dataclass(frozen=True)
class Step:
    """A discontinuity: ``right - left`` of one component at one event.

    ``order`` is 0 for the value, 1 for the rate, 2 for the acceleration; ``size`` is
    ``|right - left|`` in ``unit``; ``relative`` is ``size / scale``.

    Examples
    --------
    >>> import numpy as np
    >>> zero, half, one = np.zeros((1, 1)), np.full((1, 1), 0.5), np.ones(1)
    >>> channel = Channel("joints", ("q1",), (("m",), ("m/s",)), (zero, zero), (zero, half), (one, one))
    >>> (step,) = continuity([Event(1.0, "ramp", "time law")], [channel]).steps
    >>> step.what, step.size, step.unit
    ('d/dt q1', 0.5, 'm/s')
    """

    t: float
    event: str
    kind: str
    channel: str
    component: str
    order: int
    left: float
    right: float
    size: float
    relative: float
    unit: str

    @property
    def what(self) -> str:
        prefix = ("", "d/dt ", "d2/dt2 ")[self.order]
        return f"{prefix}{self.component}"


@dataclass(frozen=True)
class Continuity:
    """Steps found at the events of a motion (only those above ``rtol``).

    Examples
    --------
    >>> import numpy as np
    >>> zero, half, one = np.zeros((1, 1)), np.full((1, 1), 0.5), np.ones(1)
    >>> channel = Channel("joints", ("q1",), (("m",), ("m/s",)), (zero, zero), (zero, half), (one, one))
    >>> found = continuity([Event(1.0, "ramp", "time law")], [channel])
    >>> found.smooth, found.lowest_order("joints")
    (False, 1)

    The value is continuous, its rate steps by 0.5 m/s.
    """

    events: tuple[Event, ...]
    steps: tuple[Step, ...]
    rtol: float

    def of(self, channel: str | None = None, order: int | None = None, kind: str | None = None) -> tuple[Step, ...]:
        return tuple(s for s in self.steps if (channel is None or s.channel == channel)
                     and (order is None or s.order == order) and (kind is None or s.kind == kind))

    @property
    def smooth(self) -> bool:
        """No step in any value, rate or acceleration."""
        return not self.steps

    def lowest_order(self, channel: str) -> int | None:
        """The lowest derivative that steps in ``channel`` (0 value, 1 rate, 2 acceleration), or None."""
        orders = [s.order for s in self.steps if s.channel == channel]
        return min(orders) if orders else None

    def __repr__(self) -> str:
        channels = sorted({s.channel for s in self.steps})
        return (f"Continuity({len(self.events)} events, {len(self.steps)} steps above {self.rtol:g}"
                f"{' in ' + ', '.join(channels) if channels else ''})")


def continuity(events, channels, rtol: float = CONTINUITY_RTOL) -> Continuity:
    """Compare the one-sided limits of every channel at every event.

    Parameters
    ----------
    events : sequence of Event
        E events, in the order of the rows of the channels' arrays.
    channels : sequence of Channel
    rtol : float
        A step is reported when ``|right - left| > rtol * max(scale, |left|, |right|)``, with the scale
        of each component at least :data:`CHANNEL_FLOOR` of the largest in its channel.

    Examples
    --------
    >>> import numpy as np
    >>> same = np.ones((1, 1))
    >>> channel = Channel("tool point", ("x",), (("m",),), (same,), (same,), (np.ones(1),))
    >>> continuity([Event(0.0, "start", "start")], [channel]).smooth
    True
    """
    events = tuple(events)
    steps: list[Step] = []
    for ch in channels:
        for order, (lo, hi) in enumerate(zip(ch.left, ch.right, strict=True)):
            lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
            if lo.shape != (len(events), len(ch.components)) or hi.shape != lo.shape:
                raise ValueError(f"channel {ch.name!r} order {order}: expected shape "
                                 f"({len(events)}, {len(ch.components)}), got {lo.shape} and {hi.shape}")
            size = np.abs(hi - lo)
            sc = np.asarray(ch.scale[order], dtype=float)
            sc = np.maximum(sc, CHANNEL_FLOOR * (sc.max() if sc.size else 0.0))
            ref = np.maximum(np.maximum(np.abs(lo), np.abs(hi)), sc[None, :])
            bad = size > rtol * ref
            for e, c in zip(*np.nonzero(bad), strict=True):
                ev = events[e]
                steps.append(Step(ev.t, ev.label, ev.kind, ch.name, ch.components[c], order, float(lo[e, c]),
                                  float(hi[e, c]), float(size[e, c]), float(size[e, c] / ref[e, c]),
                                  ch.units[order][c]))
    steps.sort(key=lambda s: (s.t, s.channel, s.order, s.component))
    return Continuity(events, tuple(steps), rtol)


@dataclass(frozen=True)
class JointLimit:
    """How one joint's motion and force compare with its limits (infinite limits pass).

    Attributes
    ----------
    name, unit : str
        Joint name and its unit (m or rad).
    q_low, q_high : float
        Smallest and largest value reached.
    q_min, q_max : float
        Stroke limits.
    dq_peak, dq_max : float
        Largest ``|dq|`` and the rate limit.
    effort_peak, effort_max : float
        Largest ``|Q|`` (N or N m; NaN when no forces were given) and the effort limit.
    first_violation : float or None
        Time of the first sample beyond any limit, s.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> first = joint_limits(ttr_robot(), ttr_motion(samples=201)).joints[0]
    >>> first.name, round(first.stroke, 4), first.ok
    ('lambda10', 0.1, True)
    """

    name: str
    unit: str
    q_low: float
    q_high: float
    q_min: float
    q_max: float
    dq_peak: float
    dq_max: float
    effort_peak: float
    effort_max: float
    first_violation: float | None

    @property
    def ok(self) -> bool:
        return self.first_violation is None

    @property
    def stroke(self) -> float:
        """Travel used, ``q_high - q_low``."""
        return self.q_high - self.q_low


@dataclass(frozen=True)
class LimitReport:
    """The :class:`JointLimit` of every joint, in the robot's order.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> report = joint_limits(ttr_robot(), ttr_motion(samples=201))
    >>> report.ok, [j.name for j in report.joints]
    (True, ['lambda10', 'lambda21', 'phi32'])
    """

    joints: tuple[JointLimit, ...]

    @property
    def ok(self) -> bool:
        return all(j.ok for j in self.joints)


def joint_limits(robot: Robot, motion: Motion, forces: np.ndarray | None = None) -> LimitReport:
    """Stroke, rate and effort of every joint along ``motion`` against ``Body`` limits.

    ``forces`` is the generalised force Q of shape (N, n), if known.

    Examples
    --------
    >>> from serialdyn.dynamics import virtual_powers
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> robot, motion = ttr_robot(), ttr_motion(samples=201)
    >>> report = joint_limits(robot, motion, virtual_powers(robot, motion).Q)
    >>> round(report.joints[0].effort_peak, 5)
    0.05112
    """
    out = []
    units = joint_units(robot).position
    for j, b in enumerate(robot.bodies):
        q, dq = motion.q[:, j], motion.dq[:, j]
        bad = (q < b.q_min) | (q > b.q_max) | (np.abs(dq) > b.dq_max)
        effort = np.nan
        if forces is not None:
            effort = float(np.abs(forces[:, j]).max())
            bad |= np.abs(forces[:, j]) > b.effort_max
        first = float(motion.t[np.argmax(bad)]) if bad.any() else None
        out.append(JointLimit(b.joint_name, units[j], float(q.min()),
                              float(q.max()), b.q_min, b.q_max, float(np.abs(dq).max()), b.dq_max, effort,
                              b.effort_max, first))
    return LimitReport(tuple(out))


@dataclass(frozen=True)
class Manipulability:
    """Yoshikawa's manipulability and the singularity trace of a Jacobian along a motion.

    Attributes
    ----------
    t : ndarray, shape (N,)
    value : ndarray, shape (N,)
        Product of the singular values: ``sqrt(det(J J^T))`` for at most as many rows as columns,
        ``sqrt(det(J^T J))`` otherwise (m^k for k positional rows).
    singular : Singularities
        ``sigma_min / sigma_max`` and the singular samples.

    Examples
    --------
    >>> import numpy as np
    >>> m = manipulability(np.array([2 * np.eye(2), [[1.0, 0.0], [0.0, 0.0]]]), np.array([0.0, 1.0]))
    >>> m.value, m.singular.singular
    (array([4., 0.]), array([False,  True]))
    """

    t: np.ndarray
    value: np.ndarray
    singular: Singularities

    @property
    def worst(self) -> tuple[float, float]:
        """``(t, value)`` at the least manipulable sample."""
        i = int(np.argmin(self.value))
        return float(self.t[i]), float(self.value[i])

    def __repr__(self) -> str:
        t, v = self.worst
        return (f"Manipulability({self.t.shape[0]} samples, smallest {v:.4g} at t = {t:g} s, "
                f"{int(np.count_nonzero(self.singular.singular))} singular)")


def manipulability(jacobian: np.ndarray, t: np.ndarray, rtol: float = SINGULAR_RTOL) -> Manipulability:
    """Manipulability and singularities of a batch of Jacobians ``(N, m, k)``.

    Examples
    --------
    >>> import numpy as np
    >>> manipulability(np.array([[[1.0, 0.0, 0.0], [0.0, 3.0, 0.0]]]), np.array([0.0])).value
    array([3.])
    """
    # One SVD gives both the product of the singular values and the ratio of singularities().
    sv = np.linalg.svd(jacobian, compute_uv=False)
    largest = sv[:, 0]
    ratio = np.divide(sv[:, -1], largest, out=np.zeros_like(largest), where=largest > 0)
    t = np.asarray(t)
    return Manipulability(t, np.prod(sv, axis=1), Singularities(t, ratio, ratio <= rtol, rtol))


def weld_events(seam, law, weave=None) -> tuple[Event, ...]:
    """The breakpoints of a weld, sorted by time, those at one instant merged: the start and the end,
    the time law's breakpoints (ramps, dwells), the seam's joins, the weave's edges and the ends of
    its amplitude ramps.

    Parameters
    ----------
    seam : Seam
        The seam (its joins become events).
    law : TimeLaw
        The time law along the seam (its duration and breakpoints).
    weave : Weave or WeaveSpec, optional
        The weave, bare or as a seam file gives it (``load_weld(...).weave``, whose ``.weave`` is
        the bare one); None for a weld without weave.

    Returns
    -------
    tuple of Event
        Sorted by time ``t`` (s), from 0 to ``law.duration``.

    Examples
    --------
    >>> from serialdyn.motion import load_weld
    >>> spec = load_weld("examples/seams/ttr_line.toml")
    >>> [event.kind for event in weld_events(spec.seam, spec.law)]
    ['start', 'time law', 'time law', 'end']
    >>> zigzag = load_weld("line_zigzag")
    >>> [(round(e.t, 3), e.kind) for e in weld_events(zigzag.seam, zigzag.law, zigzag.weave)][:4]
    [(0.0, 'start'), (0.1, 'weave'), (0.167, 'weave'), (0.2, 'time law')]
    """
    from serialdyn.motion.seamfile import WeaveSpec
    from serialdyn.motion.timelaws import TravelLaw
    from serialdyn.motion.weaving import travel_times

    if isinstance(weave, WeaveSpec):
        weave = weave.weave

    duration = law.duration
    found: list[tuple[float, str, str]] = [(0.0, "start (from rest)", "start"), (duration, "end (to rest)", "end")]
    found += [(float(t), "time law breakpoint (ramp or dwell)", "time law") for t in law.breakpoints]
    joins = seam.joins
    if joins:
        times = travel_times(seam, law, [j.s for j in joins])
        found += [(float(t), f"seam join: {j.label}", "seam join") for t, j in zip(times, joins, strict=True)]
    if weave is not None:
        speed = law.speed if isinstance(law, TravelLaw) else seam.length / duration
        if weave.frequency is not None:
            cycles = weave.frequency * duration
            phases = weave.phase_breakpoints(speed, cycles)
            times = phases / weave.frequency
        else:
            cycles = seam.length / weave.cycle
            phases = weave.phase_breakpoints(speed, cycles)
            times = travel_times(seam, law, phases * weave.cycle)
        found += [(float(t), "weave edge or blend", "weave") for t in times]
        if weave.ramp_in > 0:
            found.append((weave.ramp_in, "end of the weave's ramp-in", "weave ramp"))
        if weave.ramp_out > 0:
            found.append((duration - weave.ramp_out, "start of the weave's ramp-out", "weave ramp"))
    found.sort()
    merged: list[Event] = []
    tol = 1e-9 * max(duration, 1e-300)
    for t, label, kind in found:
        if not 0.0 <= t <= duration:
            continue
        if merged and t - merged[-1].t <= tol:
            last = merged[-1]
            if label not in last.label:
                rank = ("start", "end", "seam join", "time law", "weave ramp", "weave")
                keep = last.kind if rank.index(last.kind) <= rank.index(kind) else kind
                merged[-1] = Event(last.t, f"{last.label}; {label}", keep)
            continue
        merged.append(Event(t, label, kind))
    return tuple(merged)
