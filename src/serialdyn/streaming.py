"""Long motions in chunks: from time samples to actuator forces without holding the whole motion.

A motion of 1e7 samples of a 3-joint robot takes 0.7 GiB as q, dq and ddq, and the kinematics
of the recursion several times that. :func:`stream_inverse_dynamics` instead takes a function
that evaluates the motion at given times (a seam with its time law, a spline, the paper's
``ttr_motion_at``) and runs it chunk by chunk, the chunks shared among threads: only the time
samples and the forces, shape (N, n), are ever held whole. Every stage is element-wise in the
samples, so the forces are the same bit for bit whatever the chunk and the threads (for a method
whose value at a sample depends only on that sample, as all of serialdyn's do).

For runs that keep no array of every sample, summaries gathered chunk by chunk, the same to the
bit whatever the chunks: sums (:class:`BlockSum`), the samples a figure draws
(:class:`EnvelopeSamples`), the singular instants of a Jacobian (:class:`SingularRuns`), and the
time grid of ``np.linspace`` a chunk at a time (:func:`linspace_chunk`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from serialdyn.dynamics import AUTO, Method, recursion_tier
from serialdyn.dynamics.common import JointForces, check_finite
from serialdyn.finite import NonFiniteError
from serialdyn.model import Robot
from serialdyn.motion.core import Motion
from serialdyn.parallel import cpu_count, keep_freed_memory, run_chunks, small_pages
from serialdyn.progress import bar

STREAM_CHUNK = 16384
"""Time samples per chunk: a chunk's motion and kinematics stay within a few MB (cache-sized),
and the per-chunk Python overhead (about 20 µs) stays below 2 ns per sample."""


def _chunk_forces(robot: Robot, method: Method) -> Callable[[Motion], np.ndarray]:
    """The forces of one chunk by ``method``, on the calling thread only."""
    if method is Method.COMPILED:
        from serialdyn.dynamics.compiled import compiled_forces

        return lambda m: compiled_forces(robot, m.q, m.dq, m.ddq, threads=1)
    if method is Method.GENERATED:
        from serialdyn.codegen import inverse_dynamics_kernel

        # The NumPy variant: the numba one is a parallel loop of its own, not to be launched from
        # several threads at once.
        kernel = inverse_dynamics_kernel(robot)
        return lambda m: kernel(m.q, m.dq, m.ddq, backend="numpy")
    if method is Method.VIRTUAL_POWERS:
        from serialdyn.dynamics.powers import virtual_powers

        return lambda m: virtual_powers(robot, m, threads=1).Q
    from serialdyn.dynamics import METHODS

    return lambda m: METHODS[method](robot, m).Q


def stream_inverse_dynamics(robot: Robot, motion_at: Callable[[np.ndarray], Motion], t: np.ndarray,
                            method: Method | str = AUTO, chunk: int = STREAM_CHUNK,
                            threads: int | None = None) -> JointForces:
    """Actuator forces and torques at the times ``t``, the motion evaluated chunk by chunk.

    Parameters
    ----------
    robot : Robot
    motion_at : callable
        ``motion_at(t_chunk) -> Motion`` with ``robot.n`` joints, for any slice ``t_chunk`` of ``t``.
    t : array_like, shape (N,)
        Time, s, strictly increasing.
    method : Method or str
        As in :func:`serialdyn.dynamics.inverse_dynamics`; ``"auto"`` (the default) takes the
        faster recursion (:func:`serialdyn.dynamics.recursion_tier`). The generated kernels run
        with their NumPy variant here.
    chunk : int
        Time samples per chunk; the result does not depend on it.
    threads : int, optional
        Threads that share the chunks (default: the CPUs available to the process); the result
        does not depend on it. Over more than one chunk the process keeps the memory it frees
        (:func:`serialdyn.parallel.keep_freed_memory`).

    Returns
    -------
    JointForces
        ``Q`` of shape (N, n), N or N m; ``method`` names the method that ran.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.dynamics import inverse_dynamics
    >>> from serialdyn.robots.ttr import ttr_motion_at, ttr_robot
    >>> robot, t = ttr_robot(), np.linspace(0.0, 8.0, 801)
    >>> from serialdyn.robots.ttr import TTRParameters
    >>> def motion_at(t_chunk):
    ...     return ttr_motion_at(TTRParameters(), t_chunk)
    >>> streamed = stream_inverse_dynamics(robot, motion_at, t, method="virtual-powers", chunk=100)
    >>> streamed.Q.shape
    (801, 3)
    >>> bool(np.allclose(streamed.Q, inverse_dynamics(robot, motion_at(t), "virtual-powers").Q))
    True
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.shape[0] < 1:
        raise ValueError(f"t: expected the time samples as an array (N,) with N >= 1, got shape {t.shape}")
    if chunk < 1:
        raise ValueError(f"chunk must be a positive number of samples, got {chunk}")
    if threads is not None and threads < 1:
        raise ValueError(f"threads must be a positive number, got {threads}")
    samples = t.shape[0]
    key = recursion_tier(robot) if method == AUTO else Method(method)
    forces = _chunk_forces(robot, key)
    if samples > chunk:
        # Every chunk allocates its motion and kinematics again: the same memory, reused.
        keep_freed_memory()
    with small_pages():
        out = np.empty((samples, robot.n))

    with bar(samples, f"{robot.name}: inverse dynamics") as progress:
        def work(start: int) -> None:
            stop = min(start + chunk, samples)
            motion = motion_at(t[start:stop])
            motion.require_joints(robot)
            if motion.samples != stop - start:
                raise ValueError(f"motion_at gave {motion.samples} samples for {stop - start} times")
            try:
                out[start:stop] = forces(motion)
            except NonFiniteError as exc:
                raise exc.shifted(start) from None
            progress.update(stop - start)

        run_chunks(work, range(0, samples, chunk), cpu_count() if threads is None else threads)
    check_finite(out, robot.joint_names, t, f"{robot.name}: {key.value} force")
    return JointForces.of(robot, t, out, key.value)


# -- summaries accumulated chunk by chunk ----------------------------------------------------------

def linspace_chunk(start: float, stop: float, samples: int, a: int, b: int) -> np.ndarray:
    """``np.linspace(start, stop, samples)[a:b]``, the same to the bit, without the other samples.

    Examples
    --------
    >>> import numpy as np
    >>> whole = np.linspace(0.0, 8.0, 1001)
    >>> bool((np.concatenate([linspace_chunk(0.0, 8.0, 1001, a, min(a + 64, 1001))
    ...                       for a in range(0, 1001, 64)]) == whole).all())
    True
    """
    if samples == 1:
        return np.full(b - a, float(start))
    # np.linspace: arange(samples) * step + start, its last sample set to stop exactly.
    step = (stop - start) / (samples - 1)
    t = np.arange(a, b, dtype=float) * step + start
    if b == samples and b > a:
        t[-1] = stop
    return t


SUM_BLOCK = 4096
"""Terms summed together by :class:`BlockSum` (NumPy's sum over a fixed block, the blocks exactly)."""


class BlockSum:
    """Sums of terms pushed in order in chunks, the same to the bit however the terms are chunked.

    The terms go into fixed blocks of :data:`SUM_BLOCK` rows counted from the first term; each full
    block is summed by NumPy, and the block sums are added exactly (``math.fsum``), so that the
    result depends only on the terms, not on where the chunks start.

    Examples
    --------
    >>> import numpy as np
    >>> terms = np.random.default_rng(1).normal(size=(10000, 2))
    >>> a, b = BlockSum(2), BlockSum(2)
    >>> a.add(terms)
    >>> for k in range(0, 10000, 7):
    ...     b.add(terms[k:k + 7])
    >>> bool((a.total() == b.total()).all()), bool(np.allclose(a.total(), terms.sum(axis=0)))
    (True, True)
    """

    def __init__(self, width: int, block: int = SUM_BLOCK) -> None:
        self._buffer = np.zeros((block, width))
        self._filled = 0
        self._sums: list[np.ndarray] = []

    def add(self, terms: np.ndarray) -> None:
        """Push the terms (k, width), in order."""
        block = self._buffer.shape[0]
        k = 0
        while k < len(terms):
            take = min(block - self._filled, len(terms) - k)
            self._buffer[self._filled:self._filled + take] = terms[k:k + take]
            self._filled += take
            k += take
            if self._filled == block:
                self._sums.append(self._buffer.sum(axis=0))
                self._filled = 0

    def total(self) -> np.ndarray:
        """The sum of every term pushed, shape (width,)."""
        import math

        sums = [*self._sums, self._buffer[:self._filled].sum(axis=0)]
        return np.array([math.fsum(s[j] for s in sums) for j in range(self._buffer.shape[1])])


class EnvelopeSamples:
    """The samples that a line drawn over ``columns`` pixel columns shows, gathered chunk by chunk.

    For each series, each column of ``[x0, x1]`` keeps its first smallest and first largest
    sample (as :func:`serialdyn.figures.reduce.envelope` over the whole series), and the first and
    last samples are kept; :meth:`result` gives the union over the series, in time order, as
    whole rows: every value kept is a sample of the run. Chunks must come in time order.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.linspace(0.0, 1.0, 100001)
    >>> y = np.column_stack([np.sin(40 * x), np.cos(7 * x)])
    >>> acc = EnvelopeSamples(0.0, 1.0, 200, 2)
    >>> for a in range(0, x.size, 3000):
    ...     acc.add(x[a:a + 3000], y[a:a + 3000])
    >>> xs, ys = acc.result()
    >>> len(xs) <= 2 * (2 * 200 + 2), bool((ys.max(axis=0) == y.max(axis=0)).all())
    (True, True)
    """

    def __init__(self, x0: float, x1: float, columns: int, width: int) -> None:
        self.x0, self.x1, self.columns, self.width = float(x0), float(x1), int(columns), int(width)
        self._x: list[np.ndarray] = []
        self._y: list[np.ndarray] = []
        self._count = 0

    def _column(self, x: np.ndarray) -> np.ndarray:
        if self.x1 <= self.x0:
            return np.zeros(x.shape, dtype=np.int64)
        return np.minimum(((x - self.x0) * (self.columns / (self.x1 - self.x0))).astype(np.int64), self.columns - 1)

    @staticmethod
    def _extremes(col: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Per column run of ``col`` and per series, the first argmin and argmax (indices into y)."""
        starts = np.flatnonzero(np.r_[True, col[1:] != col[:-1]])
        seg = np.repeat(np.arange(starts.size), np.diff(np.r_[starts, len(col)]))
        keep = []
        for j in range(y.shape[1]):
            for reduce in (np.minimum, np.maximum):
                ext = reduce.reduceat(y[:, j], starts)
                idx = np.flatnonzero(y[:, j] == ext[seg])
                s = seg[idx]
                keep.append(idx[np.r_[True, s[1:] != s[:-1]]])
        return np.unique(np.concatenate(keep))

    def add(self, x: np.ndarray, y: np.ndarray) -> None:
        """Push the samples ``x`` (k,) and values ``y`` (k, width) that follow those pushed before."""
        if len(x) == 0:
            return
        keep = np.unique(np.r_[self._extremes(self._column(x), y), 0, len(x) - 1])
        self._x.append(x[keep])
        self._y.append(y[keep])
        self._count += 1
        if self._count >= 64:
            self._compact()

    def _compact(self) -> None:
        x, y = np.concatenate(self._x), np.concatenate(self._y)
        keep = np.unique(np.r_[self._extremes(self._column(x), y), 0, len(x) - 1])
        self._x, self._y, self._count = [x[keep]], [y[keep]], 1

    def result(self) -> tuple[np.ndarray, np.ndarray]:
        """The samples kept: ``x`` (K,) and ``y`` (K, width), in time order."""
        if not self._x:
            return np.empty(0), np.empty((0, self.width))
        self._compact()
        return self._x[0], self._y[0]



@dataclass(frozen=True)
class SingularInstants:
    """Where a Jacobian loses rank along a streamed motion: what
    :class:`serialdyn.jacobians.Singularities` tells, without its arrays of every sample.

    Attributes
    ----------
    intervals : list of (float, float, int)
        Runs of consecutive singular samples as ``(t_first, t_last, count)``, s.
    instants : ndarray, shape (K,)
        Time of the least-conditioned sample of each run, s.
    near_instants : ndarray
        Times of the interior local minima of the ratio below ``sqrt(rtol)`` that are not singular
        samples, s.
    rtol : float
        The threshold of ``sigma_min / sigma_max``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> runs = SingularRuns(1e-9)
    >>> runs.add(t, np.abs(t - 0.5))  # rank lost at t = 0.5 s
    >>> found = runs.result()
    >>> found.intervals, found.instants
    ([(0.5, 0.5, 1)], array([0.5]))
    """

    intervals: list[tuple[float, float, int]]
    instants: np.ndarray
    near_instants: np.ndarray
    rtol: float


class SingularRuns:
    """:class:`SingularInstants` gathered from the ratio ``sigma_min / sigma_max`` chunk by chunk,
    the same as :class:`serialdyn.jacobians.Singularities` of the whole motion.

    Examples
    --------
    >>> import numpy as np
    >>> from serialdyn.jacobians import Singularities
    >>> t = np.linspace(0.0, 1.0, 101)
    >>> ratio = np.abs(np.sin(7 * t)) + (np.abs(t - 0.5) < 0.02)
    >>> runs = SingularRuns(1e-9)
    >>> for a in range(0, 101, 10):
    ...     runs.add(t[a:a + 10], ratio[a:a + 10])
    >>> whole = Singularities(t, ratio, ratio <= 1e-9, 1e-9)
    >>> got = runs.result()
    >>> got.intervals == whole.intervals, bool((got.near_instants == whole.near_instants).all())
    (True, True)
    """

    def __init__(self, rtol: float) -> None:
        self.rtol = float(rtol)
        self._runs: list[list] = []  # [t_first, t_last, count, min ratio, t at min ratio]
        self._open = False
        self._near: list[np.ndarray] = []
        self._tail_t = np.empty(0)
        self._tail_r = np.empty(0)
        self._tail_s = np.empty(0, dtype=bool)

    def add(self, t: np.ndarray, ratio: np.ndarray) -> None:
        """Push the ratios (k,) at the times ``t`` (k,) that follow those pushed before."""
        if len(t) == 0:
            return
        singular = ratio <= self.rtol
        idx = np.flatnonzero(singular)
        if idx.size:
            for run in np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1):
                k = run[np.argmin(ratio[run])]
                if self._open and run[0] == 0:
                    last = self._runs[-1]
                    last[1], last[2] = float(t[run[-1]]), last[2] + run.size
                    if ratio[k] < last[3]:
                        last[3], last[4] = float(ratio[k]), float(t[k])
                else:
                    self._runs.append([float(t[run[0]]), float(t[run[-1]]), int(run.size), float(ratio[k]),
                                       float(t[k])])
        self._open = bool(singular[-1])
        # Interior minima need both neighbours: the last two samples wait for the next chunk.
        bt, br, bs = (np.r_[self._tail_t, t], np.r_[self._tail_r, ratio], np.r_[self._tail_s, singular])
        if br.size >= 3:
            inner = (br[1:-1] <= br[:-2]) & (br[1:-1] < br[2:]) & (br[1:-1] <= np.sqrt(self.rtol))
            self._near.append(bt[1:-1][inner & ~bs[1:-1]])
        self._tail_t, self._tail_r, self._tail_s = bt[-2:], br[-2:], bs[-2:]

    def result(self) -> SingularInstants:
        near = np.concatenate(self._near) if self._near else np.empty(0)
        return SingularInstants([(a, b, n) for a, b, n, _, _ in self._runs],
                                np.array([r[4] for r in self._runs]), near, self.rtol)



def small_ratio(jacobian: np.ndarray, floor: float) -> np.ndarray:
    """``sigma_min / sigma_max`` of a batch of square Jacobians (N, m, m) where it may be below
    ``floor``, and a lower bound of it, at least ``floor``, elsewhere.

    The bound ``|det J| / ||J||_F^m`` (the product of the singular values over a power of the
    largest) spares the singular value decomposition, a microsecond per sample, at the samples far
    from a singularity; what is decided below ``floor`` (singular samples, near-singular minima)
    is decided as with every ratio exact.

    Examples
    --------
    >>> import numpy as np
    >>> J = np.array([np.eye(3), np.diag([1.0, 1.0, 1e-12])])
    >>> small_ratio(J, 1e-4)
    array([1.9245009e-01, 1.0000000e-12])
    """
    m = jacobian.shape[-1]
    if jacobian.ndim != 3 or jacobian.shape[-2] != m:
        raise ValueError(f"expected square Jacobians (N, m, m), got shape {jacobian.shape}")
    norm = np.sqrt(np.einsum("kij,kij->k", jacobian, jacobian))
    ratio = np.divide(np.abs(np.linalg.det(jacobian)), norm**m, out=np.zeros(len(norm)), where=norm > 0)
    near = np.flatnonzero(ratio < floor)
    if near.size:
        sv = np.linalg.svd(jacobian[near], compute_uv=False)
        ratio[near] = np.divide(sv[:, -1], sv[:, 0], out=np.zeros(near.size), where=sv[:, 0] > 0)
    return ratio

__all__ = ["STREAM_CHUNK", "SUM_BLOCK", "BlockSum", "EnvelopeSamples", "SingularInstants", "SingularRuns",
           "linspace_chunk", "small_ratio", "stream_inverse_dynamics"]
