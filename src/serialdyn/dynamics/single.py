"""Dynamics at given joint states: one state ``(n,)`` or a batch ``(N, n)``, as a controller calls it.

These are the calls for one control tick, in the manner of ``pinocchio.rnea(model, data, q, v, a)``,
without a :class:`~serialdyn.motion.Motion` and its time axis:

- :func:`inverse_dynamics_at` ``Q = ID(q, dq, ddq)``, eq. (20)-(21) of the seed paper;
- :func:`mass_matrix_at` ``M(q)`` and :func:`bias_forces_at` ``h(q, dq) = ID(q, dq, 0)``;
- :func:`forward_dynamics_at` ``ddq = M^-1 (Q - h)``;
- :func:`tip_pose` the tip's frame in T0 and :func:`jacobian` a point's geometric Jacobian in T0.

A state of shape ``(n,)`` gives a result without the sample axis (``Q`` of shape ``(n,)``, ``M``
``(n, n)``); a batch ``(N, n)`` gives ``(N, n)``, ``(N, n, n)``: the leading axis is the batch's.

The recursion is the one of :mod:`serialdyn.kinematics` and :mod:`serialdyn.dynamics.virtual_powers`
(eq. 3-14 forward, eq. 21 wrenches, eq. 20 projected from the last body inwards), written on
scalars. With numba installed (the ``jit`` extra) it runs compiled, so one call costs about what
``pinocchio.rnea`` costs from Python (``benchmarks/single_state.py``); without numba it runs
through the vectorised NumPy recursion, with the same results to rounding.
"""

from __future__ import annotations

import math
import weakref

import numpy as np

from serialdyn.model import BodyPoint, JointType, Robot, find_point

_FLOAT = np.dtype(float)
_ARRAY = np.ndarray

_STRIDE = 26
"""Floats per body in the packed model: joint kind, a_k (9), p_k (3), mass, com (3), J^_k (9)."""


def _pack(robot: Robot) -> np.ndarray:
    """The robot's constants as one flat array: gravity (3), then :data:`_STRIDE` floats per body."""
    out = np.empty(3 + _STRIDE * robot.n)
    out[:3] = robot.gravity
    for k, b in enumerate(robot.bodies):
        row = out[3 + _STRIDE * k: 3 + _STRIDE * (k + 1)]
        row[0] = 1.0 if b.joint is JointType.REVOLUTE else 0.0
        row[1:10] = np.asarray(b.rotation).ravel()
        row[10:13] = b.offset
        row[13] = b.mass
        row[14:17] = b.com
        row[17:26] = np.asarray(b.inertia).ravel()
    out.flags.writeable = False
    return out


_PACKED: dict[int, tuple[weakref.ref, np.ndarray]] = {}


def _packed(robot: Robot) -> np.ndarray:
    entry = _PACKED.get(id(robot))
    if entry is not None and entry[0]() is robot:
        return entry[1]
    packed = _pack(robot)
    key = id(robot)
    _PACKED[key] = (weakref.ref(robot), packed)
    weakref.finalize(robot, _PACKED.pop, key, None)
    return packed


# -- the recursion on scalars (compiled by numba when installed) ------------------------------------

def _frame(p, k, qk, row):
    """a_{k,k-1} into ``row[0:9]`` (row-major) and r_{k,k-1} into ``row[9:12]`` for body k at joint
    value ``qk`` (eq. 1-3)."""
    base = 3 + 26 * k
    if p[base] > 0.5:
        c, s = math.cos(qk), math.sin(qk)
        for j in range(3):
            r0, r1, r2 = p[base + 1 + j], p[base + 4 + j], p[base + 7 + j]
            row[j] = c * r0 + s * r1
            row[3 + j] = c * r1 - s * r0
            row[6 + j] = r2
            row[9 + j] = p[base + 10 + j]
    else:
        for i in range(9):
            row[i] = p[base + 1 + i]
        for j in range(3):
            row[9 + j] = p[base + 10 + j] + qk * p[base + 7 + j]


def _rnea(p, n, q, dq, ddq, gravity_on, out):
    """Actuator forces ``out`` (n,) at one state: eq. (3)-(14) forward, (21) wrenches, (20) inwards.

    The body quantities are scalars rather than small arrays: in compiled code each array is a heap
    allocation, which would cost more than the arithmetic of a short chain.
    """
    ws = np.empty((n, 18))
    w0 = w1 = w2 = 0.0
    e0 = e1 = e2 = 0.0
    y0 = y1 = y2 = 0.0
    g0, g1, g2 = p[0] * gravity_on, p[1] * gravity_on, p[2] * gravity_on
    for k in range(n):
        ak = ws[k]
        _frame(p, k, q[k], ak)
        # w_p = w x r, e_p = e x r + w x w_p; gamma_k0 = a (gamma + e_p) (eq. 13)
        wp0 = w1 * ak[11] - w2 * ak[10]
        wp1 = w2 * ak[9] - w0 * ak[11]
        wp2 = w0 * ak[10] - w1 * ak[9]
        t0 = y0 + e1 * ak[11] - e2 * ak[10] + w1 * wp2 - w2 * wp1
        t1 = y1 + e2 * ak[9] - e0 * ak[11] + w2 * wp0 - w0 * wp2
        t2 = y2 + e0 * ak[10] - e1 * ak[9] + w0 * wp1 - w1 * wp0
        nw0 = ak[0] * w0 + ak[1] * w1 + ak[2] * w2
        nw1 = ak[3] * w0 + ak[4] * w1 + ak[5] * w2
        nw2 = ak[6] * w0 + ak[7] * w1 + ak[8] * w2
        ne0 = ak[0] * e0 + ak[1] * e1 + ak[2] * e2
        ne1 = ak[3] * e0 + ak[4] * e1 + ak[5] * e2
        ne2 = ak[6] * e0 + ak[7] * e1 + ak[8] * e2
        y0 = ak[0] * t0 + ak[1] * t1 + ak[2] * t2
        y1 = ak[3] * t0 + ak[4] * t1 + ak[5] * t2
        y2 = ak[6] * t0 + ak[7] * t1 + ak[8] * t2
        h0 = ak[0] * g0 + ak[1] * g1 + ak[2] * g2
        h1 = ak[3] * g0 + ak[4] * g1 + ak[5] * g2
        h2 = ak[6] * g0 + ak[7] * g1 + ak[8] * g2
        g0, g1, g2 = h0, h1, h2
        base = 3 + 26 * k
        if p[base] > 0.5:
            # omega_k0 = a w + dphi u3; eps_k0 = a e + ddphi u3 + dphi (a w) x u3 (eq. 11-12)
            ne0 += dq[k] * nw1
            ne1 -= dq[k] * nw0
            ne2 += ddq[k]
            nw2 += dq[k]
        else:
            # gamma_k0 += ddlambda u3 + 2 dlambda (a w) x u3 (eq. 13)
            y0 += 2.0 * dq[k] * nw1
            y1 -= 2.0 * dq[k] * nw0
            y2 += ddq[k]
        w0, w1, w2 = nw0, nw1, nw2
        e0, e1, e2 = ne0, ne1, ne2
        # the wrench of eq. (21) about O_k, frame k
        mass = p[base + 13]
        c0, c1, c2 = p[base + 14], p[base + 15], p[base + 16]
        l0, l1, l2 = y0 - g0, y1 - g1, y2 - g2
        wc0 = w1 * c2 - w2 * c1
        wc1 = w2 * c0 - w0 * c2
        wc2 = w0 * c1 - w1 * c0
        ws[k, 12] = mass * (l0 + e1 * c2 - e2 * c1 + w1 * wc2 - w2 * wc1)
        ws[k, 13] = mass * (l1 + e2 * c0 - e0 * c2 + w2 * wc0 - w0 * wc2)
        ws[k, 14] = mass * (l2 + e0 * c1 - e1 * c0 + w0 * wc1 - w1 * wc0)
        ie0 = p[base + 17] * e0 + p[base + 18] * e1 + p[base + 19] * e2
        ie1 = p[base + 20] * e0 + p[base + 21] * e1 + p[base + 22] * e2
        ie2 = p[base + 23] * e0 + p[base + 24] * e1 + p[base + 25] * e2
        iw0 = p[base + 17] * w0 + p[base + 18] * w1 + p[base + 19] * w2
        iw1 = p[base + 20] * w0 + p[base + 21] * w1 + p[base + 22] * w2
        iw2 = p[base + 23] * w0 + p[base + 24] * w1 + p[base + 25] * w2
        ws[k, 15] = mass * (c1 * l2 - c2 * l1) + ie0 + w1 * iw2 - w2 * iw1
        ws[k, 16] = mass * (c2 * l0 - c0 * l2) + ie1 + w2 * iw0 - w0 * iw2
        ws[k, 17] = mass * (c0 * l1 - c1 * l0) + ie2 + w0 * iw1 - w1 * iw0
    fa0, fa1, fa2 = ws[n - 1, 12], ws[n - 1, 13], ws[n - 1, 14]
    ma0, ma1, ma2 = ws[n - 1, 15], ws[n - 1, 16], ws[n - 1, 17]
    for k in range(n - 1, -1, -1):
        if k < n - 1:
            # eq. (20): the outer bodies' wrenches brought back to O_k, frame k
            ak = ws[k + 1]
            fb0 = ak[0] * fa0 + ak[3] * fa1 + ak[6] * fa2
            fb1 = ak[1] * fa0 + ak[4] * fa1 + ak[7] * fa2
            fb2 = ak[2] * fa0 + ak[5] * fa1 + ak[8] * fa2
            mb0 = ak[0] * ma0 + ak[3] * ma1 + ak[6] * ma2
            mb1 = ak[1] * ma0 + ak[4] * ma1 + ak[7] * ma2
            mb2 = ak[2] * ma0 + ak[5] * ma1 + ak[8] * ma2
            ma0 = ws[k, 15] + mb0 + ak[10] * fb2 - ak[11] * fb1
            ma1 = ws[k, 16] + mb1 + ak[11] * fb0 - ak[9] * fb2
            ma2 = ws[k, 17] + mb2 + ak[9] * fb1 - ak[10] * fb0
            fa0, fa1, fa2 = ws[k, 12] + fb0, ws[k, 13] + fb1, ws[k, 14] + fb2
        out[k] = ma2 if p[3 + 26 * k] > 0.5 else fa2


def _id_one(p, q, dq, ddq):
    """Forces at one state, or an empty array when a state is not (n,) or a value is not finite."""
    n = (p.shape[0] - 3) // 26
    if q.shape[0] != n or dq.shape[0] != n or ddq.shape[0] != n:
        return np.empty(0)
    for k in range(n):
        if not (math.isfinite(q[k]) and math.isfinite(dq[k]) and math.isfinite(ddq[k])):
            return np.empty(0)
    out = np.empty(n)
    _rnea(p, n, q, dq, ddq, 1.0, out)
    for k in range(n):
        if not math.isfinite(out[k]):
            return np.empty(0)
    return out


def _id_batch(p, q, dq, ddq, out):
    n = q.shape[1]
    for s in range(q.shape[0]):
        _rnea(p, n, q[s], dq[s], ddq[s], 1.0, out[s])


def _mass_batch(p, q, out):
    samples, n = q.shape
    zero = np.zeros(n)
    unit = np.zeros(n)
    col = np.empty(n)
    for s in range(samples):
        for j in range(n):
            unit[j] = 1.0
            _rnea(p, n, q[s], zero, unit, 0.0, col)
            unit[j] = 0.0
            for i in range(n):
                out[s, i, j] = col[i]
        for i in range(n):
            for j in range(i + 1, n):
                x = 0.5 * (out[s, i, j] + out[s, j, i])
                out[s, i, j] = x
                out[s, j, i] = x


def _bias_batch(p, q, dq, out):
    n = q.shape[1]
    zero = np.zeros(n)
    for s in range(q.shape[0]):
        _rnea(p, n, q[s], dq[s], zero, 1.0, out[s])


def _place(p, n, q, upto, point, rot0, orig0, pos):
    """Orientation a_k0 into ``rot0`` (upto + 1, 3, 3), origin O_k in T0 into ``orig0`` (eq. 4, 7) and the
    point with coordinates ``point`` in frame ``upto`` into ``pos`` (3,), T0."""
    row = np.empty(12)
    prev = np.eye(3)
    o = np.zeros(3)
    for k in range(upto + 1):
        _frame(p, k, q[k], row)
        for i in range(3):
            o[i] += prev[0, i] * row[9] + prev[1, i] * row[10] + prev[2, i] * row[11]
        for i in range(3):
            for j in range(3):
                rot0[k, i, j] = row[3 * i] * prev[0, j] + row[3 * i + 1] * prev[1, j] + row[3 * i + 2] * prev[2, j]
        for i in range(3):
            orig0[k, i] = o[i]
        prev = rot0[k]
    for i in range(3):
        pos[i] = o[i] + prev[0, i] * point[0] + prev[1, i] * point[1] + prev[2, i] * point[2]


def _jacobian_batch(p, q, body, point, out):
    samples, n = q.shape
    rot0 = np.empty((body + 1, 3, 3))
    orig0 = np.empty((body + 1, 3))
    pos = np.empty(3)
    for s in range(samples):
        _place(p, n, q[s], body, point, rot0, orig0, pos)
        for j in range(n):
            for i in range(6):
                out[s, i, j] = 0.0
        for j in range(body + 1):
            z0, z1, z2 = rot0[j, 2, 0], rot0[j, 2, 1], rot0[j, 2, 2]
            if p[3 + 26 * j] > 0.5:
                d0, d1, d2 = pos[0] - orig0[j, 0], pos[1] - orig0[j, 1], pos[2] - orig0[j, 2]
                out[s, 0, j] = z1 * d2 - z2 * d1
                out[s, 1, j] = z2 * d0 - z0 * d2
                out[s, 2, j] = z0 * d1 - z1 * d0
                out[s, 3, j] = z0
                out[s, 4, j] = z1
                out[s, 5, j] = z2
            else:
                out[s, 0, j] = z0
                out[s, 1, j] = z1
                out[s, 2, j] = z2


def _pose_batch(p, q, body, point, out):
    samples, n = q.shape
    rot0 = np.empty((body + 1, 3, 3))
    orig0 = np.empty((body + 1, 3))
    pos = np.empty(3)
    for s in range(samples):
        _place(p, n, q[s], body, point, rot0, orig0, pos)
        for i in range(3):
            for j in range(3):
                out[s, i, j] = rot0[body, j, i]
            out[s, i, 3] = pos[i]
            out[s, 3, i] = 0.0
        out[s, 3, 3] = 1.0


_KERNELS: dict | None = None
_ONE = None
"""The compiled kernel of one state's forces, once :func:`_kernels` has run."""
_TRIED = False


def _kernels() -> dict | None:
    """The kernels compiled by numba (cached on disk), or None without numba.

    Imported on the first call, not with the module: numba takes a noticeable time to import, which
    the commands that never call these functions should not pay.
    """
    global _KERNELS, _ONE, _TRIED
    if _TRIED:
        return _KERNELS
    _TRIED = True
    try:
        import numba
    except ImportError:
        return None
    jit = numba.njit(cache=True, nogil=True)
    g = globals()
    for name in ("_frame", "_rnea", "_place"):
        g[name] = jit(g[name])
    _KERNELS = {name: jit(g[name]) for name in ("_id_batch", "_mass_batch", "_bias_batch", "_jacobian_batch",
                                                "_pose_batch")}
    # One state: compiled for one signature (any 1-D float64 arrays, read-only or not), whose entry
    # point is called without numba's dispatch by type, a large part of the cost of a short call.
    # The caller checks the types that signature assumes.
    vector = numba.types.Array(numba.float64, 1, "A", readonly=True)
    one = numba.njit(numba.float64[:](numba.types.Array(numba.float64, 1, "C", readonly=True), vector, vector,
                                      vector), cache=True, nogil=True)(g["_id_one"])
    _KERNELS["_id_one"] = one
    _ONE = one.overloads[one.signatures[0]].entry_point
    return _KERNELS


def compiled() -> bool:
    """Whether the single-state calls run compiled (numba installed).

    Examples
    --------
    >>> isinstance(compiled(), bool)
    True
    """
    return _kernels() is not None


# -- the public calls -------------------------------------------------------------------------------

def _state(robot: Robot, name: str, value, shape: tuple[int, ...] | None = None) -> np.ndarray:
    """``value`` as a float array (n,) or (N, n) for ``robot``, refused with a clear message otherwise."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim not in (1, 2) or arr.shape[-1] != robot.n:
        raise ValueError(f"{name}: expected shape ({robot.n},) or (N, {robot.n}) for robot {robot.name!r}, "
                         f"got {arr.shape}")
    if shape is not None and arr.shape != shape:
        raise ValueError(f"{name}: expected shape {shape} (as q), got {arr.shape}")
    if not np.isfinite(arr).all():
        index = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        raise ValueError(f"{name}: non-finite value {float(arr[index])!r} at index {index}")
    return arr


def _finite(robot: Robot, what: str, out: np.ndarray) -> np.ndarray:
    if not np.isfinite(out).all():
        index = tuple(int(i) for i in np.argwhere(~np.isfinite(out))[0])
        raise FloatingPointError(f"{robot.name}: non-finite {what} at index {index} from finite inputs; the state "
                                 "overflows the model's arithmetic")
    return out


def _batch(*arrays: np.ndarray) -> tuple[np.ndarray, ...]:
    return tuple(np.ascontiguousarray(a.reshape(-1, a.shape[-1])) for a in arrays)


def inverse_dynamics_at(robot: Robot, q, dq, ddq) -> np.ndarray:
    """Actuator forces and torques at joint states, eq. (20)-(21) of the seed paper.

    Parameters
    ----------
    robot : Robot
    q, dq, ddq : array_like, shape (n,) or (N, n)
        Joint values (m or rad), rates (m/s or rad/s) and accelerations (m/s^2 or rad/s^2), all of
        one shape.

    Returns
    -------
    ndarray, shape (n,) or (N, n)
        ``Q`` in N (prismatic) or N m (revolute), in the order of ``robot.actuator_names``.

    Examples
    --------
    >>> from serialdyn.dynamics import inverse_dynamics
    >>> from serialdyn.robots import ttr_robot
    >>> inverse_dynamics(ttr_robot(), [0.1, 0.2, 0.3], [0, 0, 0], [1.0, 0, 0]).round(4)
    array([7.5   , 0.    , 0.2187])

    The 7.5 kg the first actuator carries, accelerated at 1 m/s^2, take f10 = 7.5 N; m32 holds the
    arm against gravity.
    """
    if (_ONE is not None and type(q) is _ARRAY and type(dq) is _ARRAY and type(ddq) is _ARRAY
            and q.dtype is _FLOAT and dq.dtype is _FLOAT and ddq.dtype is _FLOAT
            and q.ndim == 1 and dq.ndim == 1 and ddq.ndim == 1):
        # One state of floats, the control tick: straight to the kernel, which checks the lengths and
        # finiteness itself and returns an empty array for the checks below to explain.
        entry = _PACKED.get(id(robot))
        if entry is not None and entry[0]() is robot:
            out = _ONE(entry[1], q, dq, ddq)
            if out.shape[0]:
                return out
    kernels = _kernels()
    q = _state(robot, "q", q)
    dq = _state(robot, "dq", dq, q.shape)
    ddq = _state(robot, "ddq", ddq, q.shape)
    if kernels is None:
        from serialdyn.dynamics.newton_euler import newton_euler_forces

        out = newton_euler_forces(robot, *_batch(q, dq, ddq))
    else:
        bq, bdq, bddq = _batch(q, dq, ddq)
        out = np.empty(bq.shape)
        # Packing here also readies the one-state path above for this robot.
        kernels["_id_batch"](_packed(robot), bq, bdq, bddq, out)
    return _finite(robot, "force", out).reshape(q.shape)


def mass_matrix_at(robot: Robot, q) -> np.ndarray:
    """The joint-space mass matrix ``M(q)`` at joint values.

    Parameters
    ----------
    robot : Robot
    q : array_like, shape (n,) or (N, n)
        Joint values, m or rad.

    Returns
    -------
    ndarray, shape (n, n) or (N, n, n)
        Symmetric, positive definite for a robot whose every joint moves mass; entry (i, j) in kg,
        kg m or kg m^2 by the joint types.

    Examples
    --------
    >>> from serialdyn.dynamics import mass_matrix
    >>> from serialdyn.robots import ttr_robot
    >>> mass_matrix(ttr_robot(), [0.1, 0.2, 0.0]).shape
    (3, 3)
    """
    q = _state(robot, "q", q)
    kernels = _kernels()
    if kernels is None:
        from serialdyn.dynamics.forward import mass_matrix

        out = mass_matrix(robot, *_batch(q))
    else:
        (bq,) = _batch(q)
        out = np.empty((bq.shape[0], robot.n, robot.n))
        kernels["_mass_batch"](_packed(robot), bq, out)
    return _finite(robot, "mass matrix", out).reshape((*q.shape, robot.n))


def bias_forces_at(robot: Robot, q, dq) -> np.ndarray:
    """Coriolis, centrifugal and gravity forces ``h(q, dq) = ID(q, dq, 0)``.

    Parameters
    ----------
    robot : Robot
    q, dq : array_like, shape (n,) or (N, n)
        Joint values (m or rad) and rates (m/s or rad/s).

    Returns
    -------
    ndarray, shape (n,) or (N, n)
        In N or N m: the actuator forces that hold the joints at zero acceleration.

    Examples
    --------
    >>> from serialdyn.dynamics import bias_forces
    >>> from serialdyn.robots import ttr_robot
    >>> bias_forces(ttr_robot(), [[0.1, 0.2, 0.3], [0.0, 0.0, 0.0]], [[0, 0, 0], [0, 0, 0]]).shape
    (2, 3)
    """
    q = _state(robot, "q", q)
    dq = _state(robot, "dq", dq, q.shape)
    kernels = _kernels()
    if kernels is None:
        from serialdyn.dynamics.forward import bias_forces

        out = bias_forces(robot, *_batch(q, dq))
    else:
        bq, bdq = _batch(q, dq)
        out = np.empty(bq.shape)
        kernels["_bias_batch"](_packed(robot), bq, bdq, out)
    return _finite(robot, "bias force", out).reshape(q.shape)


def forward_dynamics_at(robot: Robot, q, dq, Q) -> np.ndarray:
    """Joint accelerations produced by actuator forces: ``ddq = M(q)^-1 (Q - h(q, dq))``.

    Parameters
    ----------
    robot : Robot
    q, dq : array_like, shape (n,) or (N, n)
        Joint values (m or rad) and rates (m/s or rad/s).
    Q : array_like, shape (n,) or (N, n)
        Actuator forces and torques, N or N m.

    Returns
    -------
    ndarray, shape (n,) or (N, n)
        ``ddq`` in m/s^2 or rad/s^2; its inverse dynamics is ``Q``.

    Raises
    ------
    serialdyn.dynamics.forward.SingularMassMatrix
        Where M is not positive definite (a joint that moves no mass), naming the state.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.dynamics import forward_dynamics, inverse_dynamics
    >>> from serialdyn.robots import ttr_robot
    >>> robot, q, dq = ttr_robot(), np.array([0.1, 0.2, 0.3]), np.array([0.01, 0.0, 0.5])
    >>> ddq = forward_dynamics(robot, q, dq, [1.0, 50.0, 0.0])
    >>> np.allclose(inverse_dynamics(robot, q, dq, ddq), [1.0, 50.0, 0.0])
    True
    """
    from serialdyn.dynamics.forward import check_positive_definite

    q = _state(robot, "q", q)
    dq = _state(robot, "dq", dq, q.shape)
    force = _state(robot, "Q", Q, q.shape)
    mass = mass_matrix_at(robot, q).reshape(-1, robot.n, robot.n)
    check_positive_definite(robot, mass)
    rhs = (force - bias_forces_at(robot, q, dq)).reshape(-1, robot.n, 1)
    ddq = np.linalg.solve(mass, rhs)[..., 0]
    return _finite(robot, "acceleration", ddq).reshape(q.shape)


def tip_pose(robot: Robot, q, point: BodyPoint | str | None = None) -> np.ndarray:
    """The homogeneous transform in T0 of the tip's frame (eq. 4, 7): rotation ``a_k0^T``, origin the point.

    Parameters
    ----------
    robot : Robot
    q : array_like, shape (n,) or (N, n)
        Joint values, m or rad.
    point : str or BodyPoint, optional
        The point (see :func:`serialdyn.model.find_point`); default the robot's tip.

    Returns
    -------
    ndarray, shape (4, 4) or (N, 4, 4)
        ``[[R, p], [0, 1]]``: R (3, 3) the axes of the point's body frame as columns in T0, p the
        point in T0, m.

    Examples
    --------
    >>> from serialdyn.dynamics import tip_pose
    >>> from serialdyn.robots import ttr_robot
    >>> tip_pose(ttr_robot(), [0.1, 0.2, 0.0], "O3")[:3, 3].round(6)
    array([0.1, 0.3, 1. ])
    """
    q = _state(robot, "q", q)
    pt = find_point(robot, point)
    kernels = _kernels()
    if kernels is None:
        return _pose_numpy(robot, q, pt)
    (bq,) = _batch(q)
    out = np.empty((bq.shape[0], 4, 4))
    kernels["_pose_batch"](_packed(robot), bq, pt.body, np.asarray(pt.position, dtype=float), out)
    return out.reshape((*q.shape[:-1], 4, 4))


def jacobian(robot: Robot, q, point: BodyPoint | str | None = None) -> np.ndarray:
    """The geometric Jacobian in T0 of a body point at joint values (eq. 15-16, in T0).

    Parameters
    ----------
    robot : Robot
    q : array_like, shape (n,) or (N, n)
        Joint values, m or rad.
    point : str or BodyPoint, optional
        The point (see :func:`serialdyn.model.find_point`); default the robot's tip.

    Returns
    -------
    ndarray, shape (6, n) or (N, 6, n)
        Rows ``[v_P; omega]`` in T0 (m/s and rad/s per unit joint rate), columns in joint order.

    Examples
    --------
    >>> from serialdyn.dynamics import jacobian
    >>> from serialdyn.robots import ttr_robot
    >>> jacobian(ttr_robot(), [0.1, 0.2, 0.0], "O3")[:3].round(6)  # lambda10 moves O3 along x0, lambda21 along y0
    array([[1., 0., 0.],
           [0., 1., 0.],
           [0., 0., 0.]])
    """
    q = _state(robot, "q", q)
    pt = find_point(robot, point)
    kernels = _kernels()
    if kernels is None:
        from serialdyn.jacobians import point_jacobian_0
        from serialdyn.motion.core import Motion

        bq = q.reshape(-1, robot.n)
        zeros = np.zeros_like(bq)
        out = point_jacobian_0(robot, Motion(np.arange(bq.shape[0], dtype=float), bq, zeros, zeros), pt)
    else:
        (bq,) = _batch(q)
        out = np.empty((bq.shape[0], 6, robot.n))
        kernels["_jacobian_batch"](_packed(robot), bq, pt.body, np.asarray(pt.position, dtype=float), out)
    return out.reshape((*q.shape[:-1], 6, robot.n))


def _pose_numpy(robot: Robot, q: np.ndarray, pt: BodyPoint) -> np.ndarray:
    from serialdyn.kinematics import kinematics
    from serialdyn.motion.core import Motion

    bq = q.reshape(-1, robot.n)
    zeros = np.zeros_like(bq)
    kin = kinematics(robot, Motion(np.arange(bq.shape[0], dtype=float), bq, zeros, zeros))
    rt = np.swapaxes(kin.a_k0[:, pt.body], 1, 2)
    out = np.zeros((bq.shape[0], 4, 4))
    out[:, :3, :3] = rt
    out[:, :3, 3] = kin.origin_0[:, pt.body] + rt @ pt.position
    out[:, 3, 3] = 1.0
    return out.reshape((*q.shape[:-1], 4, 4))
