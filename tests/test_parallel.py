"""The library's own threads: fewer inside ``limit_threads``, and a process that keeps the memory it
frees, as a study's workers do."""

import os
import subprocess
import sys
import threading

import pytest
from hypothesis import given
from hypothesis import strategies as st

from serialdyn.parallel import cpu_count, limit_threads
from serialdyn.studies.run import TASKS_PER_WORKER, _batches


def test_limit_threads_holds_in_its_context_and_thread_only():
    full = cpu_count()
    seen = {}
    with limit_threads(1):
        assert cpu_count() == 1
        other = threading.Thread(target=lambda: seen.setdefault("other", cpu_count()))
        other.start()
        other.join()
        with limit_threads(10**6):
            assert cpu_count() == full, "a limit above the CPUs gives the CPUs"
        assert cpu_count() == 1
    assert cpu_count() == full
    assert seen["other"] == full, "another thread keeps its own setting"


ALLOCATE = """
import resource, sys
import numpy as np
from serialdyn.parallel import keep_freed_memory
if sys.argv[1] == "keep":
    assert keep_freed_memory()
np.ones(1 << 18)
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(200):
    np.ones(1 << 18)
print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's allocator")
def test_a_process_that_keeps_freed_memory_stops_faulting_in_its_arrays_again():
    """Under Dask's MALLOC_TRIM_THRESHOLD_, every 2 MiB array is mapped afresh: 512 page faults each.
    After keep_freed_memory the same array comes back from the heap."""
    env = dict(os.environ, MALLOC_TRIM_THRESHOLD_="65536")

    def faults(mode: str) -> int:
        out = subprocess.run([sys.executable, "-c", ALLOCATE, mode], env=env, capture_output=True, text=True,
                             check=True)
        return int(out.stdout)

    assert faults("trim") > 200 * 256, "each array is faulted in again"
    assert faults("keep") < 200 * 8, "the array is reused from the heap"


@given(n=st.integers(0, 400), workers=st.integers(1, 16), one=st.floats(1e-4, 5.0),
       size=st.one_of(st.none(), st.integers(1, 50)))
def test_batches_cover_the_variants_in_order_and_shrink_towards_the_end(n, workers, one, size):
    todo = list(range(n))
    batches = _batches(todo, size, one, 1.0, workers)
    assert [x for b in batches for x in b] == todo
    lengths = [len(b) for b in batches]
    if size:
        assert all(k == size for k in lengths[:-1])
    else:
        assert lengths == sorted(lengths, reverse=True), "batches only shrink"
        assert all(k * one < 1.0 + one for k in lengths), "no batch lasts much over the aimed second"
        left = n
        for k in lengths:
            assert k <= max(1, left // (TASKS_PER_WORKER * workers)), "a batch takes at most its share of what is left"
            left -= k


def test_ordered_map_yields_in_order_and_an_early_stop_waits_for_the_items_started():
    import time

    from serialdyn.parallel import ordered_map

    done = []

    def slow_square(x: int) -> int:
        time.sleep(0.01 * (5 - x % 5))
        done.append(x)
        return x * x

    assert list(ordered_map(slow_square, range(12), threads=2)) == [x * x for x in range(12)]
    done.clear()
    results = ordered_map(slow_square, range(100), threads=2)
    assert next(results) == 0
    results.close()
    assert 0 < len(done) <= 6, "at most two items per thread run ahead, and none after the stop"


ARENA = """
import os, sys
import numpy as np
from serialdyn.parallel import SharedArena
arena = SharedArena(1 << 16)
packed = arena.pack({"q": np.arange(1000.0), "strided": np.arange(10.0)[::2], "big": np.ones(20000)})
read, write = os.pipe()
if os.fork() == 0:
    got = arena.unpack(packed)
    ok = (np.array_equal(got["q"], np.arange(1000.0)) and np.array_equal(got["strided"], np.arange(0.0, 10.0, 2.0))
          and np.array_equal(got["big"], np.ones(20000)))
    os.write(write, b"1" if ok else b"0")
    os._exit(0)
os.wait()
print(os.read(read, 1).decode(), len(packed.buffers), len(packed.pickle) > 20000 * 8)
"""


def test_a_shared_arena_hands_arrays_to_a_forked_process_and_what_does_not_fit_goes_in_the_pickle():
    done = subprocess.run([sys.executable, "-c", ARENA], capture_output=True, text=True, check=True)
    # q lies in the arena; the strided array is not contiguous and the big one does not fit (64 KiB):
    # both travel inside the pickle, and all three arrive whole.
    assert done.stdout.split() == ["1", "1", "True"]


def test_a_weld_on_the_cpus_is_the_weld_on_one_thread_bit_for_bit(monkeypatch):
    from serialdyn import ik
    from serialdyn.weld import weld
    from tests.weld_robots import ur5_like

    monkeypatch.setattr(ik, "NEWTON_CHUNK", 97)  # the batched IK in many chunks, side by side
    robot = ur5_like()
    threaded = weld(robot, "examples/seams/line_zigzag.toml", time={"sample_rate": 200.0})
    with limit_threads(1):
        alone = weld(robot, "examples/seams/line_zigzag.toml", time={"sample_rate": 200.0})
    assert threaded.tables() == alone.tables(), "every table the same to the byte"
    assert threaded.summary_markdown() == alone.summary_markdown()


def test_small_pages_holds_for_its_context_and_gives_numpy_back_its_setting():
    from numpy._core import multiarray

    from serialdyn.parallel import small_pages

    before = multiarray._get_madvise_hugepage()
    with small_pages():
        assert multiarray._get_madvise_hugepage() is False
    assert multiarray._get_madvise_hugepage() == before
