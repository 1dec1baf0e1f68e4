"""Actuator sizing figures along a motion: peaks, RMS, power and energy."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from serialdyn.dynamics.common import JointForces
from serialdyn.motion.core import Motion


@dataclass(frozen=True)
class ActuatorSizing:
    """What each actuator must deliver along a motion; arrays of shape (n,), one entry per joint.

    Attributes
    ----------
    joint_names : tuple of str
        The actuators' names (:attr:`serialdyn.dynamics.JointForces.actuator_names`), one per joint.
    power : ndarray, shape (N, n)
        Actuator power ``Q * dq`` along the motion, W.
    peak : ndarray
        Largest ``|Q|``, N or N m.
    rms : ndarray
        Root mean square of Q over time (trapezoidal rule), N or N m.
    peak_power : ndarray
        Largest ``|Q * dq|``, W.
    energy : ndarray
        Net work ``integral Q dq dt`` delivered over the motion, J.
    positive_energy : ndarray
        Work of the driving phases only, ``integral max(Q dq, 0) dt``, J: what the actuator must
        supply when it cannot recover energy.
    duration : float
        Length of the motion, s.

    Examples
    --------
    >>> from serialdyn.dynamics import virtual_powers
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> from serialdyn.sizing import actuator_sizing
    >>> motion = ttr_motion(samples=201)
    >>> sizing = actuator_sizing(virtual_powers(ttr_robot(), motion), motion)
    >>> sizing.joint_names, sizing.power.shape
    (('f10', 'f21', 'm32'), (201, 3))
    """

    joint_names: tuple[str, ...]
    power: np.ndarray
    peak: np.ndarray
    rms: np.ndarray
    peak_power: np.ndarray
    energy: np.ndarray
    positive_energy: np.ndarray
    duration: float

    def __repr__(self) -> str:
        rows = ", ".join(f"{name} peak {self.peak[j]:.4g} rms {self.rms[j]:.4g} energy {self.energy[j]:.4g} J"
                         for j, name in enumerate(self.joint_names))
        return f"ActuatorSizing({self.duration:g} s: {rows})"


def actuator_sizing(forces: JointForces, motion: Motion) -> ActuatorSizing:
    """Peaks, RMS, power and energy of every actuator along ``motion``.

    Examples
    --------
    >>> from serialdyn.dynamics import virtual_powers
    >>> from serialdyn.robots.ttr import ttr_motion, ttr_robot
    >>> motion = ttr_motion(samples=201)
    >>> actuator_sizing(virtual_powers(ttr_robot(), motion), motion).peak.round(5)
    array([0.05112, 0.03084, 0.04234])
    """
    if forces.Q.shape != motion.dq.shape:
        raise ValueError(f"forces have shape {forces.Q.shape}, the motion's rates {motion.dq.shape}")
    t = motion.t
    power = forces.Q * motion.dq
    duration = float(t[-1] - t[0])
    if t.shape[0] > 1:
        rms = np.sqrt(np.trapezoid(forces.Q**2, t, axis=0) / duration)
        energy = np.trapezoid(power, t, axis=0)
        positive = np.trapezoid(np.maximum(power, 0.0), t, axis=0)
    else:
        rms = np.abs(forces.Q[0])
        energy = positive = np.zeros(motion.n)
    return ActuatorSizing(
        joint_names=forces.actuator_names,
        power=power,
        peak=np.abs(forces.Q).max(axis=0),
        rms=rms,
        peak_power=np.abs(power).max(axis=0),
        energy=energy,
        positive_energy=positive,
        duration=duration,
    )
