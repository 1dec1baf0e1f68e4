"""The cold-start benchmark's targets: which it checks and that a miss fails the run (no timing
is asserted; the steps are replaced by given figures)."""

from benchmarks import coldstart


def _row(robot, **changes):
    row = {"robot": robot, "generation_s": 0.1, "generated": True, "compile_s": 3.0, "load_s": 0.05, "loaded": True,
           "sympy_imported": False, "first_numba_s": 0.5, "numba_from_cache": True, "first_auto_s": 0.01,
           "rel_diff": 1e-15}
    return {**row, **changes}


def test_quick_run_enforces_only_the_stable_targets(monkeypatch):
    no_numba = {"compile_s": None, "first_numba_s": None, "numba_from_cache": False, "first_auto_s": None}
    monkeypatch.setattr(coldstart, "measure", lambda name, numba=True: _row(name, **({} if numba else no_numba)))
    quick = coldstart.run(quick=True)
    assert [r["robot"] for r in quick["rows"]] == ["ttr", "ur5"]
    assert coldstart.failures(quick) == []
    assert not any("numba" in t["target"] or "auto" in t["target"] for t in quick["targets"])
    assert "| ttr | 0.100 | - | 0.050 | no | - | - |" in coldstart.markdown(quick)
    full = coldstart.run(quick=False)
    assert [r["robot"] for r in full["rows"]] == ["ttr", "ttr-t", "ur5", "panda"]
    missed = {t["target"] for t in coldstart.failures(full)}
    assert missed == {f"{label}: a new process's first numba call of the cached kernel [s]"
                      for label in coldstart.LABELS.values()}
    assert "**no**" in coldstart.markdown(full)


def test_sympy_on_load_or_a_disagreement_fails_even_the_quick_run(monkeypatch):
    rows = {"ttr": _row("ttr", sympy_imported=True), "ur5": _row("ur5", rel_diff=1e-6)}
    monkeypatch.setattr(coldstart, "measure", lambda name, numba=True: rows[name])
    missed = {t["target"] for t in coldstart.failures(coldstart.run(quick=True))}
    assert missed == {"TTR: cached kernel loads and runs without importing SymPy",
                      "UR5: forces against the recursion (max relative difference)"}
