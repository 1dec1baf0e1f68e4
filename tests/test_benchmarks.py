"""The benchmark suite on tiny sizes: its table is complete and well formed, every row agrees with
Pinocchio, the chunked TTR case reproduces the unchunked one bit for bit, and the peers' models
are the same robot. No timing is asserted."""

import dataclasses
import json
import math

import numpy as np
import pytest
from benchmarks import models, peers, report, run, suite

from serialdyn.dynamics import METHODS
from serialdyn.robots.ttr import TTRParameters, ttr_motion, ttr_motion_at, ttr_robot
from tests.helpers import RTOL_METHODS, RTOL_ROUNDING, assert_rel_close

# numba=False: compiling the generated kernels would take longer than the whole test.
TINY = dataclasses.replace(suite.QUICK, name="tiny", ttr_samples=3000, ur5_samples=2000, loop_samples=400,
                           memory_samples=20000, growth_samples=300, growth_joints=(1, 2), startup_runs=0,
                           repeats=1, threads=2, numba=False)
PEERS = {peers.PIN_LOOP, peers.pin_parallel_name(1), peers.pin_parallel_name(2), peers.MUJOCO_LOOP}


@pytest.fixture(scope="module")
def result():
    return suite.run(TINY)


def test_every_method_and_peer_has_a_row_per_robot(result):
    for robot in ("ttr", "ur5"):
        methods = {r["method"] for r in result["rows"] if r["robot"] == robot}
        assert {suite.method_label(m) for m in METHODS} | PEERS <= methods, robot
    assert any(r["given"] == "t" for r in result["rows"] if r["robot"] == "ttr")


def test_rows_are_well_formed_and_agree_with_pinocchio(result):
    json.dumps(result)
    for r in result["rows"]:
        what = f"{r['robot']} {r['method']}"
        assert 0 < r["timed"] <= r["samples"], what
        assert len(r["runs_ns"]) == TINY.repeats and all(x > 0 and math.isfinite(x) for x in r["runs_ns"]), what
        assert r["ns"] == float(np.median(r["runs_ns"])), what
        assert set(r["ratios"]) == PEERS, what
        assert all(x > 0 and math.isfinite(x) for x in r["ratios"].values()), what
        assert r["ours"] == (r["method"] not in PEERS), what
        assert 0 <= r["rel_diff"] <= RTOL_METHODS, f"{what}: {r['rel_diff']:.2e} relative to Pinocchio"
        if r["method"] in (peers.PIN_LOOP, peers.MUJOCO_LOOP):
            assert r["timed"] == min(r["samples"], TINY.loop_samples), what
    for p in result["growth"]["points"]:
        assert 0 <= p["rel_diff"] <= RTOL_METHODS, p


def test_chunked_run_reproduces_the_unchunked_one(result):
    memory = result["memory"]
    assert memory["identical"] and memory["digest"] == memory["unchunked_digest"]
    assert memory["peak_rss_bytes"] >= memory["rss_before_bytes"] > 0


def test_report_and_files(result, tmp_path):
    text = report.markdown(result)
    table = [line for line in text.splitlines() if line.startswith(("| ttr ", "| ur5 ", "| panda "))]
    assert len(table) == len(result["rows"])
    header = report.table(result["rows"])[0]
    assert all(line.count("|") == header.count("|") for line in table)
    targets = {t["target"] for t in result["targets"]}
    assert any("peak resident set" in t for t in targets)
    files = run.files(result)
    assert set(files) == {"quick.json", "quick.md", "cost_growth_quick.png"}
    assert files["cost_growth_quick.png"].startswith(b"\x89PNG")
    assert json.loads(files["quick.json"])["rows"] == result["rows"]


def test_quick_run_checks_only_the_stable_targets_and_fails_on_a_miss(result):
    checked = {t["target"] for t in result["targets"] if t["checked"]}
    assert any("Pinocchio" in t for t in checked) and any("identical" in t for t in checked)
    assert not any("ns/sample" in t["unit"] or t["unit"] == "x" for t in result["targets"] if t["checked"])
    assert any(t["unit"] == "x" and "compiled" in t["target"] for t in result["targets"])
    assert suite.failures(result) == [t for t in result["targets"] if t["checked"] and t["met"] is not True]
    broken = json.loads(json.dumps(result))
    broken["rows"][0]["rel_diff"] = 1e-6
    broken["targets"] = suite.targets(broken, TINY)
    assert [t["target"] for t in suite.failures(broken)] == ["every row against Pinocchio (max relative difference)"]
    full = suite.targets(result, dataclasses.replace(TINY, name="full"))
    assert all(t["checked"] for t in full)


def test_report_shows_ratios_that_moved_on_another_cpu(result):
    previous = json.loads(json.dumps(result))
    previous["environment"]["cpu"] = "Another CPU"
    row = previous["rows"][0]
    row["ratios"][suite.REFERENCE] *= 3
    assert report.previous_on_other_cpu(result, [previous, result]) is previous
    assert report.previous_on_other_cpu(result, [result]) is None
    (moved_row, before, now), = report.moved(result, previous)
    assert moved_row["method"] == row["method"] and before == 3 * now
    assert "Another CPU" in report.markdown(result, previous=previous)


def test_motion_from_t_is_the_library_motion():
    params = TTRParameters()
    motion = ttr_motion(params, samples=501)
    again = ttr_motion_at(params, motion.t)
    for name in ("q", "dq", "ddq"):
        np.testing.assert_array_equal(getattr(again, name), getattr(motion, name), err_msg=name)


def test_stream_is_the_whole_run_bit_for_bit():
    from benchmarks.pipelines import stream, whole

    params = TTRParameters()
    robot = ttr_robot(params)
    step = models.ttr_step(params, 5000)
    np.testing.assert_array_equal(stream(params, robot, 5000, step, chunk=777, threads=2),
                                  whole(params, robot, 5000, step))


def test_ur5_model_matches_pinocchio_s_own_parse():
    import pinocchio as pin

    robot = models.ur5()
    pin_model = pin.buildModelFromUrdf(str(models.example_robot_data(models.UR5_URDF)))
    motion = models.sine_motion(np.random.default_rng(2), 6, 50)
    ours = peers.pinocchio_parallel(models.pinocchio_model(robot), 1).forces(motion.q, motion.dq, motion.ddq)
    theirs = peers.pinocchio_parallel(pin_model, 1).forces(motion.q, motion.dq, motion.ddq)
    assert_rel_close(ours, theirs, RTOL_ROUNDING, "UR5 rebuilt from our model")


def test_mujoco_model_is_the_same_robot():
    rng = np.random.default_rng(3)
    robot = models.random_chain(rng, 4)
    motion = models.sine_motion(rng, 4, 50)
    mj = models.mujoco_model(robot)
    assert mj.raised_moments == 0
    pin_forces = peers.pinocchio_loop(models.pinocchio_model(robot)).forces(motion.q, motion.dq, motion.ddq)
    assert_rel_close(peers.mujoco_loop(mj.compile()).forces(motion.q, motion.dq, motion.ddq), pin_forces,
                     RTOL_METHODS, "MuJoCo")


def test_readme_section_is_replaced():
    readme = f"# B\n\nintro\n\n{run.BEGIN}\nold\n{run.END}\n\nafter\n"
    assert run.readme_with("new table", readme) == f"# B\n\nintro\n\n{run.BEGIN}\nnew table\n{run.END}\n\nafter\n"
    assert run.BEGIN in run.README.read_text() and run.END in run.README.read_text()


def test_both_readmes_carry_the_whole_latest_full_run():
    latest = (run.RESULTS / "latest.md").read_text()
    for readme in (run.README, run.PROJECT_README):
        section = readme.read_text().partition(run.BEGIN)[2].partition(run.END)[0]
        assert section.strip() == latest.strip(), readme
    # Every part of the run, with its targets: the README snippet and the weld among them.
    for part in ("the README snippet as written", "**Weld at scale**", "end to end (wall)", "## Long runs",
                 "**Cold start of the generated kernels**", "## One state from Python", "**Closed loop**"):
        assert part in latest, part


def test_results_are_written_file_by_file_beside_the_others(tmp_path):
    """The results folder holds every benchmark's files and the recorded runs; the README's folder
    holds the sources: writing one benchmark's files leaves the rest in place."""
    from benchmarks import write_results

    (tmp_path / "bench-20260101T000000.json").write_text("{}")
    (tmp_path / "sweep.md").write_text("old")
    written = write_results(tmp_path, {"sweep.md": b"new", "sweep.json": b"{}"})
    assert [p.name for p in written] == ["sweep.md", "sweep.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bench-20260101T000000.json", "sweep.json", "sweep.md"]
    assert (tmp_path / "sweep.md").read_text() == "new"
