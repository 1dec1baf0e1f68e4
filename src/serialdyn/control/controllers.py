"""Controllers at a fixed control rate with zero-order hold, and the seam-correction loop.

With ``e = q_ref - q_m`` and ``de = dq_ref - dq_m`` (reference minus measured):

- **computed torque**: ``u = M^(q_m) (ddq_ref + K_d de + K_p e) + h^(q_m, dq_m)`` with the model's
  ``M^`` and ``h^`` (the inverse model of eq. 20-21) and ``K_p = wn^2``, ``K_d = 2 zeta wn``. With an
  exact model the joint errors obey ``de' + 2 zeta wn de + wn^2 e = 0``;
- **PD + gravity compensation**: ``u = K_p e + K_d de + g^(q_m)``, with ``K_p = m_j wn^2`` and
  ``K_d = 2 zeta wn m_j``, ``m_j`` the diagonal of ``M^`` at the first reference sample;
- **independent-joint PID**: ``u = K_p e + K_i int(e) + K_d de``, gains that place the poles of a
  joint of inertia ``m_j`` at ``(s + wi)(s^2 + 2 zeta wn s + wn^2)``, ``wi = wn / INTEGRAL_RATIO``:
  ``K_d = m_j (2 zeta wn + wi)``, ``K_p = m_j (wn^2 + 2 zeta wn wi)``, ``K_i = m_j wn^2 wi``; the
  integral stops while its joint saturates (anti-windup).

The commands are clipped to the actuators' limits. The "ideal" (feed-forward) force of each tick
is the model's inverse dynamics of the corrected reference, ``ID^(q_ref, dq_ref, ddq_ref)``.

**Seam correction** (the paper's "corrections made in the joints when the trajectory slips"):
the filtered seam-sensor offset ``d = d_n n + d_b b`` (m, T0) drives a Cartesian correction of
the programmed tool path, ``dc/dt = -d / tau_c`` with ``|dc/dt|`` limited to ``rate_limit``,
mapped to the joints through the pseudo-inverse of the tracked point's Jacobian along the
reference: ``q_ref = q_prog + J^+ c``, ``dq_ref = dq_prog + J^+ dc/dt``. For a seam that steps
by ``A``, the tool's offset decays as ``A exp(-t / tau_c)`` once the joint loop has settled
(sensor latency and filter add a lag of about ``latency + filter``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from serialdyn.dynamics.kernel import inverse_dynamics_one, jit, point_and_jacobian

INTEGRAL_RATIO = 4.0
"""PID: the integral pole ``wi`` is ``wn`` divided by this, slow enough to leave the PD's
second-order response in front."""


class ControllerKind(StrEnum):
    """The joint controllers (see the module's description for their laws and gains).

    Examples
    --------
    >>> from serialdyn.control import ControllerKind
    >>> [k.value for k in ControllerKind], ControllerKind("pid").code
    (['computed-torque', 'pd-gravity', 'pid'], 2)
    """

    COMPUTED_TORQUE = "computed-torque"
    PD_GRAVITY = "pd-gravity"
    PID = "pid"

    @property
    def code(self) -> int:
        return list(ControllerKind).index(self)


@dataclass(frozen=True)
class Controller:
    """A joint controller.

    Attributes
    ----------
    kind : ControllerKind
    rate : float
        Control rate, Hz (ticks per second, zero-order hold between ticks).
    wn : float
        Designed natural frequency of the joint-error response, rad/s.
    zeta : float
        Designed damping ratio.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.control import Controller
    >>> ct = Controller("computed-torque", rate=1000.0, wn=60.0, zeta=1.0)
    >>> [g.tolist() for g in ct.gains(np.array([7.5, 4.0, 0.01125]))]  # K_p 1/s^2, K_d 1/s, K_i
    [[3600.0, 3600.0, 3600.0], [120.0, 120.0, 120.0], [0.0, 0.0, 0.0]]
    >>> kp, kd, ki = Controller("pid", wn=60.0).gains(np.array([4.0]))  # a 4 kg slide: N/m, N s/m, N/(m s)
    >>> float(kp[0]), float(kd[0]), float(ki[0])
    (21600.0, 540.0, 216000.0)
    """

    kind: ControllerKind = ControllerKind.COMPUTED_TORQUE
    rate: float = 1000.0
    wn: float = 60.0
    zeta: float = 1.0

    def __post_init__(self) -> None:
        try:
            object.__setattr__(self, "kind", ControllerKind(self.kind))
        except ValueError:
            raise ValueError(f"controller {self.kind!r}: expected one of "
                             f"{', '.join(k.value for k in ControllerKind)}") from None
        for name in ("rate", "wn"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"controller {name}: expected a number > 0, got {v!r}")
        if not (math.isfinite(self.zeta) and self.zeta >= 0):
            raise ValueError(f"controller zeta: expected a number >= 0, got {self.zeta!r}")

    @property
    def period(self) -> float:
        return 1.0 / self.rate

    def gains(self, mass_diagonal: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(K_p, K_d, K_i)``, shapes (n,): in 1/s^2 and 1/s for computed torque, in force units
        per m or rad (and per m s or rad s) for the others; ``mass_diagonal`` (n,) is ``M^_jj``."""
        return _gains(self.kind, self.wn, self.zeta, np.asarray(mass_diagonal, dtype=float))

    def sampled_radius(self, wn: float | None = None) -> float:
        """Spectral radius of one joint's error dynamics as sampled: a unit inertia driven by the
        law's gains at ``wn`` (default the designed one) through a zero-order hold of one period
        ``T``, the integral summed once per tick,

        .. math::
            e_{k+1} = e_k + T \\dot e_k - \\tfrac{T^2}{2} a_k, \\quad
            \\dot e_{k+1} = \\dot e_k - T a_k, \\quad a_k = K_p e_k + K_d \\dot e_k + K_i z_k,
            \\quad z_{k+1} = z_k + T e_k.

        Exact for computed torque with an exact model; for the other laws, the joint alone at the
        inertia its gains were scaled by. Below 1 the errors decay by that factor per tick (at
        best); above 1 they grow by it: the continuous design does not survive the sampling.

        Examples
        --------
        >>> from serialdyn.control import Controller
        >>> round(Controller(wn=60.0).sampled_radius(), 4)  # wn T = 0.06: exp(-wn T) = 0.9418 continuous
        0.9495
        >>> round(Controller(wn=2000.0).sampled_radius(), 3)  # wn T = 2: errors grow 4.2-fold per tick
        4.236
        """
        return float(_radii(self, np.array([self.wn if wn is None else wn]))[0])

    def largest_stable_wn(self) -> float:
        """The largest natural frequency, rad/s, below which :meth:`sampled_radius` stays under 1 at
        this rate and damping (first crossing of 1 on a grid of 1/1000 of the rate; 0 when none is).

        Examples
        --------
        >>> from serialdyn.control import Controller
        >>> Controller(rate=1000.0, zeta=1.0).largest_stable_wn()  # rad/s: wn T = 1 with critical damping
        1000.0
        """
        wn = np.arange(1, STABILITY_GRID + 1) * (self.rate / 1000.0)
        unstable = np.flatnonzero(_radii(self, wn) >= 1.0 + UNSTABLE_MARGIN)
        return float(wn[unstable[0] - 1]) if unstable.size and unstable[0] > 0 else (
            0.0 if unstable.size else math.inf)


def _gains(kind: ControllerKind, wn, z: float, m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The laws of the module's description, for the inertias ``m`` and natural frequencies ``wn``
    (one, or one per entry of ``m``)."""
    wn = np.broadcast_to(np.asarray(wn, dtype=float), m.shape)
    if kind is ControllerKind.COMPUTED_TORQUE:
        return wn**2, 2 * z * wn, np.zeros(m.shape)
    if kind is ControllerKind.PD_GRAVITY:
        return m * wn**2, m * 2 * z * wn, np.zeros(m.shape)
    wi = wn / INTEGRAL_RATIO
    return m * (wn**2 + 2 * z * wn * wi), m * (2 * z * wn + wi), m * wn**2 * wi


UNSTABLE_MARGIN = 1e-9
"""A sampled radius above 1 by more than this counts as unstable (an undamped design sits at 1)."""

STABILITY_GRID = 20_000
"""Grid points of :meth:`Controller.largest_stable_wn`, in steps of 1/1000 of the rate: up to wn T = 20."""


def _radii(ctrl: Controller, wn: np.ndarray) -> np.ndarray:
    """:meth:`Controller.sampled_radius` at each of the natural frequencies ``wn`` (k,)."""
    t = ctrl.period
    kp, kd, ki = _gains(ctrl.kind, wn, ctrl.zeta, np.ones(wn.shape))
    half = 0.5 * t * t
    a = np.zeros((wn.size, 3, 3))
    a[:, 0, 0] = 1.0
    a[:, 0, 1] = t
    a[:, 1, :] = np.stack([-half * ki, 1.0 - half * kp, t - half * kd], axis=1)
    a[:, 2, :] = np.stack([-t * ki, -t * kp, 1.0 - t * kd], axis=1)
    if ctrl.kind is not ControllerKind.PID:
        a = a[:, 1:, 1:]
    return np.abs(np.linalg.eigvals(a)).max(axis=1)


@dataclass(frozen=True)
class SeamCorrection:
    """The seam-correction loop: ``time_constant`` tau_c (s; 0 switches the loop off) and
    ``rate_limit`` (m/s) on the correction's rate.

    Examples
    --------
    >>> from serialdyn.control import SeamCorrection
    >>> SeamCorrection().on, SeamCorrection(time_constant=0.0).on  # 0 s switches the loop off
    (True, False)
    """

    time_constant: float = 0.1
    rate_limit: float = 0.05

    def __post_init__(self) -> None:
        if not (math.isfinite(self.time_constant) and self.time_constant >= 0):
            raise ValueError(f"correction time_constant: expected a number of s >= 0, got {self.time_constant!r}")
        if not (self.rate_limit > 0):
            raise ValueError(f"correction rate_limit: expected a number of m/s > 0, got {self.rate_limit!r}")

    @property
    def on(self) -> bool:
        return self.time_constant > 0


# Layout of the controller's state vector: filtered seam offset (2), correction c (3), its rate (3),
# then the PID integrals (n).
STATE_FILTER, STATE_C, STATE_DC, STATE_INT = 0, 2, 5, 8



@jit
def control_tick(i, dt, kind, model, tool_body, tool_point, kp, kd, ki, limit,
                 q_prog, dq_prog, ddq_prog, jac_pinv, target, normal, binormal,
                 resolution, encoder_noise, velocity_noise, seam_noise, every, lag, alpha, correction_gain, rate_limit,
                 q, dq, state, deviation, q_meas, dq_meas, q_ref, dq_ref, command, ideal, saturated, correction,
                 M, h, a, r, work, L, jac, p, acc):
    """One control tick ``i``: sense, correct the reference, command. Reads the true state ``q``,
    ``dq`` (n,); writes row ``i`` of the records (``deviation`` (N, 2), ``q_meas``, ``dq_meas``,
    ``q_ref``, ``dq_ref``, ``command``, ``ideal`` (N, n), ``saturated`` (N, n), ``correction`` (N, 3))
    and updates the controller ``state``; the last arguments are scratch."""
    n = q.shape[0]
    # The tool's offset from the real seam, which the seam sensor sees.
    point_and_jacobian(model, q, tool_body, tool_point, p, jac, a, r, work)
    dn = 0.0
    db = 0.0
    for k in range(3):
        dn += (p[k] - target[i, k]) * normal[i, k]
        db += (p[k] - target[i, k]) * binormal[i, k]
    deviation[i, 0] = dn
    deviation[i, 1] = db
    for j in range(n):
        qj = q[j]
        if resolution[j] > 0.0:
            qj = resolution[j] * math.floor(qj / resolution[j] + 0.5)
        q_meas[i, j] = qj + encoder_noise[i, j]
        dq_meas[i, j] = dq[j] + velocity_noise[i, j]
    if i % every == 0:
        seen = i - lag if i >= lag else 0
        for k in range(2):
            state[STATE_FILTER + k] += alpha * (deviation[seen, k] + seam_noise[i, k] - state[STATE_FILTER + k])
    # Seam correction: integrate -d / tau_c, rate-limited.
    speed = 0.0
    for k in range(3):
        v = -correction_gain * (state[STATE_FILTER] * normal[i, k] + state[STATE_FILTER + 1] * binormal[i, k])
        state[STATE_DC + k] = v
        speed += v * v
    speed = math.sqrt(speed)
    if speed > rate_limit:
        for k in range(3):
            state[STATE_DC + k] *= rate_limit / speed
    for k in range(3):
        state[STATE_C + k] += state[STATE_DC + k] * dt
        correction[i, k] = state[STATE_C + k]
    for j in range(n):
        s0 = 0.0
        s1 = 0.0
        for k in range(3):
            s0 += jac_pinv[i, j, k] * state[STATE_C + k]
            s1 += jac_pinv[i, j, k] * state[STATE_DC + k]
        q_ref[i, j] = q_prog[i, j] + s0
        dq_ref[i, j] = dq_prog[i, j] + s1
    # The ideal force: the model's inverse dynamics of the corrected reference.
    inverse_dynamics_one(model, q_ref[i], dq_ref[i], ddq_prog[i], ideal[i], a, r, work)
    qm = q_meas[i]
    dqm = dq_meas[i]
    if kind == 0:
        # M^(q_m) a + h^(q_m, dq_m) is the model's inverse dynamics at (q_m, dq_m, a): one recursion.
        for j in range(n):
            acc[j] = ddq_prog[i, j] + kd[j] * (dq_ref[i, j] - dqm[j]) + kp[j] * (q_ref[i, j] - qm[j])
        inverse_dynamics_one(model, qm, dqm, acc, command[i], a, r, work)
    else:
        if kind == 1:
            for j in range(n):
                acc[j] = 0.0
            inverse_dynamics_one(model, qm, acc, acc, h, a, r, work)
        for j in range(n):
            e = q_ref[i, j] - qm[j]
            u = kp[j] * e + kd[j] * (dq_ref[i, j] - dqm[j])
            if kind == 1:
                u += h[j]
            else:
                if i == 0 or not saturated[i - 1, j]:
                    state[STATE_INT + j] += e * dt
                u += ki[j] * state[STATE_INT + j]
            command[i, j] = u
    for j in range(n):
        u = command[i, j]
        if u > limit[j]:
            command[i, j] = limit[j]
            saturated[i, j] = True
        elif u < -limit[j]:
            command[i, j] = -limit[j]
            saturated[i, j] = True
        else:
            saturated[i, j] = False
