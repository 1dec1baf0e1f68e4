"""The tables of docs/welding.md on filling the bead are what docs/figures/uniform_filling.py computes."""

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
GUIDE = (ROOT / "docs" / "welding.md").read_text()


def _script():
    spec = importlib.util.spec_from_file_location("uniform_filling", ROOT / "docs" / "figures" / "uniform_filling.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_the_guides_law_and_pattern_tables_are_computed():
    script = _script()
    for table in (script.law_table(script.paper_runs()),
                  script.pattern_table(script.pattern_maps(0.0), script.pattern_maps(script.LINE_SPOT))):
        for row in table.splitlines():
            assert row in GUIDE, row
    for name in ("uniform_filling", "deposit_paper", "deposit_uniform", "deposit_patterns"):
        assert f"(figures/{name}.png)" in GUIDE and (ROOT / "docs" / "figures" / f"{name}.png").exists()
