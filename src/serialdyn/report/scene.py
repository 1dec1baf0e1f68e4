"""The 3D scene of a weld: the robot's poses along the motion, drawn from its description.

A :class:`Scene` holds, for a few hundred frames evenly spaced in time, the joint origins O_k in
T0 (the links are the segments between them), the joint axes (the z axis ``u3`` of each frame,
about or along which its joint moves), and the tool (flange and torch tip); and, for the whole
weld, the programmed seam, the traced torch-tip path with its weave, and the events (singular
instants, joint-limit violations, force steps) placed where the torch tip is then. The poses come
from serialdyn's recursive kinematics (eq. 3-7) on the sampled motion, so the same code draws the
TTR robot, UR5, Panda or any loaded chain.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field

import numpy as np

from serialdyn.kinematics import kinematics, point_kinematics
from serialdyn.model import BodyPoint, Robot
from serialdyn.motion import Motion

FRAMES = 240
"""Frames of the animation at most: smooth at 24 frames per second for ten seconds, and small."""

PATH_POINTS = 6000
"""Points of the traced path at most (the weave needs a few dozen per cycle)."""

AXIS_FRACTION = 0.08
"""Length of a drawn joint axis, relative to the robot's reach over the weld."""


@dataclass(frozen=True)
class Event:
    """Something to mark on the path: ``kind`` ("singular", "limit", "step", or "shift" where the
    seam deviates), a label, the time (s) and where the torch tip is then (m, T0).

    Examples
    --------
    >>> event = Event("singular", "tip Jacobian singular", 2.0, (0.1, 0.2, 0.85))
    >>> event.kind, event.t
    ('singular', 2.0)
    """

    kind: str
    label: str
    t: float
    position: tuple[float, float, float]


@dataclass(frozen=True)
class Plot:
    """A time plot of the report: columns of a CSV of the output folder, by header name.

    Examples
    --------
    >>> plot = Plot("Actuator forces", "ttr.csv", ("f10 [N]", "f21 [N]"), "force [N]")
    >>> plot.csv, plot.columns, plot.log
    ('ttr.csv', ('f10 [N]', 'f21 [N]'), False)
    """

    title: str
    csv: str
    columns: tuple[str, ...]
    ylabel: str
    log: bool = False


@dataclass(frozen=True)
class Curve:
    """A path drawn in the 3D view for the whole weld: its label and points (M, 3), m, T0.

    Examples
    --------
    >>> Curve("real seam", [[0.0, 0.1, 1.0], [0.1, 0.1, 1.0]]).label
    'real seam'
    """

    label: str
    points: list


@dataclass(frozen=True)
class Scene:
    """What the report's 3D view and plots show.

    Attributes
    ----------
    title, case : str
        The heading and the case in words (robot, seam, weave).
    robot : str
        Robot name; ``joint_names`` its joints.
    t : list of float, length F
        Time of each frame, s; ``index`` the sample of the tables it shows (row of the CSVs).
    origins : list, shape (F, n + 1, 3)
        O_0 (the base) and O_1..O_n in T0, m, per frame.
    axes : list, shape (F, n, 2, 3)
        The two ends of each joint axis, m, T0.
    tool : list, shape (F, K, 3)
        From O_n (or the torch's body origin) through the flange to the torch tip, m.
    seam, path : list, shape (M, 3)
        The programmed seam and the traced torch-tip path, m, T0.
    path_label : str
        The traced point's name (``torch tip G``, ``torch tip TCP``).
    events : list of Event
    plots : list of Plot
        Time plots, from the CSVs of the folder.
    readout : list of Plot
        The columns whose values at the slider's time the report prints, one table per CSV.
    curves : list of Curve
        Further paths drawn beside the seam (the real seam of a tracked weld).

    Examples
    --------
    >>> from serialdyn.report import ttr_scene
    >>> from serialdyn.robots.ttr.case import paper_case
    >>> scene = ttr_scene(paper_case(samples=101))
    >>> scene.robot, scene.joint_names, len(scene.t), len(scene.origins[0])  # frames; O0..O3
    ('ttr', ('lambda10', 'lambda21', 'phi32'), 101, 4)
    >>> Scene.from_json(scene.to_json()).to_json() == scene.to_json()  # what report.html reads
    True
    """

    title: str
    case: str
    robot: str
    joint_names: tuple[str, ...]
    t: list
    index: list
    origins: list
    axes: list
    tool: list
    seam: list
    path: list
    path_label: str
    events: list[Event] = field(default_factory=list)
    plots: list[Plot] = field(default_factory=list)
    readout: list[Plot] = field(default_factory=list)
    curves: list[Curve] = field(default_factory=list)

    def to_json(self) -> bytes:
        return json.dumps(asdict(self), separators=(",", ":")).encode()

    @classmethod
    def from_json(cls, data: bytes) -> Scene:
        d = json.loads(data)
        d["events"] = [Event(**e) for e in d["events"]]
        d["plots"] = [Plot(**{**p, "columns": tuple(p["columns"])}) for p in d["plots"]]
        d["readout"] = [Plot(**{**p, "columns": tuple(p["columns"])}) for p in d["readout"]]
        d["curves"] = [Curve(**c) for c in d.get("curves", [])]
        d["joint_names"] = tuple(d["joint_names"])
        return cls(**d)


def frame_indices(samples: int, frames: int = FRAMES) -> np.ndarray:
    """Up to ``frames`` sample indices, evenly spaced, first and last included.

    Examples
    --------
    >>> frame_indices(1001, frames=5)
    array([   0,  250,  500,  750, 1000])
    >>> frame_indices(3)
    array([0, 1, 2])
    """
    return np.unique(np.linspace(0, samples - 1, min(frames, samples)).round().astype(np.int64))


def robot_poses(robot: Robot, motion: Motion, tool: list[BodyPoint], frames: int = FRAMES):
    """Frame indices, origins (F, n + 1, 3), joint axes (F, n, 2, 3) and tool polylines (F, K, 3).

    ``tool`` lists the tool's points from the flange to the torch tip; the polyline starts at the
    origin of the first one's body.

    Examples
    --------
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> robot = ttr_robot()
    >>> idx, origins, axes, tool = robot_poses(robot, ttr_motion(samples=11), [robot.tip_point], frames=3)
    >>> idx, origins.shape, axes.shape, tool.shape
    (array([ 0,  5, 10]), (3, 4, 3), (3, 3, 2, 3), (3, 2, 3))
    """
    idx = frame_indices(motion.samples, frames)
    m = Motion(motion.t[idx], motion.q[idx], motion.dq[idx], motion.ddq[idx])
    kin = kinematics(robot, m)
    base = np.zeros((len(idx), 1, 3))
    origins = np.concatenate([base, kin.origin_0], axis=1)
    reach = max(float(np.ptp(origins.reshape(-1, 3), axis=0).max()), 1e-3)
    # u3 of frame k in T0 is the third row of a_k0 (a_k0 maps T0 coordinates to frame k).
    z = kin.a_k0[:, :, 2, :]
    half = 0.5 * AXIS_FRACTION * reach * z
    axes = np.stack([kin.origin_0 - half, kin.origin_0 + half], axis=2)
    pts = [kin.origin_0[:, tool[0].body]] + [point_kinematics(robot, m, p).position_0 for p in tool]
    return idx, origins, axes, np.stack(pts, axis=1)


def decimated(points: np.ndarray, limit: int = PATH_POINTS) -> np.ndarray:
    """At most about ``limit`` of ``points`` (M, 3), evenly spaced, the first and the last kept.

    Examples
    --------
    >>> import numpy as np
    >>> points = np.zeros((10_001, 3))
    >>> decimated(points, limit=100).shape
    (100, 3)
    """
    n = len(points)
    if n <= limit:
        return points
    return points[np.unique(np.r_[np.linspace(0, n - 1, limit).round().astype(np.int64), n - 1])]


def singular_events(t: np.ndarray, tip: np.ndarray, singular: np.ndarray, what: str) -> list[Event]:
    """One event at the start of each run of singular samples.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 5)
    >>> tip = np.zeros((5, 3))
    >>> [(e.t, e.label) for e in singular_events(t, tip, np.array([0, 1, 1, 0, 1], bool), "tip Jacobian")]
    [(0.25, 'tip Jacobian singular'), (1.0, 'tip Jacobian singular')]
    """
    starts = np.flatnonzero(singular & ~np.r_[False, singular[:-1]])
    return [Event("singular", f"{what} singular", float(t[k]), tuple(float(x) for x in tip[k])) for k in starts]


def at_time(t: np.ndarray, tip: np.ndarray, when: float) -> tuple[float, float, float]:
    """The point of ``tip`` (N, 3), m, at the first sample of ``t`` (s) not before ``when``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 3)
    >>> at_time(t, np.array([[0.0, 0.0, 1.0], [0.1, 0.0, 1.0], [0.2, 0.0, 1.0]]), 0.4)
    (0.1, 0.0, 1.0)
    """
    k = int(np.clip(np.searchsorted(t, when), 0, len(t) - 1))
    return tuple(float(x) for x in tip[k])
