"""Forces from time samples in chunks: the same bit for bit as one chunk of every sample, whatever
the chunk and the threads, for each recursion; errors name the problem."""

import numpy as np
import pytest

from serialdyn.dynamics import virtual_powers
from serialdyn.dynamics.compiled import compiled_inverse_dynamics
from serialdyn.robots.ttr import TTRParameters, ttr_motion_at, ttr_robot
from serialdyn.streaming import stream_inverse_dynamics
from tests.chains import SineMotion
from tests.oracles import seeded_chain

PARAMS = TTRParameters()


def ttr_at(t):
    return ttr_motion_at(PARAMS, t)


@pytest.mark.parametrize(("method", "whole"), [
    ("virtual-powers", lambda robot, m: virtual_powers(robot, m, chunk=m.samples, threads=1).Q),
    ("compiled", lambda robot, m: compiled_inverse_dynamics(robot, m, threads=1).Q),
])
@pytest.mark.parametrize(("chunk", "threads"), [(777, 2), (5000, 1), (64, 3)])
def test_chunks_reproduce_the_whole_run(method, whole, chunk, threads):
    robot = ttr_robot(PARAMS)
    t = np.linspace(0.0, PARAMS.T / 4, 5000)
    got = stream_inverse_dynamics(robot, ttr_at, t, method, chunk=chunk, threads=threads)
    assert got.method == method and got.Q.shape == (5000, 3) and got.t is not None
    np.testing.assert_array_equal(got.Q, whole(robot, ttr_at(t)))


def test_auto_takes_the_faster_recursion():
    t = np.linspace(0.0, 1.0, 300)
    assert stream_inverse_dynamics(ttr_robot(PARAMS), ttr_at, t).method == "virtual-powers"
    chain = seeded_chain(91, 6)
    sine = SineMotion(np.random.default_rng(92), 6)
    got = stream_inverse_dynamics(chain, sine.motion, t, chunk=100)
    assert got.method == "compiled"
    np.testing.assert_array_equal(got.Q, compiled_inverse_dynamics(chain, sine.motion(t), threads=1).Q)


def test_errors():
    robot = ttr_robot(PARAMS)
    with pytest.raises(ValueError, match=r"t: expected the time samples as an array \(N,\)"):
        stream_inverse_dynamics(robot, ttr_at, np.zeros((3, 2)))
    with pytest.raises(ValueError, match="chunk must be a positive"):
        stream_inverse_dynamics(robot, ttr_at, np.arange(3.0), chunk=0)
    with pytest.raises(ValueError, match="threads must be a positive"):
        stream_inverse_dynamics(robot, ttr_at, np.arange(3.0), threads=0)
    with pytest.raises(ValueError, match="joint"):
        stream_inverse_dynamics(seeded_chain(93, 2), ttr_at, np.arange(3.0))
    with pytest.raises(ValueError, match="gave 2 samples for 3 times"):
        stream_inverse_dynamics(robot, lambda t: ttr_at(t[:2]), np.arange(3.0))
