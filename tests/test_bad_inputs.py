"""Bad and extreme inputs end in a located, one-line error (exit 2), never a traceback or NaN."""

from __future__ import annotations

from pathlib import Path

import pytest

from serialdyn.cli import main
from serialdyn.resources import ResourceError, check_memory

EXAMPLES = Path(__file__).parents[1] / "examples"
SEAM = EXAMPLES / "seams" / "ttr_line.toml"


def chain_urdf(n: int) -> str:
    parts = [f'<robot name="c{n}">', '<link name="l0"/>']
    for k in range(1, n + 1):
        axis = ("0 0 1", "0 1 0", "1 0 0")[k % 3]
        parts.append(f'<link name="l{k}"><inertial><origin xyz="0.05 0 0.1"/><mass value="1"/><inertia ixx="0.01" '
                     f'ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>')
        parts.append(f'<joint name="j{k}" type="revolute"><parent link="l{k - 1}"/><child link="l{k}"/>'
                     f'<origin xyz="0 0 0.1"/><axis xyz="{axis}"/>'
                     '<limit lower="-3" upper="3" effort="9" velocity="2"/></joint>')
    return "\n".join([*parts, "</robot>"])


def motion_csv(n: int, rows: int = 3) -> str:
    head = ",".join(["t", *(f"{p}q{j + 1}" for p in ("", "d", "dd") for j in range(n))])
    return head + "\n" + "\n".join(",".join([str(0.1 * i)] + ["0.1"] * 3 * n) for i in range(rows)) + "\n"


def run(capsys, *args) -> tuple[int, str]:
    status = main([str(a) for a in args])
    err = capsys.readouterr().err
    assert "Traceback" not in err and "internal error" not in err, err
    return status, err


TTR_SET = [
    ("T=1e-300", "parameter T: 1e-300 s is out of the valid range [0.001, 1e+07] s"),
    ("T=1e300", "parameter T: 1e+300 s is out of the valid range"),
    ("nu=1e200", "parameter nu: 1e+200 1/s is out of the valid range [0, 10000] 1/s"),
    ("l3=1e200", "parameter l3: 1e+200 m is out of the valid range [1e-06, 1000] m"),
    ("m3=1e308", "parameter m3: 1e+308 kg is out of the valid range [0, 1e+06] kg"),
    ("r=1e308", "parameter r: 1e+308 m is out of the valid range"),
    ("T=nan", "parameter T: expected a finite value > 0, got nan"),
]


@pytest.mark.parametrize(("setting", "message"), TTR_SET)
def test_ttr_parameters_out_of_range(capsys, tmp_path, setting, message):
    status, err = run(capsys, "ttr", "--out", tmp_path / "o", "--set", setting, "--samples", "5")
    assert status == 2 and message in err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(("option", "value", "message"), [
    ("--frequency", "1e200", "--frequency: expected cycles per second: at most 10000, got 1e+200"),
    ("--cycle", "1e-300", "--cycle: expected m of seam per cycle: a finite number >= 1e-06"),
    ("--amplitude", "1e300", "--amplitude: expected the weave's amplitude"),
    ("--speed", "1e-9", "time samples need about"),
    ("--rate", "1e8", "reduce the samples: a lower sample rate (--rate, [time] sample_rate)"),
    ("--initial", "1,2", "--initial: expected 3 joint values (lambda10, lambda21, phi32), got 2"),
    ("--weave-joint", "9", "--weave-joint: weave joint '9': expected one of lambda10, lambda21, phi32 or 1..3"),
])
def test_weld_options_out_of_range(capsys, tmp_path, option, value, message):
    status, err = run(capsys, "weld", "ttr", "--seam", SEAM, "--out", tmp_path / "o", "--no-figures", option, value)
    assert status == 2 and message in err


@pytest.mark.parametrize(("edit", "message"), [
    (lambda t: t.replace('joint = "phi32"', 'joint = "bogus"'), ":23: [weave]: joint: weave joint 'bogus'"),
    (lambda t: t + "\n[tool]\ninitial = [1, 2]\n", ":30: [tool]: initial: expected 3 joint values"),
    (lambda t: t.replace("frequency = 0.5", "frequency = 1e200"), ":25: [weave]: frequency: expected cycles per "
                                                                  "second: at most 10000"),
    (lambda t: t.replace("speed = 0.02", "speed = 1e-9"), "of memory"),
    (lambda t: "a = " + "[" * 100000 + "]" * 100000 + "\n", "seam.toml: invalid TOML: nested too deeply"),
])
def test_seam_file_values_are_located(capsys, tmp_path, edit, message):
    seam = tmp_path / "seam.toml"
    seam.write_text(edit(SEAM.read_text()))
    status, err = run(capsys, "weld", "ttr", "--seam", seam, "--out", tmp_path / "o", "--no-figures")
    assert status == 2 and message in err
    if "joint" in message or "initial" in message:
        assert str(seam) in err


def test_a_seam_file_with_a_byte_order_mark_loads(capsys, tmp_path):
    seam = tmp_path / "bom.toml"
    seam.write_bytes(b"\xef\xbb\xbf" + SEAM.read_bytes())
    status, _ = run(capsys, "weld", "ttr", "--seam", seam, "--out", tmp_path / "o", "--no-figures", "--rate", "10")
    assert status == 0


def test_ttr_samples_beyond_the_disk_are_refused_at_once(capsys, tmp_path):
    """A long case streams in bounded memory, but its table must still fit on the disk."""
    status, err = run(capsys, "ttr", "--out", tmp_path / "o", "--samples", "1000000000000")
    assert status == 2 and "a table of 1e+12 rows takes about 568 TB as csv" in err and "reduce --samples" in err
    assert not (tmp_path / "o").exists()


def test_the_ttr_table_has_the_columns_the_disk_check_counts():
    from serialdyn.robots.ttr.case import TABLE_COLUMNS, paper_case

    assert len(paper_case(samples=3).columns()) == TABLE_COLUMNS


def test_check_memory_names_what_fits():
    with pytest.raises(ResourceError, match=r"need about 3.91 MB .* 1 MB are available; reduce --x \(at most"):
        check_memory(1000, 3, "--x", available=2**20)
    check_memory(1000, 3, "--x", available=2**30)


def test_check_seed_must_be_a_valid_seed(capsys):
    status, err = run(capsys, "check", "ttr", "--seed", "-1", "--samples", "2")
    assert status == 2 and "--seed: expected a whole number from 0" in err


@pytest.fixture(scope="module")
def chains(tmp_path_factory):
    folder = tmp_path_factory.mktemp("chains")
    for n in (7, 100):
        (folder / f"c{n}.urdf").write_text(chain_urdf(n))
        (folder / f"m{n}.csv").write_text(motion_csv(n))
    return folder


def test_symbolic_paths_refuse_long_chains_at_once(capsys, chains):
    status, err = run(capsys, "symbolic", chains / "c100.urdf")
    assert status == 2 and "has 100 joints; the symbolic derivation is limited to 32 joints" in err
    status, err = run(capsys, "invdyn", chains / "c100.urdf", "--motion", chains / "m100.csv", "--method",
                      "generated", "--out", chains / "g.csv")
    assert status == 2 and "limited to 32 joints" in err
    status, err = run(capsys, "invdyn", chains / "c7.urdf", "--motion", chains / "m7.csv", "--method", "lagrange",
                      "--out", chains / "l.csv")
    assert status == 2 and "the symbolic Lagrange method is limited to 6 joints" in err


def test_a_100_joint_chain_runs_where_it_can_and_says_what_it_skips(capsys, chains):
    status = main(["opcount", str(chains / "c100.urdf")])
    out = capsys.readouterr().out
    assert status == 0 and "generated kernel: not derived" in out and "raw recursion" in out
    status = main(["check", str(chains / "c100.urdf"), "--samples", "2"])
    out = capsys.readouterr().out
    assert status == 0
    assert "not evaluated: generated: the symbolic derivation is limited to 32 joints" in out
    status, _ = run(capsys, "invdyn", chains / "c100.urdf", "--motion", chains / "m100.csv", "--out", chains / "f.csv")
    assert status == 0 and (chains / "f.csv").read_text().startswith("t [s],j1 [N m],")


def test_symbolic_tip_on_the_ttr_robot_is_refused(capsys):
    status, err = run(capsys, "symbolic", "ttr", "--tip", "G")
    assert status == 2 and "tip and lock apply to URDF files only" in err


def test_an_unexpected_exception_is_one_line_with_a_debug_pointer(capsys, monkeypatch):
    import serialdyn.commands.opcount as opcount

    def broken(_args):
        raise KeyError("boom")

    monkeypatch.setattr(opcount, "run", broken)
    assert main(["opcount", "ttr"]) == 1
    err = capsys.readouterr().err
    assert err.strip() == ("serialdyn opcount: internal error: KeyError: 'boom' "
                           "(run again with --debug for the traceback)")
    with pytest.raises(KeyError):
        main(["opcount", "ttr", "--debug"])
