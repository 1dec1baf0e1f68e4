"""Singular values of many small matrices (Jacobians, (N, m, k) with m, k of a few): by one-sided
Jacobi rotations compiled with numba where its kernels are loaded, by LAPACK (``numpy.linalg.svd``)
otherwise.

One-sided Jacobi (Hestenes) rotates pairs of columns of the matrix (of its transpose when it has
fewer rows than columns) until every pair is orthogonal to the working precision; the singular
values are then the norms of the columns. It is backward stable like LAPACK's bidiagonal QR (an
error of a few ulp of ``sigma_max`` on every singular value, and no worse on the small ones: it
never forms ``A^T A``, whose eigenvalues would lose ``sigma_min`` below ``sqrt(eps) sigma_max``),
and for a 6 x 6 Jacobian a few sweeps of 15 rotations cost a fraction of LAPACK's call per matrix.
"""

from __future__ import annotations

import sys

import numpy as np

JACOBI_SWEEPS = 60
"""Most sweeps over all column pairs; convergence is quadratic, a 6 x 6 matrix takes 5 to 8."""

KERNEL_MODULE = "serialdyn.dynamics.kernel"
"""The module of numba's kernels. The compiled path serves where it is already loaded: loading it
(numba's import, the kernels' cache) costs a new process more than it saves on one weld."""

_KERNEL = None


def _compiled():
    """The compiled kernel where numba's kernels are loaded in this process (see
    :data:`KERNEL_MODULE`), else None."""
    global _KERNEL
    if KERNEL_MODULE not in sys.modules:
        return None
    if _KERNEL is None:
        from serialdyn.dynamics.single import compiled

        if not compiled():
            _KERNEL = False
        else:
            from serialdyn.dynamics.kernel import jit

            _KERNEL = jit(_jacobi_batch)
    return _KERNEL or None


def _jacobi_batch(a, out, work, norms):
    """``out[s]`` (c,) the singular values, descending, of ``a[s]`` (L, c) with L >= c; ``work`` (L, c)
    and ``norms`` (c,) scratch."""
    samples, length, cols = a.shape
    tol = 4.0 * length * 2.220446049250313e-16
    for s in range(samples):
        for i in range(length):
            for j in range(cols):
                work[i, j] = a[s, i, j]
        for _ in range(JACOBI_SWEEPS):
            # The squared column norms, exact at each sweep's start and carried through its rotations
            # (a rotation by t moves t * gamma from one to the other).
            for j in range(cols):
                norm = 0.0
                for i in range(length):
                    norm += work[i, j] * work[i, j]
                norms[j] = norm
            rotated = False
            for p in range(cols - 1):
                for q in range(p + 1, cols):
                    gamma = 0.0
                    for i in range(length):
                        gamma += work[i, p] * work[i, q]
                    alpha, beta = norms[p], norms[q]
                    if gamma == 0.0 or abs(gamma) <= tol * np.sqrt(alpha * beta):
                        continue
                    rotated = True
                    zeta = (beta - alpha) / (2.0 * gamma)
                    t = (1.0 if zeta >= 0.0 else -1.0) / (abs(zeta) + np.sqrt(1.0 + zeta * zeta))
                    c = 1.0 / np.sqrt(1.0 + t * t)
                    sn = c * t
                    for i in range(length):
                        wp, wq = work[i, p], work[i, q]
                        work[i, p] = c * wp - sn * wq
                        work[i, q] = sn * wp + c * wq
                    norms[p] = alpha - t * gamma
                    norms[q] = beta + t * gamma
            if not rotated:
                break
        for j in range(cols):
            norm = 0.0
            for i in range(length):
                norm += work[i, j] * work[i, j]
            out[s, j] = np.sqrt(norm)
        # insertion sort, descending: c is a few
        for j in range(1, cols):
            v = out[s, j]
            k = j - 1
            while k >= 0 and out[s, k] < v:
                out[s, k + 1] = out[s, k]
                k -= 1
            out[s, k + 1] = v


def singular_values(a: np.ndarray) -> np.ndarray:
    """The singular values of each matrix of ``a`` (N, m, k), descending: shape (N, min(m, k)), in the
    unit of ``a``'s entries; what ``numpy.linalg.svd(a, compute_uv=False)`` gives, to rounding.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn._singular import singular_values
    >>> print(singular_values(np.array([[[0.0, 2.0], [3.0, 0.0], [0.0, 0.0]]])))
    [[3. 2.]]
    """
    a = np.asarray(a, dtype=float)
    kernel = _compiled()
    if kernel is None or a.shape[0] == 0 or not np.isfinite(a).all():
        return np.linalg.svd(a, compute_uv=False)
    # Columns are the shorter side: the singular values of A and of A^T are the same.
    work_on = np.ascontiguousarray(a if a.shape[1] >= a.shape[2] else np.swapaxes(a, 1, 2))
    out = np.empty((a.shape[0], work_on.shape[2]))
    kernel(work_on, out, np.empty(work_on.shape[1:]), np.empty(work_on.shape[2]))
    return out
