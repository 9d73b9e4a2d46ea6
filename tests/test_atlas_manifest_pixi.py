"""PixiJS reads our TexturePacker frames/meta: a Spritesheet over a stub texture (node)."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from cloudbake.atlas.images import write_png
from cloudbake.atlas.layout import AtlasLayout
from cloudbake.atlas.manifest import write_manifest
from cloudbake.views.layouts import make_layout
from tests.clouds import synthetic_manifest
from tests.node_tools import PIXI_SCRIPT, need_node_package

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.slow  # a Node checker (PixiJS)
def test_pixi_spritesheet_parses_our_manifest(tmp_path):
    node, modules = need_node_package("pixi.js/lib/index.mjs", "the PixiJS loader")
    layout = make_layout("hemi-octahedral", 3)
    atlas = AtlasLayout(3, 3, cell=16, gutter=2)
    manifest = synthetic_manifest(layout, atlas)
    write_manifest(tmp_path / "atlas.json", manifest)
    write_png(tmp_path / "atlas.png", np.zeros((atlas.height, atlas.width, 4), np.float32))
    (tmp_path / "load.mjs").write_text(PIXI_SCRIPT)
    result = subprocess.run(
        [node, str(tmp_path / "load.mjs"), str(modules), str(tmp_path / "atlas.json")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 0, result.stderr
    parsed = json.loads(result.stdout.strip().splitlines()[-1])
    assert parsed["count"] == 9
    assert parsed["rects"][atlas.frame_name(1, 2)] == list(atlas.content_rect(1, 2))
