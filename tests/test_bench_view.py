"""`cloudbake bench --view`: N instanced clouds in one packed bake, and the frame-rate table."""

from __future__ import annotations

import json

import pytest

from cloudbake.atlas.manifest import validate_manifest
from cloudbake.bench.view import bench_view, format_view_table, instanced_bake
from cloudbake.view.bake_folder import read_bake_folder
from tests.view_page import require_browser, tiny_bake


def test_instanced_bake_is_a_valid_packed_bake_of_n_clouds(tmp_path):
    cloud = tiny_bake(tmp_path / "one") / "cumulus"
    folder, centre, half = instanced_bake(cloud, 7, tmp_path / "seven")
    manifest = json.loads((folder / "atlas.json").read_text())
    validate_manifest(manifest)
    clouds = manifest["cloudbake"]["clouds"]
    centres = {tuple(c["bounds"]["centre"]) for c in clouds}
    assert len(clouds) == 7 and len(centres) == 7
    assert all(abs(c[0] - centre[0]) <= half and abs(c[2] - centre[2]) <= half for c in centres)
    assert read_bake_folder(folder).atlases[0].clouds == tuple(c["cloud"]["name"] for c in clouds)


@pytest.mark.slow  # headless Chromium
def test_bench_view_measures_each_count(monkeypatch):
    require_browser()
    import cloudbake.bench.view as view

    monkeypatch.setattr(view, "MEASURED_FRAMES", 10)
    monkeypatch.setattr(view, "ROUNDS", 1)
    rows = bench_view(counts=(1, 3))
    assert [r["clouds"] for r in rows] == [1, 3]
    assert all(r["fps"] > 0 for r in rows) and rows[0]["fps_ratio"] == 1.0
    table = format_view_table(rows)
    assert rows[0]["chromium"] in table and "1280x720" in table
