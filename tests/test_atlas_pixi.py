"""PixiJS reads our TexturePacker frames/meta: a Spritesheet over a stub texture (node)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from clouds import synthetic_manifest

from cloudbake.atlas.images import write_png
from cloudbake.atlas.layout import AtlasLayout
from cloudbake.atlas.manifest import write_manifest
from cloudbake.views.layouts import make_layout

ROOT = Path(__file__).resolve().parent.parent
# Node 20 has no global navigator; pixi.js probes it on import.
SCRIPT = """
globalThis.navigator = globalThis.navigator ?? { userAgent: "node" };
const [modules, manifestPath] = process.argv.slice(2);
const PIXI = await import(modules + "/pixi.js/lib/index.mjs");
const fs = await import("node:fs");
const data = JSON.parse(fs.readFileSync(manifestPath, "utf8"));
const source = new PIXI.TextureSource({ width: data.meta.size.w, height: data.meta.size.h });
const sheet = new PIXI.Spritesheet(new PIXI.Texture({ source }), data);
await sheet.parse();
const rects = {};
for (const [name, texture] of Object.entries(sheet.textures)) {
  const f = texture.frame;
  rects[name] = [f.x, f.y, f.width, f.height];
}
console.log(JSON.stringify({ count: Object.keys(sheet.textures).length, rects }));
"""


def _node_modules() -> Path:
    default = ROOT / ".cache" / "node" / "node_modules"
    return Path(os.environ.get("CLOUDBAKE_NODE_MODULES", default))


def test_pixi_spritesheet_parses_our_manifest(tmp_path):
    node = shutil.which("node")
    modules = _node_modules()
    if node is None:
        pytest.skip("node is not on PATH: cannot run the PixiJS loader")
    if not (modules / "pixi.js" / "lib" / "index.mjs").is_file():
        pytest.skip(f"pixi.js not found under {modules} (set CLOUDBAKE_NODE_MODULES)")
    layout = make_layout("hemi-octahedral", 3)
    atlas = AtlasLayout(3, 3, cell=16, gutter=2)
    manifest = synthetic_manifest(layout, atlas)
    write_manifest(tmp_path / "atlas.json", manifest)
    write_png(tmp_path / "atlas.png", np.zeros((atlas.height, atlas.width, 4), np.float32))
    (tmp_path / "load.mjs").write_text(SCRIPT)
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
