"""The benchmark cases, run in one process on the same inputs, and their result record.

Cases (sizes of the full run; ``QUICK`` scales them down):

- ``ttr``: the seed paper's robot, N = 1e7 samples of the quarter seam. Our recursion runs from
  the time samples through motion, kinematics and forces; every inverse-dynamics method and every
  peer also runs on the precomputed joint motion (q, dq, ddq).
- ``ur5``: UR5 from example-robot-data, N = 1e6 samples of a smooth random joint motion.
- ``panda``: Panda from example-robot-data (fingers locked), the same kind of motion.
- memory: the TTR case in chunks in a process of its own (peak resident set, digest of the
  forces against an unchunked run).
- growth: random chains of 1 to 12 joints, one thread.
- start-up: ``serialdyn ttr`` with its defaults, as a user runs it (a new Python process).

Every timing is the median of several runs after a warm-up; peers called once per sample from
Python are timed on a subsample. Every result is compared with Pinocchio's on the same samples.
"""

from __future__ import annotations

import dataclasses
import datetime
import importlib
import importlib.metadata
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import serialdyn
from benchmarks import models, peers
from benchmarks.pipelines import STREAM_CHUNK, digest, readme_snippet, run_snippet, stream, whole
from serialdyn.dynamics import METHODS, Method, virtual_powers
from serialdyn.dynamics.compiled import compiled_forces, compiled_inverse_dynamics
from serialdyn.dynamics.powers import recorded_operations
from serialdyn.motion import Motion
from serialdyn.parallel import cpu_count, keep_freed_memory
from serialdyn.robots.ttr import TTRParameters, ttr_motion_at, ttr_robot

GIB = 1024**3
REPO = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Config:
    """Sizes and repeats of a run."""

    name: str
    ttr_samples: int
    ur5_samples: int
    loop_samples: int
    """Samples for the peers called once per sample from Python."""
    memory_samples: int
    growth_samples: int
    growth_joints: tuple[int, ...]
    startup_runs: int
    repeats: int
    threads: int
    budget_s: float
    """A method whose run on all samples would take longer is timed on fewer (powers of 10); runs
    that take longer together stop at 3."""
    numba: bool = True
    """Time the generated kernels' numba variants too (where numba is installed)."""
    seed: int = 5


FULL = Config("full", ttr_samples=10**7, ur5_samples=10**6, loop_samples=10**5, memory_samples=10**7,
              growth_samples=10**5, growth_joints=tuple(range(1, 13)), startup_runs=5, repeats=5,
              threads=cpu_count(), budget_s=10.0)
QUICK = Config("quick", ttr_samples=10**5, ur5_samples=10**5, loop_samples=10**4, memory_samples=10**6,
               growth_samples=10**4, growth_joints=(1, 2, 3, 4), startup_runs=3, repeats=3,
               threads=cpu_count(), budget_s=3.0)

TARGETS = {
    "ttr_recursion_ns": 300.0,
    "ur5_recursion_ns": 1000.0,
    "ttr_generated_ns": 15.0,
    "ttr_generated_vs_pin2": 10.0,
    "ur5_generated_ns": 100.0,
    "ur5_generated_vs_pin2": 4.0,
    "memory_bytes": 1 * GIB,
    "startup_s": 2.0,  # issue 14: the whole command, its matplotlib figures included
    "growth_r2": 0.98,
    "rel_diff": 1e-10,
    "compiled_vs_pin2": 2.0,
    "readme_snippet_ns": 120.0,  # issue 13: the README's long-motion code as written, from t
}
"""The figures of issues 5 and 13, at the full sizes (N = 1e7 for TTR, 1e6 for UR5 and Panda, two
cores). Linear growth of a cost is read as a straight-line fit with R^2 >= ``growth_r2``."""

QUICK_TARGETS = frozenset({"rel_diff", "identical", "memory_bytes", "operations_r2"})
"""The targets that ``--quick`` checks: those its small sizes measure as well as the full run
(agreement with Pinocchio, bit-for-bit chunking, memory, operation counts). Timings and ratios at
small N are dominated by per-call overheads and by other work on a shared machine."""

RECURSION = str(Method.VIRTUAL_POWERS)
COMPILED = str(Method.COMPILED)
GENERATED = str(getattr(Method, "GENERATED", "generated"))
REFERENCE = peers.pin_parallel_name(2)
"""The Pinocchio result every row is compared with (same samples)."""


@dataclass
class Row:
    """One method on one case.

    ``ns`` is the median wall time per sample over ``runs_ns``; ``timed`` is the number of
    samples of each timed run (the first ``timed`` samples of the case). ``ratios`` maps each
    peer to its ns/sample divided by this row's (above 1: this row is faster). ``abs_diff`` and
    ``rel_diff`` are the largest difference to Pinocchio over those samples, absolute (N, N m)
    and relative to the largest Pinocchio force of the case.
    """

    case: str
    robot: str
    method: str
    ours: bool
    given: str
    samples: int
    timed: int
    threads: int
    ns: float
    runs_ns: list[float]
    abs_diff: float
    rel_diff: float
    ratios: dict[str, float] = field(default_factory=dict)
    note: str = ""


@dataclass
class Job:
    """Something to time: ``run(k)`` computes the forces (k, n) of the first k samples."""

    method: str
    ours: bool
    given: str
    threads: int
    run: Callable[[int], np.ndarray]
    python_loop: bool = False
    note: str = ""
    prepare: Callable[[int], object] = lambda _: None
    """Makes the inputs of ``run(k)`` (outside the timed runs)."""


def _timed(run: Callable[[], np.ndarray], repeats: int, budget_s: float = math.inf,
           clock: Callable[[], float] = time.perf_counter) -> tuple[list[float], np.ndarray]:
    """Times of ``repeats`` runs (wall, or by ``clock``), or of at least 3 once they have taken
    ``budget_s`` together."""
    times: list[float] = []
    result = None
    while len(times) < repeats and not (len(times) >= 3 and sum(times) > budget_s):
        start = clock()
        result = run()
        times.append(clock() - start)
    return times, result


def _size(job: Job, samples: int, config: Config) -> int:
    """Samples to time: all, or the peers' loop subsample, or fewer where all would exceed the
    budget (estimated from a warmed-up run on 1e4 samples, so that compilation does not count)."""
    if job.python_loop:
        return min(samples, config.loop_samples)
    probe = min(samples, 10**4)
    job.prepare(probe)
    job.run(probe)
    start = time.perf_counter()
    job.run(probe)
    seconds = time.perf_counter() - start
    if seconds * samples / probe <= config.budget_s:
        return samples
    fits = config.budget_s * probe / max(seconds, 1e-9)
    return max(probe, 10 ** math.floor(math.log10(fits)))


def run_case(case: str, robot_name: str, samples: int, jobs: list[Job], reference: Job, config: Config) -> list[Row]:
    """Time each job and compare its forces with the reference job's on the samples it computed.

    The reference runs first, on all samples; the rows keep the order of ``jobs``."""
    rows: dict[int, Row] = {}
    ref_forces = None
    order = [jobs.index(reference)] + [i for i, job in enumerate(jobs) if job is not reference]
    for i in order:
        job = jobs[i]
        timed = samples if job is reference else _size(job, samples, config)
        job.prepare(timed)
        job.run(min(timed, 10**4))
        times, forces = _timed(lambda job=job, timed=timed: job.run(timed), config.repeats, config.budget_s)
        if ref_forces is None:
            ref_forces, scale = forces, float(np.abs(forces).max())
        err = float(np.abs(forces - ref_forces[:timed]).max())
        runs_ns = [t / timed * 1e9 for t in times]
        note = job.note
        if timed < samples:
            note = "; ".join(x for x in (note, f"timed on the first {sci(timed)} samples") if x)
        rows[i] = Row(case, robot_name, job.method, job.ours, job.given, samples, timed, job.threads,
                      float(np.median(runs_ns)), runs_ns, err, err / scale if scale > 0 else err, note=note)
        del forces
    ordered = [rows[i] for i in range(len(jobs))]
    peer_ns = {r.method: r.ns for r in ordered if not r.ours}
    for r in ordered:
        r.ratios = {name: ns / r.ns for name, ns in peer_ns.items()}
    return ordered


def sci(x: int) -> str:
    """1e7 for 10_000_000; other numbers as they are."""
    exponent = math.log10(x) if x > 0 else 0.5
    return f"1e{round(exponent)}" if exponent == round(exponent) else str(x)


def _motion_slicer(motion: Motion) -> Callable[[int], Motion]:
    """The first k samples of a motion, built once per k outside the timed runs."""
    cache: dict[int, Motion] = {motion.samples: motion}

    def first(k: int) -> Motion:
        if k not in cache:
            cache[k] = motion.slice(0, k)
        return cache[k]

    return first


def method_label(method: Method) -> str:
    """The row name of a registered method: its name, with the generated kernel's variant."""
    return f"{GENERATED} (numpy)" if str(method) == GENERATED else str(method)


def _lagrange_max_joints() -> int:
    from serialdyn.dynamics.lagrange import MAX_JOINTS

    return MAX_JOINTS


def method_jobs(robot, motion: Motion, threads: int) -> list[Job]:
    """Every registered inverse-dynamics method on the precomputed motion (Lagrange's up to the
    joints it is derived for)."""
    first = _motion_slicer(motion)
    jobs = []
    for method, function in METHODS.items():
        if method is Method.LAGRANGE and robot.n > _lagrange_max_joints():
            continue
        if function is virtual_powers:
            def run(k, first=first):
                return virtual_powers(robot, first(k), threads=threads).Q
            jobs.append(Job(str(method), True, "q, dq, ddq", threads, run, prepare=first))
        elif str(method) == COMPILED:
            def run(k, first=first):
                return compiled_inverse_dynamics(robot, first(k), threads=threads).Q
            jobs.append(Job(COMPILED, True, "q, dq, ddq", threads, run, prepare=first,
                            note="one numba kernel for every robot, parallel over samples"))
        else:
            def run(k, first=first, function=function):
                return function(robot, first(k)).Q
            jobs.append(Job(method_label(method), True, "q, dq, ddq", 1, run, prepare=first))
    return jobs


def peer_jobs(pin_model, robot, motion: Motion) -> list[Job]:
    """Pinocchio (loop, parallel on 1 and 2 threads) and MuJoCo (loop) on the precomputed motion."""
    mj = models.mujoco_model(robot)
    note = f"{mj.raised_moments} zero principal moments raised to {models.MUJOCO_MIN_INERTIA:g} kg m^2" \
        if mj.raised_moments else ""
    all_peers = [peers.pinocchio_parallel(pin_model, 2), peers.pinocchio_parallel(pin_model, 1),
                 peers.pinocchio_loop(pin_model), peers.mujoco_loop(mj.compile())]
    q, dq, ddq = motion.q, motion.dq, motion.ddq
    return [Job(p.name, False, "q, dq, ddq", p.threads,
                lambda k, p=p: p.forces(q[:k], dq[:k], ddq[:k]), p.python_loop,
                note if p.name == peers.MUJOCO_LOOP else "")
            for p in all_peers]


def _codegen():
    """``serialdyn.codegen`` where it exists."""
    try:
        return importlib.import_module("serialdyn.codegen")
    except ModuleNotFoundError as exc:
        if exc.name != "serialdyn.codegen":
            raise
        return None


def _numba_threads(wanted: bool = True) -> int | None:
    """Threads of numba's parallel loops, or None without numba (the optional ``jit`` extra)."""
    if not wanted:
        return None
    try:
        import numba
    except ModuleNotFoundError:
        return None
    return numba.get_num_threads()


def generated_jobs(robot, motion: Motion, numba: bool) -> list[Job]:
    """The generated kernel's numba variant on the precomputed motion (its NumPy variant is the
    registered method)."""
    codegen, threads = _codegen(), _numba_threads(numba)
    if codegen is None or threads is None:
        return []
    kernel = codegen.inverse_dynamics_kernel(robot)
    q, dq, ddq = motion.q, motion.dq, motion.ddq
    return [Job(f"{GENERATED} (numba)", True, "q, dq, ddq", threads,
                lambda k: kernel(q[:k], dq[:k], ddq[:k], backend="numba"), note="compiled, parallel over samples")]


def generated_from_t_jobs(params: TTRParameters, t: np.ndarray, numba: bool) -> list[Job]:
    """The TTR forces as one generated closed form of t (seam, weaving and eq. 20-21 fused)."""
    codegen, threads = _codegen(), _numba_threads(numba)
    if codegen is None:
        return []
    from serialdyn.robots.ttr.kernel import ttr_time_kernel

    kernel = ttr_time_kernel(params)
    note = "motion and forces in one closed form of t"
    jobs = [Job(f"{GENERATED} (numpy), from t", True, "t", 1, lambda k: kernel(t[:k], backend="numpy"), note=note)]
    if threads is not None:
        jobs.append(Job(f"{GENERATED} (numba), from t", True, "t", threads,
                        lambda k: kernel(t[:k], backend="numba"), note=note + "; compiled, parallel over samples"))
    return jobs


def ttr_case(config: Config) -> list[Row]:
    params = TTRParameters()
    robot = ttr_robot(params)
    samples = config.ttr_samples
    step = models.ttr_step(params, samples)
    motion = ttr_motion_at(params, models.time_grid(0, samples, step))
    peer = peer_jobs(models.pinocchio_model(robot), robot, motion)
    jobs = [Job(f"{RECURSION}, from t", True, "t", config.threads,
                lambda k: stream(params, robot, k, step, threads=config.threads),
                note="serialdyn.streaming: motion, kinematics and forces in chunks")]
    if Method.COMPILED in METHODS:
        jobs.append(Job(f"{COMPILED}, from t", True, "t", config.threads,
                        lambda k: stream(params, robot, k, step, threads=config.threads, method=COMPILED),
                        note="serialdyn.streaming: motion in chunks, forces by the compiled recursion"))
    jobs.append(Job("README snippet (long motions), from t", True, "t", config.threads,
                    lambda k: run_snippet(readme_snippet(k)),
                    note="the README's code as written, with N samples; t by np.linspace"))
    jobs += generated_from_t_jobs(params, motion.t, config.numba)
    jobs += method_jobs(robot, motion, config.threads) + generated_jobs(robot, motion, config.numba)
    return run_case("ttr", "ttr", samples, jobs + peer, peer[0], config)


def ur5_case(config: Config) -> list[Row]:
    import pinocchio as pin

    robot = models.ur5()
    motion = models.sine_motion(np.random.default_rng(config.seed), robot.n, config.ur5_samples)
    peer = peer_jobs(pin.buildModelFromUrdf(str(models.example_robot_data(models.UR5_URDF))), robot, motion)
    jobs = method_jobs(robot, motion, config.threads) + generated_jobs(robot, motion, config.numba)
    return run_case("ur5", "ur5", motion.samples, jobs + peer, peer[0], config)


def panda_case(config: Config) -> list[Row]:
    import pinocchio as pin

    robot = models.panda()
    motion = models.sine_motion(np.random.default_rng(config.seed + 1), robot.n, config.ur5_samples)
    full = pin.buildModelFromUrdf(str(models.example_robot_data(models.PANDA_URDF)))
    locked = [full.getJointId(name) for name in models.PANDA_LOCKED]
    pin_model = pin.buildReducedModel(full, locked, pin.neutral(full))
    peer = peer_jobs(pin_model, robot, motion)
    jobs = method_jobs(robot, motion, config.threads) + generated_jobs(robot, motion, config.numba)
    return run_case("panda", "panda", motion.samples, jobs + peer, peer[0], config)


def _subprocess_env() -> dict[str, str]:
    """Environment for child processes that import this same serialdyn and these benchmarks."""
    paths = [str(Path(serialdyn.__file__).resolve().parents[1]), str(REPO)]
    extra = os.environ.get("PYTHONPATH")
    return {**os.environ, "PYTHONPATH": os.pathsep.join(paths + ([extra] if extra else []))}


def memory_case(config: Config) -> dict:
    """Peak resident set of the chunked run in a child process, and its forces against the
    unchunked run's (equal SHA-256 digests: equal bit for bit)."""
    samples = config.memory_samples
    command = [sys.executable, "-m", "benchmarks.memory", str(samples), str(STREAM_CHUNK), str(config.threads)]
    done = subprocess.run(command, cwd=REPO, env=_subprocess_env(), capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed:\n{done.stderr}")
    import json

    child = json.loads(done.stdout)
    params = TTRParameters()
    unchunked = whole(params, ttr_robot(params), samples, models.ttr_step(params, samples))
    child["unchunked_digest"] = digest(unchunked)
    child["identical"] = child["digest"] == child["unchunked_digest"]
    child["forces_bytes"] = unchunked.nbytes
    return child


def _one_numba_thread(wanted: bool):
    """A context in which numba's parallel loops run on one thread (nothing without numba)."""
    import contextlib

    @contextlib.contextmanager
    def context():
        import numba

        before = numba.get_num_threads()
        numba.set_num_threads(1)
        try:
            yield
        finally:
            numba.set_num_threads(before)

    return context() if _numba_threads(wanted) is not None else contextlib.nullcontext()


def _growth_jobs(robot, motion: Motion, codegen, config: Config, compiled_only: bool = False) -> list[dict]:
    """The timed jobs of one chain (each warmed up once), with what its points record."""
    q, dq, ddq = motion.q, motion.dq, motion.ddq
    builds: dict[str, float] = {}
    jobs = []
    if not compiled_only:
        start = time.perf_counter()
        virtual_powers(robot, motion.slice(0, min(motion.samples, 2)), chunk=1, threads=1)
        builds[RECURSION] = time.perf_counter() - start
        jobs.append(Job(RECURSION, True, "q, dq, ddq", 1, lambda k: virtual_powers(robot, motion, threads=1).Q))
    if codegen is not None and not compiled_only:
        start = time.perf_counter()
        kernel = codegen.inverse_dynamics_kernel(robot)
        builds[f"{GENERATED} (numpy)"] = builds[f"{GENERATED} (numba)"] = time.perf_counter() - start
        jobs.append(Job(f"{GENERATED} (numpy)", True, "q, dq, ddq", 1, lambda k: kernel(q, dq, ddq, backend="numpy")))
        if _numba_threads(config.numba) is not None:
            jobs.append(Job(f"{GENERATED} (numba)", True, "q, dq, ddq", 1,
                            lambda k: kernel(q, dq, ddq, backend="numba")))
    if Method.COMPILED in METHODS:
        jobs.append(Job(COMPILED, True, "q, dq, ddq", 1, lambda k: compiled_forces(robot, q, dq, ddq, threads=1)))
    pin_model = models.pinocchio_model(robot)
    pin = peers.pinocchio_parallel(pin_model, 1)
    jobs.append(Job(pin.name, False, "q, dq, ddq", 1, lambda k: pin.forces(q, dq, ddq)))
    reference = jobs[-1].run(motion.samples)
    # Two threads: the compiled recursion beside rneaInParallel on 2 threads (issue 13's ratio).
    pin2 = peers.pinocchio_parallel(pin_model, 2)
    parallel = [Job(pin2.name, False, "q, dq, ddq", 2, lambda k: pin2.forces(q, dq, ddq))]
    if Method.COMPILED in METHODS:
        parallel.append(Job(COMPILED, True, "q, dq, ddq", 2, lambda k: compiled_forces(robot, q, dq, ddq, threads=2)))
    scale = float(np.abs(reference).max())
    out = []
    # One thread: CPU time of the process, which other work on a shared machine does not inflate as
    # it does wall time (the straight-line fits of cost against joints read this); two threads: wall.
    for job, clock in [*((j, time.process_time) for j in jobs), *((j, time.perf_counter) for j in parallel)]:
        with _one_numba_thread(config.numba if job.threads == 1 else False):
            forces = job.run(motion.samples)
        out.append({"job": job, "clock": clock, "samples": motion.samples, "best": math.inf,
                    "point": {"joints": robot.n, "method": job.method, "threads": job.threads,
                              "rel_diff": float(np.abs(forces - reference).max()) / scale,
                              "build_s": builds.get(job.method),
                              "operations": recorded_operations(robot) if job.method == RECURSION else None}})
    return out


def growth_case(config: Config, compiled_only: bool = False) -> dict:
    """ns/sample against the number of joints on one thread (CPU time, best of the repeats): our
    recursion and the generated kernel (where it exists, NumPy and numba variants) beside
    Pinocchio's ``rneaInParallel``.
    ``build_s`` is the time to record the recursion or to load or generate the kernel. The
    compiled recursion and Pinocchio also run on 2 threads (points with ``threads`` 2, wall time, best
    of the repeats, not fitted). ``compiled_only``: the compiled recursion and Pinocchio alone (the
    rows of ``python -m benchmarks.recursion``).

    The repeats go in rounds over every chain and method, each round timing each once: a spell of
    other work on the machine then falls on one run of several points, not on every run of one (a
    point kept its best of consecutive runs before, and one such spell could take a point off the
    line). The heap keeps freed memory (see :func:`run`), so that a point is not the cost of
    faulting in fresh pages."""
    keep_freed_memory()
    rng = np.random.default_rng(config.seed)
    codegen = None if compiled_only else _codegen()
    entries = []
    for n in config.growth_joints:
        robot = models.random_chain(rng, n)
        entries += _growth_jobs(robot, models.sine_motion(rng, n, config.growth_samples), codegen, config,
                                compiled_only)
    for _ in range(config.repeats):
        for e in entries:
            with _one_numba_thread(config.numba if e["job"].threads == 1 else False):
                start = e["clock"]()
                e["job"].run(e["samples"])
                e["best"] = min(e["best"], e["clock"]() - start)
    points = [{**e["point"], "ns": e["best"] / e["samples"] * 1e9} for e in entries]
    fits = {}
    single = [p for p in points if p.get("threads", 1) == 1]
    for method in dict.fromkeys(p["method"] for p in single):
        mine = [p for p in single if p["method"] == method]
        fits[method] = _line([p["joints"] for p in mine], [p["ns"] for p in mine], "ns")
    recursion = [p for p in single if p["method"] == RECURSION]
    operations = _line([p["joints"] for p in recursion], [p["operations"] for p in recursion], "operations") \
        if recursion else None
    return {"samples": config.growth_samples, "threads": 1, "points": points, "fits": fits,
            "operations_fit": operations}


def _line(x, y, what: str) -> dict:
    """Least-squares straight line ``y = slope x + intercept`` and its R^2."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    slope, intercept = np.polyfit(x, y, 1) if x.size > 1 else (0.0, float(y[0]))
    residual = y - (slope * x + intercept)
    spread = float(((y - y.mean()) ** 2).sum())
    r2 = 1.0 - float(residual @ residual) / spread if spread > 0 else 1.0
    return {f"{what}_per_joint": float(slope), f"{what}_intercept": float(intercept), "r2": r2}


def startup_case(config: Config) -> dict:
    """Wall time of ``python -m serialdyn ttr`` with its defaults (output to a temporary folder),
    including the start of Python, on a warm cache (one run first); ``python -c pass`` beside it.
    The load averages (1, 5, 15 min) at the end say how busy the machine was."""
    if config.startup_runs < 1:
        return {}
    env = _subprocess_env()
    result = {}
    with tempfile.TemporaryDirectory() as tmp:
        commands = {"serialdyn ttr": [sys.executable, "-m", "serialdyn", "ttr", "--out", str(Path(tmp) / "ttr")],
                    "python -c pass": [sys.executable, "-c", "pass"]}
        for name, command in commands.items():
            times = []
            for i in range(config.startup_runs + 1):
                start = time.perf_counter()
                subprocess.run(command, cwd=tmp, env=env, check=True, capture_output=True)
                if i:
                    times.append(time.perf_counter() - start)
            result[name] = {"median_s": float(np.median(times)), "runs_s": times, "load_average": os.getloadavg()}
    return result


def _version(dist: str) -> str:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as info:
            for line in info:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def environment(config: Config) -> dict:
    return {
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "cpu": cpu_model(),
        "cpus": os.cpu_count(),
        "threads": config.threads,
        "load_average_start": os.getloadavg(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "versions": {"serialdyn": serialdyn.__version__, "numpy": np.__version__,
                     "pinocchio": _version("pin"), "mujoco": _version("mujoco"),
                     "example-robot-data": _version("example-robot-data"), "numba": _version("numba")},
        "codegen": _codegen() is not None,
    }


def targets(result: dict, config: Config) -> list[dict]:
    """The targets of issues 5 and 13 against this run's figures (met is None where the figure is
    missing). ``checked`` says whether the run enforces it: every target in a full run, those of
    :data:`QUICK_TARGETS` in a quick one."""
    rows = [Row(**r) for r in result["rows"]]
    out = []
    quick = config.name != "full"

    def check(name: str, value: float | None, limit: float, better: str, unit: str, key: str = "") -> None:
        met = None if value is None else (value <= limit if better == "below" else value >= limit)
        out.append({"target": name, "value": value, "limit": limit, "better": better, "unit": unit, "met": met,
                    "checked": not quick or key in QUICK_TARGETS})

    def best(case: str, method: str, given: str) -> Row | None:
        """The fastest row of the case whose method starts with ``method``."""
        found = [r for r in rows if r.case == case and r.given == given and r.method.startswith(method)]
        return min(found, key=lambda r: r.ns, default=None)

    def ns(case: str, method: str, given: str = "q, dq, ddq") -> float | None:
        row = best(case, method, given)
        return None if row is None else row.ns

    def ratio(case: str, method: str, given: str = "q, dq, ddq") -> float | None:
        row = best(case, method, given)
        return None if row is None else row.ratios.get(REFERENCE)

    n_ttr, n_ur5 = sci(config.ttr_samples), sci(config.ur5_samples)
    check(f"TTR from t, recursion, N = {n_ttr}", ns("ttr", RECURSION, "t"), TARGETS["ttr_recursion_ns"],
          "below", "ns/sample")
    check(f"TTR from t, the README snippet as written, N = {n_ttr}", ns("ttr", "README snippet", "t"),
          TARGETS["readme_snippet_ns"], "below", "ns/sample")
    check(f"UR5, recursion, N = {n_ur5}", ns("ur5", RECURSION), TARGETS["ur5_recursion_ns"], "below", "ns/sample")
    check(f"TTR from t, generated kernel, N = {n_ttr}", ns("ttr", GENERATED, "t"),
          TARGETS["ttr_generated_ns"], "below", "ns/sample")
    check("TTR from t, generated kernel vs rneaInParallel (2 threads)", ratio("ttr", GENERATED, "t"),
          TARGETS["ttr_generated_vs_pin2"], "above", "x")
    check(f"UR5, generated kernel, N = {n_ur5}", ns("ur5", GENERATED), TARGETS["ur5_generated_ns"], "below",
          "ns/sample")
    check("UR5, generated kernel vs rneaInParallel (2 threads)", ratio("ur5", GENERATED),
          TARGETS["ur5_generated_vs_pin2"], "above", "x")
    memory = result["memory"]
    check(f"TTR in chunks, N = {sci(config.memory_samples)}: peak resident set", memory["peak_rss_bytes"] / GIB,
          TARGETS["memory_bytes"] / GIB, "below", "GiB", "memory_bytes")
    check("TTR in chunks: forces identical to the unchunked run", float(memory["identical"]), 1.0, "above",
          "bit for bit", "identical")
    startup = result["startup"].get("serialdyn ttr")
    check("serialdyn ttr start-up (wall, with Python)", None if startup is None else startup["median_s"],
          TARGETS["startup_s"], "below", "s")
    fit = result["growth"]["fits"].get(RECURSION)
    check("recursion time linear in the joints (straight-line fit)", None if fit is None else fit["r2"],
          TARGETS["growth_r2"], "above", "R²")
    check("recursion operations linear in the joints (straight-line fit)", result["growth"]["operations_fit"]["r2"],
          TARGETS["growth_r2"], "above", "R²", "operations_r2")
    worst = max(r.rel_diff for r in rows)
    growth = max([p["rel_diff"] for p in result["growth"]["points"]], default=0.0)
    check("every row against Pinocchio (max relative difference)", max(worst, growth), TARGETS["rel_diff"],
          "below", "", "rel_diff")
    for case, label in (("ur5", "UR5"), ("panda", "Panda")):
        check(f"{label}, compiled recursion vs rneaInParallel (2 threads)", ratio(case, COMPILED),
              TARGETS["compiled_vs_pin2"], "above", "x")
    pairs = {}
    for p in result["growth"]["points"]:
        if p.get("threads") == 2:
            pairs.setdefault(p["joints"], {})[p["method"]] = p["ns"]
    ratios = [v[REFERENCE] / v[COMPILED] for v in pairs.values() if COMPILED in v and REFERENCE in v]
    joints = sorted(pairs)
    check(f"random chains of {joints[0]}-{joints[-1]} joints, compiled recursion vs rneaInParallel (2 threads), "
          "the smallest" if joints else "random chains, compiled recursion vs rneaInParallel (2 threads)",
          min(ratios) if ratios else None, TARGETS["compiled_vs_pin2"], "above", "x")
    fit = result["growth"]["fits"].get(COMPILED)
    check("compiled recursion time linear in the joints (straight-line fit)", None if fit is None else fit["r2"],
          TARGETS["growth_r2"], "above", "R²")
    return out


def failures(result: dict) -> list[dict]:
    """The targets that the run checks and that are not met (or were not measured)."""
    return [t for t in result["targets"] if t["checked"] and t["met"] is not True]


def run(config: Config, progress: Callable[[str], None] = lambda _: None) -> dict:
    """All cases; the result as plain data (JSON-ready).

    The heap keeps the memory it frees (:func:`serialdyn.parallel.keep_freed_memory`, as the
    library's long runs do), for every row, ours and the peers': each run allocates its result
    again, and on this virtual machine a page returned to the system and faulted in afresh costs so
    much that the Panda row of the compiled recursion on 2 threads measured 387 ns/sample with the
    default heap, 154 ns with this one (Pinocchio 573 and 496 ns): the figures are the dynamics'
    cost, not the hypervisor's."""
    keep_freed_memory()
    result: dict = {"config": dataclasses.asdict(config), "environment": environment(config)}
    progress("ttr")
    rows = ttr_case(config)
    progress("ur5")
    rows += ur5_case(config)
    progress("panda")
    rows += panda_case(config)
    result["rows"] = [dataclasses.asdict(r) for r in rows]
    progress("memory")
    result["memory"] = memory_case(config)
    progress("growth")
    result["growth"] = growth_case(config)
    progress("start-up")
    result["startup"] = startup_case(config)
    result["environment"]["load_average_end"] = os.getloadavg()
    result["targets"] = targets(result, config)
    return result
