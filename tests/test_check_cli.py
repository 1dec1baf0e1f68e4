"""``serialdyn check``: the comparison table, its tolerance and its exit status."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from serialdyn import checks as check
from serialdyn import cli
from serialdyn.dynamics import METHODS, JointForces, Method
from serialdyn.model import Body, JointType
from serialdyn.robots import BUILTIN
from tests.oracles import seeded_chain


@pytest.fixture(autouse=True)
def only_check(monkeypatch):
    """The check command on its own, whichever other subcommands exist."""
    monkeypatch.setattr(cli, "COMMANDS", ("check",))


def test_ttr_passes_with_every_method_and_engine(capsys):
    assert cli.main(["check", "ttr", "--samples", "30", "--seed", "4"]) == 0
    out = capsys.readouterr().out
    assert "30 random states, seed 4" in out
    assert f"<= {check.CHECK_RTOL:g} x (largest |a| or |b| + the robot's scale" in out
    for first, second in [("virtual-powers", "newton-euler"), ("newton-euler", "lagrange"),
                          ("lagrange", "pinocchio"), ("pinocchio", "mujoco")]:
        assert any(line.startswith("Q") and first in line and second in line and line.endswith("ok")
                   for line in out.splitlines()), f"no passing row for {first} vs {second}"
    assert any(line.startswith("M") and "pinocchio" in line for line in out.splitlines())
    # Q from every method and both engines; M and h from Newton-Euler, Lagrange and both engines.
    sources = len(METHODS) + 2
    assert f"ok: all {sources * (sources - 1) // 2 + 2 * 6} pairs agree" in out
    assert "not evaluated" not in out


def test_a_wrong_method_fails_with_status_1(monkeypatch, capsys):
    exact = METHODS[Method.NEWTON_EULER]

    def biased(robot, motion):
        forces = exact(robot, motion)
        return JointForces(forces.t, forces.Q * (1 + 1e-7), forces.method, forces.joint_names)

    monkeypatch.setitem(METHODS, Method.NEWTON_EULER, biased)
    assert cli.main(["check", "ttr", "--samples", "5"]) == 1
    out = capsys.readouterr().out
    # Newton-Euler's Q disagrees with every other source of Q; its M and h are untouched.
    sources = len(METHODS) + 2
    pairs = sources * (sources - 1) // 2 + 2 * 6
    assert f"FAIL: {sources - 1} of {pairs} pairs disagree by more than their tolerance" in out
    assert any("newton-euler" in line and "1.000e-07" in line and line.endswith("FAIL") for line in out.splitlines())


def test_lagrange_beyond_six_joints_is_reported_not_run(monkeypatch, capsys):
    monkeypatch.setitem(BUILTIN, "chain7", lambda: seeded_chain(7, 7))
    assert cli.main(["check", "chain7", "--samples", "5"]) == 0
    out = capsys.readouterr().out
    assert "not evaluated: lagrange: derived for at most 6 joints, the robot has 7" in out
    assert not any(line.startswith("Q") and "lagrange" in line for line in out.splitlines())


def test_an_engine_that_cannot_hold_the_robot_is_reported(monkeypatch, capsys):
    chain = seeded_chain(8, 2)
    massless = dataclasses.replace(chain, bodies=(Body("b0", JointType.PRISMATIC), *chain.bodies[1:]))
    monkeypatch.setitem(BUILTIN, "massless", lambda: massless)
    assert cli.main(["check", "massless", "--samples", "5"]) == 0
    assert "not evaluated: mujoco: MuJoCo needs a mass above" in capsys.readouterr().out


def test_unknown_robot_is_a_clean_error(capsys):
    assert cli.main(["check", "no-such-robot"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("serialdyn check: error:")
    assert "no-such-robot" in err
    assert "Traceback" not in err


def test_samples_must_be_positive(capsys):
    assert cli.main(["check", "ttr", "--samples", "0"]) == 2
    assert "--samples must be at least 1, got 0" in capsys.readouterr().err


def test_random_states_respect_stroke_limits():
    chain = seeded_chain(9, 3, "PRR")
    limits = [(0.2, 0.5), (-0.1, 0.3), (-np.inf, np.inf)]
    robot = dataclasses.replace(chain, bodies=tuple(dataclasses.replace(b, q_min=lo, q_max=hi)
                                                    for b, (lo, hi) in zip(chain.bodies, limits, strict=True)))
    motion = check.random_states(robot, 200, 1)
    assert motion.q.shape == (200, 3)
    for j, (lo, hi) in enumerate(limits[:2]):
        assert lo <= motion.q[:, j].min() and motion.q[:, j].max() <= hi
    assert np.abs(motion.q[:, 2]).max() <= np.pi
