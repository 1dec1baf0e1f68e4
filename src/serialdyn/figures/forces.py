"""Actuator forces of any motion (:class:`serialdyn.dynamics.JointForces`), one panel each."""

from __future__ import annotations

from matplotlib.figure import Figure

from serialdyn.figures.core import case_title, color, new_figure, series, time_axis, unit_label


def joint_forces_figure(forces) -> Figure:
    """Each actuator's force or torque over time, labelled by actuator and unit, sharing the time
    axis; the method in the title."""
    t, Q = forces.t, forces.Q
    n = Q.shape[1]
    fig = new_figure(6.4, 1.6 * n + 1.1)
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    for j, ax in enumerate(axes):
        series(ax, t, Q[:, j], color=color(j), linewidth=1.2)
        ax.axhline(0.0, color="0.5", linewidth=0.6)
        time_axis(ax, t, j == n - 1)
        if j < n - 1:
            ax.tick_params(labelbottom=False)
        ax.set_ylabel(unit_label(forces.actuator_names[j], forces.units[j] if forces.units else ""),
                      fontsize="small")
    case_title(fig, "Actuator forces and torques", f"{forces.method}, {t.size} samples over {t[-1] - t[0]:g} s")
    return fig
