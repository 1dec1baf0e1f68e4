"""The weld-at-scale benchmark's seam, its report and its exit status (no timing is asserted here)."""

from __future__ import annotations

import numpy as np
from benchmarks import weld as bench

from serialdyn.motion.seamfile import load_weld


def test_the_benchmark_seam_is_the_shipped_line_stretched_to_half_a_metre(tmp_path):
    spec = load_weld(bench.seam_file(tmp_path), {"time": {"sample_rate": (bench.RATE, "--rate")}})
    shipped = load_weld(bench.SEAM)
    assert abs(spec.seam.length - 0.5) <= 1e-15
    assert spec.weave == shipped.weave and spec.tool.initial == shipped.tool.initial
    assert np.array_equal(spec.tool.offset, shipped.tool.offset)
    assert spec.sample_rate == bench.RATE


def fake_result(wall: float, r2: float, quick: bool = False) -> dict:
    points = [{"rate": r, "samples": int(50.9 * r), "cpu_s": 1e-3 * r, "wall_s": 2e-3 * r}
              for r in bench.LINEARITY_RATES]
    e2e = {"wall_s": wall, "cpu_s": 2 * wall, "runs_wall_s": [wall], "runs_cpu_s": [2 * wall], "files": 23,
           "bytes": 2**24}
    targets = [{"target": "end to end", "value": wall, "limit": 3.0, "better": "below", "unit": "s",
                "met": wall <= 3.0, "checked": not quick},
               {"target": "linear", "value": r2, "limit": 0.98, "better": "above", "unit": "R²", "met": r2 >= 0.98,
                "checked": not quick}]
    return {"end_to_end": e2e, "linearity": {"points": points, "slope_us_per_sample": 19.6, "intercept_s": 0.1,
                                             "r2": r2},
            "targets": targets, "quick": quick, "load_average_before": (1.0, 2.0, 3.0), "load_average": (4.0, 5, 6)}


def test_a_missed_target_fails_the_full_run_and_is_reported():
    assert bench.failures(fake_result(2.0, 0.999)) == []
    missed = bench.failures(fake_result(4.0, 0.999))
    assert [t["target"] for t in missed] == ["end to end"]
    text = bench.markdown(fake_result(4.0, 0.5))
    assert text.count("**no**") == 2 and "load average 1.00, 2.00, 3.00 before, 4.00, 5.00, 6.00 after" in text
    assert "| end to end (new process, 23 files, 16.0 MiB) | 50900 | 4.00 s | 8.00 s |" in text


def test_a_quick_run_reports_the_targets_without_checking_them():
    result = fake_result(4.0, 0.5, quick=True)
    assert bench.failures(result) == []
    assert bench.markdown(result).count("no (not checked)") == 2


def test_the_phases_are_tabled_with_their_total():
    result = fake_result(4.0, 0.999)
    result["phases"] = {"weld: IK, dynamics, diagnostics, process": 1.5, "tables (CSV)": 0.75}
    text = bench.markdown(result)
    rows = ["| weld: IK, dynamics, diagnostics, process | 1.50 s |", "| tables (CSV) | 0.75 s |", "| total | 2.25 s |"]
    assert "\n".join(rows) in text
