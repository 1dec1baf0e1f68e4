"""The tool positions alone (``serialdyn.motion.weaving.tool_positions``, what the deposit map
evaluates at its many instants) against the full tool path of ``weld_path``: the same numbers, on
every shipped seam file (lines, arcs, a corner, a spline, the paper's ellipse; geometric and joint
weaves, by frequency and by cycle length) from both sides of its instants, and the same refusals."""

from __future__ import annotations

import numpy as np
import pytest

from serialdyn.motion import LineSeam, TravelLaw, Weave, weld_path
from serialdyn.motion.seamfile import load_weld
from serialdyn.motion.weaving import WeaveError, WeaveMode, tool_positions
from serialdyn.weld import weld

SEAMS = ("arc_circular", "arc_torch", "arc_torch_5axis", "corner", "line_zigzag", "paper", "spline_sine",
         "ttr_line")


@pytest.mark.parametrize("side", ["right", "left"])
@pytest.mark.parametrize("name", SEAMS)
def test_tool_positions_are_those_of_the_full_path(name, side):
    spec = load_weld(f"examples/seams/{name}.toml")
    weave = spec.weave
    t = np.linspace(0.0, spec.law.duration, 2001)
    args = (spec.seam, spec.law, t, weave.weave if weave else None, weave.mode if weave else WeaveMode.GEOMETRIC,
            spec.tool.z_axis, side)
    # The same operations in the same order: equal, not merely close.
    assert np.array_equal(tool_positions(*args), weld_path(*args).tool.position)


@pytest.mark.parametrize("weave", [Weave("zigzag", 0.002, cycle=0.004, smoothing=0.2),
                                   Weave("circular", 0.002, frequency=1.0), None])
def test_tool_positions_by_cycle_length_and_without_weave(weave):
    seam = LineSeam([0.4, -0.1, 0.2], [0.4, 0.1, 0.3])
    law = TravelLaw(seam.length, 0.01, ramp_time=0.5)
    t = np.linspace(0.0, law.duration, 999)
    assert np.array_equal(tool_positions(seam, law, t, weave), weld_path(seam, law, t, weave).tool.position)


def test_tool_positions_refuse_what_the_path_refuses():
    seam = LineSeam([0.0, 0.0, 0.0], [0.0, 0.0, 0.1])  # along the tool axis: no weave frame
    law = TravelLaw(seam.length, 0.01)
    weave = Weave("sine", 0.002, frequency=1.0)
    for call in (tool_positions, weld_path):
        with pytest.raises(WeaveError, match="runs along the tool axis"):
            call(seam, law, [0.0, 1.0], weave)
        with pytest.raises(WeaveError, match="cannot be on one joint"):
            call(seam, law, [0.0, 1.0], Weave("circular", 0.002, frequency=1.0), "joint")


def test_the_deposit_map_of_a_weld_is_that_of_the_full_path(monkeypatch):
    fast = weld("ttr", "examples/seams/ttr_line.toml", tool={"offset": [0.0, 0.0, 0.0]},
                weave={"mode": "geometric", "joint": None}, time={"sample_rate": 50})
    import serialdyn.weld.pipeline as pipeline

    monkeypatch.setattr(pipeline._Track, "positions", lambda self, times: self.path(times).tool.position)
    reference = weld("ttr", "examples/seams/ttr_line.toml", tool={"offset": [0.0, 0.0, 0.0]},
                     weave={"mode": "geometric", "joint": None}, time={"sample_rate": 50})
    assert np.array_equal(fast.process.deposit.time, reference.process.deposit.time)
