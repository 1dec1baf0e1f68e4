"""The closed loop: control ticks and plant periods, with the plant as serialdyn's or MuJoCo's.

Every tick calls :func:`serialdyn.control.controllers.control_tick` (sense, correct, command) and
then advances the plant over one control period with the command held. Three plants share the
tick:

- :func:`run_rk4`: serialdyn's plant, fixed-step Runge-Kutta, the whole loop compiled;
- :func:`run_solve_ivp`: serialdyn's plant integrated by SciPy's ``solve_ivp`` in each period;
- :func:`run_mujoco`: MuJoCo stepping the true robot's MJCF export (its RK4 integrator,
  ``substeps`` steps per period, the command as ``qfrc_applied``), the independent check.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from serialdyn.control.controllers import STATE_INT, control_tick
from serialdyn.control.plant import Scratch, actuator_force, plant_jacobian, plant_rhs, rk4_period
from serialdyn.dynamics.kernel import jit
from serialdyn.progress import bar


@dataclass
class Records:
    """The arrays a run fills, one row per tick (N rows).

    Examples
    --------
    >>> from serialdyn.control.loop import Records
    >>> records = Records.empty(ticks=100, n=3)
    >>> records.q.shape, records.deviation.shape, records.saturated.dtype, bool(records.ok[0])
    ((100, 3), (100, 2), dtype('bool'), True)
    """

    q: np.ndarray
    dq: np.ndarray
    applied: np.ndarray
    deviation: np.ndarray
    q_meas: np.ndarray
    dq_meas: np.ndarray
    q_ref: np.ndarray
    dq_ref: np.ndarray
    command: np.ndarray
    ideal: np.ndarray
    saturated: np.ndarray
    correction: np.ndarray
    tool: np.ndarray
    ok: np.ndarray

    @classmethod
    def empty(cls, ticks: int, n: int) -> Records:
        z = lambda *s: np.zeros((ticks, *s))  # noqa: E731
        return cls(z(n), z(n), z(n), z(2), z(n), z(n), z(n), z(n), z(n), z(n),
                   np.zeros((ticks, n), dtype=np.bool_), z(3), z(3), np.ones(1, dtype=np.bool_))


@dataclass
class LoopInputs:
    """Everything a loop reads: the tick's arguments in order (see ``control_tick``) and the plant's.

    ``tick`` holds the arguments of :func:`control_tick` from ``kind`` to ``rate_limit`` (after ``i``
    and ``dt``); ``plant`` those of :func:`plant_rhs` from ``chain`` to ``tau``; ``force`` (N, 3) the
    tool force of every tick, ``force_body``, ``force_point`` where it acts.
    """

    dt: float
    tick: tuple
    plant: tuple
    force: np.ndarray
    force_body: int
    force_point: np.ndarray
    y0: np.ndarray
    n: int


def _tick_scratch(n: int) -> tuple:
    return (np.zeros((n, n)), np.zeros(n), np.zeros((n, 3, 3)), np.zeros((n, 3)), np.zeros((n, 12)),
            np.zeros((n, n)), np.zeros((3, n)), np.zeros(3), np.zeros(n))


def _state(n: int) -> np.ndarray:
    return np.zeros(STATE_INT + n)


IMPLICIT = ("Radau", "BDF", "LSODA")
"""The solve_ivp methods that use the Jacobian of the right-hand side: given theirs by
:func:`serialdyn.control.plant.plant_jacobian` rather than left to difference it (2n evaluations of
the forward dynamics, O(n^4), 85 ms per tick at 50 joints)."""

TICK_CHUNK = 1000
"""Ticks per call of the compiled loop: the progress bar moves between calls (one second of weld
at 1 kHz; a call costs some 50 us more than its ticks)."""


@jit
def _run_rk4(start, stop, dt, tick, plant, force, force_body, force_point, y, substeps, state,
             q_rec, dq_rec, u_rec, deviation, q_meas, dq_meas, q_ref, dq_ref, command, ideal, saturated, correction,
             tool, ok, tscratch, pscratch, stages):
    (kind, model, tool_body, tool_point, kp, kd, ki, limit, q_prog, dq_prog, ddq_prog, jac_pinv, target, normal,
     binormal, resolution, encoder_noise, velocity_noise, seam_noise, every, lag, alpha, gain, rate_limit) = tick
    chain, viscous, coulomb, smoothing, tau = plant
    M, h, a, r, work, L, jac, p, acc = tscratch
    pM, ph, pa, pr, pwork, pL, pjac, pp, prhs, pddq = pscratch
    n = q_rec.shape[1]
    ticks = q_rec.shape[0]
    for i in range(start, stop):
        for j in range(n):
            q_rec[i, j] = y[j]
            dq_rec[i, j] = y[n + j]
        control_tick(i, dt, kind, model, tool_body, tool_point, kp, kd, ki, limit, q_prog, dq_prog, ddq_prog,
                     jac_pinv, target, normal, binormal, resolution, encoder_noise, velocity_noise, seam_noise,
                     every, lag, alpha, gain, rate_limit, y[:n], y[n:2 * n], state, deviation, q_meas, dq_meas,
                     q_ref, dq_ref, command, ideal, saturated, correction, M, h, a, r, work, L, jac, p, acc)
        for k in range(3):
            tool[i, k] = p[k]
        for j in range(n):
            if tau[j] <= 0.0:
                y[2 * n + j] = command[i, j]
            u_rec[i, j] = y[2 * n + j]
        if i == ticks - 1:
            break
        if not rk4_period(chain, viscous, coulomb, smoothing, tau, command[i], force[i], force_body, force_point, y,
                          dt, substeps, stages, pM, ph, pa, pr, pwork, pL, pjac, pp, prhs, pddq):
            ok[0] = False
            return i
    return stop


def _tick_python(i, inp: LoopInputs, y, state, rec: Records, scratch) -> None:
    n = inp.n
    control_tick(i, inp.dt, *inp.tick, y[:n], y[n:2 * n], state, rec.deviation, rec.q_meas, rec.dq_meas,
                 rec.q_ref, rec.dq_ref, rec.command, rec.ideal, rec.saturated, rec.correction, *scratch)
    rec.q[i] = y[:n]
    rec.dq[i] = y[n:2 * n]
    rec.tool[i] = scratch[7]


def run_rk4(inp: LoopInputs, ticks: int, substeps: int) -> tuple[Records, int]:
    """serialdyn's plant by fixed-step RK4; returns the records and the ticks completed."""
    rec = Records.empty(ticks, inp.n)
    y = inp.y0.copy()
    pscratch = Scratch(inp.n)
    state, tscratch = _state(inp.n), _tick_scratch(inp.n)
    done = 0
    with bar(ticks, "closed loop", unit="tick") as progress:
        while done < ticks:
            stop = min(done + TICK_CHUNK, ticks)
            reached = int(_run_rk4(done, stop, inp.dt, inp.tick, inp.plant, inp.force, inp.force_body,
                                   inp.force_point, y, substeps, state, rec.q, rec.dq, rec.applied, rec.deviation,
                                   rec.q_meas, rec.dq_meas, rec.q_ref, rec.dq_ref, rec.command, rec.ideal,
                                   rec.saturated, rec.correction, rec.tool, rec.ok, tscratch, pscratch.arrays,
                                   pscratch.stages))
            progress.update(reached - done)
            if reached < stop:
                return rec, reached
            done = stop
    return rec, ticks


def run_solve_ivp(inp: LoopInputs, ticks: int, method: str, rtol: float, atol: float) -> tuple[Records, int]:
    """serialdyn's plant by ``scipy.integrate.solve_ivp(method, rtol, atol)`` in each period."""
    from scipy.integrate import solve_ivp

    n = inp.n
    rec = Records.empty(ticks, n)
    y = inp.y0.copy()
    state = _state(n)
    scratch = _tick_scratch(n)
    ps = Scratch(n).arrays
    chain, viscous, coulomb, smoothing, tau = inp.plant
    singular = []
    jscratch = Scratch.jacobian(n)

    with bar(ticks, "closed loop", unit="tick") as progress:
        for i in range(ticks):
            progress.update()
            _tick_python(i, inp, y, state, rec, scratch)
            y[2 * n:] = np.where(tau > 0, y[2 * n:], rec.command[i])
            rec.applied[i] = y[2 * n:]
            if i == ticks - 1:
                break
            command, force = rec.command[i], inp.force[i]
            u0 = y[2 * n:].copy()
            t0 = i * inp.dt

            def rhs(t, yy, command=command, force=force, u0=u0, t0=t0):
                dy = np.empty_like(yy)
                if not plant_rhs(chain, viscous, coulomb, smoothing, tau, command, u0, t - t0, force,
                                 inp.force_body, inp.force_point, yy, dy, *ps):
                    singular.append(t)
                return dy

            options = {}
            if method in IMPLICIT:
                def jacobian(t, yy, rhs=rhs, force=force):
                    return plant_jacobian(inp.plant, force, inp.force_body, inp.force_point, yy,
                                          rhs(t, yy)[n:], jscratch)

                options["jac"] = jacobian
            sol = solve_ivp(rhs, (t0, t0 + inp.dt), y[:2 * n], method=method, rtol=rtol, atol=atol, **options)
            if not sol.success or singular:
                rec.ok[0] = False
                return rec, i
            y[:2 * n] = sol.y[:, -1]
            actuator_force(tau, command, u0, inp.dt, y[2 * n:])
    return rec, ticks


class MujocoPlant:
    """MuJoCo stepping the true robot: ``substeps`` RK4 steps of ``dt / substeps`` per control period.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.control.loop import MujocoPlant
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> plant = MujocoPlant(ttr_robot(), dt=0.001, substeps=1)
    >>> plant.reset(np.zeros(3), np.zeros(3))
    >>> plant.step(np.array([7.5, 0.0, 0.0]))  # f10 = 7.5 N for 1 ms on the 7.5 kg of the three bodies
    >>> round(float(plant.data.qvel[0]), 6)  # m/s: the arm swings back, 7.5 N on an effective 6.375 kg
    0.001176
    """

    def __init__(self, robot, dt: float, substeps: int):
        import mujoco

        from serialdyn.oracles import mjcf

        self._mj = mujoco
        self.model = mujoco.MjModel.from_xml_string(mjcf(robot))
        self.model.opt.timestep = dt / substeps
        self.model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
        self.data = mujoco.MjData(self.model)
        self.substeps = substeps

    def reset(self, q: np.ndarray, dq: np.ndarray) -> None:
        self._mj.mj_resetData(self.model, self.data)
        self.data.qpos[:] = q
        self.data.qvel[:] = dq

    def step(self, u: np.ndarray) -> None:
        self.data.qfrc_applied[:] = u
        for _ in range(self.substeps):
            self._mj.mj_step(self.model, self.data)


def run_mujoco(inp: LoopInputs, ticks: int, plant: MujocoPlant) -> tuple[Records, int]:
    """The same ticks with MuJoCo as the plant (ideal actuators, no friction, no tool force)."""
    n = inp.n
    rec = Records.empty(ticks, n)
    state = _state(n)
    scratch = _tick_scratch(n)
    plant.reset(inp.y0[:n], inp.y0[n:2 * n])
    y = np.zeros(3 * n)
    data = plant.data
    with bar(ticks, "closed loop (MuJoCo)", unit="tick") as progress:
        for i in range(ticks):
            progress.update()
            y[:n] = data.qpos
            y[n:2 * n] = data.qvel
            _tick_python(i, inp, y, state, rec, scratch)
            rec.applied[i] = rec.command[i]
            if i < ticks - 1:
                plant.step(rec.command[i])
    return rec, ticks

