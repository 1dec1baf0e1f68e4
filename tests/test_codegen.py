"""Generated kernels against the numeric recursion, the disk cache, and operation counts."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import sympy

from serialdyn import codegen as C
from serialdyn.dynamics import inverse_dynamics
from serialdyn.dynamics.powers import virtual_powers
from serialdyn.model import Body, Robot
from serialdyn.opcounts import table
from serialdyn.robots.ttr import TTRParameters, ttr_motion, ttr_robot
from serialdyn.robots.ttr.kernel import ttr_time_kernel
from tests.chains import SineMotion, random_robot
from tests.helpers import RTOL_ROUNDING, assert_rel_close

CHAINS = [(1, "P"), (1, "R"), (2, None), (3, None), (4, None), (5, None), (6, None)]


def _states(rng, n, samples=257):
    """Random states (not a trajectory): every combination of signs and sizes is met."""
    return (rng.normal(size=(samples, n)) * 2, rng.normal(size=(samples, n)), rng.normal(size=(samples, n)))


def _reference(robot, q, dq, ddq):
    from serialdyn.motion import Motion

    return virtual_powers(robot, Motion(np.arange(q.shape[0], dtype=float), q, dq, ddq)).Q


@pytest.mark.parametrize(("n", "joints"), CHAINS)
def test_numpy_kernel_matches_the_recursion(tmp_path, n, joints):
    rng = np.random.default_rng(100 + n)
    robot = random_robot(rng, n, joints)
    q, dq, ddq = _states(rng, n)
    kernel = C.inverse_dynamics_kernel(robot, tmp_path)
    assert_rel_close(kernel.numpy(q, dq, ddq, chunk=100), _reference(robot, q, dq, ddq), RTOL_ROUNDING, "numpy kernel")


def test_numba_kernels_match_the_recursion(tmp_path):
    """TTR and chains of 1, 2 and 6 joints (compiling takes seconds per kernel; the printed code is
    the NumPy kernel's, tested on every length above)."""
    rng = np.random.default_rng(7)
    chains = [random_robot(rng, n, j) for n, j in (CHAINS[1], CHAINS[2], CHAINS[6])]
    robots = [ttr_robot(TTRParameters(m3=2.0)), *chains]
    for robot in robots:
        q, dq, ddq = _states(rng, robot.n)
        kernel = C.inverse_dynamics_kernel(robot, tmp_path)
        assert_rel_close(kernel.numba(q, dq, ddq), _reference(robot, q, dq, ddq), RTOL_ROUNDING, f"numba {robot.name}")


def test_ttr_kernel_and_generated_method(tmp_path, monkeypatch):
    monkeypatch.setenv(C.CACHE_ENV, str(tmp_path))
    robot, motion = ttr_robot(), ttr_motion(samples=401)
    got = inverse_dynamics(robot, motion, "generated")
    assert got.method == "generated" and got.joint_names == robot.joint_names
    assert_rel_close(got.Q, virtual_powers(robot, motion).Q, RTOL_ROUNDING, "Method.GENERATED")
    assert any(tmp_path.iterdir())


@pytest.mark.parametrize("weaving", [True, False])
def test_ttr_kernel_of_time_matches_the_recursion_along_the_seam(tmp_path, weaving):
    params = TTRParameters()
    motion = ttr_motion(params, span="half", samples=2001, weaving=weaving)
    kernel = ttr_time_kernel(params, weaving, tmp_path)
    ref = virtual_powers(ttr_robot(params), motion).Q
    assert_rel_close(kernel(motion.t), ref, RTOL_ROUNDING, "numpy kernel of t")
    assert_rel_close(kernel(motion.t, backend="numba"), ref, RTOL_ROUNDING, "numba kernel of t")


def test_expression_kernel_of_any_expressions(tmp_path):
    t, x = sympy.symbols("t x")
    kernel = C.expression_kernel("demo", [sympy.sin(t) * x**2 / (1 + t**2), sympy.sqrt(1 + x**2) - 3, 0],
                                 [C.Argument("t", (t,), vector=False), C.Argument("x", (x,))], tmp_path)
    tt = np.linspace(-2, 2, 50)
    xx = np.linspace(0, 1, 50)[:, None]
    got = kernel(tt, xx)
    want = np.column_stack([np.sin(tt) * xx[:, 0] ** 2 / (1 + tt**2), np.sqrt(1 + xx[:, 0] ** 2) - 3, np.zeros(50)])
    assert_rel_close(got, want, RTOL_ROUNDING, "expression kernel")
    with pytest.raises(ValueError, match=r"x must have shape \(N, 1\)"):
        kernel(tt, xx[:, 0])
    y = sympy.Symbol("y")
    with pytest.raises(ValueError, match="depend on y"):
        C.expression_kernel("bad", [t * y], [C.Argument("t", (t,), vector=False)], tmp_path)


def _heavier(robot: Robot, body: int) -> Robot:
    bodies = list(robot.bodies)
    b = bodies[body]
    bodies[body] = Body(b.name, b.joint, b.rotation, b.offset, b.mass * 1.5, b.com, b.inertia * 1.5, b.joint_name)
    return Robot(robot.name, tuple(bodies), robot.gravity, robot.points, robot.tip)


def test_cache_is_reused_and_stale_entries_are_regenerated(tmp_path):
    rng = np.random.default_rng(11)
    robot = random_robot(rng, 3)
    q, dq, ddq = _states(rng, 3, samples=31)
    first = C.inverse_dynamics_kernel(robot, tmp_path)
    assert (first.origin, first.reason) == ("generated", "not cached")
    again = C.inverse_dynamics_kernel(robot, tmp_path)
    assert again.origin == "cache" and again.numpy_path == first.numpy_path

    # A changed description has another key: the old kernel is never used for it.
    heavy = _heavier(robot, 1)
    changed = C.inverse_dynamics_kernel(heavy, tmp_path)
    assert changed.origin == "generated" and changed.key != first.key
    assert_rel_close(changed(q, dq, ddq), _reference(heavy, q, dq, ddq), RTOL_ROUNDING, "changed mass")

    # A modified body (same length, one digit changed) fails its checksum.
    path = first.numpy_path
    text = path.read_text()
    i = text.index("0.", text.index("def evaluate"))
    path.write_text(text[:i] + ("1" if text[i] != "1" else "2") + text[i + 1:])
    tampered = C.inverse_dynamics_kernel(robot, tmp_path)
    assert tampered.origin == "generated" and "checksum" in tampered.reason
    assert_rel_close(tampered(q, dq, ddq), _reference(robot, q, dq, ddq), RTOL_ROUNDING, "after tampering")

    # Truncated, or under another key, or not a kernel at all.
    for damage, reason in ((lambda s: s[: len(s) // 2], "checksum"),
                           (lambda s: s.replace(first.key, "0" * 64, 1), "key mismatch"),
                           (lambda s: "garbage", "not a generated kernel")):
        path.write_text(damage(path.read_text()))
        k = C.inverse_dynamics_kernel(robot, tmp_path)
        assert k.origin == "generated" and reason in k.reason
        assert_rel_close(k(q, dq, ddq), _reference(robot, q, dq, ddq), RTOL_ROUNDING, reason)
    assert C.inverse_dynamics_kernel(robot, tmp_path).origin == "cache"


def test_cache_directory_from_the_environment(tmp_path, monkeypatch):
    monkeypatch.setenv(C.CACHE_ENV, str(tmp_path / "kernels"))
    assert C.cache_dir() == tmp_path / "kernels"
    monkeypatch.delenv(C.CACHE_ENV)
    assert C.cache_dir().parts[-2:] == (".cache", "serialdyn")


def test_numba_backend_without_numba_says_what_to_install(tmp_path, monkeypatch):
    kernel = C.inverse_dynamics_kernel(ttr_robot(), tmp_path)
    monkeypatch.setitem(sys.modules, "numba", None)
    motion = ttr_motion(samples=5)
    with pytest.raises(C.JitUnavailableError, match=r"serialdyn\[jit\]"):
        kernel(motion.q, motion.dq, motion.ddq, backend="numba")


def test_generated_kernel_has_fewer_operations_than_the_recursion():
    for robot in (ttr_robot(), random_robot(np.random.default_rng(3), 4)):
        raw = C.recursion_op_count(robot)
        gen = C.program_op_count(C.inverse_dynamics_program(robot))
        assert gen.total < raw.total
        assert gen.trig == raw.trig == 2 * sum(b.joint.value == "revolute" for b in robot.bodies)


def test_recursion_count_of_one_prismatic_joint():
    """A single prismatic joint along gravity with its centre on the axis: Q = m (ddq + 9.81).

    Counted by hand on the recursion: the Coriolis factor ``2 dq`` of eq. (13) (one
    multiplication, then multiplied by the base's zero angular velocity, which costs nothing),
    ``ddq - g`` (one addition; gravity is a constant, its negation is folded) and ``m (...)``."""
    robot = Robot("p", (Body("b", "prismatic", mass=2.0),), gravity=[0.0, 0.0, -9.81])
    raw = C.recursion_op_count(robot)
    assert (raw.additions, raw.multiplications, raw.divisions, raw.negations, raw.trig) == (1, 2, 0, 0, 0)
    gen = C.program_op_count(C.inverse_dynamics_program(robot))
    assert (gen.additions, gen.multiplications) == (1, 1)


def test_opcount_table_prints_both_counts_and_the_published_figure():
    text = table(ttr_robot())
    assert "raw recursion" in text and "generated kernel" in text
    assert "345" in text and "402" in text and "Luh" in text


def test_sine_motion_through_the_generated_method(tmp_path):
    robot = random_robot(np.random.default_rng(12), 3, "RRP")
    motion = SineMotion(np.random.default_rng(13), 3).motion(np.linspace(0, 2, 300))
    got = C.generated_inverse_dynamics(robot, motion, directory=tmp_path)
    assert_rel_close(got.Q, virtual_powers(robot, motion).Q, RTOL_ROUNDING, "sine motion")


def test_numba_kernel_loads_compiled_from_the_cache_in_a_new_process(tmp_path):
    robot = ttr_robot()
    motion = ttr_motion(samples=11)
    kernel = C.inverse_dynamics_kernel(robot, tmp_path)
    expected = kernel.numba(motion.q, motion.dq, motion.ddq)
    assert list(tmp_path.glob("__pycache__/*.nbi")), "numba wrote no cache index"
    script = textwrap.dedent(f"""
        import numpy as np
        from serialdyn import codegen as C
        from serialdyn.robots.ttr import ttr_motion, ttr_robot
        m = ttr_motion(samples=11)
        k = C.inverse_dynamics_kernel(ttr_robot(), {str(tmp_path)!r})
        assert k.origin == "cache", k.reason
        np.save({str(tmp_path / "q.npy")!r}, k.numba(m.q, m.dq, m.ddq))
        assert sum(k._numba_fn.stats.cache_hits.values()) == 1, "recompiled instead of loading"
    """)
    subprocess.run([sys.executable, "-c", script], check=True, timeout=120)
    np.testing.assert_array_equal(np.load(tmp_path / "q.npy"), expected)


def test_cached_kernels_load_and_run_without_sympy(tmp_path):
    """A cached kernel, of a robot or of the TTR motion of t, needs no symbolic work: a new
    process loads and evaluates both with SymPy never imported."""
    robot, params = random_robot(np.random.default_rng(21), 4), TTRParameters()
    C.inverse_dynamics_kernel(robot, tmp_path)
    ttr_time_kernel(params, True, tmp_path)
    script = textwrap.dedent(f"""
        import sys
        import numpy as np
        from serialdyn import codegen as C
        from serialdyn.robots.ttr import TTRParameters
        from serialdyn.robots.ttr.kernel import ttr_time_kernel
        from tests.chains import random_robot
        robot = random_robot(np.random.default_rng(21), 4)
        k = C.inverse_dynamics_kernel(robot, {str(tmp_path)!r})
        t = ttr_time_kernel(TTRParameters(), True, {str(tmp_path)!r})
        assert (k.origin, t.origin) == ("cache", "cache"), (k.reason, t.reason)
        z = np.zeros((3, 4))
        assert np.isfinite(k(z, z, z)).all() and np.isfinite(t(np.linspace(0.0, 1.0, 3))).all()
        assert "sympy" not in sys.modules, "SymPy was imported"
    """)
    subprocess.run([sys.executable, "-c", script], check=True, timeout=120, cwd=str(Path(__file__).parents[1]))


def test_auto_backend_answers_with_numpy_until_numba_is_ready(tmp_path):
    """The first call gives the NumPy variant's forces at once and loads the numba variant in the
    background; once it is ready the same call runs it, and both agree with the recursion."""
    robot = ttr_robot()
    q, dq, ddq = _states(np.random.default_rng(31), 3, samples=300)
    kernel = C.inverse_dynamics_kernel(robot, tmp_path)
    first = kernel(q, dq, ddq, backend="auto")
    np.testing.assert_array_equal(first, kernel.numpy(q, dq, ddq))
    kernel._preparing.join()
    assert kernel.numba_ready
    second = kernel(q, dq, ddq, backend="auto")
    np.testing.assert_array_equal(second, kernel.numba(q, dq, ddq))
    assert_rel_close(second, _reference(robot, q, dq, ddq), RTOL_ROUNDING, "auto backend, numba")


def test_auto_backend_without_numba_is_numpy(tmp_path, monkeypatch):
    kernel = C.inverse_dynamics_kernel(ttr_robot(), tmp_path)
    monkeypatch.setitem(sys.modules, "numba", None)
    monkeypatch.setenv("CC", str(tmp_path / "no-compiler"))
    q, dq, ddq = _states(np.random.default_rng(32), 3, samples=20)
    np.testing.assert_array_equal(kernel(q, dq, ddq, backend="auto"), kernel.numpy(q, dq, ddq))
    assert kernel._preparing is None


needs_cc = pytest.mark.skipif(__import__("serialdyn._ckernel", fromlist=["compiler"]).compiler() is None,
                              reason="the C variant needs a C compiler (cc or gcc)")


@needs_cc
def test_c_kernels_match_the_recursion_on_any_threads(tmp_path):
    """The C variant of chains of 1 (prismatic and revolute), 2 and 6 joints and of the TTR robot,
    against the recursion; the samples shared among threads give the same bits as one thread."""
    from serialdyn import _ckernel

    rng = np.random.default_rng(8)
    chains = [random_robot(rng, n, j) for n, j in (CHAINS[0], CHAINS[1], CHAINS[2], CHAINS[6])]
    for robot in [ttr_robot(TTRParameters(m3=2.0)), *chains]:
        q, dq, ddq = _states(rng, robot.n, samples=3 * _ckernel.PARALLEL_SAMPLES + 5)
        kernel = C.inverse_dynamics_kernel(robot, tmp_path)
        got = kernel(q, dq, ddq, backend="c")
        assert_rel_close(got, _reference(robot, q, dq, ddq), RTOL_ROUNDING, f"C kernel {robot.name}")
        np.testing.assert_array_equal(kernel.c(q, dq, ddq, threads=1), got)
        assert kernel.c_path.is_file() and _ckernel.machine_tag() in kernel.c_path.name


@needs_cc
def test_c_kernel_of_time_matches_the_numpy_variant(tmp_path):
    """The TTR motion of t fused with the recursion: sines, cosines and powers in C."""
    kernel = ttr_time_kernel(TTRParameters(), True, tmp_path)
    t = np.linspace(0.0, TTRParameters().T, 4001)
    assert_rel_close(kernel(t, backend="c"), kernel.numpy(t), RTOL_ROUNDING, "C kernel of t")


@needs_cc
def test_c_kernel_loads_in_a_new_process_without_numba_or_a_compiler(tmp_path):
    """Compiled once, the C variant is what a new process's first automatic call runs: from the
    cache, with neither numba imported nor a compiler called (there is none on its PATH)."""
    robot = random_robot(np.random.default_rng(22), 4)
    q, dq, ddq = _states(np.random.default_rng(23), 4, samples=50)
    kernel = C.inverse_dynamics_kernel(robot, tmp_path)
    expected = kernel.c(q, dq, ddq)
    np.save(tmp_path / "states.npy", np.stack([q, dq, ddq]))
    script = textwrap.dedent(f"""
        import sys
        import numpy as np
        from serialdyn import codegen as C
        from tests.chains import random_robot
        k = C.inverse_dynamics_kernel(random_robot(np.random.default_rng(22), 4), {str(tmp_path)!r})
        k._prepare_quietly = lambda: None  # this test is about the first call alone
        q, dq, ddq = np.load({str(tmp_path / "states.npy")!r})
        np.save({str(tmp_path / "Q.npy")!r}, k(q, dq, ddq, backend="auto"))
        assert k._c_fn is not None, "the automatic call did not run the C variant"
        assert "numba" not in sys.modules and "sympy" not in sys.modules
    """)
    env = {**__import__("os").environ, "CC": str(tmp_path / "no-compiler")}
    subprocess.run([sys.executable, "-c", script], check=True, timeout=120, cwd=str(Path(__file__).parents[1]), env=env)
    np.testing.assert_array_equal(np.load(tmp_path / "Q.npy"), expected)


@needs_cc
def test_a_broken_c_library_is_compiled_again(tmp_path):
    robot = ttr_robot()
    q, dq, ddq = _states(np.random.default_rng(24), 3, samples=10)
    kernel = C.inverse_dynamics_kernel(robot, tmp_path)
    kernel.c_path.write_bytes(b"not a library")
    fresh = C.inverse_dynamics_kernel(robot, tmp_path)
    assert_rel_close(fresh.c(q, dq, ddq), _reference(robot, q, dq, ddq), RTOL_ROUNDING, "rebuilt C kernel")
    assert fresh.reason == "C variant not cached"


def test_c_backend_without_a_compiler_says_what_is_needed(tmp_path, monkeypatch):
    from serialdyn._ckernel import CompilerError

    monkeypatch.setenv("CC", str(tmp_path / "no-compiler"))
    kernel = C.inverse_dynamics_kernel(ttr_robot(), tmp_path)
    q = np.zeros((2, 3))
    with pytest.raises(CompilerError, match="needs a C compiler"):
        kernel(q, q, q, backend="c")
    assert not kernel.c_path.exists()


@needs_cc
def test_a_compiler_failure_is_reported_with_its_message(tmp_path, monkeypatch):
    from serialdyn import _ckernel

    monkeypatch.setattr(_ckernel, "C_FLAGS", (*_ckernel.C_FLAGS, "-no-such-flag"))
    kernel = C.inverse_dynamics_kernel(ttr_robot(), tmp_path)
    q = np.zeros((2, 3))
    with pytest.raises(_ckernel.CompilerError, match=r"(?s)failed on the kernel .*-no-such-flag"):
        kernel.c(q, q, q)
    assert not kernel.c_path.exists() and not list(tmp_path.glob(".build-*"))
