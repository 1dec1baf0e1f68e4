"""The scenes of the commands' results: the TTR case (``serialdyn ttr``), a weld
(:func:`serialdyn.weld.weld`) and a weld tracked in closed loop (:func:`serialdyn.control.track`)."""

from __future__ import annotations

import numpy as np

from serialdyn.kinematics import point_kinematics
from serialdyn.model import BodyPoint, joint_units
from serialdyn.motion import Motion
from serialdyn.report.scene import (
    PATH_POINTS,
    Curve,
    Event,
    Plot,
    Scene,
    at_time,
    decimated,
    frame_indices,
    robot_poses,
    singular_events,
)

SEAM_POINTS = 400


def _sub(motion: Motion, idx: np.ndarray) -> Motion:
    return Motion(motion.t[idx], motion.q[idx], motion.dq[idx], motion.ddq[idx])


def _path(robot, motion: Motion, point: BodyPoint) -> np.ndarray:
    """The point's path over the whole motion, at up to PATH_POINTS samples."""
    idx = frame_indices(motion.samples, PATH_POINTS)
    return point_kinematics(robot, _sub(motion, idx), point).position_0


def _force_label(units: tuple[str, ...]) -> str:
    kinds = {"N": "force [N]", "N m": "torque [N m]"}
    return " / ".join(kinds[u] for u in dict.fromkeys(units))


def ttr_scene(case) -> Scene:
    """The TTR robot along the paper's ellipse: O3 follows the seam (eq. 8-9), the electrode tip G
    weaves with phi32; singular instants of the tip's Jacobian (det J = 0) marked.

    Examples
    --------
    >>> from serialdyn.robots.ttr.case import paper_case
    >>> case = paper_case(samples=101)
    >>> scene = ttr_scene(case)
    >>> scene.title, scene.path_label
    ('TTR welding robot along the elliptic seam', 'torch tip G')
    >>> [plot.title for plot in scene.plots][:2]
    ["Actuator forces (the paper's Figs. 2-4)", 'Actuator powers Q dq']
    """
    from serialdyn.figures.ttr import case_text

    robot = case.robot
    n = robot.n
    # ttr.csv: t, joint values, rates, accelerations, the tip, the forces, the powers, ..., detJ.
    cols = case.columns()
    joints, forces, powers = cols[1:1 + n], cols[4 + 3 * n:4 + 4 * n], cols[4 + 4 * n:4 + 5 * n]
    tip = robot.point("G")
    idx, origins, axes, tool = robot_poses(robot, case.motion, [tip])
    o3 = BodyPoint("O3", 2, np.zeros(3))
    events = singular_events(case.motion.t, case.tip.position_0, case.singular.singular, "tip Jacobian (det J = 0)")
    return Scene(
        title="TTR welding robot along the elliptic seam",
        case=case_text(case),
        robot=robot.name,
        joint_names=robot.joint_names,
        t=case.motion.t[idx].tolist(),
        index=idx.tolist(),
        origins=np.round(origins, 6).tolist(),
        axes=np.round(axes, 6).tolist(),
        tool=np.round(tool, 6).tolist(),
        seam=np.round(_path(robot, case.motion, o3), 6).tolist(),
        path=np.round(_path(robot, case.motion, tip), 6).tolist(),
        path_label="torch tip G",
        events=events,
        plots=[
            Plot("Actuator forces (the paper's Figs. 2-4)", "ttr.csv", tuple(forces),
                 _force_label(joint_units(robot).force)),
            Plot("Actuator powers Q dq", "ttr.csv", tuple(powers), "power [W]"),
            Plot("det J of the tip's Jacobian (eq. 16)", "ttr.csv", (cols[-1],), "det J [m]"),
        ],
        readout=[Plot("Values at the slider's time (ttr.csv)", "ttr.csv", (cols[0], *joints, *forces, *powers),
                      "")],
    )


def weld_scene(run) -> Scene:
    """A weld: the robot along the seam with its tool and torch, the traced torch tip, the singular
    instants of both Jacobians, the first joint-limit violations and the force steps.

    Examples
    --------
    >>> from serialdyn.weld import weld
    >>> scene = weld_scene(weld("ttr", "ttr_line", time={"sample_rate": 10}))
    >>> scene.path_label, len(scene.t), [plot.csv for plot in scene.plots]
    ('torch tip G', 101, ['forces.csv', 'forces.csv', 'diagnostics.csv'])
    """
    from serialdyn.figures.weld import case_text

    robot, spec, motion = run.robot, run.spec, run.motion
    tracked, tip = run.ik.point, robot.tip_point
    has_tool = bool(np.any(spec.tool.offset))
    if has_tool:
        tool = [tip, tracked] if tip.body == tracked.body and tip.name != tracked.name else [tracked]
        torch = tracked
    else:
        tool, torch = [tip], tip
    idx, origins, axes, tool_xyz = robot_poses(robot, motion, tool)
    full_torch = run.tracked.position_0 if torch is tracked else run.tip.position_0
    t = motion.t
    events = [*singular_events(t, full_torch, run.task.singular.singular, f"task Jacobian ({tracked.name})"),
              *singular_events(t, full_torch, run.tip_jacobian.singular.singular, f"tip Jacobian ({tip.name})")]
    for lim in run.limits.joints:
        if lim.first_violation is not None:
            events.append(Event("limit", f"joint {lim.name} beyond its limits", float(lim.first_violation),
                                at_time(t, full_torch, lim.first_violation)))
    steps = sorted({(s.t, s.event) for s in run.continuity.steps if s.channel == "forces" and s.kind != "weave"})
    events += [Event("step", f"forces step ({what})", float(x), at_time(t, full_torch, x)) for x, what in steps]
    seam = spec.seam
    names = robot.actuator_names
    units = joint_units(robot)
    force_cols = tuple(f"{n} [{u}]" for n, u in zip(names, units.force, strict=True))
    joint_cols = tuple(f"{n} [{u}]" for n, u in zip(robot.joint_names, units.position, strict=True))
    return Scene(
        title=f"Weld{': ' + spec.title if spec.title else ''}",
        case=case_text(run),
        robot=robot.name,
        joint_names=robot.joint_names,
        t=t[idx].tolist(),
        index=idx.tolist(),
        origins=np.round(origins, 6).tolist(),
        axes=np.round(axes, 6).tolist(),
        tool=np.round(tool_xyz, 6).tolist(),
        seam=np.round(seam.at_arc_length(np.linspace(0.0, seam.length, SEAM_POINTS)).position, 6).tolist(),
        path=np.round(decimated(full_torch), 6).tolist(),
        path_label=f"torch tip {torch.name}",
        events=events,
        plots=[
            Plot("Actuator forces and torques", "forces.csv", force_cols, _force_label(units.force)),
            Plot("Actuator powers Q dq", "forces.csv", (*(f"P_{n} [W]" for n in names), "P_total [W]"), "power [W]"),
            Plot("Singularity: sigma_min / sigma_max", "diagnostics.csv", ("task_sigma_ratio", "tip_sigma_ratio"),
                 "sigma_min / sigma_max", log=True),
        ],
        readout=[Plot("Joints at the slider's time (joints.csv)", "joints.csv", ("t [s]", *joint_cols), ""),
                 Plot("Forces at the slider's time (forces.csv)", "forces.csv", ("t [s]", *force_cols), "")],
    )


def _tool_points(robot, tracked: BodyPoint) -> list[BodyPoint]:
    """The tool's points from the flange to the tracked point (the flange alone when it is tracked)."""
    tip = robot.tip_point
    if tracked.name == tip.name:
        return [tip]
    return [tip, tracked] if tip.body == tracked.body else [tracked]


def track_scene(result) -> Scene:
    """A weld tracked in closed loop (a :class:`serialdyn.control.TrackResult`): the true robot's
    poses along the run (its true joint values), the programmed and the real seam, the path the
    tracked point actually took, the seam's deviations and the joint-limit crossings marked; plots
    and readouts from ``track.csv``.

    Examples
    --------
    >>> from dataclasses import replace
    >>> from serialdyn.control import DEFAULT, track
    >>> r = track("ttr", "paper", DEFAULT.replace(controller=replace(DEFAULT.controller, rate=200.0)))
    >>> scene = track_scene(r)
    >>> scene.path_label, [c.label for c in scene.curves], [e.kind for e in scene.events]
    ('tracked point O3', ['real seam'], ['shift'])
    >>> [plot.columns[0] for plot in scene.plots]
    ['deviation_normal [mm]', 'u_cmd_f10 [N]', 'correction_x [m]']
    """
    from serialdyn.figures.track import case_text

    r = result
    robot = r.robot
    tracked = robot.point(r.point)
    motion = Motion(r.t, r.q, r.dq, np.zeros_like(r.q))
    idx, origins, axes, tool = robot_poses(robot, motion, _tool_points(robot, tracked))
    events = [Event("shift", "seam deviates", float(x), at_time(r.t, r.tool, x)) for x in r.shift_times]
    events += [Event("limit", f"joint {x.joint} beyond its limit {x.limit:g}", float(x.t), at_time(r.t, r.tool, x.t))
               for x in r.limits]
    units = joint_units(robot)
    joints = [f"{p}_{n} [{u}]" for p in ("q_ref", "q_true") for n, u in zip(robot.joint_names, units.position,
                                                                          strict=True)]
    cmd = tuple(f"u_cmd_{n} [{u}]" for n, u in zip(robot.actuator_names, units.force, strict=True))
    ideal = tuple(f"u_ideal_{n} [{u}]" for n, u in zip(robot.actuator_names, units.force, strict=True))
    deviation = ("deviation_normal [mm]", "deviation_binormal [mm]")
    return Scene(
        title=f"Seam tracking: {r.seam_title}",
        case=case_text(r),
        robot=robot.name,
        joint_names=robot.joint_names,
        t=r.t[idx].tolist(),
        index=idx.tolist(),
        origins=np.round(origins, 6).tolist(),
        axes=np.round(axes, 6).tolist(),
        tool=np.round(tool, 6).tolist(),
        seam=np.round(decimated(r.seam_programmed), 6).tolist(),
        path=np.round(decimated(r.tool), 6).tolist(),
        path_label=f"tracked point {r.point}",
        events=events,
        plots=[
            Plot("Tracking error: tool offset from the real seam", "track.csv", deviation, "deviation [mm]"),
            Plot("Actuator forces: commanded (u_cmd) and ideal (u_ideal)", "track.csv", cmd + ideal,
                 _force_label(units.force)),
            Plot("Seam correction of the tool path", "track.csv",
                 tuple(f"correction_{a} [m]" for a in "xyz"), "correction [m]"),
        ],
        readout=[Plot("Tracking at the slider's time (track.csv)", "track.csv",
                      ("t [s]", *deviation, *(f"tool_{a} [m]" for a in "xyz")), ""),
                 Plot("Joints at the slider's time (track.csv)", "track.csv", ("t [s]", *joints), ""),
                 Plot("Forces at the slider's time (track.csv)", "track.csv", ("t [s]", *cmd, *ideal), "")],
        curves=[Curve("real seam", np.round(decimated(r.seam_real), 6).tolist())],
    )
