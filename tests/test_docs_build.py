"""The API reference and the guides build with Sphinx, warnings as errors (``make docs``)."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_sphinx_builds_without_warnings(tmp_path):
    res = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
                          str(ROOT / "docs"), str(tmp_path / "html")],
                         capture_output=True, text=True, timeout=600, check=False)
    assert res.returncode == 0, res.stdout + res.stderr
    api = (tmp_path / "html" / "api.html").read_text()
    for name in ("serialdyn.dynamics.virtual_powers", "serialdyn.kinematics.kinematics", "serialdyn.model.Robot"):
        assert f'id="{name}"' in api, name
