"""The TTR case in chunks: a case that keeps no per-sample array gives the same summary, reduced
series and table as the case that keeps them all, whatever the chunk; the streamed table reads
back in every format; the pieces it is made of agree with their whole-array counterparts."""

import numpy as np
import pytest

import serialdyn.robots.ttr.case as ttr_case
from serialdyn.cli import main
from serialdyn.figures.reduce import envelope
from serialdyn.io.tables import read_table, write_rows
from serialdyn.jacobians import SINGULAR_RTOL, point_jacobian_0, singularities
from serialdyn.robots.ttr import Span, TTRParameters, ttr_motion, ttr_robot
from serialdyn.robots.ttr.case import paper_case
from serialdyn.sizing import actuator_sizing
from serialdyn.streaming import EnvelopeSamples, linspace_chunk, small_ratio
from tests.helpers import RTOL_ROUNDING, assert_rel_close

WEAVE = TTRParameters(nu=3.0)
"""Many weave cycles over the half ellipse: near-singular minima between samples and detail panels."""


def rows(case, chunk=1000):
    return np.concatenate([np.column_stack(c) for c in case.table_chunks(chunk)])


@pytest.mark.parametrize(("params", "span", "weaving"), [(TTRParameters(), Span.QUARTER, True),
                                                          (WEAVE, Span.HALF, True),
                                                          (TTRParameters(), Span.HALF, False)])
@pytest.mark.parametrize("method", ["virtual-powers", "generated"])
def test_streamed_case_is_the_kept_case(params, span, weaving, method):
    if method == "generated":
        pytest.importorskip("numba")
    kept = paper_case(params, span, weaving, 3001, method=method)
    streamed = paper_case(params, span, weaving, 3001, method=method, chunk=7, keep=False, threads=2)
    assert kept.kept and not streamed.kept and streamed.forces is None and streamed.sizing.power is None
    assert streamed.summary_markdown() == kept.summary_markdown() and repr(streamed) == repr(kept)
    for name in ("peak", "rms", "peak_power", "energy", "positive_energy"):
        np.testing.assert_array_equal(getattr(streamed.sizing, name), getattr(kept.sizing, name), err_msg=name)
    np.testing.assert_array_equal(streamed.closed_form_rel_error, kept.closed_form_rel_error)
    np.testing.assert_array_equal(streamed.curves.t, kept.curves.t)
    np.testing.assert_array_equal(streamed.curves.Q, kept.curves.Q)
    assert streamed.singular.intervals == kept.singular.intervals
    np.testing.assert_array_equal(streamed.singular.near_instants, kept.singular.near_instants)
    np.testing.assert_array_equal(streamed.singular.instants, kept.singular.instants)
    np.testing.assert_array_equal(rows(streamed, 333), kept.table())
    np.testing.assert_array_equal(streamed.window_forces(1.0, 2.5).Q, kept.window_forces(1.0, 2.5).Q)


def test_kept_case_is_the_whole_array_computation():
    """The chunked summary against the whole-array functions: forces, sizing (trapezoidal rule),
    singular instants from every sample's singular values."""
    params = WEAVE
    case = paper_case(params, Span.HALF, True, 4001, chunk=500)
    motion = ttr_motion(params, Span.HALF, 4001)
    np.testing.assert_array_equal(case.motion.t, motion.t)
    whole = actuator_sizing(case.forces, motion)
    for name in ("peak", "peak_power"):
        np.testing.assert_array_equal(getattr(case.sizing, name), getattr(whole, name), err_msg=name)
    for name in ("rms", "energy", "positive_energy"):
        assert_rel_close(getattr(case.sizing, name), getattr(whole, name), RTOL_ROUNDING, name)
    sing = singularities(point_jacobian_0(case.robot, motion, "G")[:, :3], motion.t)
    assert case.singular.intervals == sing.intervals and case.singular.near_instants.size > 0
    np.testing.assert_array_equal(case.singular.near_instants, sing.near_instants)
    assert_rel_close(case.det_j, -params.l3 * np.sin(motion.q[:, 2]), RTOL_ROUNDING, "det J, eq. (16)")


def test_reduced_series_hold_every_pixel_columns_extremes():
    case = paper_case(WEAVE, Span.HALF, True, 60001, keep=True, chunk=4096)
    assert case.curves.Q.shape[0] < 60001
    kept = set(case.curves.t.tolist())
    for j in range(3):
        xs, _ = envelope(case.forces.t, case.forces.Q[:, j], ttr_case.CURVE_COLUMNS)
        assert set(xs.tolist()) <= kept, j
    idx = np.searchsorted(case.forces.t, case.curves.t)
    np.testing.assert_array_equal(case.forces.Q[idx], case.curves.Q)


def test_envelope_samples_do_not_depend_on_the_chunks():
    rng = np.random.default_rng(3)
    x = np.linspace(0.0, 2.0, 20001)
    y = np.column_stack([np.sin(30 * x), rng.normal(size=x.size)])
    y[[100, 5000]] = y[:, 1].max()  # ties: the first of equal extremes is kept
    got = []
    for chunk in (x.size, 1, 977):
        acc = EnvelopeSamples(0.0, 2.0, 300, 2)
        for a in range(0, x.size, chunk):
            acc.add(x[a:a + chunk], y[a:a + chunk])
        got.append(acc.result())
    for xs, ys in got[1:]:
        np.testing.assert_array_equal(xs, got[0][0])
        np.testing.assert_array_equal(ys, got[0][1])


def test_linspace_chunks_and_small_ratio():
    for samples in (1, 2, 17, 1001):
        whole = np.linspace(0.0, 8.0, samples)
        parts = [linspace_chunk(0.0, 8.0, samples, a, min(a + 5, samples)) for a in range(0, samples, 5)]
        np.testing.assert_array_equal(np.concatenate(parts), whole)
    robot, motion = ttr_robot(), ttr_motion(WEAVE, Span.HALF, 3001)
    jac = point_jacobian_0(robot, motion, "G")[:, :3]
    sv = np.linalg.svd(jac, compute_uv=False)
    exact = sv[:, -1] / sv[:, 0]
    floor = 2 * np.sqrt(SINGULAR_RTOL)
    got = small_ratio(jac, floor)
    below = exact < floor
    np.testing.assert_array_equal(got[got < floor], exact[got < floor])
    assert below.any() and (got <= exact * (1 + 1e-12)).all() and (got[~below] >= floor).all()


@pytest.mark.parametrize("fmt", ["csv", "parquet", "npz"])
def test_streamed_command_writes_the_kept_table(tmp_path, monkeypatch, fmt):
    assert main(["ttr", "--out", str(tmp_path / "kept"), "--samples", "801", "--format", fmt,
                 "--formats", "png"]) == 0
    monkeypatch.setattr(ttr_case, "WHOLE_SAMPLES", 100)
    monkeypatch.setattr(ttr_case, "CASE_CHUNK", 64)
    assert main(["ttr", "--out", str(tmp_path / "long"), "--samples", "801", "--format", fmt,
                 "--formats", "png"]) == 0
    kept, long = read_table(tmp_path / "kept" / f"ttr.{fmt}"), read_table(tmp_path / "long" / f"ttr.{fmt}")
    assert list(kept) == list(long)
    for name in kept:
        np.testing.assert_array_equal(long[name], kept[name], err_msg=name)
    assert (tmp_path / "long" / "summary.md").read_text() == (tmp_path / "kept" / "summary.md").read_text()
    assert {p.name for p in (tmp_path / "long").iterdir()} == {p.name for p in (tmp_path / "kept").iterdir()}


def test_forked_csv_rows_read_back_bit_for_bit(tmp_path):
    rng = np.random.default_rng(4)
    data = rng.normal(size=(1000, 3)) * 10.0 ** rng.integers(-300, 300, (1000, 3))
    data[0] = [-0.0, 5e-324, 1e-5]

    def chunk(a):
        return list(data[a:a + 128].T)

    path = tmp_path / "t.csv"
    with open(path, "wb") as fh:
        assert write_rows(fh, ["t", "a", "b"], chunk, range(0, 1000, 128), processes=2) == 1000
    back = read_table(path)
    np.testing.assert_array_equal(np.column_stack(list(back.values())), data + 0.0)
    assert path.read_text().splitlines()[0] == "t,a,b"


def test_html_report_of_a_long_run_is_refused(tmp_path, capsys):
    out = tmp_path / "never"
    assert main(["ttr", "--out", str(out), "--samples", "5000000", "--html"]) == 2
    assert "--html: the report holds every sample" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize("keep", [True, False])
def test_a_non_finite_generated_force_stops_the_case_naming_its_time(monkeypatch, keep):
    """A kernel of t that overflowed (planted here: a NaN at t = 6.4 s) is refused where it leaves
    the kernel, kept or streamed, instead of reaching the summary's sums."""
    from serialdyn.finite import NonFiniteError

    pytest.importorskip("numba")
    params = TTRParameters()

    class Planted:
        def __call__(self, t, backend="numpy"):
            Q = np.zeros((t.size, 3))
            Q[np.isclose(t, 6.4), 2] = np.nan
            return Q

    monkeypatch.setitem(ttr_case._KERNELS, (params, True), Planted())
    case = paper_case(params, samples=41)
    at = int(np.flatnonzero(np.isclose(case.forces.t, 6.4))[0])
    with pytest.raises(NonFiniteError, match=rf"generated force: non-finite value for joint 'phi32' \(nan\) at "
                                             rf"sample {at} \(t = 6\.4 s\)") as info:
        paper_case(params, samples=41, method="generated", keep=keep, chunk=16)
    assert (info.value.t, info.value.sample) == (6.4, at) and at > 16, "a sample of the third chunk"
