"""One TOML reader: robot files and seam files give their errors in the same located form, and the
reader's API serves any other file."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from serialdyn.io import DescriptionError, InputError, load_robot, parse_toml, read_toml
from serialdyn.motion.seamfile import SeamFileError, load_weld

ROOT = Path(__file__).resolve().parents[1]
ROBOT = (ROOT / "examples" / "ttr.toml").read_text()
SEAM = (ROOT / "examples" / "seams" / "ttr_line.toml").read_text()


def _robot_error(path: Path) -> InputError:
    with pytest.raises(DescriptionError) as info:
        load_robot(path)
    return info.value


def _seam_error(path: Path) -> InputError:
    with pytest.raises(SeamFileError) as info:
        load_weld(path)
    return info.value


def _write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), start=1) if needle in line)


def test_a_syntax_error_reads_the_same_in_robot_and_seam_files(tmp_path):
    robot = _write(tmp_path, "robot.toml", ROBOT.replace("mass = 2.5", "mass = = 2.5"))
    seam = _write(tmp_path, "seam.toml", SEAM.replace("[time]", "[time"))
    errors = [(_robot_error(robot), robot, ROBOT.replace("mass = 2.5", "mass = = 2.5"), "mass = = 2.5"),
              (_seam_error(seam), seam, SEAM.replace("[time]", "[time"), "[time")]
    for err, path, text, needle in errors:
        assert isinstance(err, InputError)
        assert (err.file, err.line) == (str(path), _line_of(text, needle))
        assert str(err).startswith(f"{path}:{err.line}: invalid TOML: "), str(err)


def test_an_unknown_key_reads_the_same_in_robot_and_seam_files(tmp_path):
    robot_text = ROBOT.replace('joint_name = "lambda21"', 'joint_name = "lambda21"\ncolour = "red"')
    seam_text = SEAM.replace("[time]", "[time]\ncolour = \"red\"")
    robot = _write(tmp_path, "robot.toml", robot_text)
    seam = _write(tmp_path, "seam.toml", seam_text)
    for err, path, text, element in ((_robot_error(robot), robot, robot_text, "body 2 ('slide')"),
                                     (_seam_error(seam), seam, seam_text, "[time]")):
        assert (err.line, err.element) == (_line_of(text, "colour"), element)
        assert re.fullmatch(rf"{re.escape(str(path))}:{err.line}: {re.escape(element)}: colour: unknown key; "
                            r"expected one of: [a-z_, ]+", str(err)), str(err)


def test_a_missing_file_reads_the_same(tmp_path):
    absent = tmp_path / "absent.toml"
    assert str(_robot_error(absent)) == str(_seam_error(absent)) == f"{absent}: no such file"


def test_values_from_options_name_the_option_not_the_file():
    doc = parse_toml("[time]\nspeed = 0.01\n", "w.toml")
    time = doc.root.subtable("time")
    time.override("speed", -1, "--speed")
    with pytest.raises(InputError) as info:
        time.number("speed", "the travel speed, m/s", minimum=0.0, strict=True)
    assert str(info.value) == "--speed: expected the travel speed, m/s: a finite number > 0, got -1"


def test_the_reader_serves_any_file(tmp_path):
    path = _write(tmp_path, "study.toml", 'title = "cell"\n[[case]]\nmass = 2.0\nat = [0, 0, 1]\n'
                                          '[[case]]\nmass = "heavy"\n')
    doc = read_toml(path)
    top = doc.root
    assert top.string("title") == "cell"
    cases = top.tables("case")
    assert cases[0].number("mass", "a mass, kg", minimum=0.0) == 2.0
    np.testing.assert_array_equal(cases[0].vec3("at"), [0.0, 0.0, 1.0])
    with pytest.raises(DescriptionError) as info:
        cases[1].number("mass", "a mass, kg")
    assert str(info.value) == f"{path}:6: [case[2]]: mass: expected a mass, kg, got 'heavy'"
    with pytest.raises(DescriptionError, match=r":2: \[case\[1\]\]: missing key 'speed': expected a speed"):
        cases[0].number("speed", "a speed")
    top.finish()


def test_the_formats_page_example_runs():
    text = (ROOT / "docs" / "formats.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert any("parse_toml" in b for b in blocks)
    for code in blocks:
        exec(compile(code, "docs/formats.md", "exec"), {})


def test_every_input_file_is_read_by_one_reader_with_located_errors(tmp_path):
    """Robot, seam, scenario and study files and a study's seam: a byte-order mark is accepted, a
    folder, a missing file and bytes that are not UTF-8 are refused naming the file."""
    from serialdyn.io import read_input_text
    from serialdyn.studies.study import StudyError, load_study

    study = tmp_path / "study.toml"
    shipped = ROOT / "src" / "serialdyn" / "data" / "studies" / "ur5_placement.toml"
    study.write_bytes(b"\xef\xbb\xbf" + shipped.read_bytes())
    assert load_study(study).names == ("base.x", "base.y")
    bad = tmp_path / "bad.toml"
    bad.write_bytes(b"title = \"\xff\"\n")
    for path, message in ((tmp_path, "is a folder, not a file"), (tmp_path / "none.toml", "no such file"),
                          (bad, r"not UTF-8 text \(byte 9\)")):
        for error in (SeamFileError, StudyError):
            with pytest.raises(error, match=f"^{re.escape(str(path))}: {message}$"):
                read_input_text(path, error)
