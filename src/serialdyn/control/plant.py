"""The plant: the "true" robot, which may differ from the controller's model, and its actuators.

The true robot moves by

.. math::
    M_t(q)\\,\\ddot q + h_t(q, \\dot q) + b\\,\\dot q + F_c \\tanh(\\dot q / v_c) = u + J_F(q)^T F,

where ``M_t``, ``h_t`` are those of the model with masses, inertias and centres of mass off by
given fractions and a payload at the tool (:func:`true_robot`); ``b`` and ``F_c`` are viscous and
Coulomb joint friction (the Coulomb step smoothed over ``v_c`` so that the integrator sees a
continuous right-hand side); ``F`` is a force at the tool point (wire-feed drag, cable) and ``J_F``
its positional Jacobian in T0. The actuator force ``u`` follows the saturated command ``u_c``
through a first-order lag, ``tau du/dt = u_c - u`` (``tau = 0``: an ideal actuator, ``u = u_c``).

With the command held over a control period (zero-order hold) the lag has the exact solution
``u(s) = u_c + (u_0 - u_c) exp(-s / tau)`` (:func:`actuator_force`), so only ``[q, dq]`` is
integrated: by a fixed-step classical Runge-Kutta scheme (:func:`rk4_period`, compiled) or by
SciPy's ``solve_ivp`` with any of its methods and tolerances.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from serialdyn.dynamics.kernel import (
    cholesky_solve,
    inverse_dynamics_one,
    jit,
    joints,
    mass_and_bias,
    point_and_jacobian,
)
from serialdyn.model import Body, Robot, inertia_about_origin

COULOMB_SMOOTHING = 1e-4
"""``v_c``: joint rate (m/s or rad/s) over which the Coulomb friction force reaches 76 % of its
value (``tanh 1``); well below the rates of a weld, well above the integrator's noise."""


def _per_joint(value, n: int, what: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{what}: expected one number or {n} (one per joint), got {arr.tolist()}")
    if not np.all(np.isfinite(arr) | (arr == np.inf)) or np.any(arr < 0):
        raise ValueError(f"{what}: expected numbers >= 0, got {arr.tolist()}")
    arr.flags.writeable = False
    return arr


@dataclass(frozen=True)
class Mismatch:
    """How far the true robot is from the controller's model, as fractions (0.1 = 10 % more).

    Attributes
    ----------
    mass, inertia, com : float
        Every body's mass, inertia about its centre of mass and centre-of-mass position (in its
        frame) are multiplied by ``1 + fraction``.

    Examples
    --------
    >>> from serialdyn.control import Mismatch, true_robot
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> heavy = true_robot(ttr_robot(), Mismatch(mass=0.1))  # 10 % heavier than the model
    >>> [round(b.mass, 6) for b in heavy.bodies]
    [3.85, 2.75, 1.65]
    """

    mass: float = 0.0
    inertia: float = 0.0
    com: float = 0.0

    def __post_init__(self) -> None:
        for name in ("mass", "inertia", "com"):
            v = getattr(self, name)
            if not math.isfinite(v) or v <= -1.0:
                raise ValueError(f"mismatch {name}: expected a fraction > -1, got {v!r}")


@dataclass(frozen=True)
class Payload:
    """A point mass carried at the tool (torch, wire feeder): ``mass`` kg at ``position`` (m) in the
    frame of body ``body`` (0-based).

    Examples
    --------
    >>> from serialdyn.control import Payload, true_robot
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> robot = ttr_robot()
    >>> torch = Payload(0.5, body=2, position=robot.point("G").position)  # 0.5 kg at the electrode tip
    >>> arm = true_robot(robot, payload=torch).bodies[2]
    >>> arm.mass, arm.com.round(6).tolist()  # kg, m: the centre of mass moves towards G
    (2.0, [0.0, -0.09375, 0.0])
    """

    mass: float = 0.0
    body: int = -1
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))


@dataclass(frozen=True)
class Actuators:
    """Joint actuators: force or torque limit (N or N m, ``inf``: none) and first-order time
    constant (s, 0: ideal), shapes (n,). ``assumption`` says where the values come from.

    Examples
    --------
    >>> from serialdyn.control import Actuators
    >>> ideal = Actuators.ideal(3)
    >>> ideal.limit.tolist(), ideal.time_constant.tolist(), ideal.assumption
    ([inf, inf, inf], [0.0, 0.0, 0.0], 'ideal: no limit, no lag')
    >>> Actuators([80.0, 200.0, 0.5], 0.001).checked(3).time_constant.tolist()  # one number for every joint
    [0.001, 0.001, 0.001]
    """

    limit: np.ndarray
    time_constant: np.ndarray
    assumption: str = ""

    @classmethod
    def ideal(cls, n: int) -> Actuators:
        return cls(np.full(n, np.inf), np.zeros(n), "ideal: no limit, no lag")

    def checked(self, n: int) -> Actuators:
        lim = _per_joint(self.limit, n, "actuator limit")
        if np.any(lim <= 0):
            raise ValueError(f"actuator limit: expected values > 0, got {lim.tolist()}")
        return Actuators(lim, _per_joint(self.time_constant, n, "actuator time_constant"), self.assumption)


@dataclass(frozen=True)
class Friction:
    """Viscous (N s/m or N m s/rad) and Coulomb (N or N m) joint friction, shapes (n,).

    Examples
    --------
    >>> from serialdyn.control import Friction
    >>> friction = Friction(viscous=[2.0, 2.0, 0.01], coulomb=0.5).checked(3)
    >>> friction.coulomb.tolist(), friction.any, Friction.none(3).any
    ([0.5, 0.5, 0.5], True, False)
    """

    viscous: np.ndarray
    coulomb: np.ndarray

    @classmethod
    def none(cls, n: int) -> Friction:
        return cls(np.zeros(n), np.zeros(n))

    def checked(self, n: int) -> Friction:
        return Friction(_per_joint(self.viscous, n, "friction viscous"),
                        _per_joint(self.coulomb, n, "friction coulomb"))

    @property
    def any(self) -> bool:
        return bool(np.any(self.viscous) or np.any(self.coulomb))


def true_robot(model: Robot, mismatch: Mismatch = Mismatch(), payload: Payload = Payload()) -> Robot:
    """The robot the plant integrates: ``model`` with its inertial parameters scaled by
    ``1 + mismatch`` and the payload added to its body as a point mass (parallel axes). The
    geometry (joints, placements, points) is the model's.

    Examples
    --------
    >>> from serialdyn.control import Mismatch, true_robot
    >>> from serialdyn.robots.ttr import ttr_robot
    >>> arm = true_robot(ttr_robot(), Mismatch(inertia=0.2, com=0.1)).bodies[2]
    >>> arm.com.round(6).tolist(), round(float(arm.inertia_com[0, 0]), 6)  # m, kg m^2
    ([0.0, -0.0825, 0.0], 0.003375)
    """
    bodies = []
    for k, b in enumerate(model.bodies):
        m = b.mass * (1.0 + mismatch.mass)
        com = b.com * (1.0 + mismatch.com)
        inertia = inertia_about_origin(m, com, b.inertia_com * (1.0 + mismatch.inertia))
        if payload.mass and k == payload.body % model.n:
            p = np.asarray(payload.position, dtype=float)
            com = (m * com + payload.mass * p) / (m + payload.mass)
            inertia = inertia + inertia_about_origin(payload.mass, p, np.zeros((3, 3)))
            m += payload.mass
        bodies.append(Body(b.name, b.joint, b.rotation, b.offset, m, com, inertia, b.joint_name,
                           b.q_min, b.q_max, b.dq_max, b.effort_max))
    return dataclasses.replace(model, bodies=tuple(bodies))


@jit
def actuator_force(tau, command, u0, s, u):
    """The actuators' forces ``u`` (n,) a time ``s`` into a period that started at ``u0`` under the
    held ``command``: the first-order lag solved exactly, ``c + (u0 - c) exp(-s / tau)``."""
    for j in range(u.shape[0]):
        u[j] = command[j] + (u0[j] - command[j]) * math.exp(-s / tau[j]) if tau[j] > 0.0 else command[j]


@jit
def plant_rhs(chain, viscous, coulomb, smoothing, tau, command, u0, s, force, force_body, force_point, y, dy,
              M, h, a, r, work, L, jac, p, rhs, ddq):
    """``dy = f(y)`` for ``y = [q, dq]`` (2n,) a time ``s`` into a period started with actuator forces
    ``u0`` under the held command (n,) and tool force (3,) in T0; the other arguments are scratch.
    Returns False if M is singular."""
    n = joints(chain)
    q = y[:n]
    dq = y[n:2 * n]
    if force[0] != 0.0 or force[1] != 0.0 or force[2] != 0.0:
        point_and_jacobian(chain, q, force_body, force_point, p, jac, a, r, work)
        for j in range(n):
            rhs[j] = jac[0, j] * force[0] + jac[1, j] * force[1] + jac[2, j] * force[2]
    else:
        for j in range(n):
            rhs[j] = 0.0
    mass_and_bias(chain, q, dq, M, h, a, r, work)
    actuator_force(tau, command, u0, s, ddq)
    for j in range(n):
        rhs[j] += ddq[j] - h[j] - viscous[j] * dq[j]
        if coulomb[j] != 0.0:
            rhs[j] -= coulomb[j] * math.tanh(dq[j] / smoothing)
    ok = cholesky_solve(M, rhs, ddq, L)
    for j in range(n):
        dy[j] = dq[j]
        dy[n + j] = ddq[j]
    return ok


@jit
def _residual(chain, viscous, coulomb, smoothing, force, force_body, force_point, q, dq, ddq, out, a, r, work, jac,
              p):
    """``out = M(q) ddq + h(q, dq) + b dq + F_c tanh(dq / v_c) - J_F(q)^T F`` (n,): the plant's
    equation of motion less the actuator force, zero along its solutions."""
    n = q.shape[0]
    inverse_dynamics_one(chain, q, dq, ddq, out, a, r, work)
    for j in range(n):
        out[j] += viscous[j] * dq[j]
        if coulomb[j] != 0.0:
            out[j] += coulomb[j] * math.tanh(dq[j] / smoothing)
    if force[0] != 0.0 or force[1] != 0.0 or force[2] != 0.0:
        point_and_jacobian(chain, q, force_body, force_point, p, jac, a, r, work)
        for j in range(n):
            out[j] -= jac[0, j] * force[0] + jac[1, j] * force[1] + jac[2, j] * force[2]


JACOBIAN_STEP = 1.5e-8
"""Relative step of the forward differences of :func:`residual_derivatives`: about the square
root of the double's precision, the step that balances truncation and rounding."""


@jit
def residual_derivatives(chain, viscous, coulomb, smoothing, force, force_body, force_point, y, ddq, R, M, h, a, r,
                         work, jac, p, base, moved, x):
    """``R = d residual / d [q, dq]`` (n, 2n) at the state ``y = [q, dq]`` and its acceleration
    ``ddq`` by forward differences of :func:`_residual`, one recursion per column (O(n^2) in
    all), and the mass matrix ``M`` (n, n) there; the other arguments are scratch (``x`` (2n,))."""
    n = ddq.shape[0]
    for j in range(2 * n):
        x[j] = y[j]
    _residual(chain, viscous, coulomb, smoothing, force, force_body, force_point, x[:n], x[n:], ddq, base, a, r,
              work, jac, p)
    for c in range(2 * n):
        step = JACOBIAN_STEP * max(1.0, abs(y[c]))
        x[c] = y[c] + step
        _residual(chain, viscous, coulomb, smoothing, force, force_body, force_point, x[:n], x[n:], ddq, moved, a,
                  r, work, jac, p)
        x[c] = y[c]
        for i in range(n):
            R[i, c] = (moved[i] - base[i]) / step
    mass_and_bias(chain, y[:n], y[n:], M, h, a, r, work)


def plant_jacobian(plant: tuple, force: np.ndarray, force_body: int, force_point: np.ndarray, y: np.ndarray,
                   ddq: np.ndarray, scratch: tuple) -> np.ndarray:
    """``d [dq, ddq] / d [q, dq]`` (2n, 2n) of :func:`plant_rhs` at ``y = [q, dq]`` (2n,) whose
    acceleration is ``ddq`` (n,): ``[[0, E], -M^-1 dr/d[q, dq]]`` with ``r`` the equation of motion
    less the actuator force (which does not depend on the state). One recursion per column and one
    solve with the mass matrix: O(n^3), where differencing ``plant_rhs`` costs 2n Cholesky factors,
    O(n^4). For the implicit ``solve_ivp`` methods (Radau, BDF, LSODA); ``scratch`` is
    :meth:`Scratch.jacobian`'s."""
    chain, viscous, coulomb, smoothing, _ = plant
    n = ddq.shape[0]
    R, M, h, a, r, work, jac, p, base, moved, x = scratch
    residual_derivatives(chain, viscous, coulomb, smoothing, force, force_body, force_point, y, ddq, R, M, h, a, r,
                         work, jac, p, base, moved, x)
    out = np.zeros((2 * n, 2 * n))
    out[:n, n:] = np.eye(n)
    out[n:] = -np.linalg.solve(M, R)
    return out


class Scratch:
    """Work arrays for :func:`plant_rhs` and :func:`rk4_period` for an n-joint chain.

    Examples
    --------
    >>> from serialdyn.control.plant import Scratch
    >>> scratch = Scratch(3)
    >>> len(scratch.arrays), scratch.arrays[0].shape, scratch.stages.shape  # M (n, n) first; 6 RK4 stages of [q, dq]
    (10, (3, 3), (6, 6))
    """

    def __init__(self, n: int):
        self.arrays = (np.zeros((n, n)), np.zeros(n), np.zeros((n, 3, 3)), np.zeros((n, 3)), np.zeros((n, 12)),
                       np.zeros((n, n)), np.zeros((3, n)), np.zeros(3), np.zeros(n), np.zeros(n))
        self.stages = np.zeros((6, 2 * n))

    @staticmethod
    def jacobian(n: int) -> tuple:
        """Work arrays of :func:`plant_jacobian`."""
        return (np.zeros((n, 2 * n)), np.zeros((n, n)), np.zeros(n), np.zeros((n, 3, 3)), np.zeros((n, 3)),
                np.zeros((n, 12)), np.zeros((3, n)), np.zeros(3), np.zeros(n), np.zeros(n), np.zeros(2 * n))


@jit
def rk4_period(chain, viscous, coulomb, smoothing, tau, command, force, force_body, force_point, y, dt, substeps,
               stages, M, h, a, r, work, L, jac, p, rhs, ddq):
    """Advance ``y = [q, dq, u]`` (3n,) in place over one control period ``dt`` by ``substeps``
    classical Runge-Kutta steps (fourth order) with the command held; the actuators' lag is solved
    exactly. Returns False if M became singular."""
    k1, k2, k3, k4, tmp, u0 = stages[0], stages[1], stages[2], stages[3], stages[4], stages[5]
    n = command.shape[0]
    m = 2 * n
    for j in range(n):
        u0[j] = y[m + j]
    step = dt / substeps
    ok = True
    for i in range(substeps):
        s = i * step
        ok &= plant_rhs(chain, viscous, coulomb, smoothing, tau, command, u0, s, force, force_body, force_point,
                        y[:m], k1, M, h, a, r, work, L, jac, p, rhs, ddq)
        for j in range(m):
            tmp[j] = y[j] + 0.5 * step * k1[j]
        ok &= plant_rhs(chain, viscous, coulomb, smoothing, tau, command, u0, s + 0.5 * step, force, force_body,
                        force_point, tmp, k2, M, h, a, r, work, L, jac, p, rhs, ddq)
        for j in range(m):
            tmp[j] = y[j] + 0.5 * step * k2[j]
        ok &= plant_rhs(chain, viscous, coulomb, smoothing, tau, command, u0, s + 0.5 * step, force, force_body,
                        force_point, tmp, k3, M, h, a, r, work, L, jac, p, rhs, ddq)
        for j in range(m):
            tmp[j] = y[j] + step * k3[j]
        ok &= plant_rhs(chain, viscous, coulomb, smoothing, tau, command, u0, s + step, force, force_body,
                        force_point, tmp, k4, M, h, a, r, work, L, jac, p, rhs, ddq)
        for j in range(m):
            y[j] += step / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
    actuator_force(tau, command, u0, dt, ddq)
    for j in range(n):
        y[m + j] = ddq[j]
    return ok
