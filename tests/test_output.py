"""Outputs appear whole or not at all, and nothing the user had is overwritten unasked."""

from __future__ import annotations

import json

import pytest

from cloudbake.errors import CloudbakeError
from cloudbake.output import staged_directory, staged_file, write_json


def test_directory_appears_only_when_complete(tmp_path):
    out = tmp_path / "out"
    with staged_directory(out) as staging:
        (staging / "a.txt").write_text("a")
        assert not out.exists()
    assert (out / "a.txt").read_text() == "a"
    assert [p.name for p in tmp_path.iterdir()] == ["out"]


def test_failure_leaves_nothing_behind(tmp_path):
    out = tmp_path / "out"
    with pytest.raises(RuntimeError), staged_directory(out) as staging:
        (staging / "half.txt").write_text("half")
        raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def _previous_bake(out):
    out.mkdir()
    (out / "report.json").write_text('{"cloudbake": {"version": "0"}}')
    (out / "old.txt").write_text("old")


def test_a_previous_bake_is_kept_unless_overwrite(tmp_path):
    out = tmp_path / "out"
    _previous_bake(out)
    with pytest.raises(CloudbakeError, match="--overwrite"), staged_directory(out):
        pass
    assert (out / "old.txt").read_text() == "old"
    with staged_directory(out, overwrite=True) as staging:
        (staging / "new.txt").write_text("new")
    assert sorted(p.name for p in out.iterdir()) == ["new.txt"]  # replaced as a whole
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_overwrite_never_replaces_a_folder_cloudbake_did_not_write(tmp_path):
    out = tmp_path / "out"
    (out / "sub").mkdir(parents=True)
    (out / "notes.txt").write_text("precious")
    with pytest.raises(CloudbakeError, match="did not write.*notes.txt"):
        with staged_directory(out, overwrite=True):
            pass
    assert (out / "notes.txt").read_text() == "precious" and (out / "sub").is_dir()
    (out / "report.json").write_text('{"not": "ours"}')  # a report.json, but not a bake's
    with pytest.raises(CloudbakeError, match="did not write"):
        with staged_directory(out, overwrite=True):
            pass


def test_the_input_and_a_folder_holding_it_are_never_outputs(tmp_path):
    folder = tmp_path / "clouds"
    folder.mkdir()
    source = folder / "a.usda"
    source.write_text("#usda 1.0\n")
    (folder / "report.json").write_text('{"cloudbake": {}}')  # even one that looks like a bake
    for out in (folder, tmp_path):
        with pytest.raises(CloudbakeError, match="holds the input"):
            with staged_directory(out, overwrite=True, inputs=[source]):
                pass
    with pytest.raises(CloudbakeError, match="is the input"):
        with staged_file(source, overwrite=True, inputs=[folder / ".." / "clouds" / "a.usda"]):
            pass
    assert source.read_text() == "#usda 1.0\n"


def test_a_previous_output_that_is_a_file_is_refused(tmp_path):
    (tmp_path / "out").write_text("a file")
    with pytest.raises(CloudbakeError, match="not a folder"):
        with staged_directory(tmp_path / "out", overwrite=True):
            pass
    with pytest.raises(CloudbakeError, match="is a folder"):
        with staged_file(tmp_path, overwrite=True):
            pass


def test_failed_overwrite_keeps_the_old_output(tmp_path):
    out = tmp_path / "out"
    _previous_bake(out)
    with pytest.raises(RuntimeError), staged_directory(out, overwrite=True):
        raise RuntimeError("boom")
    assert (out / "old.txt").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_missing_parent_folders_are_made(tmp_path):
    with staged_directory(tmp_path / "a" / "b" / "out") as staging:
        (staging / "x.txt").write_text("x")
    assert (tmp_path / "a" / "b" / "out" / "x.txt").read_text() == "x"
    with staged_file(tmp_path / "c" / "layer.usda") as staging:
        staging.write_text("#usda 1.0\n")
    assert (tmp_path / "c" / "layer.usda").is_file()


def test_a_failed_write_removes_the_parents_it_made_and_nothing_else(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "mine.txt").write_text("precious")
    with pytest.raises(RuntimeError), staged_directory(tmp_path / "a" / "b" / "c" / "out"):
        raise RuntimeError("boom")
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["mine.txt"]
    with pytest.raises(RuntimeError), staged_file(tmp_path / "d" / "layer.usda"):
        raise RuntimeError("boom")
    assert not (tmp_path / "d").exists()


def test_a_parent_that_is_a_file_is_a_clear_error(tmp_path):
    (tmp_path / "file").write_text("not a folder")
    with pytest.raises(CloudbakeError, match="cannot make the output's parent folder"):
        with staged_directory(tmp_path / "file" / "out"):
            pass


def test_staged_file(tmp_path):
    target = tmp_path / "layer.usda"
    with staged_file(target) as staging:
        staging.write_text("#usda 1.0\n")
        assert not target.exists()
    assert target.read_text() == "#usda 1.0\n"
    with pytest.raises(CloudbakeError), staged_file(target):
        pass
    with pytest.raises(RuntimeError), staged_file(target, overwrite=True) as staging:
        staging.write_text("half")
        raise RuntimeError("boom")
    assert target.read_text() == "#usda 1.0\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["layer.usda"]


def test_json_is_stable(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    write_json(a, {"b": 1, "a": [1.5, "x"]})
    write_json(b, {"a": [1.5, "x"], "b": 1})
    assert a.read_bytes() == b.read_bytes()
    assert json.loads(a.read_text()) == {"a": [1.5, "x"], "b": 1}
    assert a.read_text().endswith("\n")
