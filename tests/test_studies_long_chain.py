"""A study on a chain of 100 joints runs to its table and best variants (the sizes real users hit,
issue 12): every variant's weld is the IK and the dynamics of 100 joints."""

from __future__ import annotations

import csv
import subprocess
import sys

import pytest

from serialdyn.io import load_robot
from tests.test_bad_inputs import chain_urdf
from tests.test_track_robust import LONG_CHAIN_TIMEOUT_S, chain_seam

STUDY = '''title = "100-joint chain: payload and the mass of a middle link"
[design]
type = "lhs"
samples = 2
seed = 3
[variables]
payload.mass = { min = 0.0, max = 2.0 }
mass_scale.l50 = { min = 0.5, max = 1.5 }
[weld]
sample_rate = 20
[objectives]
peak.j1 = "min"
[constraints]
reached = { min = 1.0 }
'''


@pytest.mark.timeout(LONG_CHAIN_TIMEOUT_S)
def test_a_sweep_on_a_100_joint_chain_finishes_with_every_variant(tmp_path):
    (tmp_path / "c100.urdf").write_text(chain_urdf(100))
    (tmp_path / "seam.toml").write_text(chain_seam(load_robot(tmp_path / "c100.urdf"), 0.3))
    (tmp_path / "study.toml").write_text(STUDY)
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "serialdyn", "sweep", tmp_path / "c100.urdf", "--seam",
                           tmp_path / "seam.toml", "--study", tmp_path / "study.toml", "--workers", "0",
                           "--no-figures", "--out", out], capture_output=True, text=True, timeout=LONG_CHAIN_TIMEOUT_S)
    assert "Traceback" not in proc.stderr and "internal error" not in proc.stderr, proc.stderr
    assert proc.returncode == 0, proc.stderr
    assert "2 variants (2 computed, 0 stored before), 2 reachable, 2 feasible" in proc.stdout
    with (out / "results.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2
    peak = [float(r[next(k for k in r if k.startswith("peak.j1"))]) for r in rows]
    # The first joint holds the whole chain: 100 links of 1 kg, a torque of the order of m g reach.
    assert all(100.0 < p < 100 * 9.81 * 10.0 for p in peak)
