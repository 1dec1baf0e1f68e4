"""What a tracked weld writes: the CSV table, the Markdown summary and the figures (matplotlib,
imported inside the figure functions only)."""

from __future__ import annotations

import io
import math

import numpy as np

from serialdyn.control.track import SETTLING_BAND, TrackResult
from serialdyn.io.output import csv_bytes
from serialdyn.model import joint_units

PNG_DPI = 150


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
              "- `deviation.png`: the tool's offset from the real seam, the shifts marked, with the design",
              "- `forces.png`: commanded against ideal (feed-forward) actuator forces",
              "- `path.png`: the tool path against the real and the programmed seam", ""]
    return "\n".join(lines)


def deviation_figure(r: TrackResult):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 6.5))
    axes = fig.subplots(2, 1)
    t = r.t
    sc = r.scenario
    for ax in axes:
        ax.plot(t, r.deviation[:, 0] * 1e3, color="C0", lw=1.2, label="along the seam normal")
        ax.plot(t, r.deviation[:, 1] * 1e3, color="C1", lw=1.0, label="along the binormal")
        for k, ts in enumerate(r.shift_times):
            ax.axvline(ts, color="0.4", ls=":", lw=1.0, label="seam shift" if k == 0 else None)
        ax.axhline(0.0, color="0.7", lw=0.6)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("deviation [mm]")
        ax.grid(alpha=0.3)
    design = r.designed_deviation
    if design is not None:
        for ax in axes:
            ax.plot(t, design[:, 0] * 1e3, color="k", ls="--", lw=0.9,
                    label=f"design (tau_c = {sc.correction.time_constant:g} s, sensor lag and filter)")
        if r.shift_times:
            t0 = r.shift_times[0]
            span = 8 * sc.correction.time_constant + sc.seam_sensor.latency
            axes[1].set_xlim(t0 - 0.1 * span, t0 + span)
            axes[1].set_title("around the first shift", fontsize=10)
    axes[0].set_title(f"tool offset from the real seam ({r.robot.name}, {sc.controller.kind.value} at "
                      f"{sc.controller.rate:g} Hz)", fontsize=10)
    axes[0].legend(fontsize=8, loc="best")
    fig.subplots_adjust(hspace=0.45, left=0.1, right=0.97, top=0.94, bottom=0.08)
    return fig


def forces_figure(r: TrackResult):
    from matplotlib.figure import Figure

    n = r.robot.n
    _, fu = _units(r)
    fig = Figure(figsize=(9, 2.3 * n + 0.6))
    axes = np.atleast_1d(fig.subplots(n, 1, sharex=True))
    for j, ax in enumerate(axes):
        ax.plot(r.t, r.command[:, j], color="C0", lw=1.0, label="commanded")
        ax.plot(r.t, r.ideal[:, j], color="C3", lw=1.0, ls="--", label="ideal (model inverse dynamics)")
        if r.saturated[:, j].any():
            ax.fill_between(r.t, 0, 1, where=r.saturated[:, j], color="C1", alpha=0.25,
                            transform=ax.get_xaxis_transform(), label="saturated")
        for ts in r.shift_times:
            ax.axvline(ts, color="0.4", ls=":", lw=1.0)
        ax.set_ylabel(f"{r.robot.actuator_names[j]} [{fu[j]}]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="best")
    axes[0].set_title("actuator forces: commanded against ideal", fontsize=10)
    axes[-1].set_xlabel("t [s]")
    fig.subplots_adjust(hspace=0.25, left=0.12, right=0.97, top=0.95, bottom=0.07)
    return fig


def path_figure(r: TrackResult):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 7))
    ax1, ax2 = fig.subplots(2, 1, gridspec_kw={"height_ratios": [1.4, 1]})
    prog, real, tool = r.seam_programmed, r.seam_real, r.tool
    # The two axes of T0 along which the seam spreads most.
    spread = np.ptp(np.vstack([prog, real, tool]), axis=0)
    i1, i2 = sorted(np.argsort(spread)[-2:])
    for pts, style, label in ((prog, dict(color="0.5", ls="--"), "programmed seam"),
                              (real, dict(color="C2"), "real seam"), (tool, dict(color="C0", lw=0.9),
                                                                       f"tool ({r.point})")):
        ax1.plot(pts[:, i1] * 1e3, pts[:, i2] * 1e3, label=label, **style)
    ax1.set_aspect("equal", adjustable="datalim")
    ax1.set_xlabel(f"{'xyz'[i1]}0 [mm]")
    ax1.set_ylabel(f"{'xyz'[i2]}0 [mm]")
    ax1.legend(fontsize=8)
    ax1.grid(alpha=0.3)
    ax1.set_title("tool path against the real and the programmed seam", fontsize=10)
    # The same as sideways offsets from the programmed seam along its normal, magnified.
    n = r.seam_normal
    ax2.plot(r.t, np.zeros_like(r.t), color="0.5", ls="--", label="programmed seam")
    ax2.plot(r.t, np.einsum("ij,ij->i", real - prog, n) * 1e3, color="C2", label="real seam")
    ax2.plot(r.t, np.einsum("ij,ij->i", tool - prog, n) * 1e3, color="C0", lw=0.9, label=f"tool ({r.point})")
    ax2.set_xlabel("t [s]")
    ax2.set_ylabel("along the seam normal [mm]")
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=8)
    fig.subplots_adjust(hspace=0.35, left=0.1, right=0.97, top=0.95, bottom=0.07)
    return fig


def figures(r: TrackResult) -> dict:
    """``{"deviation": Figure, "forces": Figure, "path": Figure}``."""
    return {"deviation": deviation_figure(r), "forces": forces_figure(r), "path": path_figure(r)}


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=PNG_DPI)
    return buf.getvalue()


def files(r: TrackResult, with_figures: bool = True) -> dict[str, bytes]:
    cols, data = table(r)
    out = {"track.csv": csv_bytes(cols, data), "summary.md": summary_markdown(r).encode()}
    if with_figures:
        out.update({f"{name}.png": _png(fig) for name, fig in figures(r).items()})
    return out
