"""What a tracked weld writes: the CSV table, the Markdown summary and the figures
(:mod:`serialdyn.figures.track`, which imports matplotlib)."""

from __future__ import annotations

import math

import numpy as np

from serialdyn.control.tracking import SETTLING_BAND, TrackResult
from serialdyn.io.output import csv_bytes
from serialdyn.model import joint_units


def _units(result: TrackResult) -> tuple[tuple[str, ...], tuple[str, ...]]:
    units = joint_units(result.robot)
    return units.position, units.force


def table(result: TrackResult) -> tuple[list[str], np.ndarray]:
    """Columns ``name [unit]`` and the data (N, columns): time, per joint the programmed, reference,
    measured and true values, the true rate, the commanded, ideal and applied forces and the
    saturation flag; the deviation (mm), the tracked point, the real seam and the correction (m)."""
    qu, fu = _units(result)
    cols: list[str] = ["t [s]"]
    data: list[np.ndarray] = [result.t]
    joints, actuators = result.robot.joint_names, result.robot.actuator_names
    groups = (("q_prog", result.q_prog, qu, joints), ("q_ref", result.q_ref, qu, joints),
              ("q_meas", result.q_meas, qu, joints), ("q_true", result.q, qu, joints),
              ("dq_true", result.dq, [u + "/s" for u in qu], joints), ("u_cmd", result.command, fu, actuators),
              ("u_ideal", result.ideal, fu, actuators), ("u_applied", result.applied, fu, actuators),
              ("saturated", result.saturated.astype(float), ["0/1"] * result.robot.n, actuators))
    for prefix, values, units, names in groups:
        for j, name in enumerate(names):
            cols.append(f"{prefix}_{name} [{units[j]}]")
            data.append(values[:, j])
    cols += ["deviation_normal [mm]", "deviation_binormal [mm]"]
    data += [result.deviation[:, 0] * 1e3, result.deviation[:, 1] * 1e3]
    for prefix, values in (("tool", result.tool), ("seam_real", result.seam_real),
                           ("seam_programmed", result.seam_programmed), ("correction", result.correction)):
        for k, axis in enumerate("xyz"):
            cols.append(f"{prefix}_{axis} [m]")
            data.append(values[:, k])
    return cols, np.column_stack(data)


def _g(x: float) -> str:
    if x is None:
        return "-"
    if isinstance(x, float) and math.isinf(x):
        return "never"
    return f"{x:.4g}"


def summary_markdown(r: TrackResult) -> str:
    """The Markdown summary of a tracked weld (``summary.md``): the robot, the weld and the scenario,
    the deviation of the tool from the real seam (RMS, peak, settling time beside the designed one)
    and the actuators (limit, time at the limit, peak command, work)."""
    sc = r.scenario
    c = sc.controller
    _, fu = _units(r)
    settle = r.settling_time()
    design = r.designed_settling_time
    lines = [
        f"# Seam tracking: {sc.title}",
        "",
        f"- Robot: `{r.robot.name}` ({r.robot.n} joints: {', '.join(r.robot.joint_names)}); tracked point "
        f"{r.point}",
        f"- Weld: {r.seam_title}; {r.t.size} ticks over 0..{r.t[-1]:g} s",
        f"- Controller: {c.kind.value} at {c.rate:g} Hz, wn = {c.wn:g} rad/s, zeta = {c.zeta:g}, "
        f"zero-order hold",
        "- Seam correction: " + (f"tau_c = {sc.correction.time_constant:g} s, rate limit "
                                   f"{sc.correction.rate_limit * 1e3:g} mm/s" if sc.correction.on else "off"),
        f"- Seam sensor: {sc.seam_sensor.rate:g} Hz, latency {sc.seam_sensor.latency * 1e3:g} ms, noise "
        f"{sc.seam_sensor.noise * 1e3:g} mm, filter {sc.seam_sensor.filter * 1e3:g} ms; seed {sc.seed}",
        f"- True robot: mass {sc.mismatch.mass:+.0%}, inertia {sc.mismatch.inertia:+.0%}, centres of mass "
        f"{sc.mismatch.com:+.0%}, payload {sc.payload:g} kg at the tip",
        f"- Actuators: {r.actuators.assumption}",
        f"- Plant integrator: {sc.integrator.value}"
        + (f", {sc.substeps} steps per period" if sc.integrator.value == "rk4"
           else f", rtol {sc.rtol:g}, atol {sc.atol:g}"),
    ]
    for d in sc.deviations:
        lines.append(f"- Disturbance: {d.describe(float(r.t[-1]))}")
    if sc.tool_force is not None:
        tf = sc.tool_force
        lines.append(f"- Disturbance: tool force {np.asarray(tf.force).tolist()} N in T0 and {tf.along_seam:g} N "
                     f"along the seam from t = {tf.start:g} s")
    if sc.initial_offset:
        lines.append(f"- Disturbance: initial joint offset {list(sc.initial_offset)}")
    lines += [
        "",
        "## Deviation of the tool from the real seam",
        "",
        "| quantity | value |",
        "|---|---|",
        f"| RMS deviation | {r.rms_deviation * 1e3:.4g} mm |",
        f"| peak deviation | {r.peak_deviation * 1e3:.4g} mm |",
        f"| settling time after the first shift (within {SETTLING_BAND:.0%} of it) | "
        + ("-" if settle is None else f"{_g(settle)} s") + " |",
        "| designed settling time (the correction loop around an exact joint loop) | "
        + ("-" if design is None else f"{_g(design)} s") + " |",
        "",
        "## Actuators",
        "",
        "| actuator | limit | time at the limit [s] | peak command | net work [J] | driving work [J] |",
        "|---|---|---|---|---|---|",
    ]
    for j, name in enumerate(r.robot.actuator_names):
        lines.append(f"| {name} | {_g(float(r.actuators.limit[j]))} {fu[j]} | {r.saturation_time[j]:.4g} | "
                     f"{np.abs(r.command[:, j]).max():.4g} {fu[j]} | {r.energy[j]:.4g} | {r.driving_energy[j]:.4g} |")
    lines += ["", f"Energy used by the actuators (driving work, all joints): {r.driving_energy.sum():.4g} J.", ""]
    lines += ["## Joint limits", ""]
    if r.limits:
        lines += [f"- {x.joint} crosses its limit {x.limit:g} at t = {x.t:.6g} s (value {x.value:.6g})"
                  for x in r.limits]
    else:
        lines.append("No joint left its stroke.")
    lines += ["", "## Files", "",
              "- `track.csv`: every tick (units in the header)",
              "- `deviation` (PNG, SVG): the tool's offset from the real seam, the shifts marked, with the design",
              "- `forces`: commanded against ideal (feed-forward) actuator forces",
              "- `path`: the tool path against the real and the programmed seam", ""]
    return "\n".join(lines)


def figures(r: TrackResult) -> dict:
    """``{"deviation": Figure, "forces": Figure, "path": Figure}`` (:mod:`serialdyn.figures.track`)."""
    from serialdyn.figures import track_figures

    return {name: job() for name, job in track_figures(r).items()}


def files(r: TrackResult, with_figures: bool = True, formats: tuple[str, ...] = ("png", "svg"),
          html: bool = False) -> dict[str, bytes]:
    """The output folder's files: ``track.csv``, ``summary.md`` (embedding the PNG figures), the
    figures, and with ``html`` the report (``report.html``, ``scene.json``; :mod:`serialdyn.report`)."""
    from functools import partial

    from serialdyn.report.options import finish

    cols, data = table(r)
    out = {"track.csv": csv_bytes(cols, data), "summary.md": summary_markdown(r).encode()}
    if with_figures:
        from serialdyn.figures import render, track_figures

        out.update(render(track_figures(r), formats))
    return finish(out, partial(_scene, r), html)


def _scene(r: TrackResult):
    from serialdyn.report import track_scene

    return track_scene(r)
