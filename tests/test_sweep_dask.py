"""Sweeps on a real Dask LocalCluster of two worker processes: the same table as a serial run bit for
bit, no variant lost or doubled when a worker is killed, resumed runs, the command end to end."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import pytest

from serialdyn.cli import main
from serialdyn.studies import sweep
from serialdyn.studies.dataset import MANIFEST
from tests.weld_robots import ur5_like

distributed = pytest.importorskip("distributed")

ROOT = Path(__file__).parents[1]
TTR_LINE = ROOT / "examples" / "seams" / "ttr_line.toml"

TTR_STUDY = """
title = "TTR weave frequency and arm mass"
[variables]
weave.frequency = { min = 0.25, max = 2.0, num = 4 }
ttr.m3 = [1.5, 3.0]
[weld]
sample_rate = 10
[objectives]
peak.m32 = "min"
energy = "min"
"""

SHORT_SEAM = """
# 3 cm of straight seam for the UR5-like arm, torch down, a short zigzag
[seam]
type = "line"
start = [0.60, 0.03, 0.22]
end = [0.60, 0.06, 0.22]
[time]
law = "travel"
speed = 0.02
ramp_time = 0.3
sample_rate = 10
[weave]
pattern = "zigzag"
width = 0.003
frequency = 2.0
smoothing = 0.2
[tool]
point = "tool0"
offset = [0.0, 0.0, 0.1]
initial = [0.0, -1.2, 1.6, -1.97, -1.5708, 0.0]
"""

PLACEMENT_STUDY = """
title = "placement"
[variables]
base.x = [-0.5, 0.0, 0.15]
base.yaw = [0.0, 0.4]
[objectives]
peak.q2 = "min"
[constraints]
reached = { min = 1.0 }
"""


def _cached_contexts() -> list[str]:
    from serialdyn.studies import run

    return list(run._CONTEXTS)


def table_bits(result) -> dict[str, list]:
    """Every column, floats as their 64-bit patterns: equal dicts are equal tables bit for bit."""
    out = {}
    for name, col in result.columns.items():
        out[name] = col.view(np.uint64).tolist() if col.dtype == np.float64 else col.tolist()
    return out


def stored_ids(out: Path) -> list[int]:
    import pyarrow.parquet as pq

    ids = []
    for part in sorted((out / "variants").glob("part-*.parquet")):
        ids += pq.read_table(part, columns=["variant"]).column("variant").to_pylist()
    return ids


def children(pid: int | None = None) -> set[int]:
    """The processes started by this one (or by ``pid``), but for multiprocessing's resource tracker,
    which lives as long as its parent."""
    out = set()
    for p in psutil.Process(pid).children(recursive=True):
        try:
            if not any("resource_tracker" in part for part in p.cmdline()):
                out.add(p.pid)
        except psutil.NoSuchProcess:
            pass
    return out


def wait_gone(pids: set[int], timeout: float = 20.0) -> set[int]:
    end = time.monotonic() + timeout
    alive = {p for p in pids if _running(p)}
    while alive and time.monotonic() < end:
        time.sleep(0.2)
        alive = {p for p in alive if _running(p)}
    return alive


def _running(pid: int) -> bool:
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


@pytest.fixture(scope="module")
def cluster():
    before = children()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as c:
        yield c
    left = wait_gone(children() - before)
    assert not left, f"worker processes left behind: {left}"


@pytest.fixture
def client(cluster):
    with distributed.Client(cluster) as c:
        yield c


@pytest.fixture
def files(tmp_path):
    (tmp_path / "ttr.toml").write_text(TTR_STUDY)
    (tmp_path / "seam.toml").write_text(SHORT_SEAM)
    (tmp_path / "placement.toml").write_text(PLACEMENT_STUDY)
    return tmp_path


def test_two_workers_give_the_serial_table_bit_for_bit(client, files):
    serial = sweep("ttr", TTR_LINE, files / "ttr.toml", workers=0)
    parallel = sweep("ttr", TTR_LINE, files / "ttr.toml", client, out=files / "out", batch_size=1)
    assert parallel.workers == 2
    assert len(parallel.task_seconds) == 8, "batches of one variant: 8 tasks"
    assert table_bits(parallel) == table_bits(serial)
    assert sorted(stored_ids(files / "out")) == list(range(8))
    cached = client.run(_cached_contexts)
    assert len(cached) == 2 and all(keys == [parallel.fingerprint] for keys in cached.values()), \
        "each worker unpickled the study's context once and keeps it"

    arm = ur5_like()
    serial = sweep(arm, files / "seam.toml", files / "placement.toml", workers=0)
    parallel = sweep(arm, files / "seam.toml", files / "placement.toml", client, batch_size=2)
    assert table_bits(parallel) == table_bits(serial)
    c = serial.columns
    assert c["reachable"].tolist() == [False, False, True, True, True, True], "x = -0.5 puts the seam out of reach"


@pytest.mark.slow
def test_a_worker_killed_mid_sweep_loses_no_variant(files):
    """SIGKILL one of the two workers after the first batches: its batch runs again on the other (or on
    the nanny's new worker), and every variant is stored exactly once."""
    arm = ur5_like()
    (files / "many.toml").write_text(PLACEMENT_STUDY.replace("base.yaw = [0.0, 0.4]",
                                                             "base.yaw = [0.0, 0.1, 0.2, 0.3, 0.4]"))
    serial = sweep(arm, files / "seam.toml", files / "many.toml", workers=0)
    before = children()
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as lc, \
            distributed.Client(lc) as client:
        pids = client.run(os.getpid)
        killed = []

        def kill_one(done: int, total: int) -> None:
            if done == 5 and not killed:
                # The worker that has a task running now: its batch is lost mid-way.
                busy = [w for w, tasks in client.processing().items() if tasks] or list(pids)
                killed.append(pids[busy[0]])
                os.kill(pids[busy[0]], signal.SIGKILL)

        result = sweep(arm, files / "seam.toml", files / "many.toml", client, out=files / "out", batch_size=1,
                       on_batch=kill_one)
    assert killed, "a worker was killed"
    assert sorted(stored_ids(files / "out")) == list(range(15)), "every variant stored exactly once"
    assert table_bits(result) == table_bits(serial)
    assert not wait_gone(children() - before), "no worker process left behind"


def test_resume_completes_an_interrupted_sweep_without_recomputing(client, files):
    out = files / "out"

    def interrupt(done: int, total: int) -> None:
        if done >= 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sweep("ttr", TTR_LINE, files / "ttr.toml", client, out=out, batch_size=1, on_batch=interrupt)
    first = {p.name: p.read_bytes() for p in (out / "variants").glob("part-*.parquet")}
    kept = stored_ids(out)
    assert 5 <= len(kept) < 8 and len(set(kept)) == len(kept)

    result = sweep("ttr", TTR_LINE, files / "ttr.toml", client, out=out, resume=True, batch_size=1)
    assert sorted(result.stored.tolist()) == sorted(kept)
    assert sorted(result.computed.tolist()) == sorted(set(range(8)) - set(kept)), "only the missing variants"
    assert sorted(stored_ids(out)) == list(range(8))
    for name, data in first.items():
        assert (out / "variants" / name).read_bytes() == data, "the stored parts are left as they were"
    assert table_bits(result) == table_bits(sweep("ttr", TTR_LINE, files / "ttr.toml", workers=0))

    again = sweep("ttr", TTR_LINE, files / "ttr.toml", client, out=out, resume=True)
    assert again.computed.size == 0 and again.stored.size == 8


def test_resume_refuses_the_rows_of_another_study(files):
    out = files / "out"
    sweep("ttr", TTR_LINE, files / "ttr.toml", workers=0, out=out)
    (files / "other.toml").write_text(TTR_STUDY.replace("num = 4", "num = 5"))
    from serialdyn.studies import DatasetError

    with pytest.raises(DatasetError, match="computed from another robot, seam or design"):
        sweep("ttr", TTR_LINE, files / "other.toml", workers=0, out=out, resume=True)
    with pytest.raises(DatasetError, match="holds the variants of an earlier sweep: --resume completes it"):
        sweep("ttr", TTR_LINE, files / "ttr.toml", workers=0, out=out)
    assert (out / "variants" / MANIFEST).exists()


def test_the_command_runs_on_a_given_scheduler(cluster, files, capsys):
    out = files / "out"
    assert main(["sweep", "ttr", "--seam", str(TTR_LINE), "--study", str(files / "ttr.toml"), "--out", str(out),
                 "--scheduler", cluster.scheduler_address, "--no-figures"]) == 0
    text = capsys.readouterr().out
    assert "8 variants (8 computed, 0 stored before), 8 reachable, 8 feasible" in text
    assert "on 2 Dask workers" in text
    assert "best peak.m32:" in text
    names = {p.name for p in out.iterdir()}
    assert {"results.parquet", "results.csv", "best.csv", "summary.md", "pareto.png", "map.png", "variants",
            "best"} <= names
    assert (out / "best" / "forces.csv").exists()
    summary = (out / "summary.md").read_text()
    assert "gives its row of the table bit for bit" in summary


def test_bad_study_files_are_command_errors_that_write_nothing(files, capsys):
    (files / "bad.toml").write_text("[variables]\nweave.frequency = { min = 2.0, max = 1.0, num = 3 }\n")
    out = files / "out"
    assert main(["sweep", "ttr", "--seam", str(TTR_LINE), "--study", str(files / "bad.toml"), "--out",
                 str(out)]) == 2
    err = capsys.readouterr().err
    assert f"serialdyn sweep: error: {files / 'bad.toml'}:2: variables.weave.frequency: empty range" in err
    assert "Traceback" not in err
    assert not out.exists()


@pytest.mark.slow
def test_ctrl_c_stops_the_command_and_resume_completes_it(files):
    """The command on its embedded LocalCluster, interrupted by SIGINT once a batch is stored: it says
    how to resume and leaves no worker process; ``--resume`` then computes the missing variants only."""
    out = files / "out"
    (files / "slow.toml").write_text(TTR_STUDY.replace("sample_rate = 10", "sample_rate = 400")
                                     .replace("num = 4", "num = 10"))
    cmd = [sys.executable, "-m", "serialdyn", "sweep", "ttr", "--seam", str(TTR_LINE), "--study",
           str(files / "slow.toml"), "--out", str(out), "--workers", "2", "--batch", "1", "--no-figures"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        end = time.monotonic() + 120
        while len(stored_ids(out)) < 4 and proc.poll() is None and time.monotonic() < end:
            time.sleep(0.1)
        workers = children(proc.pid)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, err
    assert "interrupted;" in err and "--resume completes the sweep" in err
    assert not wait_gone(workers), "no worker process left behind"
    kept = stored_ids(out)
    assert 4 <= len(kept) < 20 and len(set(kept)) == len(kept)

    res = subprocess.run([*cmd, "--resume"], capture_output=True, text=True, timeout=300, check=False)
    assert res.returncode == 0, res.stderr
    assert f"20 variants ({20 - len(kept)} computed, {len(kept)} stored before)" in res.stdout
    assert sorted(stored_ids(out)) == list(range(20))


@pytest.mark.slow
def test_a_ur5_placement_study_gives_a_map_and_a_best_pose_that_weld_confirms(client, files):
    """The example placement study, on a coarser grid, for the UR5 of example-robot-data along the
    straight seam of examples/seams: the map figure, and a best pose that serialdyn weld solves again
    from the exported files to the forces of its row."""
    from tests.test_io_urdf import UR5, robot_data

    text = (ROOT / "examples" / "studies" / "ur5_placement.toml").read_text().replace("num = 9", "num = 3")
    (files / "ur5.toml").write_text(text)
    out = files / "out"
    result = sweep(str(robot_data(UR5)), ROOT / "examples" / "seams" / "line_zigzag.toml", files / "ur5.toml",
                   client, out=out)
    result.write(out, weld_figures=False)
    assert (out / "map.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    c = result.columns
    assert result.variants == 9 and not c["reachable"][0], "at x = -0.3 the seam is 0.9 m away: out of reach"
    row = result.best_row()
    assert row is not None and result.feasible[row]
    best = out / "best"
    assert main(["weld", str(best / "robot.toml"), "--seam", str(best / "seam.toml"), "--out", str(files / "w"),
                 "--no-figures"]) == 0
    header = (files / "w" / "forces.csv").read_text().splitlines()[0].split(",")
    forces = np.loadtxt(files / "w" / "forces.csv", delimiter=",", skiprows=1)
    lift = header.index("shoulder_lift_joint [N m]")
    assert np.abs(forces[:, lift]).max() == c["peak.shoulder_lift_joint"][row]
