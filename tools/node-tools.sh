#!/usr/bin/env bash
# Installs the Node packages the tests use as independent checkers of our outputs:
# the Khronos glTF validator (particles.glb), PixiJS (its spritesheet parser reads atlas.json) and
# ktx-parse (the KTX2 files of --texture).
# Into .cache/node; the tests skip, printing why, where Node or these packages are missing.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
dest="$here/.cache/node"
if ! command -v npm >/dev/null 2>&1; then
  echo "node-tools: npm not found; the glTF-validator and PixiJS tests will be skipped" >&2
  exit 0
fi
mkdir -p "$dest"
if [ ! -d "$dest/node_modules/gltf-validator" ] || [ ! -d "$dest/node_modules/pixi.js" ] \
   || [ ! -d "$dest/node_modules/ktx-parse" ]; then
  (cd "$dest" && npm install --silent --no-audit --no-fund --prefix "$dest" gltf-validator@2.0.0-dev.3.10 pixi.js@8 ktx-parse@1.1.0 >/dev/null) \
    || echo "node-tools: npm install failed; the glTF-validator and PixiJS tests will be skipped" >&2
fi
