"""Faults in subprocesses: kill -9 at every stage of writing an output, Ctrl-C and SIGTERM, two
runs into one folder. The output is always the complete old result or the complete new one."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from serialdyn.io.output import HOOK_ENV, MARKER, RENAME_ENV

WRITER = textwrap.dedent("""
    import sys
    from pathlib import Path
    from serialdyn.io.output import write_folder, write_file
    tag, n = sys.argv[2], int(sys.argv[3])
    if sys.argv[4] == "folder":
        write_folder(Path(sys.argv[1]), {f"f{i}.txt": f"{tag} {i}\\n".encode() for i in range(n)})
    else:
        write_file(Path(sys.argv[1]), f"{tag}\\n".encode() * 1000)
""")


def run_writer(path, tag, n=6, kind="folder", env=None):
    return subprocess.run([sys.executable, "-c", WRITER, str(path), tag, str(n), kind],
                          env={**os.environ, **(env or {})}, capture_output=True, text=True, timeout=60)


def expected(tag, n):
    return {f"f{i}.txt": f"{tag} {i}\n".encode() for i in range(n)}


def state(folder):
    """'old', 'new', 'missing' or a description of a mixed folder."""
    if not folder.exists():
        return "missing"
    found = {p.name: p.read_bytes() for p in folder.iterdir() if p.name != MARKER}
    for tag, n in (("old", 8), ("new", 3)):
        if found == expected(tag, n) and (folder / MARKER).is_file():
            return tag
    return f"mixed: {sorted(found)}"


def leftovers(folder):
    return sorted(p.name for p in folder.parent.iterdir() if p.name != folder.name and not p.name.endswith(".lock"))


STAGES = [("exchange", s) for s in ("locked", "staging", "staged", "swap", "swapped")] + \
         [("two-step", s) for s in ("staging", "staged", "swap", "window", "swapped")]


@pytest.mark.parametrize(("mode", "stage"), STAGES)
def test_kill_9_at_each_stage_leaves_the_old_or_the_new_result(tmp_path, mode, stage):
    out = tmp_path / "run"
    env = {RENAME_ENV: mode}
    assert run_writer(out, "old", 8, env=env).returncode == 0
    killed = run_writer(out, "new", 3, env={**env, HOOK_ENV: f"{stage}=kill"})
    assert killed.returncode == -signal.SIGKILL, killed.stderr
    after = state(out)
    if stage == "window":
        # The two-rename swap's one window: DIR is absent, its complete old result is beside it.
        assert after == "missing"
    else:
        assert after == ("new" if stage == "swapped" else "old"), after
    # The next run puts back or removes whatever the killed one left, then writes whole.
    if stage == "window":
        assert run_writer(out, "new", 0, env={HOOK_ENV: "locked=fail"}).returncode != 0
        assert state(out) == "old", "recovered before anything else, even by a run that then fails"
    assert run_writer(out, "new", 3).returncode == 0
    assert state(out) == "new"
    assert leftovers(out) == [], "stale staging folders and old results are removed"


def test_kill_9_of_a_single_file_write_leaves_the_old_file_and_the_next_run_tidies(tmp_path):
    path = tmp_path / "forces.csv"
    assert run_writer(path, "old", kind="file").returncode == 0
    killed = run_writer(path, "new", kind="file", env={HOOK_ENV: "staged=kill"})
    assert killed.returncode == -signal.SIGKILL
    assert path.read_text() == "old\n" * 1000
    assert run_writer(path, "new", kind="file").returncode == 0
    assert path.read_text() == "new\n" * 1000
    assert leftovers(path) == [], "no .tmp file is left"


def start_ttr(out, samples, hook=None):
    env = {**os.environ}
    if hook:
        env[HOOK_ENV] = hook
    return subprocess.Popen([sys.executable, "-m", "serialdyn", "ttr", "--out", str(out), "--samples", str(samples)],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for(proc, text, timeout=60):
    """Read the stderr of ``proc`` until a line holds ``text``; return what was read."""
    seen = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = proc.stderr.readline()
        if not line:
            break
        seen.append(line)
        if text in line:
            return "".join(seen)
    proc.kill()
    raise AssertionError(f"{text!r} never appeared; stderr: {''.join(seen)}")


def rows(out):
    return (out / "ttr.csv").read_text().count("\n") - 1


@pytest.mark.parametrize(("sig", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
@pytest.mark.parametrize("stage", ["staging", "swap"])
def test_ctrl_c_and_sigterm_while_writing(tmp_path, sig, status, stage):
    out = tmp_path / "ttr"
    done = start_ttr(out, 21)
    done.communicate(timeout=120)
    assert done.returncode == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    proc = start_ttr(out, 31, hook=f"{stage}=pause")
    wait_for(proc, f"serialdyn-hook: {stage}")
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == status
    assert err.strip().splitlines()[-1] == f"serialdyn ttr: interrupted; {out} unchanged"
    assert "Traceback" not in err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert leftovers(out) == []


def test_sigterm_after_the_swap_says_the_new_result_is_there(tmp_path):
    out = tmp_path / "ttr"
    proc = start_ttr(out, 31, hook="swapped=pause")
    wait_for(proc, "serialdyn-hook: swapped")
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143
    assert f"interrupted; {out} already holds the new result" in err
    assert rows(out) == 31


def test_ctrl_c_during_the_computation_is_clean(tmp_path):
    out = tmp_path / "ttr"
    proc = start_ttr(out, 21, hook="locked=pause")
    wait_for(proc, "serialdyn-hook: locked")
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert "Traceback" not in err
    assert not out.exists()
    assert leftovers(out) == []


def test_a_second_run_waits_for_the_first_and_then_replaces_its_result_whole(tmp_path):
    out = tmp_path / "ttr"
    first = start_ttr(out, 21, hook="staged=pause")
    wait_for(first, "serialdyn-hook: staged")
    second = start_ttr(out, 41)
    wait_for(second, "waiting for another run writing")
    assert first.poll() is None and second.poll() is None
    first.send_signal(signal.SIGTERM)
    first.communicate(timeout=60)
    assert first.returncode == 143
    _, err = second.communicate(timeout=120)
    assert second.returncode == 0, err
    assert rows(out) == 41
    summary = (out / "summary.md").read_text()
    assert "41" in summary
    assert leftovers(out) == []


def test_no_figures_run_leaves_no_old_figures(tmp_path):
    out = tmp_path / "weld"
    seam = str(Path(__file__).parents[1] / "examples" / "seams" / "ttr_line.toml")
    cmd = [sys.executable, "-m", "serialdyn", "weld", "ttr", "--seam", seam, "--out", str(out), "--rate", "10"]
    assert subprocess.run(cmd, capture_output=True, timeout=120).returncode == 0
    assert list(out.glob("*.png"))
    assert subprocess.run([*cmd, "--no-figures"], capture_output=True, timeout=120).returncode == 0
    assert not list(out.glob("*.png")) and not list(out.glob("*.svg"))


def test_out_empty_is_an_error(tmp_path):
    res = subprocess.run([sys.executable, "-m", "serialdyn", "ttr", "--out", ""], capture_output=True, text=True,
                         cwd=tmp_path, timeout=60)
    assert res.returncode == 2
    assert "--out" in res.stderr and "Traceback" not in res.stderr
    assert list(tmp_path.iterdir()) == []
