"""Single-state dynamics for a control tick: the recursion on one state, compiled when numba is there.

A 1 kHz loop evaluates the mass matrix and the bias forces of one state several times per tick
(once in the controller, four times per Runge-Kutta step in the plant). The vectorised recursion
of :mod:`serialdyn.dynamics.newton_euler` is built for thousands of samples at once; on a single
state its array set-up costs far more than its arithmetic. Here the same Newton-Euler recursion
(equal to the paper's eq. 20-21, as the tests of the dynamics package hold) runs on scalars:

- forward, in frame k: ``omega_k = a_{k,k-1} omega_{k-1} (+ dq_k u3)``,
  ``epsilon_k = a_{k,k-1} epsilon_{k-1} (+ ddq_k u3 + a_{k,k-1} omega_{k-1} x dq_k u3)``,
  ``gamma_k = a_{k,k-1} (gamma_{k-1} + epsilon_{k-1} x r + omega_{k-1} x (omega_{k-1} x r))
  (+ ddq_k u3 + 2 omega_k x dq_k u3)`` (brackets: revolute / prismatic), ``gamma_0 = -g``;
- backward: ``f_k = m_k (gamma_k + epsilon_k x c_k + omega_k x (omega_k x c_k)) + a^T f_{k+1}``,
  ``n_k = J_k epsilon_k + omega_k x J_k omega_k + m_k c_k x gamma_k + a^T n_{k+1} + r x a^T f_{k+1}``,
  and the joint force is ``u3 . f_k`` or ``u3 . n_k``.

``h = ID(q, dq, 0)``; column j of ``M`` is the force for ``ddq = e_j`` from rest without gravity,
which :func:`composite_mass_matrix` obtains from composite bodies in one sweep.
With numba (the ``jit`` extra) every function here is compiled on first use (and cached on disk);
without it they run as plain Python, slowly but with the same results. The tests hold them equal
to :mod:`serialdyn.dynamics.forward`.
"""

from __future__ import annotations

import math

import numpy as np

from serialdyn.model import JointType, Robot

try:
    import numba

    def jit(fn):
        return numba.njit(cache=True, error_model="numpy")(fn)

    COMPILED = True
except ImportError:  # the jit extra is absent: same code, interpreted
    def jit(fn):
        return fn

    COMPILED = False


def chain_arrays(robot: Robot) -> tuple[np.ndarray, ...]:
    """The robot as arrays for the kernels: ``(revolute (n,) int, rotation (n, 3, 3), offset (n, 3),
    mass (n,), com (n, 3), inertia about O_k (n, 3, 3), gravity (3,))``."""
    b = robot.bodies
    return (
        np.array([1 if x.joint is JointType.REVOLUTE else 0 for x in b], dtype=np.int64),
        np.array([x.rotation for x in b], dtype=float),
        np.array([x.offset for x in b], dtype=float),
        np.array([x.mass for x in b], dtype=float),
        np.array([x.com for x in b], dtype=float),
        np.array([x.inertia for x in b], dtype=float),
        np.array(robot.gravity, dtype=float),
    )


@jit
def placements(revolute, rotation, offset, q, a, r):
    """Fill ``a[k] = a_{k,k-1}`` (3, 3) and ``r[k] = r_{k,k-1}`` (3,), O_k in frame k-1, for ``q``."""
    n = q.shape[0]
    for k in range(n):
        if revolute[k]:
            c = math.cos(q[k])
            s = math.sin(q[k])
            for j in range(3):
                a[k, 0, j] = c * rotation[k, 0, j] + s * rotation[k, 1, j]
                a[k, 1, j] = -s * rotation[k, 0, j] + c * rotation[k, 1, j]
                a[k, 2, j] = rotation[k, 2, j]
                r[k, j] = offset[k, j]
        else:
            for i in range(3):
                for j in range(3):
                    a[k, i, j] = rotation[k, i, j]
            for j in range(3):
                # O_k moves by q_k along u3 of frame k: a_k^T u3 in frame k-1.
                r[k, j] = offset[k, j] + q[k] * rotation[k, 2, j]


@jit
def _cross(u0, u1, u2, v0, v1, v2):
    return u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0


@jit
def rnea(revolute, mass, com, inertia, a, r, g, dq, ddq, out, work):
    """Joint forces ``out`` (n,) of one state by Newton-Euler, with placements ``a``, ``r`` already
    filled by :func:`placements`; ``g`` (3,) is gravity in T0 (zeros for none); ``work`` (n, 12)."""
    n = dq.shape[0]
    w0 = w1 = w2 = 0.0
    e0 = e1 = e2 = 0.0
    y0, y1, y2 = -g[0], -g[1], -g[2]
    for k in range(n):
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
        if revolute[k]:
            # epsilon += omega x (dq u3) = dq (omega_y, -omega_x, 0)
            ne2 += ddq[k]
            ne0 += dq[k] * nw1
            ne1 -= dq[k] * nw0
            nw2 += dq[k]
        else:
            # gamma += ddq u3 + 2 omega x (dq u3)
            ny2 += ddq[k]
            ny0 += 2.0 * dq[k] * nw1
            ny1 -= 2.0 * dq[k] * nw0
        w0, w1, w2 = nw0, nw1, nw2
        e0, e1, e2 = ne0, ne1, ne2
        y0, y1, y2 = ny0, ny1, ny2
        # force and moment about O_k of body k alone
        m = mass[k]
        cx, cy, cz = com[k, 0], com[k, 1], com[k, 2]
        d0, d1, d2 = _cross(e0, e1, e2, cx, cy, cz)
        work[k, 0] = m * (y0 + d0)
        work[k, 1] = m * (y1 + d1)
        work[k, 2] = m * (y2 + d2)
        t0, t1, t2 = _cross(w0, w1, w2, cx, cy, cz)
        c0, c1, c2 = _cross(w0, w1, w2, t0, t1, t2)
        work[k, 0] += m * c0
        work[k, 1] += m * c1
        work[k, 2] += m * c2
        je0 = inertia[k, 0, 0] * e0 + inertia[k, 0, 1] * e1 + inertia[k, 0, 2] * e2
        je1 = inertia[k, 1, 0] * e0 + inertia[k, 1, 1] * e1 + inertia[k, 1, 2] * e2
        je2 = inertia[k, 2, 0] * e0 + inertia[k, 2, 1] * e1 + inertia[k, 2, 2] * e2
        h0, h1, h2 = _cross(cx, cy, cz, y0, y1, y2)
        work[k, 3] = je0 + m * h0
        work[k, 4] = je1 + m * h1
        work[k, 5] = je2 + m * h2
        jw0 = inertia[k, 0, 0] * w0 + inertia[k, 0, 1] * w1 + inertia[k, 0, 2] * w2
        jw1 = inertia[k, 1, 0] * w0 + inertia[k, 1, 1] * w1 + inertia[k, 1, 2] * w2
        jw2 = inertia[k, 2, 0] * w0 + inertia[k, 2, 1] * w1 + inertia[k, 2, 2] * w2
        g0, g1, g2 = _cross(w0, w1, w2, jw0, jw1, jw2)
        work[k, 3] += g0
        work[k, 4] += g1
        work[k, 5] += g2
    f0 = f1 = f2 = 0.0
    n0 = n1 = n2 = 0.0
    for k in range(n - 1, -1, -1):
        if k < n - 1:
            # a_{k+1,k}^T carries the outer body's force into frame k
            tf0 = a[k + 1, 0, 0] * f0 + a[k + 1, 1, 0] * f1 + a[k + 1, 2, 0] * f2
            tf1 = a[k + 1, 0, 1] * f0 + a[k + 1, 1, 1] * f1 + a[k + 1, 2, 1] * f2
            tf2 = a[k + 1, 0, 2] * f0 + a[k + 1, 1, 2] * f1 + a[k + 1, 2, 2] * f2
            tn0 = a[k + 1, 0, 0] * n0 + a[k + 1, 1, 0] * n1 + a[k + 1, 2, 0] * n2
            tn1 = a[k + 1, 0, 1] * n0 + a[k + 1, 1, 1] * n1 + a[k + 1, 2, 1] * n2
            tn2 = a[k + 1, 0, 2] * n0 + a[k + 1, 1, 2] * n1 + a[k + 1, 2, 2] * n2
            m0, m1, m2 = _cross(r[k + 1, 0], r[k + 1, 1], r[k + 1, 2], tf0, tf1, tf2)
            f0, f1, f2 = work[k, 0] + tf0, work[k, 1] + tf1, work[k, 2] + tf2
            n0, n1, n2 = work[k, 3] + tn0 + m0, work[k, 4] + tn1 + m1, work[k, 5] + tn2 + m2
        else:
            f0, f1, f2 = work[k, 0], work[k, 1], work[k, 2]
            n0, n1, n2 = work[k, 3], work[k, 4], work[k, 5]
        out[k] = n2 if revolute[k] else f2


@jit
def composite_mass_matrix(revolute, mass, com, inertia, a, r, M, work):
    """Fill ``M`` (n, n) by composite bodies, with placements ``a``, ``r`` filled; ``work`` (n, 12).

    Bodies k..n-1 moving rigidly with joint k form a composite of mass ``m``, first moment ``s``
    and inertia ``J`` about O_k in frame k, built from the outermost body inwards (parallel axes:
    ``J_k = R J_{k+1} R^T + m (|r|^2 I - r r^T) + 2 (r . sigma) I - r sigma^T - sigma r^T`` with
    ``R = a_{k+1,k}^T``, ``r = r_{k+1,k}`` and ``sigma = R s_{k+1}``). A unit acceleration of joint
    j from rest moves that composite alone: its wrench about O_j, ``(u3 x s, J u3)`` for a revolute
    joint and ``(m u3, s x u3)`` for a prismatic one, carried inwards gives column j of M, the
    same as the recursion with ``ddq = e_j``, ``dq = 0`` and no gravity."""
    n = mass.shape[0]
    for k in range(n - 1, -1, -1):
        m = mass[k]
        s0, s1, s2 = m * com[k, 0], m * com[k, 1], m * com[k, 2]
        j00, j11, j22 = inertia[k, 0, 0], inertia[k, 1, 1], inertia[k, 2, 2]
        j01, j02, j12 = inertia[k, 0, 1], inertia[k, 0, 2], inertia[k, 1, 2]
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
        if revolute[j]:
            f0, f1, f2 = -s1, s0, 0.0
            n0, n1, n2 = work[j, 8], work[j, 9], work[j, 6]
            M[j, j] = n2
        else:
            f0, f1, f2 = 0.0, 0.0, m
            n0, n1, n2 = s1, -s0, 0.0
            M[j, j] = f2
        for i in range(j - 1, -1, -1):
            # carry the wrench from frame i + 1 (about O_{i+1}) to frame i (about O_i)
            tf0 = a[i + 1, 0, 0] * f0 + a[i + 1, 1, 0] * f1 + a[i + 1, 2, 0] * f2
            tf1 = a[i + 1, 0, 1] * f0 + a[i + 1, 1, 1] * f1 + a[i + 1, 2, 1] * f2
            tf2 = a[i + 1, 0, 2] * f0 + a[i + 1, 1, 2] * f1 + a[i + 1, 2, 2] * f2
            tn0 = a[i + 1, 0, 0] * n0 + a[i + 1, 1, 0] * n1 + a[i + 1, 2, 0] * n2
            tn1 = a[i + 1, 0, 1] * n0 + a[i + 1, 1, 1] * n1 + a[i + 1, 2, 1] * n2
            tn2 = a[i + 1, 0, 2] * n0 + a[i + 1, 1, 2] * n1 + a[i + 1, 2, 2] * n2
            m0, m1, m2 = _cross(r[i + 1, 0], r[i + 1, 1], r[i + 1, 2], tf0, tf1, tf2)
            f0, f1, f2 = tf0, tf1, tf2
            n0, n1, n2 = tn0 + m0, tn1 + m1, tn2 + m2
            v = n2 if revolute[i] else f2
            M[i, j] = v
            M[j, i] = v


@jit
def mass_and_bias(revolute, rotation, offset, mass, com, inertia, gravity, q, dq, M, h, a, r, work):
    """Fill ``M`` (n, n) and ``h`` (n,) at one state; ``a`` (n, 3, 3), ``r`` (n, 3), ``work`` (n, 12)
    are scratch. Gravity is in ``h``."""
    placements(revolute, rotation, offset, q, a, r)
    composite_mass_matrix(revolute, mass, com, inertia, a, r, M, work)
    still = work[:, 10]
    for j in range(q.shape[0]):
        still[j] = 0.0
    rnea(revolute, mass, com, inertia, a, r, gravity, dq, still, h, work)


@jit
def inverse_dynamics_one(revolute, rotation, offset, mass, com, inertia, gravity, q, dq, ddq, out, a, r, work):
    """Actuator forces ``out`` (n,) of one state, N or N m (eq. 20-21 by Newton-Euler)."""
    placements(revolute, rotation, offset, q, a, r)
    rnea(revolute, mass, com, inertia, a, r, gravity, dq, ddq, out, work)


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
def point_and_jacobian(revolute, rotation, offset, q, body, point, p, jac, a, r, work):
    """Position ``p`` (3,) in T0 of ``point`` (frame ``body``) and its positional Jacobian ``jac``
    (3, n) in T0; joints beyond ``body`` get zero columns. ``work`` (n, 12) is scratch."""
    n = q.shape[0]
    placements(revolute, rotation, offset, q, a, r)
    # R = a_{k0}^T (columns: the axes of frame k in T0), o = O_k in T0
    R00, R01, R02, R10, R11, R12, R20, R21, R22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    o0 = o1 = o2 = 0.0
    for k in range(body + 1):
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
        work[k, 3], work[k, 4], work[k, 5] = R02, R12, R22
    p[0] = o0 + R00 * point[0] + R01 * point[1] + R02 * point[2]
    p[1] = o1 + R10 * point[0] + R11 * point[1] + R12 * point[2]
    p[2] = o2 + R20 * point[0] + R21 * point[1] + R22 * point[2]
    for j in range(n):
        if j > body:
            jac[0, j] = jac[1, j] = jac[2, j] = 0.0
        elif revolute[j]:
            c0, c1, c2 = _cross(work[j, 3], work[j, 4], work[j, 5],
                                p[0] - work[j, 0], p[1] - work[j, 1], p[2] - work[j, 2])
            jac[0, j], jac[1, j], jac[2, j] = c0, c1, c2
        else:
            jac[0, j], jac[1, j], jac[2, j] = work[j, 3], work[j, 4], work[j, 5]


class Kernel:
    """One robot's single-state dynamics with its scratch arrays: ``M(q)``, ``h(q, dq)``, ``ddq``.

    Parameters
    ----------
    robot : Robot
    """

    def __init__(self, robot: Robot):
        self.robot = robot
        self.chain = chain_arrays(robot)
        n = robot.n
        self._a = np.zeros((n, 3, 3))
        self._r = np.zeros((n, 3))
        self._work = np.zeros((n, 12))

    def mass_and_bias(self, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``M`` (n, n) and ``h`` (n,) at one state ``q``, ``dq`` (n,)."""
        n = self.robot.n
        M, h = np.zeros((n, n)), np.zeros(n)
        mass_and_bias(*self.chain, np.asarray(q, float), np.asarray(dq, float), M, h, self._a, self._r, self._work)
        return M, h

    def inverse_dynamics(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """Actuator forces (n,) at one state."""
        out = np.zeros(self.robot.n)
        inverse_dynamics_one(*self.chain, np.asarray(q, float), np.asarray(dq, float), np.asarray(ddq, float),
                             out, self._a, self._r, self._work)
        return out

    def point_and_jacobian(self, q: np.ndarray, body: int, point: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Position (3,) in T0 of a body point and its positional Jacobian (3, n)."""
        p, jac = np.zeros(3), np.zeros((3, self.robot.n))
        rev, rot, off = self.chain[:3]
        point_and_jacobian(rev, rot, off, np.asarray(q, float), body, np.asarray(point, float), p, jac,
                           self._a, self._r, self._work)
        return p, jac
