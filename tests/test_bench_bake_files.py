"""`bench --bake`'s files column (bench/bake_files.py): every way is timed on the same rendered
atlas and writes the files a bake writes; the table shows each way and the CPU ratio."""

from __future__ import annotations

import pytest

from cloudbake.bench import bake_files
from cloudbake.bench.bake_files import WAYS, files_seconds, format_files_table
from cloudbake.generate import generate_stage


def test_every_way_writes_the_bakes_files_and_is_timed(ctx, tmp_path, monkeypatch):
    stage = tmp_path / "cumulus.usda"
    generate_stage("cumulus", str(stage), seed=0, particles=300)
    written, files = [], bake_files._files

    def recording(ctx, texture, folder, *args):
        files(ctx, texture, folder, *args)
        written.append(sorted(p.name for p in folder.iterdir()))

    monkeypatch.setattr(bake_files, "_files", recording)
    seconds = files_seconds(stage, frames=4, tile=32, repeats=2)
    assert list(seconds) == [name for name, _, _ in WAYS]
    assert all(wall > 0 and cpu > 0 for wall, cpu in seconds.values())
    assert len(written) == 2 * len(WAYS)
    assert all(names == ["atlas.exr", "atlas.json", "atlas.png", "particles.glb",
                         "preview.png"] for names in written)
    table = format_files_table([{"particles": 300, "files": seconds}, {"particles": 1}])
    lines = table.splitlines()
    assert len(lines) == 4 and lines[2].split()[0] == "300"
    ratio = seconds["2 threads"][1] / seconds["host"][1]
    assert float(lines[2].split()[-1]) == pytest.approx(ratio, abs=0.006)


def test_rows_without_the_column_give_no_table():
    assert format_files_table([{"particles": 1, "files": {}}]) == ""
