"""The long-run benchmark on tiny sizes: the command and the README snippet run in processes of
their own, their wall time and peak memory are recorded with the load, and a missed target fails."""

import json

from benchmarks import long_runs


def test_long_runs_record_time_memory_and_load(monkeypatch):
    monkeypatch.setattr(long_runs, "QUICK", {"ttr_samples": 2001, "formats": ("parquet",), "readme_samples": 5000})
    result = json.loads(json.dumps(long_runs.run(quick=True)))
    command, snippet = result["rows"]
    assert command["format"] == "parquet" and command["table_bytes"] > 2001 * 26 * 8 / 4
    assert 0 < command["peak_rss_bytes"] < long_runs.GIB and command["seconds"] > 0
    assert snippet["ns_per_sample"] > 0 and len(snippet["load_before"]) == 3
    assert [t["unit"] for t in result["targets"]] == ["GiB", "GiB"] and long_runs.failures(result) == []
    assert "| serialdyn ttr --samples 2001 --format parquet |" in long_runs.markdown(result)
    assert "table [GB]" in long_runs.markdown(result)
    result["targets"][0]["met"] = False
    assert long_runs.failures(result) == [result["targets"][0]]


def test_the_peak_resident_set_is_the_command_s_not_the_caller_s():
    """A caller holding 1 GiB (a long test session) does not lend it to the command it measures."""
    import sys

    import numpy as np

    ballast = np.ones(long_runs.GIB // 8)
    row = long_runs.timed([sys.executable, "-c", "pass"])
    assert ballast[-1] == 1.0 and row["peak_rss_bytes"] < long_runs.GIB / 8
