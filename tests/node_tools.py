"""The Node.js tools some tests run (tools/node-tools.sh installs them), found or skipped.

Where they live: $CLOUDBAKE_NODE_MODULES, else .cache/node/node_modules in the checkout.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def node_modules() -> Path:
    default = ROOT / ".cache" / "node" / "node_modules"
    return Path(os.environ.get("CLOUDBAKE_NODE_MODULES", default))


def need_node_package(entry: str, what: str) -> tuple[str, Path]:
    """(node, node_modules) when node and the package file `entry` (relative to
    node_modules) are there; otherwise the test is skipped saying which is missing."""
    node, modules = shutil.which("node"), node_modules()
    if node is None:
        pytest.skip(f"node is not on PATH: cannot run {what}")
    if not (modules / entry).is_file():
        pytest.skip(f"{entry.split('/')[0]} not found under {modules} "
                    "(set CLOUDBAKE_NODE_MODULES or run tools/node-tools.sh)")
    return node, modules


# Node 20 has no global navigator; pixi.js probes it on import.
PIXI_SCRIPT = """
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
