"""Progress: bars and wait messages on a terminal only, after the delay, silenced by --quiet."""

import io
import time

import numpy as np
import pytest

from serialdyn import progress
from serialdyn.cli import main
from serialdyn.robots.ttr import TTRParameters, ttr_motion_at, ttr_robot
from serialdyn.streaming import stream_inverse_dynamics


class Terminal(io.StringIO):
    def isatty(self):
        return True


@pytest.fixture
def terminal(monkeypatch):
    """Standard error as a terminal. (Set in the test's own phase: pytest's capture sets it again
    between a fixture's setup and the test.)"""
    err = Terminal()
    monkeypatch.setattr(progress, "DELAY", 0.05)
    monkeypatch.delenv("SERIALDYN_QUIET", raising=False)
    monkeypatch.setattr(progress, "_quiet", False)

    def use():
        monkeypatch.setattr("sys.stderr", err)
        return err

    return use


def test_wait_message_after_the_delay_only(terminal):
    terminal = terminal()
    with progress.waiting("quick work"):
        pass
    with progress.waiting("slow work"):
        time.sleep(0.3)
    text = terminal.getvalue()
    assert "quick work" not in text
    assert "serialdyn: slow work ..." in text and "serialdyn: slow work: done in" in text


def test_bar_counts_from_threads(terminal):
    terminal = terminal()
    params = TTRParameters()
    t = np.linspace(0.0, 1.0, 20000)

    def slow(t_chunk):
        time.sleep(0.02)
        return ttr_motion_at(params, t_chunk)

    stream_inverse_dynamics(ttr_robot(params), slow, t, chunk=1000, threads=2)
    assert "ttr: inverse dynamics" in terminal.getvalue() and "20.0k" in terminal.getvalue()


def test_silent_without_a_terminal_or_when_quiet(terminal, monkeypatch):
    terminal()
    monkeypatch.setenv("SERIALDYN_QUIET", "1")
    assert not progress.enabled()
    monkeypatch.delenv("SERIALDYN_QUIET")
    progress.set_quiet()
    assert not progress.enabled()
    progress.set_quiet(False)
    monkeypatch.setattr("sys.stderr", io.StringIO())
    assert not progress.enabled()
    with progress.waiting("work"), progress.bar(10, "steps") as b:
        b.update(10)
        time.sleep(0.1)


def test_quiet_option(terminal, tmp_path):
    terminal = terminal()
    assert main(["--quiet", "ttr", "--out", str(tmp_path / "o"), "--samples", "5"]) == 0
    assert not progress.enabled() and terminal.getvalue() == ""
