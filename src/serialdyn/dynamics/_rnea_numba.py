"""The numba kernel of :mod:`serialdyn.dynamics.compiled` (imported only where numba is installed).

One function, :func:`forces`, runs eq. (3)-(7), (11)-(14) and (20)-(21) of the seed paper for any
serial chain: the robot is data (joint types, constant rotations and offsets, masses, first
moments, inertias about the origins, gravity), so nothing is generated or compiled per robot.
numba compiles it once per machine and keeps it in its cache (``cache=True``).

Samples are taken in blocks of :data:`BLOCK`; within a block each stage of the recursion is a
loop over the block's samples with unit stride, which LLVM vectorises, with sine and cosine from
:func:`serialdyn._fasttrig.sincos_in_range` (the C library's where an angle exceeds its range).
Blocks are shared among ``workers`` threads (``numba.prange``), each with its own work arrays.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from serialdyn._fasttrig import SINCOS_MAX, sincos_in_range

BLOCK = 64
"""Samples per block: the block's work arrays (about 0.1 MB for 12 joints) stay in cache."""

_FLAGS = {"contract"}
"""Products and sums may fuse into FMA instructions (as in the generated kernels): each result
stays within a few ulp of the unfused one."""


@numba.njit(fastmath=_FLAGS, error_model="numpy", cache=True)
def _trig(m, n, revolute, qr, cs):
    """Cosine and sine of each revolute joint's angle over the block, ``cs[k, 0|1, i]``."""
    for k in range(n):
        if not revolute[k]:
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


@numba.njit(fastmath=_FLAGS, error_model="numpy", cache=True)
def _block(m, q, dq, ddq, revolute, rot, off, mass, first, inertia, gravity, out, work):
    """The forces of ``m`` samples: ``q, dq, ddq`` and ``out`` of shape (m, n)."""
    n = q.shape[1]
    qr, dqr, ddqr, cs, a, r, st, fm = work
    for i in range(m):
        for k in range(n):
            qr[k, i] = q[i, k]
            dqr[k, i] = dq[i, k]
            ddqr[k, i] = ddq[i, k]
    _trig(m, n, revolute, qr, cs)
    # st rows: omega (0-2), epsilon (3-5), gamma (6-8) of the previous body, in its frame. The
    # base's acceleration is -g: then gamma already holds gamma_k0 - a_k0 g_0 of eq. (21).
    for i in range(m):
        for j in range(6):
            st[j, i] = 0.0
        st[6, i] = -gravity[0]
        st[7, i] = -gravity[1]
        st[8, i] = -gravity[2]
    for k in range(n):
        # a_{k,k-1} (eq. 2-3) and r_{k,k-1} (in frame k-1) of every sample, kept for the way back.
        if revolute[k]:
            for i in range(m):
                c, s = cs[k, 0, i], cs[k, 1, i]
                for j in range(3):
                    a[k, j, i] = c * rot[k, 0, j] + s * rot[k, 1, j]
                    a[k, 3 + j, i] = c * rot[k, 1, j] - s * rot[k, 0, j]
                    a[k, 6 + j, i] = rot[k, 2, j]
                    r[k, j, i] = off[k, j]
        else:
            for i in range(m):
                for j in range(3):
                    a[k, j, i] = rot[k, 0, j]
                    a[k, 3 + j, i] = rot[k, 1, j]
                    a[k, 6 + j, i] = rot[k, 2, j]
                    r[k, j, i] = off[k, j] + qr[k, i] * rot[k, 2, j]
        rev = revolute[k]
        mk = mass[k]
        c0, c1, c2 = first[k, 0], first[k, 1], first[k, 2]
        j00, j01, j02 = inertia[k, 0, 0], inertia[k, 0, 1], inertia[k, 0, 2]
        j10, j11, j12 = inertia[k, 1, 0], inertia[k, 1, 1], inertia[k, 1, 2]
        j20, j21, j22 = inertia[k, 2, 0], inertia[k, 2, 1], inertia[k, 2, 2]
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
            # eq. (21), with first = m_k r_k^C and inertia = J^_k about O_k.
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
        row = 5 if revolute[k] else 2
        for i in range(m):
            out[i, k] = fm[k, row, i]


@numba.njit(fastmath=_FLAGS, error_model="numpy", cache=True)
def _work(n):
    return (np.empty((n, BLOCK)), np.empty((n, BLOCK)), np.empty((n, BLOCK)), np.zeros((n, 2, BLOCK)),
            np.empty((n, 9, BLOCK)), np.empty((n, 3, BLOCK)), np.empty((9, BLOCK)), np.empty((n, 6, BLOCK)))


@numba.njit(nogil=True, error_model="numpy", cache=True)
def forces_serial(q, dq, ddq, revolute, rot, off, mass, first, inertia, gravity, out):
    """:func:`forces` on the calling thread only, without the GIL: for callers that share chunks
    among threads of their own (numba's parallel loops are not to be launched from several
    threads at once)."""
    samples, n = q.shape
    work = _work(n)
    for start in range(0, samples, BLOCK):
        stop = min(start + BLOCK, samples)
        _block(stop - start, q[start:stop], dq[start:stop], ddq[start:stop], revolute, rot, off, mass, first,
               inertia, gravity, out[start:stop], work)


@numba.njit(parallel=True, error_model="numpy", cache=True)
def forces(q, dq, ddq, revolute, rot, off, mass, first, inertia, gravity, out, workers):
    """Fill ``out`` (N, n) with the actuator forces of samples ``q, dq, ddq`` (N, n, C-contiguous),
    the blocks shared among ``workers`` threads.

    ``revolute`` (n,) bool, ``rot`` (n, 3, 3), ``off`` (n, 3), ``mass`` (n,), ``first`` (n, 3) the
    first moments m_k r_k^C, ``inertia`` (n, 3, 3) about O_k, ``gravity`` (3,) in T0.
    """
    samples, n = q.shape
    blocks = (samples + BLOCK - 1) // BLOCK
    workers = max(1, min(workers, blocks))
    for w in numba.prange(workers):
        work = _work(n)
        for b in range(w * blocks // workers, (w + 1) * blocks // workers):
            start = b * BLOCK
            stop = min(start + BLOCK, samples)
            _block(stop - start, q[start:stop], dq[start:stop], ddq[start:stop], revolute, rot, off, mass, first,
                   inertia, gravity, out[start:stop], work)
