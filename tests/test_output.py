"""Output folders and files replaced whole: staging, swap, lock, marker, recovery (io/output.py)."""

from __future__ import annotations

import os
import threading

import pytest

from serialdyn.io import output
from serialdyn.io.output import MARKER, OutputError, output_path, recover, write_file, write_folder


def files(tag: str, n: int = 5) -> dict[str, bytes]:
    return {f"f{i}.txt": f"{tag} {i}\n".encode() for i in range(n)}


def contents(folder) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in folder.iterdir() if p.name != MARKER}


def beside(folder) -> list[str]:
    return sorted(p.name for p in folder.parent.iterdir() if p.name != folder.name)


@pytest.mark.parametrize("mode", ["exchange", "two-step"])
def test_replaces_the_folder_whole_and_leaves_nothing_beside(tmp_path, monkeypatch, mode):
    if mode == "two-step":
        monkeypatch.setenv(output.RENAME_ENV, "two-step")
    out = tmp_path / "run"
    write_folder(out, files("old", 5) | {"extra.png": b"old figure"})
    assert (out / MARKER).is_file()
    write_folder(out, files("new", 3))
    assert contents(out) == files("new", 3), "no old file survives a replacement"
    assert beside(out) == [], "no staging folder, old result or lock file left beside DIR"


def test_refuses_a_folder_serialdyn_did_not_write(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("precious")
    with pytest.raises(OutputError, match=r"not written by serialdyn \(no \.serialdyn file\)"):
        write_folder(out, files("new"))
    assert (out / "thesis.tex").read_text() == "precious"
    assert beside(out) == []


def test_an_empty_folder_or_none_is_fine(tmp_path):
    (tmp_path / "empty").mkdir()
    write_folder(tmp_path / "empty", files("a"))
    write_folder(tmp_path / "deep" / "er" / "run", files("b"))
    assert contents(tmp_path / "empty") == files("a")
    assert contents(tmp_path / "deep" / "er" / "run") == files("b")


def test_a_file_in_the_way_is_refused(tmp_path):
    (tmp_path / "run").write_text("x")
    with pytest.raises(OutputError, match="exists and is not a folder"):
        write_folder(tmp_path / "run", files("a"))


def test_a_failure_while_staging_or_at_the_swap_leaves_the_old_result(tmp_path, monkeypatch):
    out = tmp_path / "run"
    write_folder(out, files("old"))
    for stage in ("locked", "staging", "staged", "swap"):
        monkeypatch.setenv(output.HOOK_ENV, f"{stage}=fail")
        with pytest.raises(OutputError, match="the folder is unchanged"):
            write_folder(out, files("new"))
        assert contents(out) == files("old"), stage
        assert beside(out) == [], stage


def test_a_failure_between_the_two_renames_rolls_back(tmp_path, monkeypatch):
    out = tmp_path / "run"
    write_folder(out, files("old"))
    monkeypatch.setenv(output.RENAME_ENV, "two-step")
    monkeypatch.setenv(output.HOOK_ENV, "window=fail")
    with pytest.raises(OutputError):
        write_folder(out, files("new"))
    assert contents(out) == files("old")
    assert beside(out) == []


def test_recover_puts_back_an_old_result_left_by_a_kill_between_the_renames(tmp_path):
    out = tmp_path / "run"
    write_folder(out, files("old"))
    os.rename(out, tmp_path / ".run.old-1234abcd")
    (tmp_path / ".run.staging-deadbeef").mkdir()
    (tmp_path / ".run.staging-deadbeef" / "half.csv").write_text("1,2")
    recover(out)
    assert contents(out) == files("old")
    assert beside(out) == []


def test_concurrent_writers_each_replace_the_folder_whole(tmp_path):
    out = tmp_path / "run"
    errors = []

    def writer(tag):
        try:
            for _ in range(10):
                write_folder(out, files(tag, 4))
        except Exception as exc:
            errors.append(exc)

    threads = [threading.Thread(target=writer, args=(t,)) for t in ("a", "b", "c")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert contents(out) in (files("a", 4), files("b", 4), files("c", 4))


def test_output_path_refuses_empty_and_the_current_folder():
    for bad in ("", " ", ".", "..", "a/.."):
        with pytest.raises(ValueError):
            output_path(bad)
    assert output_path("out/x").name == "x"


def test_write_file_replaces_in_one_rename_and_refuses_foreign_files(tmp_path, monkeypatch):
    path = tmp_path / "forces.csv"
    path.write_text("my notes")
    ours = lambda head: head.startswith(b"t,")  # noqa: E731
    with pytest.raises(OutputError, match="not written by serialdyn"):
        write_file(path, b"t,Q1\n0,1\n", replaces=ours)
    assert path.read_text() == "my notes"
    path.unlink()
    write_file(path, b"t,Q1\n0,1\n", replaces=ours)
    (tmp_path / ".forces.csv.0badc0de.tmp").write_text("partial of a killed run")
    monkeypatch.setenv(output.HOOK_ENV, "staged=fail")
    with pytest.raises(OutputError):
        write_file(path, b"t,Q1\n0,2\n", replaces=ours)
    assert path.read_text() == "t,Q1\n0,1\n"
    assert beside(path) == [], "the temporary files of the killed and the failed run are gone"
    with pytest.raises(OutputError, match="is a folder"):
        write_file(tmp_path, b"x")


def test_a_streamed_sub_folder_is_taken_over_and_the_rest_replaced(tmp_path):
    out = tmp_path / "out"
    output.claim_folder(out)
    (out / "variants").mkdir()
    (out / "variants" / "part-0.parquet").write_bytes(b"rows")
    (out / "old.csv").write_bytes(b"t,x\n")
    write_folder(out, {"summary.md": b"new"}, keep=("variants",))
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "summary.md", "variants"]
    assert (out / "variants" / "part-0.parquet").read_bytes() == b"rows"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_claiming_a_folder_serialdyn_did_not_write_is_refused(tmp_path):
    (tmp_path / "mine.txt").write_text("keep")
    with pytest.raises(OutputError, match="not written by serialdyn"):
        output.claim_folder(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine.txt"]


def test_files_made_while_the_first_are_written_join_them_and_a_name_given_twice_is_refused(tmp_path):
    out = tmp_path / "run"
    seen = []

    def figures() -> dict[str, bytes]:
        seen.extend(sorted(p.name for p in out.parent.iterdir() if ".staging-" in p.name))
        return {"b.png": b"drawn meanwhile"}

    written = write_folder(out, files("tables", 2), then=figures)
    assert [p.name for p in written] == ["f0.txt", "f1.txt", "b.png"]
    assert contents(out) == files("tables", 2) | {"b.png": b"drawn meanwhile"}
    assert len(seen) == 1, "the later files are asked for while the first wait in the staging folder"
    with pytest.raises(ValueError, match=r"'f0\.txt': given twice"):
        write_folder(out, files("new", 2), then=lambda: {"f0.txt": b"again"})
    assert contents(out) == files("tables", 2) | {"b.png": b"drawn meanwhile"}
    assert beside(out) == []


def test_a_large_file_written_through_in_pieces_holds_its_bytes(tmp_path, monkeypatch):
    monkeypatch.setattr(output, "WRITE_THROUGH", 4096)
    big = os.urandom(5 * 4096 + 123)
    write_folder(tmp_path / "run", {"big.csv": big, "small.md": b"# run\n"})
    assert contents(tmp_path / "run") == {"big.csv": big, "small.md": b"# run\n"}
