"""Running a study on Dask: batches of variants as tasks, rows streamed into a Parquet dataset.

:func:`sweep` evaluates every variant of a study (:mod:`serialdyn.studies.variant`) on a Dask cluster:
the one of ``client`` (any ``distributed`` cluster, from a laptop's ``LocalCluster`` to
``dask-jobqueue`` on SLURM or a Kubernetes cluster), or else an embedded ``distributed.LocalCluster``
of one single-threaded worker process per CPU. ``workers=0`` evaluates in this process, without Dask.

- The study's context (robot, seam file, settings) is pickled once, scattered to every worker, and
  unpickled once per worker (cached by its fingerprint), whatever the number of tasks.
- The first variants go one per worker; their time on the workers sets the size of the batches of
  the others, which last about ``task_seconds`` (1 s by default) each, so that Dask's per-task
  overhead (about a millisecond) stays negligible, and shrink towards the end of the study, so that
  the workers finish together.
- Each task evaluates its variants on one thread (:func:`serialdyn.parallel.limit_threads`): the
  cluster already runs one task per CPU.
- Each finished batch becomes one Parquet file of the dataset at once (:mod:`.dataset`), in the order
  the batches finish; a worker that dies mid-batch has its batch run again elsewhere by Dask, and only
  finished batches, received once, are written, so every variant appears exactly once.
- ``resume=True`` reads the ids already stored and computes the others only.

A variant's row depends on its values alone, never on the batch, the worker or the order: a sweep on
any number of workers gives the same table, bit for bit, as a serial one.
"""

from __future__ import annotations

import hashlib
import json
import math
import pickle
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from serialdyn.io.output import claim_folder
from serialdyn.model import Robot
from serialdyn.parallel import keep_freed_memory, limit_threads
from serialdyn.studies.dataset import Dataset, DatasetError, schema
from serialdyn.studies.design import variant_values
from serialdyn.studies.study import Study, load_study
from serialdyn.studies.variant import Context, check, evaluate

TASK_SECONDS = 1.0
"""Aimed duration of one task: Dask's overhead per task is about 1 ms, so this keeps it near 0.1 %."""

TASKS_PER_WORKER = 4
"""A batch is at most the remaining variants' share of this many tasks per worker: batches shrink
towards the end of the study, so that no worker is left with a long last task while the others wait."""

_CONTEXTS: dict[str, Context] = {}
"""The worker's unpickled study context, by fingerprint (one at a time)."""


# -- the worker's side ---------------------------------------------------------------------------

def _context(fingerprint: str, payload: bytes) -> Context:
    ctx = _CONTEXTS.get(fingerprint)
    if ctx is None:
        keep_freed_memory()
        ctx = pickle.loads(payload)
        _CONTEXTS.clear()
        _CONTEXTS[fingerprint] = ctx
    return ctx


def run_batch(fingerprint: str, payload: bytes, batch: list[tuple[int, dict]]) -> tuple[list[dict], float]:
    """Evaluate a batch of ``(id, values)`` variants: their rows and the time it took (s)."""
    ctx = _context(fingerprint, payload)
    start = time.perf_counter()
    with limit_threads(1):
        rows = [row_of(ctx, i, values) for i, values in batch]
    return rows, time.perf_counter() - start


def row_of(ctx: Context, variant: int, values: dict) -> dict:
    return {"variant": variant, **values, **evaluate(ctx, values)}


# -- the client's side ---------------------------------------------------------------------------

def _canonical(x: Any) -> Any:
    """A JSON-able form of ``x`` in which every float keeps all its bits."""
    if isinstance(x, float):
        return float.hex(x)
    if isinstance(x, np.ndarray):
        return [_canonical(float(v)) for v in x.ravel()] + [list(x.shape)]
    if isinstance(x, dict):
        return {str(k): _canonical(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_canonical(v) for v in x]
    if hasattr(x, "__dataclass_fields__"):
        return {k: _canonical(getattr(x, k)) for k in x.__dataclass_fields__ if k != "lines"}
    return x if isinstance(x, (int, str, bool, type(None))) else str(x)


def fingerprint(ctx: Context, values: list[dict]) -> str:
    """What the rows are computed from: robot, TTR parameters, seam file, weld settings, payload point
    and every variant's values (not the objectives, constraints or figures, which use the rows)."""
    s = ctx.study
    data = [_canonical(ctx.robot), _canonical(ctx.ttr), ctx.seam_text, _canonical(s.weld), s.payload_point,
            _canonical(values)]
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def make_context(robot: Robot | str, seam: str | Path, study: Study | str | Path) -> Context:
    """The context of a study: ``robot`` a :class:`Robot`, a description for
    :func:`serialdyn.io.load_robot`, or :class:`serialdyn.robots.ttr.TTRParameters` (the TTR robot,
    whose parameters ``ttr.*`` variables may change); ``seam`` a seam file or the name of a shipped
    seam (``"ttr_line"``); ``study`` a :class:`Study`, a study file or the name of a shipped study."""
    from serialdyn.io import load_robot
    from serialdyn.robots.ttr import TTRParameters, ttr_robot

    ttr = None
    if isinstance(robot, TTRParameters):
        ttr, robot = robot, ttr_robot(robot)
    elif isinstance(robot, str) and robot == "ttr":
        ttr, robot = TTRParameters(), ttr_robot(TTRParameters())
    elif not isinstance(robot, Robot):
        robot = load_robot(robot)
    if not isinstance(study, Study):
        study = load_study(study)
    from serialdyn.io import read_input_text
    from serialdyn.motion.seamfile import SeamFileError, seam_file

    seam = seam_file(seam)
    return Context(robot, ttr, read_input_text(seam, SeamFileError), str(seam), study)


def sweep(robot: Robot | str, seam: str | Path, study: Study | str | Path, client=None, *,
          workers: int | None = None, out: str | Path | None = None, resume: bool = False,
          task_seconds: float = TASK_SECONDS, batch_size: int | None = None, progress: bool | None = None,
          on_batch: Callable[[int, int], None] | None = None):
    """Evaluate every variant of a study on Dask; see the module.

    Parameters
    ----------
    robot : Robot, str or TTRParameters
        See :func:`make_context`.
    seam : path
        The seam file (``docs/welding.md``); the study's ``time.*`` and ``weave.*`` values replace its own.
    study : Study or path
        The study file (``docs/sweeps.md``).
    client : distributed.Client, optional
        Run on its cluster, unchanged. Without it, an embedded ``LocalCluster`` of ``workers`` worker
        processes (default: one per CPU) is started and closed.
    workers : int, optional
        Size of the embedded cluster; 0 evaluates in this process.
    out : path, optional
        Stream the rows into the Parquet dataset ``out/variants`` (see :mod:`.dataset`).
    resume : bool
        Keep the rows already in ``out/variants`` and compute the missing variants only.
    task_seconds : float
        Aimed duration of one task.
    batch_size : int, optional
        Variants per task (default: from ``task_seconds`` and the first variants' time).
    progress : bool, optional
        Show a progress bar on stderr (default: when stderr is a terminal).
    on_batch : callable, optional
        Called as ``on_batch(done, total)`` after each batch is stored.

    Returns
    -------
    SweepResult

    Examples
    --------
    >>> from serialdyn.studies import parse_study
    >>> study = parse_study('title = "weave frequency"\\n[variables]\\nweave.frequency = [0.5, 1.0]\\n'
    ...                     '[weld]\\nsample_rate = 10\\n[objectives]\\npeak.m32 = "min"\\n')
    >>> result = sweep("ttr", "ttr_line", study, workers=0)  # in this process: no cluster
    >>> result
    SweepResult('weave frequency': 2 variants, 2 reachable, 2 feasible; best peak.m32 = 0.03525 N m at variant 1)
    """
    from serialdyn.studies.result import SweepResult

    started = time.perf_counter()
    ctx = make_context(robot, seam, study)
    values = variant_values(ctx.study)
    check(ctx, values)
    mets = ctx.metrics()
    fp = fingerprint(ctx, values)
    variables = {v.name: v.categorical for v in ctx.study.variables}
    sch = schema(variables, tuple(mets))
    dataset = Dataset(Path(out) / "variants", sch, fp, len(values)) if out is not None else None
    stored = np.zeros(0, dtype=np.int64)
    if dataset is not None:
        if resume:
            dataset.check_fingerprint()
            stored = np.unique(dataset.stored_ids())
        elif dataset.exists():
            raise DatasetError(f"{dataset.folder} holds the variants of an earlier sweep: --resume completes "
                               "it; or choose another --out")
        claim_folder(Path(out))
        dataset.start()
    done_ids = set(stored.tolist())
    todo = [(i, v) for i, v in enumerate(values) if i not in done_ids]
    rows: list[dict] = []
    seconds: list[float] = []
    bar = _progress_bar(len(values), len(stored), progress)

    def store(batch_rows: list[dict], took: float) -> None:
        if dataset is not None:
            dataset.write(batch_rows)
        rows.extend(batch_rows)
        seconds.append(took)
        bar.update(len(batch_rows))
        if on_batch is not None:
            on_batch(len(stored) + len(rows), len(values))

    n_workers = 0
    try:
        if todo and client is None and workers == 0:
            # The first variant, timed, sets the size of the batches stored as one part each; a broken
            # evaluation fails here, with a traceback a user can read.
            first = time.perf_counter()
            store([row_of(ctx, *todo[0])], time.perf_counter() - first)
            for batch in _batches(todo[1:], batch_size, seconds[-1], task_seconds, 1):
                start = time.perf_counter()
                batch_rows = [row_of(ctx, i, v) for i, v in batch]
                store(batch_rows, time.perf_counter() - start)
        elif todo:
            n_workers = _run_on_dask(client, workers, ctx, fp, todo, task_seconds, batch_size, store)
    finally:
        bar.close()
    if dataset is not None:
        table = dataset.read()
    else:
        import pyarrow as pa

        table = pa.Table.from_pylist(rows, schema=sch).sort_by("variant")
    return SweepResult(
        study=ctx.study, context=ctx, table=table, metrics=mets,
        computed=np.array(sorted(r["variant"] for r in rows), dtype=np.int64), stored=stored,
        task_seconds=np.array(seconds), workers=n_workers,
        elapsed=time.perf_counter() - started, fingerprint=fp,
    )


def _batches(todo: list, size: int | None, one: float, task_seconds: float, workers: int) -> list[list]:
    """``todo`` cut into tasks: of ``size`` variants if given, else of about ``task_seconds`` of work
    (``one`` the time of one variant), and at most the remaining variants' share of
    TASKS_PER_WORKER tasks a worker."""
    by_time = size or max(1, math.ceil(task_seconds / max(one, 1e-9)))
    out, k = [], 0
    while k < len(todo):
        n = by_time if size else min(by_time, max(1, (len(todo) - k) // (TASKS_PER_WORKER * max(workers, 1))))
        out.append(todo[k:k + n])
        k += n
    return out


def _run_on_dask(client, workers, ctx, fp, todo, task_seconds, batch_size, store) -> int:
    """Submit the batches, store each as it finishes; the number of workers that ran them."""
    from distributed import Client, LocalCluster, as_completed

    own = client is None
    cluster = None
    if own:
        from serialdyn.parallel import cpu_count

        # One single-threaded process per CPU: the evaluation is NumPy on small arrays, where
        # processes scale and threads contend for the GIL. The scheduler's web server takes a free port:
        # the usual 8787 may be another cluster's.
        cluster = LocalCluster(n_workers=workers or cpu_count(), threads_per_worker=1, processes=True,
                               dashboard_address=":0")
        client = Client(cluster)
    futures = []
    try:
        # A cluster whose workers are still queued (dask-jobqueue) gets its first one before the study.
        client.wait_for_workers(1)
        n = max(sum(client.nthreads().values()), 1)
        payload = client.scatter(pickle.dumps(ctx), broadcast=True, hash=False)

        def submit(batch: list) -> Any:
            future = client.submit(run_batch, fp, payload, batch, pure=False)
            futures.append(future)
            return future

        if batch_size:
            queue = as_completed([submit(b) for b in _batches(todo, batch_size, 0.0, task_seconds, n)],
                                 with_results=True)
            rest = []
        else:
            # One variant per worker first: the first of them to finish, warm-up included, sizes the
            # batches of the others (an overestimate only makes more, shorter tasks).
            queue = as_completed([submit([x]) for x in todo[:n]], with_results=True)
            rest = todo[n:]
        for _future, (batch_rows, took) in queue:
            store(batch_rows, took)
            if rest:
                for b in _batches(rest, None, took / len(batch_rows), task_seconds, n):
                    queue.add(submit(b))
                rest = []
        return n
    finally:
        if futures:
            client.cancel(futures)
        if own:
            client.close()
            cluster.close()


class _NoBar:
    def update(self, n: int) -> None:
        pass

    def close(self) -> None:
        pass


def _progress_bar(total: int, initial: int, show: bool | None):
    if show is False or (show is None and not sys.stderr.isatty()):
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="variant", file=sys.stderr, dynamic_ncols=True)
