"""The closed-loop benchmark runs and reports (no timing is asserted: speed goes to benchmarks/)."""

from __future__ import annotations

import pytest
from benchmarks import control

from serialdyn.robots.ttr import ttr_robot


def test_closed_loop_benchmark_case_and_report():
    pytest.importorskip("mujoco")
    case = control.case("ttr", ttr_robot(), control.SEAMS / "paper.toml", repeats=1)
    assert case["ticks"] == 8001
    assert case["mujoco_max_joint_diff"] <= 1e-9
    for key in ("mass_and_bias_ns", "plant_period_ns", "tick_ns", "loop_cpu_s", "mujoco_cpu_s"):
        assert case[key] > 0
    text = control.markdown({"cases": [case], "targets": [], "load_average": (0.0, 0.0, 0.0)})
    assert text.count("| ttr | 8001 |") == 1
