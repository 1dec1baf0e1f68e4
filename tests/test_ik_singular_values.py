"""The singular values of the IK's and the weld's Jacobians by compiled one-sided Jacobi rotations
(``serialdyn._singular``) against LAPACK's (``numpy.linalg.svd``), which they replace where numba is
installed: random matrices of every shape the solver and the diagnostics meet, graded spectra down to
the rounding error, rank-deficient and zero matrices, and the singularity flag on either side of
``SINGULAR_RTOL``."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import serialdyn._singular as singular
from serialdyn._singular import singular_values
from serialdyn.diagnostics import manipulability
from serialdyn.dynamics.single import compiled
from serialdyn.jacobians import SINGULAR_RTOL

ATOL_SIGMA = 1e-14
"""Both methods are backward stable: each singular value within a few ulp of ``sigma_max``
(measured: 2e-15 on 6 x 6), whatever its own size."""

SHAPES = [(6, 6), (3, 6), (5, 6), (6, 5), (6, 3), (3, 3), (2, 3), (1, 4), (1, 1)]


def random_with_spectrum(rng, samples: int, m: int, k: int, sigma: np.ndarray) -> np.ndarray:
    u = np.linalg.qr(rng.standard_normal((samples, m, m)))[0]
    v = np.linalg.qr(rng.standard_normal((samples, k, k)))[0]
    d = np.zeros((m, k))
    d[np.arange(sigma.size), np.arange(sigma.size)] = sigma
    return u @ d @ v


def assert_agree(a: np.ndarray) -> np.ndarray:
    got, ref = singular_values(a), np.linalg.svd(a, compute_uv=False)
    assert got.shape == ref.shape
    scale = np.maximum(ref[:, :1], 1e-300)
    assert np.all(np.abs(got - ref) <= ATOL_SIGMA * scale), float(np.max(np.abs(got - ref) / scale))
    assert np.all(np.diff(got, axis=1) <= 0.0)
    return got


@pytest.mark.parametrize("shape", SHAPES)
def test_random_matrices_agree(shape):
    rng = np.random.default_rng(sum(shape))
    assert_agree(rng.standard_normal((500, *shape)) * rng.uniform(1e-3, 1e3, (500, 1, 1)))


@pytest.mark.parametrize("m, k", [(6, 6), (3, 6), (5, 6)])
def test_graded_and_rank_deficient_spectra_agree(m, k):
    rng = np.random.default_rng(7)
    r = min(m, k)
    for sigma in (np.geomspace(2.0, 1e-13, r), np.r_[np.ones(r - 1), 0.0], np.r_[np.geomspace(1.0, 1e-4, r - 2),
                                                                                 0.0, 0.0]):
        got = assert_agree(random_with_spectrum(rng, 300, m, k, sigma))
        assert np.all(np.abs(got - sigma) <= ATOL_SIGMA * sigma[0])


def test_zero_and_empty_batches():
    assert np.array_equal(singular_values(np.zeros((3, 6, 6))), np.zeros((3, 6)))
    assert singular_values(np.zeros((0, 6, 6))).shape == (0, 6)


def test_the_singular_flag_is_the_same_on_either_side_of_the_threshold():
    rng = np.random.default_rng(11)
    sigma_max = 2.0
    for factor, singular_expected in ((0.5, True), (2.0, False)):
        sigma = np.r_[sigma_max, 1.0, 0.7, 0.3, 0.1, factor * SINGULAR_RTOL * sigma_max]
        jac = random_with_spectrum(rng, 200, 6, 6, sigma)
        flags = manipulability(jac, np.arange(200.0)).singular.singular
        assert np.all(flags == singular_expected)
        sv = np.linalg.svd(jac, compute_uv=False)
        assert np.array_equal(flags, sv[:, -1] / sv[:, 0] <= SINGULAR_RTOL)


def test_non_finite_matrices_go_to_lapack():
    a = np.ones((2, 3, 3))
    a[1, 0, 0] = np.nan
    with pytest.raises(np.linalg.LinAlgError):
        np.linalg.svd(a, compute_uv=False)
    with pytest.raises(np.linalg.LinAlgError):
        singular_values(a)


@pytest.mark.skipif(not compiled(), reason="the Jacobi kernel is compiled with numba (the jit extra)")
def test_the_compiled_kernel_is_what_runs(monkeypatch):
    a = np.random.default_rng(3).standard_normal((50, 6, 6))
    fast = singular_values(a)
    monkeypatch.setattr(singular, "_compiled", lambda: None)
    lapack = singular_values(a)
    assert not np.array_equal(fast, lapack)  # two algorithms: equal only to rounding
    assert np.all(np.abs(fast - lapack) <= ATOL_SIGMA * lapack[:, :1])


def test_a_weld_does_not_load_numba_for_its_kinematics():
    """The compiled poses, Jacobians and singular values serve where numba's kernels are loaded; a
    weld alone does not load them (their import costs a new process more than they save)."""
    code = ("import sys\n"
            "from serialdyn.weld import weld\n"
            "result = weld('ttr', 'examples/seams/ttr_line.toml', ik='numerical', time={'sample_rate': 50})\n"
            "assert result.ik.ratio.size == result.motion.samples\n"
            "print(sorted(m for m in ('numba', 'serialdyn.dynamics.kernel') if m in sys.modules))\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"
