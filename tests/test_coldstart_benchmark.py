"""The cold-start benchmark's targets: which it checks and that a miss fails the run (no timing
is asserted; the steps are replaced by given figures)."""

from benchmarks import coldstart


def _row(robot, **changes):
    row = {"robot": robot, "generation_s": 0.1, "generated": True, "compile_s": 3.0, "load_s": 0.05, "loaded": True,
           "sympy_imported": False, "first_numba_s": 0.5, "numba_from_cache": True, "first_auto_s": 0.01,
           "rel_diff": 1e-15, "c_compile_s": 0.2, "first_c_s": 0.003, "c_without_numba": True, "c_rel_diff": 1e-15}
    return {**row, **changes}


def test_quick_run_enforces_only_the_stable_targets(monkeypatch):
    no_numba = {"compile_s": None, "first_numba_s": None, "numba_from_cache": False, "first_auto_s": None}
    monkeypatch.setattr(coldstart, "measure", lambda name, numba=True: _row(name, **({} if numba else no_numba)))
    quick = coldstart.run(quick=True)
    assert [r["robot"] for r in quick["rows"]] == ["ttr", "ur5"]
    assert coldstart.failures(quick) == []
    assert not any("numba call" in t["target"] or "auto" in t["target"] for t in quick["targets"])
    assert "| ttr | 0.100 | 0.20 | - | 0.050 | no | 0.0030 | - | - |" in coldstart.markdown(quick)
    full = coldstart.run(quick=False)
    assert [r["robot"] for r in full["rows"]] == ["ttr", "ttr-t", "ur5", "panda"]
    assert coldstart.failures(full) == []
    # numba's first call (0.5 s here) is shown against the target, never enforced: its import alone takes longer.
    numba_rows = [t for t in full["targets"] if "first numba call" in t["target"]]
    assert len(numba_rows) == 4 and not any(t["met"] or t["checked"] for t in numba_rows)
    assert "**no**" in coldstart.markdown(full)


def test_a_slow_first_compiled_call_or_one_that_imports_numba_fails_the_run(monkeypatch):
    rows = {"ttr": _row("ttr", first_c_s=0.5), "ttr-t": _row("ttr-t"), "ur5": _row("ur5", c_without_numba=False),
            "panda": _row("panda")}
    monkeypatch.setattr(coldstart, "measure", lambda name, numba=True: rows[name])
    missed = {t["target"] for t in coldstart.failures(coldstart.run(quick=False))}
    assert missed == {"TTR: a new process's first call of the compiled kernel (C variant, cached) [s]",
                      "UR5: that first call imports no numba"}


def test_sympy_on_load_or_a_disagreement_fails_even_the_quick_run(monkeypatch):
    rows = {"ttr": _row("ttr", sympy_imported=True), "ur5": _row("ur5", rel_diff=1e-6)}
    monkeypatch.setattr(coldstart, "measure", lambda name, numba=True: rows[name])
    missed = {t["target"] for t in coldstart.failures(coldstart.run(quick=True))}
    assert missed == {"TTR: cached kernel loads and runs without importing SymPy",
                      "UR5: forces against the recursion (max relative difference)"}
