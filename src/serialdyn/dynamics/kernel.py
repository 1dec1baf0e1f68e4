"""The compiled recursion, generic in the robot: the one home of every numba kernel of the dynamics.

The robot enters as numbers, its *tables* (:func:`robot_tables`): gravity, then per body its joint
kind, constant rotation ``a_k`` and offset ``p_k``, mass, centre of mass and inertia about the
frame origin, packed body after body in one float array and kept on the robot. Nothing is
generated or compiled per robot: numba compiles these functions once per machine and keeps them in
its cache (``cache=True``), so a new process only loads them. Without numba (the ``jit`` extra)
the same functions run as Python, slowly but with the same results;
:mod:`serialdyn.dynamics.compiled` refuses the batch kernel then.

The recursion is eq. (3)-(7), (11)-(14) forward and (20)-(21) inwards of the seed paper, in the
Newton-Euler arrangement (the tests of the dynamics package hold the two equal):

- forward, in frame k: ``omega_k = a_{k,k-1} omega_{k-1} (+ dq_k u3)``,
  ``epsilon_k = a_{k,k-1} epsilon_{k-1} (+ ddq_k u3 + a_{k,k-1} omega_{k-1} x dq_k u3)``,
  ``gamma_k = a_{k,k-1} (gamma_{k-1} + epsilon_{k-1} x r + omega_{k-1} x (omega_{k-1} x r))
  (+ ddq_k u3 + 2 omega_k x dq_k u3)`` (brackets: revolute / prismatic); the base moves with
  ``gamma_0 = -g``, so that ``gamma_k`` already holds the weight term ``-a_k0 g_0`` of eq. (21);
- inwards: ``f_k = m_k (gamma_k + epsilon_k x c_k + omega_k x (omega_k x c_k)) + a^T f_{k+1}``,
  ``n_k = J_k epsilon_k + omega_k x J_k omega_k + m_k c_k x gamma_k + a^T n_{k+1} + r x a^T f_{k+1}``;
  the joint force is ``u3 . f_k`` (prismatic) or ``u3 . n_k`` (revolute).

It is written twice over the same tables, for the two shapes of work:

- one state (:func:`rnea`, :func:`inverse_dynamics_one`, :func:`mass_and_bias`): body quantities
  as scalars in registers, each body's placement computed where the forward sweep reaches it, for a
  control tick (:mod:`serialdyn.control`) and the single-state calls
  (:mod:`serialdyn.dynamics.single`), with the mass matrix by composite bodies; the same
  :func:`rnea` is also compiled as a C function over raw pointers (:func:`one_state_address`),
  which :mod:`serialdyn._onestate` calls for one state from Python;
- many samples (:func:`forces`, :func:`forces_serial`): blocks of :data:`BLOCK` samples, each
  stage of the recursion a unit-stride loop over the block's samples, which LLVM vectorises, sine
  and cosine from :func:`serialdyn._fasttrig.sincos_in_range`. Blocks are shared among threads.

The tests hold both equal to the NumPy recursion and to Pinocchio on random chains.
"""

from __future__ import annotations

import math
import threading

import numpy as np

from serialdyn.model import JointType, Robot

try:
    import numba

    from serialdyn._fasttrig import SINCOS_MAX, sincos_in_range

    COMPILED = True
except ImportError:  # the jit extra is absent: the same code, interpreted
    numba = None
    SINCOS_MAX = -1.0
    """Every angle takes the C library's sine and cosine."""
    sincos_in_range = None
    COMPILED = False

_FLAGS = {"contract"}
"""Products and sums may fuse into FMA instructions (as in the generated kernels): each result
stays within a few ulp of the unfused one."""


def jit(fn=None, **options):
    """``numba.njit`` with the kernels' options (cached on disk, NumPy's error model); the function
    itself without numba. Takes keyword options (``parallel``, ``nogil``, ``fastmath``, ``inline``)."""
    if fn is None:
        return lambda f: jit(f, **options)
    if numba is None:
        return fn
    return numba.njit(cache=True, error_model="numpy", **options)(fn)


prange = numba.prange if numba is not None else range

BLOCK = 64
"""Samples per block of the batch kernel: its work arrays (about 0.1 MB for 12 joints) stay in cache."""

STRIDE = 26
"""Floats per body in the tables: joint kind (1.0 revolute, 0.0 prismatic), a_k (9, row-major),
p_k (3), mass, com (3), J^_k (9, row-major); the tables start with gravity (3)."""

_TABLES = "_serialdyn_kernel_tables"
"""The attribute under which a robot keeps its tables (see :func:`robot_tables`)."""


def _pack(robot: Robot) -> np.ndarray:
    out = np.empty(3 + STRIDE * robot.n)
    out[:3] = robot.gravity
    for k, b in enumerate(robot.bodies):
        row = out[3 + STRIDE * k: 3 + STRIDE * (k + 1)]
        row[0] = 1.0 if b.joint is JointType.REVOLUTE else 0.0
        row[1:10] = np.asarray(b.rotation).ravel()
        row[10:13] = b.offset
        row[13] = b.mass
        row[14:17] = b.com
        row[17:26] = np.asarray(b.inertia).ravel()
    out.flags.writeable = False
    return out


def robot_tables(robot: Robot) -> np.ndarray:
    """The robot as the kernels take it: one read-only float array (3 + 26 n,), gravity (m/s² in T0)
    then :data:`STRIDE` numbers per body (SI units), built once and kept on the robot (robots are
    frozen, so the tables never go stale)."""
    tables = robot.__dict__.get(_TABLES)
    if tables is None:
        tables = _pack(robot)
        robot.__dict__[_TABLES] = tables
    return tables


@jit(inline="always")
def joints(p):
    """The number of bodies of tables ``p``."""
    return (p.shape[0] - 3) // STRIDE


# -- one state: scalars in registers ----------------------------------------------------------------

@jit(inline="always")
def _cross(u0, u1, u2, v0, v1, v2):
    return u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0


@jit(inline="always")
def frame(p, k, qk, a, r):
    """``a[k] = a_{k,k-1}`` (3, 3) and ``r[k] = r_{k,k-1}`` (3,), O_k in frame k-1, of body k at joint
    value ``qk`` (eq. 1-3)."""
    base = 3 + STRIDE * k
    if p[base] > 0.5:
        c = math.cos(qk)
        s = math.sin(qk)
        for j in range(3):
            r0, r1 = p[base + 1 + j], p[base + 4 + j]
            a[k, 0, j] = c * r0 + s * r1
            a[k, 1, j] = c * r1 - s * r0
            a[k, 2, j] = p[base + 7 + j]
            r[k, j] = p[base + 10 + j]
    else:
        for i in range(3):
            for j in range(3):
                a[k, i, j] = p[base + 1 + 3 * i + j]
        for j in range(3):
            # O_k moves by q_k along u3 of frame k: a_k^T u3 in frame k-1.
            r[k, j] = p[base + 10 + j] + qk * p[base + 7 + j]


@jit(inline="always")
def _carry(a, r, k, f0, f1, f2, n0, n1, n2):
    """A wrench about O_k in frame k seen in frame k-1: ``a_{k,k-1}^T f``, ``a_{k,k-1}^T n`` and the
    moment ``r_{k,k-1} x a_{k,k-1}^T f`` that moving it to O_{k-1} adds (eq. 21 inwards), returned
    apart so that each caller adds them in its own order."""
    tf0 = a[k, 0, 0] * f0 + a[k, 1, 0] * f1 + a[k, 2, 0] * f2
    tf1 = a[k, 0, 1] * f0 + a[k, 1, 1] * f1 + a[k, 2, 1] * f2
    tf2 = a[k, 0, 2] * f0 + a[k, 1, 2] * f1 + a[k, 2, 2] * f2
    tn0 = a[k, 0, 0] * n0 + a[k, 1, 0] * n1 + a[k, 2, 0] * n2
    tn1 = a[k, 0, 1] * n0 + a[k, 1, 1] * n1 + a[k, 2, 1] * n2
    tn2 = a[k, 0, 2] * n0 + a[k, 1, 2] * n1 + a[k, 2, 2] * n2
    m0, m1, m2 = _cross(r[k, 0], r[k, 1], r[k, 2], tf0, tf1, tf2)
    return tf0, tf1, tf2, tn0, tn1, tn2, m0, m1, m2


@jit
def placements(p, q, a, r):
    """:func:`frame` of every body at ``q``."""
    for k in range(q.shape[0]):
        frame(p, k, q[k], a, r)


@jit
def rnea(p, q, dq, ddq, out, a, r, work):
    """Joint forces ``out`` (n,) of one state, N or N m; ``ddq`` None for zero accelerations. Fills
    the placements ``a`` (n, 3, 3), ``r`` (n, 3) on the way; ``work`` (n, 12) is scratch."""
    n = q.shape[0]
    w0 = w1 = w2 = 0.0
    e0 = e1 = e2 = 0.0
    y0, y1, y2 = -p[0], -p[1], -p[2]
    for k in range(n):
        frame(p, k, q[k], a, r)
        base = 3 + STRIDE * k
        # acceleration of O_k carried from O_{k-1}, still in frame k-1
        r0, r1, r2 = r[k, 0], r[k, 1], r[k, 2]
        d0, d1, d2 = _cross(e0, e1, e2, r0, r1, r2)
        y0 += d0
        y1 += d1
        y2 += d2
        t0, t1, t2 = _cross(w0, w1, w2, r0, r1, r2)
        c0, c1, c2 = _cross(w0, w1, w2, t0, t1, t2)
        y0 += c0
        y1 += c1
        y2 += c2
        nw0 = a[k, 0, 0] * w0 + a[k, 0, 1] * w1 + a[k, 0, 2] * w2
        nw1 = a[k, 1, 0] * w0 + a[k, 1, 1] * w1 + a[k, 1, 2] * w2
        nw2 = a[k, 2, 0] * w0 + a[k, 2, 1] * w1 + a[k, 2, 2] * w2
        ne0 = a[k, 0, 0] * e0 + a[k, 0, 1] * e1 + a[k, 0, 2] * e2
        ne1 = a[k, 1, 0] * e0 + a[k, 1, 1] * e1 + a[k, 1, 2] * e2
        ne2 = a[k, 2, 0] * e0 + a[k, 2, 1] * e1 + a[k, 2, 2] * e2
        ny0 = a[k, 0, 0] * y0 + a[k, 0, 1] * y1 + a[k, 0, 2] * y2
        ny1 = a[k, 1, 0] * y0 + a[k, 1, 1] * y1 + a[k, 1, 2] * y2
        ny2 = a[k, 2, 0] * y0 + a[k, 2, 1] * y1 + a[k, 2, 2] * y2
        acc = 0.0 if ddq is None else ddq[k]
        if p[base] > 0.5:
            # epsilon += omega x (dq u3) = dq (omega_y, -omega_x, 0)
            ne2 += acc
            ne0 += dq[k] * nw1
            ne1 -= dq[k] * nw0
            nw2 += dq[k]
        else:
            # gamma += ddq u3 + 2 omega x (dq u3)
            ny2 += acc
            ny0 += 2.0 * dq[k] * nw1
            ny1 -= 2.0 * dq[k] * nw0
        w0, w1, w2 = nw0, nw1, nw2
        e0, e1, e2 = ne0, ne1, ne2
        y0, y1, y2 = ny0, ny1, ny2
        # force and moment about O_k of body k alone
        m = p[base + 13]
        cx, cy, cz = p[base + 14], p[base + 15], p[base + 16]
        j00, j01, j02 = p[base + 17], p[base + 18], p[base + 19]
        j10, j11, j12 = p[base + 20], p[base + 21], p[base + 22]
        j20, j21, j22 = p[base + 23], p[base + 24], p[base + 25]
        d0, d1, d2 = _cross(e0, e1, e2, cx, cy, cz)
        t0, t1, t2 = _cross(w0, w1, w2, cx, cy, cz)
        c0, c1, c2 = _cross(w0, w1, w2, t0, t1, t2)
        work[k, 0] = m * (y0 + d0) + m * c0
        work[k, 1] = m * (y1 + d1) + m * c1
        work[k, 2] = m * (y2 + d2) + m * c2
        h0, h1, h2 = _cross(cx, cy, cz, y0, y1, y2)
        jw0 = j00 * w0 + j01 * w1 + j02 * w2
        jw1 = j10 * w0 + j11 * w1 + j12 * w2
        jw2 = j20 * w0 + j21 * w1 + j22 * w2
        g0, g1, g2 = _cross(w0, w1, w2, jw0, jw1, jw2)
        work[k, 3] = (j00 * e0 + j01 * e1 + j02 * e2) + m * h0 + g0
        work[k, 4] = (j10 * e0 + j11 * e1 + j12 * e2) + m * h1 + g1
        work[k, 5] = (j20 * e0 + j21 * e1 + j22 * e2) + m * h2 + g2
    f0 = f1 = f2 = 0.0
    n0 = n1 = n2 = 0.0
    for k in range(n - 1, -1, -1):
        if k < n - 1:
            tf0, tf1, tf2, tn0, tn1, tn2, m0, m1, m2 = _carry(a, r, k + 1, f0, f1, f2, n0, n1, n2)
            f0, f1, f2 = work[k, 0] + tf0, work[k, 1] + tf1, work[k, 2] + tf2
            n0, n1, n2 = work[k, 3] + tn0 + m0, work[k, 4] + tn1 + m1, work[k, 5] + tn2 + m2
        else:
            f0, f1, f2 = work[k, 0], work[k, 1], work[k, 2]
            n0, n1, n2 = work[k, 3], work[k, 4], work[k, 5]
        out[k] = n2 if p[3 + STRIDE * k] > 0.5 else f2


@jit
def composite_mass_matrix(p, a, r, M, work):
    """Fill ``M`` (n, n) by composite bodies, with placements ``a``, ``r`` filled; ``work`` (n, 12).

    Bodies k..n-1 moving rigidly with joint k form a composite of mass ``m``, first moment ``s``
    and inertia ``J`` about O_k in frame k, built from the outermost body inwards (parallel axes:
    ``J_k = R J_{k+1} R^T + m (|r|^2 I - r r^T) + 2 (r . sigma) I - r sigma^T - sigma r^T`` with
    ``R = a_{k+1,k}^T``, ``r = r_{k+1,k}`` and ``sigma = R s_{k+1}``). A unit acceleration of joint
    j from rest moves that composite alone: its wrench about O_j, ``(u3 x s, J u3)`` for a revolute
    joint and ``(m u3, s x u3)`` for a prismatic one, carried inwards gives column j of M, the
    same as the recursion with ``ddq = e_j``, ``dq = 0`` and no gravity."""
    n = joints(p)
    for k in range(n - 1, -1, -1):
        base = 3 + STRIDE * k
        m = p[base + 13]
        s0, s1, s2 = m * p[base + 14], m * p[base + 15], m * p[base + 16]
        j00, j11, j22 = p[base + 17], p[base + 21], p[base + 25]
        j01, j02, j12 = p[base + 18], p[base + 19], p[base + 22]
        if k < n - 1:
            mc = work[k + 1, 0]
            c0, c1, c2 = work[k + 1, 1], work[k + 1, 2], work[k + 1, 3]
            # R = a_{k+1,k}^T: R[i, l] = a[k + 1, l, i]
            g0 = a[k + 1, 0, 0] * c0 + a[k + 1, 1, 0] * c1 + a[k + 1, 2, 0] * c2
            g1 = a[k + 1, 0, 1] * c0 + a[k + 1, 1, 1] * c1 + a[k + 1, 2, 1] * c2
            g2 = a[k + 1, 0, 2] * c0 + a[k + 1, 1, 2] * c1 + a[k + 1, 2, 2] * c2
            r0, r1, r2 = r[k + 1, 0], r[k + 1, 1], r[k + 1, 2]
            # B = R J_{k+1} R^T, J_{k+1} symmetric in work[k + 1, 4:10]
            q00, q11, q22 = work[k + 1, 4], work[k + 1, 5], work[k + 1, 6]
            q01, q02, q12 = work[k + 1, 7], work[k + 1, 8], work[k + 1, 9]
            b00 = b11 = b22 = b01 = b02 = b12 = 0.0
            for i in range(3):
                # row i of R J: (R J)[i, l] = sum_p R[i, p] J[p, l]
                ri0, ri1, ri2 = a[k + 1, 0, i], a[k + 1, 1, i], a[k + 1, 2, i]
                t0 = ri0 * q00 + ri1 * q01 + ri2 * q02
                t1 = ri0 * q01 + ri1 * q11 + ri2 * q12
                t2 = ri0 * q02 + ri1 * q12 + ri2 * q22
                for jj in range(i, 3):
                    v = t0 * a[k + 1, 0, jj] + t1 * a[k + 1, 1, jj] + t2 * a[k + 1, 2, jj]
                    if i == 0 and jj == 0:
                        b00 = v
                    elif i == 0 and jj == 1:
                        b01 = v
                    elif i == 0:
                        b02 = v
                    elif jj == 1:
                        b11 = v
                    elif i == 1:
                        b12 = v
                    else:
                        b22 = v
            rr = r0 * r0 + r1 * r1 + r2 * r2
            rg = 2.0 * (r0 * g0 + r1 * g1 + r2 * g2)
            j00 += b00 + mc * (rr - r0 * r0) + rg - 2.0 * r0 * g0
            j11 += b11 + mc * (rr - r1 * r1) + rg - 2.0 * r1 * g1
            j22 += b22 + mc * (rr - r2 * r2) + rg - 2.0 * r2 * g2
            j01 += b01 - mc * r0 * r1 - (r0 * g1 + g0 * r1)
            j02 += b02 - mc * r0 * r2 - (r0 * g2 + g0 * r2)
            j12 += b12 - mc * r1 * r2 - (r1 * g2 + g1 * r2)
            s0 += mc * r0 + g0
            s1 += mc * r1 + g1
            s2 += mc * r2 + g2
            m += mc
        work[k, 0] = m
        work[k, 1], work[k, 2], work[k, 3] = s0, s1, s2
        work[k, 4], work[k, 5], work[k, 6] = j00, j11, j22
        work[k, 7], work[k, 8], work[k, 9] = j01, j02, j12
    for j in range(n):
        m = work[j, 0]
        s0, s1, s2 = work[j, 1], work[j, 2], work[j, 3]
        if p[3 + STRIDE * j] > 0.5:
            f0, f1, f2 = -s1, s0, 0.0
            n0, n1, n2 = work[j, 8], work[j, 9], work[j, 6]
            M[j, j] = n2
        else:
            f0, f1, f2 = 0.0, 0.0, m
            n0, n1, n2 = s1, -s0, 0.0
            M[j, j] = f2
        for i in range(j - 1, -1, -1):
            tf0, tf1, tf2, tn0, tn1, tn2, m0, m1, m2 = _carry(a, r, i + 1, f0, f1, f2, n0, n1, n2)
            f0, f1, f2 = tf0, tf1, tf2
            n0, n1, n2 = tn0 + m0, tn1 + m1, tn2 + m2
            v = n2 if p[3 + STRIDE * i] > 0.5 else f2
            M[i, j] = v
            M[j, i] = v


@jit
def mass_and_bias(p, q, dq, M, h, a, r, work):
    """Fill ``M`` (n, n) and ``h`` (n,) at one state; ``a`` (n, 3, 3), ``r`` (n, 3), ``work`` (n, 12)
    are scratch. Gravity is in ``h``."""
    rnea(p, q, dq, None, h, a, r, work)
    composite_mass_matrix(p, a, r, M, work)


@jit
def inverse_dynamics_one(p, q, dq, ddq, out, a, r, work):
    """Actuator forces ``out`` (n,) of one state, N or N m (eq. 20-21 by Newton-Euler); ``a``
    (n, 3, 3), ``r`` (n, 3), ``work`` (n, 12) are scratch."""
    rnea(p, q, dq, ddq, out, a, r, work)


@jit
def cholesky_solve(M, b, x, L):
    """Solve ``M x = b`` for symmetric positive definite ``M`` (n, n); ``L`` (n, n) is scratch.
    Returns False when M is not positive definite."""
    n = b.shape[0]
    for j in range(n):
        s = M[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > 0.0:
            return False
        L[j, j] = math.sqrt(s)
        for i in range(j + 1, n):
            s = M[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s / L[j, j]
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= L[i, k] * x[k]
        x[i] = s / L[i, i]
    for i in range(n - 1, -1, -1):
        s = x[i]
        for k in range(i + 1, n):
            s -= L[k, i] * x[k]
        x[i] = s / L[i, i]
    return True


@jit
def frames_0(a, r, upto, point, pos, work):
    """Body frames in T0 (eq. 4, 7) from placements ``a``, ``r``: ``work[k, 0:3]`` the origin O_k
    and ``work[k, 3:12]`` a_k0 (row-major) for bodies 0..``upto``, and ``pos`` (3,) the point with
    coordinates ``point`` in frame ``upto``, in T0."""
    # R = a_{k0}^T (columns: the axes of frame k in T0), o = O_k in T0
    R00, R01, R02, R10, R11, R12, R20, R21, R22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    o0 = o1 = o2 = 0.0
    for k in range(upto + 1):
        r0, r1, r2 = r[k, 0], r[k, 1], r[k, 2]
        o0 += R00 * r0 + R01 * r1 + R02 * r2
        o1 += R10 * r0 + R11 * r1 + R12 * r2
        o2 += R20 * r0 + R21 * r1 + R22 * r2
        # R_k = R_{k-1} a_{k,k-1}^T
        n00 = R00 * a[k, 0, 0] + R01 * a[k, 0, 1] + R02 * a[k, 0, 2]
        n01 = R00 * a[k, 1, 0] + R01 * a[k, 1, 1] + R02 * a[k, 1, 2]
        n02 = R00 * a[k, 2, 0] + R01 * a[k, 2, 1] + R02 * a[k, 2, 2]
        n10 = R10 * a[k, 0, 0] + R11 * a[k, 0, 1] + R12 * a[k, 0, 2]
        n11 = R10 * a[k, 1, 0] + R11 * a[k, 1, 1] + R12 * a[k, 1, 2]
        n12 = R10 * a[k, 2, 0] + R11 * a[k, 2, 1] + R12 * a[k, 2, 2]
        n20 = R20 * a[k, 0, 0] + R21 * a[k, 0, 1] + R22 * a[k, 0, 2]
        n21 = R20 * a[k, 1, 0] + R21 * a[k, 1, 1] + R22 * a[k, 1, 2]
        n22 = R20 * a[k, 2, 0] + R21 * a[k, 2, 1] + R22 * a[k, 2, 2]
        R00, R01, R02, R10, R11, R12, R20, R21, R22 = n00, n01, n02, n10, n11, n12, n20, n21, n22
        work[k, 0], work[k, 1], work[k, 2] = o0, o1, o2
        work[k, 3], work[k, 4], work[k, 5] = R00, R10, R20
        work[k, 6], work[k, 7], work[k, 8] = R01, R11, R21
        work[k, 9], work[k, 10], work[k, 11] = R02, R12, R22
    pos[0] = o0 + R00 * point[0] + R01 * point[1] + R02 * point[2]
    pos[1] = o1 + R10 * point[0] + R11 * point[1] + R12 * point[2]
    pos[2] = o2 + R20 * point[0] + R21 * point[1] + R22 * point[2]


@jit
def point_and_jacobian(p, q, body, point, pos, jac, a, r, work):
    """Position ``pos`` (3,) in T0 of ``point`` (frame ``body``) and its positional Jacobian ``jac``
    (3, n) in T0 (eq. 15-16); joints beyond ``body`` get zero columns. ``a``, ``r``, ``work``
    (n, 12) are scratch."""
    n = q.shape[0]
    placements(p, q, a, r)
    frames_0(a, r, body, point, pos, work)
    for j in range(n):
        if j > body:
            jac[0, j] = jac[1, j] = jac[2, j] = 0.0
        elif p[3 + STRIDE * j] > 0.5:
            c0, c1, c2 = _cross(work[j, 9], work[j, 10], work[j, 11],
                                pos[0] - work[j, 0], pos[1] - work[j, 1], pos[2] - work[j, 2])
            jac[0, j], jac[1, j], jac[2, j] = c0, c1, c2
        else:
            jac[0, j], jac[1, j], jac[2, j] = work[j, 9], work[j, 10], work[j, 11]


# -- one state from Python: one call, exact types ---------------------------------------------------

@jit
def rnea_checked(p, q, dq, ddq, out, a, r, work):
    """:func:`rnea` of a state of lengths n; 0, or 2 when an input is not finite, 3 when a force is
    not (the caller explains which)."""
    n = q.shape[0]
    for k in range(n):
        if not (math.isfinite(q[k]) and math.isfinite(dq[k]) and math.isfinite(ddq[k])):
            return 2
    rnea(p, q, dq, ddq, out, a, r, work)
    for k in range(n):
        if not math.isfinite(out[k]):
            return 3
    return 0


def _one_state(p, q, dq, ddq, out):
    """Forces ``out`` (n,) at one state; 0, or 1 when a state is not (n,), 2 when an input is not
    finite, 3 when a force is not (the caller explains which)."""
    n = joints(p)
    if q.shape[0] != n or dq.shape[0] != n or ddq.shape[0] != n or out.shape[0] != n:
        return 1
    return rnea_checked(p, q, dq, ddq, out, np.empty((n, 3, 3)), np.empty((n, 3)), np.empty((n, 12)))


def _one_state_pointers(p, q, dq, ddq, out, a, r, work, n):
    """:func:`rnea_checked` over raw memory: tables ``p`` (3 + 26 n), ``q``, ``dq``, ``ddq``, ``out``
    (n), scratch ``a`` (9 n), ``r`` (3 n), ``work`` (12 n), all contiguous float64."""
    return rnea_checked(numba.carray(p, 3 + STRIDE * n), numba.carray(q, n), numba.carray(dq, n),
                        numba.carray(ddq, n), numba.carray(out, n), numba.carray(a, (n, 3, 3)),
                        numba.carray(r, (n, 3)), numba.carray(work, (n, 12)))


_POINTERS = None
"""The compiled :func:`_one_state_pointers`, kept alive for as long as its address is in use."""
_POINTERS_LOCK = threading.Lock()


def one_state_address() -> int | None:
    """The address of :func:`_one_state_pointers` compiled as a C function
    ``int64 f(double *p, *q, *dq, *ddq, *out, *a, *r, *work, int64 n)``, for
    :mod:`serialdyn._onestate`, which calls it without numba's unboxing of five arrays (the larger
    part of a short call's cost); None where numba is absent or disabled. Compiled once per
    machine (numba's cache), loaded on the first call in a process."""
    global _POINTERS
    if numba is None or numba.config.DISABLE_JIT:
        return None
    # Compiled once even when threads make their first calls together: a second compilation would
    # replace, and free, the code whose address the first one handed out.
    with _POINTERS_LOCK:
        if _POINTERS is None:
            pointer = numba.types.CPointer(numba.float64)
            signature = numba.int64(pointer, pointer, pointer, pointer, pointer, pointer, pointer, pointer,
                                    numba.int64)
            _POINTERS = numba.cfunc(signature, cache=True, error_model="numpy")(_one_state_pointers)
    return _POINTERS.address


if numba is not None and not numba.config.DISABLE_JIT:
    _VECTOR = numba.types.Array(numba.float64, 1, "A", readonly=True)
    _ONE_STATE = numba.njit(numba.int64(numba.types.Array(numba.float64, 1, "C", readonly=True), _VECTOR, _VECTOR,
                                        _VECTOR, numba.float64[::1]), cache=True, error_model="numpy")(_one_state)
    one_state = _ONE_STATE.overloads[_ONE_STATE.signatures[0]].entry_point
    """:func:`_one_state` compiled for one signature (tables, any 1-D float arrays, a contiguous
    output), called without numba's dispatch by type. The caller checks the types that signature
    assumes: float64 ndarrays of one dimension."""
else:
    one_state = _one_state


# -- many states: the batch kernels -----------------------------------------------------------------

@jit
def mass_batch(p, q, out):
    """``out[s]`` (n, n) the mass matrix at ``q[s]`` (N, n), by composite bodies."""
    samples, n = q.shape
    a = np.empty((n, 3, 3))
    r = np.empty((n, 3))
    work = np.empty((n, 12))
    for s in range(samples):
        placements(p, q[s], a, r)
        composite_mass_matrix(p, a, r, out[s], work)


@jit
def frame_batch(p, q, body, point, jac, pose):
    """The geometric Jacobian ``jac`` (N, 6, n), rows ``[v_P; omega]`` in T0, and the pose ``pose``
    (N, 4, 4) ``[[a_k0^T, P], [0, 1]]`` of ``point`` (frame ``body``) at ``q`` (N, n)."""
    samples, n = q.shape
    a = np.empty((n, 3, 3))
    r = np.empty((n, 3))
    work = np.empty((n, 12))
    pos = np.empty(3)
    for s in range(samples):
        placements(p, q[s], a, r)
        frames_0(a, r, body, point, pos, work)
        for j in range(n):
            for i in range(6):
                jac[s, i, j] = 0.0
        for j in range(body + 1):
            z0, z1, z2 = work[j, 9], work[j, 10], work[j, 11]
            if p[3 + STRIDE * j] > 0.5:
                c0, c1, c2 = _cross(z0, z1, z2, pos[0] - work[j, 0], pos[1] - work[j, 1], pos[2] - work[j, 2])
                jac[s, 0, j], jac[s, 1, j], jac[s, 2, j] = c0, c1, c2
                jac[s, 3, j], jac[s, 4, j], jac[s, 5, j] = z0, z1, z2
            else:
                jac[s, 0, j], jac[s, 1, j], jac[s, 2, j] = z0, z1, z2
        for i in range(3):
            for j in range(3):
                # a_k0^T[i, j] = a_k0[j, i], stored row-major from column 3
                pose[s, i, j] = work[body, 3 + 3 * j + i]
            pose[s, i, 3] = pos[i]
            pose[s, 3, i] = 0.0
        pose[s, 3, 3] = 1.0


@jit(fastmath=_FLAGS)
def _trig(m, n, p, qr, cs):
    """Cosine and sine of each revolute joint's angle over the block, ``cs[k, 0|1, i]``."""
    for k in range(n):
        if not p[3 + STRIDE * k] > 0.5:
            continue
        outside = False
        for i in range(m):
            outside |= not abs(qr[k, i]) <= SINCOS_MAX
        if outside:
            for i in range(m):
                cs[k, 0, i] = math.cos(qr[k, i])
                cs[k, 1, i] = math.sin(qr[k, i])
        else:
            for i in range(m):
                s, c = sincos_in_range(qr[k, i])
                cs[k, 0, i] = c
                cs[k, 1, i] = s


@jit(fastmath=_FLAGS)
def _block(m, q, dq, ddq, p, out, work):
    """The forces of ``m`` samples: ``q, dq, ddq`` and ``out`` of shape (m, n). The recursion of
    :func:`rnea`, each stage a loop over the block's samples; the body wrenches use the first
    moment ``m_k c_k``."""
    n = q.shape[1]
    qr, dqr, ddqr, cs, a, r, st, fm = work
    for i in range(m):
        for k in range(n):
            qr[k, i] = q[i, k]
            dqr[k, i] = dq[i, k]
            ddqr[k, i] = ddq[i, k]
    _trig(m, n, p, qr, cs)
    # st rows: omega (0-2), epsilon (3-5), gamma (6-8) of the previous body, in its frame.
    for i in range(m):
        for j in range(6):
            st[j, i] = 0.0
        st[6, i] = -p[0]
        st[7, i] = -p[1]
        st[8, i] = -p[2]
    for k in range(n):
        base = 3 + STRIDE * k
        rev = p[base] > 0.5
        # a_{k,k-1} (eq. 2-3) and r_{k,k-1} (in frame k-1) of every sample, kept for the way back.
        if rev:
            for i in range(m):
                c, s = cs[k, 0, i], cs[k, 1, i]
                for j in range(3):
                    a[k, j, i] = c * p[base + 1 + j] + s * p[base + 4 + j]
                    a[k, 3 + j, i] = c * p[base + 4 + j] - s * p[base + 1 + j]
                    a[k, 6 + j, i] = p[base + 7 + j]
                    r[k, j, i] = p[base + 10 + j]
        else:
            for i in range(m):
                for j in range(3):
                    a[k, j, i] = p[base + 1 + j]
                    a[k, 3 + j, i] = p[base + 4 + j]
                    a[k, 6 + j, i] = p[base + 7 + j]
                    r[k, j, i] = p[base + 10 + j] + qr[k, i] * p[base + 7 + j]
        mk = p[base + 13]
        c0, c1, c2 = mk * p[base + 14], mk * p[base + 15], mk * p[base + 16]
        j00, j01, j02 = p[base + 17], p[base + 18], p[base + 19]
        j10, j11, j12 = p[base + 20], p[base + 21], p[base + 22]
        j20, j21, j22 = p[base + 23], p[base + 24], p[base + 25]
        for i in range(m):
            w0, w1, w2 = st[0, i], st[1, i], st[2, i]
            e0, e1, e2 = st[3, i], st[4, i], st[5, i]
            g0, g1, g2 = st[6, i], st[7, i], st[8, i]
            r0, r1, r2 = r[k, 0, i], r[k, 1, i], r[k, 2, i]
            # eq. (5), (13): omega x r and the acceleration of O_k in frame k-1.
            p0 = w1 * r2 - w2 * r1
            p1 = w2 * r0 - w0 * r2
            p2 = w0 * r1 - w1 * r0
            h0 = g0 + (e1 * r2 - e2 * r1) + (w1 * p2 - w2 * p1)
            h1 = g1 + (e2 * r0 - e0 * r2) + (w2 * p0 - w0 * p2)
            h2 = g2 + (e0 * r1 - e1 * r0) + (w0 * p1 - w1 * p0)
            a00, a01, a02 = a[k, 0, i], a[k, 1, i], a[k, 2, i]
            a10, a11, a12 = a[k, 3, i], a[k, 4, i], a[k, 5, i]
            a20, a21, a22 = a[k, 6, i], a[k, 7, i], a[k, 8, i]
            # eq. (3), (11)-(12): the previous body's motion in frame k.
            wi0 = a00 * w0 + a01 * w1 + a02 * w2
            wi1 = a10 * w0 + a11 * w1 + a12 * w2
            wi2 = a20 * w0 + a21 * w1 + a22 * w2
            ek0 = a00 * e0 + a01 * e1 + a02 * e2
            ek1 = a10 * e0 + a11 * e1 + a12 * e2
            ek2 = a20 * e0 + a21 * e1 + a22 * e2
            gk0 = a00 * h0 + a01 * h1 + a02 * h2
            gk1 = a10 * h0 + a11 * h1 + a12 * h2
            gk2 = a20 * h0 + a21 * h1 + a22 * h2
            v, acc = dqr[k, i], ddqr[k, i]
            if rev:
                wi2 = wi2 + v
                ek0 = ek0 + v * wi1
                ek1 = ek1 - v * wi0
                ek2 = ek2 + acc
            else:
                gk0 = gk0 + 2.0 * v * wi1
                gk1 = gk1 - 2.0 * v * wi0
                gk2 = gk2 + acc
            st[0, i], st[1, i], st[2, i] = wi0, wi1, wi2
            st[3, i], st[4, i], st[5, i] = ek0, ek1, ek2
            st[6, i], st[7, i], st[8, i] = gk0, gk1, gk2
            # eq. (21), with c = m_k r_k^C and inertia = J^_k about O_k.
            x0 = wi1 * c2 - wi2 * c1
            x1 = wi2 * c0 - wi0 * c2
            x2 = wi0 * c1 - wi1 * c0
            fm[k, 0, i] = mk * gk0 + (ek1 * c2 - ek2 * c1) + (wi1 * x2 - wi2 * x1)
            fm[k, 1, i] = mk * gk1 + (ek2 * c0 - ek0 * c2) + (wi2 * x0 - wi0 * x2)
            fm[k, 2, i] = mk * gk2 + (ek0 * c1 - ek1 * c0) + (wi0 * x1 - wi1 * x0)
            y0 = j00 * wi0 + j01 * wi1 + j02 * wi2
            y1 = j10 * wi0 + j11 * wi1 + j12 * wi2
            y2 = j20 * wi0 + j21 * wi1 + j22 * wi2
            fm[k, 3, i] = (c1 * gk2 - c2 * gk1) + (j00 * ek0 + j01 * ek1 + j02 * ek2) + (wi1 * y2 - wi2 * y1)
            fm[k, 4, i] = (c2 * gk0 - c0 * gk2) + (j10 * ek0 + j11 * ek1 + j12 * ek2) + (wi2 * y0 - wi0 * y2)
            fm[k, 5, i] = (c0 * gk1 - c1 * gk0) + (j20 * ek0 + j21 * ek1 + j22 * ek2) + (wi0 * y1 - wi1 * y0)
    # eq. (20): the wrenches of bodies k..n-1 reduced at O_k, from the last body inwards.
    for k in range(n - 1, -1, -1):
        if k < n - 1:
            for i in range(m):
                f0, f1, f2 = fm[k + 1, 0, i], fm[k + 1, 1, i], fm[k + 1, 2, i]
                n0, n1, n2 = fm[k + 1, 3, i], fm[k + 1, 4, i], fm[k + 1, 5, i]
                a00, a01, a02 = a[k + 1, 0, i], a[k + 1, 1, i], a[k + 1, 2, i]
                a10, a11, a12 = a[k + 1, 3, i], a[k + 1, 4, i], a[k + 1, 5, i]
                a20, a21, a22 = a[k + 1, 6, i], a[k + 1, 7, i], a[k + 1, 8, i]
                r0, r1, r2 = r[k + 1, 0, i], r[k + 1, 1, i], r[k + 1, 2, i]
                b0 = a00 * f0 + a10 * f1 + a20 * f2
                b1 = a01 * f0 + a11 * f1 + a21 * f2
                b2 = a02 * f0 + a12 * f1 + a22 * f2
                fm[k, 0, i] += b0
                fm[k, 1, i] += b1
                fm[k, 2, i] += b2
                fm[k, 3, i] += (a00 * n0 + a10 * n1 + a20 * n2) + (r1 * b2 - r2 * b1)
                fm[k, 4, i] += (a01 * n0 + a11 * n1 + a21 * n2) + (r2 * b0 - r0 * b2)
                fm[k, 5, i] += (a02 * n0 + a12 * n1 + a22 * n2) + (r0 * b1 - r1 * b0)
        row = 5 if p[3 + STRIDE * k] > 0.5 else 2
        for i in range(m):
            out[i, k] = fm[k, row, i]


@jit
def _work(n):
    return (np.empty((n, BLOCK)), np.empty((n, BLOCK)), np.empty((n, BLOCK)), np.zeros((n, 2, BLOCK)),
            np.empty((n, 9, BLOCK)), np.empty((n, 3, BLOCK)), np.empty((9, BLOCK)), np.empty((n, 6, BLOCK)))


@jit(nogil=True)
def forces_serial(q, dq, ddq, p, out):
    """:func:`forces` on the calling thread only, without the GIL: for callers that share chunks
    among threads of their own (numba's parallel loops are not to be launched from several
    threads at once)."""
    samples, n = q.shape
    work = _work(n)
    for start in range(0, samples, BLOCK):
        stop = min(start + BLOCK, samples)
        _block(stop - start, q[start:stop], dq[start:stop], ddq[start:stop], p, out[start:stop], work)


@jit(parallel=True)
def forces(q, dq, ddq, p, out, workers):
    """Fill ``out`` (N, n) with the actuator forces of samples ``q, dq, ddq`` (N, n, C-contiguous),
    the blocks shared among ``workers`` threads; ``p`` the robot's tables (:func:`robot_tables`)."""
    samples, n = q.shape
    blocks = (samples + BLOCK - 1) // BLOCK
    workers = max(1, min(workers, blocks))
    for w in prange(workers):
        work = _work(n)
        for b in range(w * blocks // workers, (w + 1) * blocks // workers):
            start = b * BLOCK
            stop = min(start + BLOCK, samples)
            _block(stop - start, q[start:stop], dq[start:stop], ddq[start:stop], p, out[start:stop], work)


class Kernel:
    """One robot's single-state dynamics with its scratch arrays: ``M(q)``, ``h(q, dq)``, ``ddq``.

    Parameters
    ----------
    robot : Robot
    """

    def __init__(self, robot: Robot):
        self.robot = robot
        self.tables = robot_tables(robot)
        n = robot.n
        self._a = np.zeros((n, 3, 3))
        self._r = np.zeros((n, 3))
        self._work = np.zeros((n, 12))

    def mass_and_bias(self, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``M`` (n, n) and ``h`` (n,) at one state ``q``, ``dq`` (n,)."""
        n = self.robot.n
        M, h = np.zeros((n, n)), np.zeros(n)
        mass_and_bias(self.tables, np.asarray(q, float), np.asarray(dq, float), M, h, self._a, self._r, self._work)
        return M, h

    def inverse_dynamics(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """Actuator forces (n,) at one state."""
        out = np.zeros(self.robot.n)
        inverse_dynamics_one(self.tables, np.asarray(q, float), np.asarray(dq, float), np.asarray(ddq, float),
                             out, self._a, self._r, self._work)
        return out

    def point_and_jacobian(self, q: np.ndarray, body: int, point: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Position (3,) in T0 of a body point and its positional Jacobian (3, n)."""
        pos, jac = np.zeros(3), np.zeros((3, self.robot.n))
        point_and_jacobian(self.tables, np.asarray(q, float), body, np.asarray(point, float), pos, jac,
                           self._a, self._r, self._work)
        return pos, jac
