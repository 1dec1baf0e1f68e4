"""docs/tutorial.md runs as written: its python blocks in sequence, in one namespace, from the
repository's root (where the tutorial's paths point)."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = ROOT / "docs" / "tutorial.md"


def test_tutorial_blocks_run_in_sequence(monkeypatch):
    monkeypatch.chdir(ROOT)
    blocks = re.findall(r"```python\n(.*?)```", TUTORIAL.read_text(), re.S)
    assert len(blocks) >= 8
    namespace: dict = {"__name__": "__tutorial__"}
    for block in blocks:
        exec(compile(block, str(TUTORIAL), "exec"), namespace)
    assert namespace["report"].ok
    tracked = namespace["tracked"]
    assert abs(tracked.settling_time() - tracked.designed_settling_time) < 0.05
