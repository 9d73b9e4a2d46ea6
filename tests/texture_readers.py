"""Readers of GPU textures that cloudbake did not write: the oracles of the texture tests.

- DDS: OpenImageIO's DDS reader (header, DX10 header, levels, BC7 via its bcdec);
- BC7 and ASTC blocks: texture2ddecoder (Perfare's decoders, from PyPI);
- KTX2 containers: Khronos' ktx-parse (npm, tools/node-tools.sh);
- UASTC: the Basis Universal transcoder that three.js ships (cloudbake/view/node_modules).
Each test skips, saying why, when its reader is not installed.
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from tests.node_tools import ROOT, need_node_package

BASIS_DIR = ROOT / "cloudbake/view/node_modules/three/examples/jsm/libs/basis"

KTX_PARSE_SCRIPT = """
const [modules, path] = process.argv.slice(2);
const { read } = await import(modules + "/ktx-parse/dist/ktx-parse.modern.js");
const fs = await import("node:fs");
const c = read(new Uint8Array(fs.readFileSync(path)));
console.log(JSON.stringify({vkFormat: c.vkFormat, typeSize: c.typeSize, width: c.pixelWidth,
  height: c.pixelHeight, depth: c.pixelDepth, layers: c.layerCount, faces: c.faceCount,
  supercompression: c.supercompressionScheme, dfd: c.dataFormatDescriptor, kv: c.keyValue,
  levels: c.levels.map(l => ({bytes: l.levelData.byteLength,
                               uncompressed: l.uncompressedByteLength,
                               data: Buffer.from(l.levelData).toString("base64")}))}));
"""

BASIS_SCRIPT = """
const [basisDir, path, level, out, target] = process.argv.slice(2);
const fs = require("fs");
globalThis.require = require;
globalThis.__dirname = basisDir;
require("vm").runInThisContext(fs.readFileSync(basisDir + "/basis_transcoder.js", "utf8"));
BASIS({ wasmBinary: fs.readFileSync(basisDir + "/basis_transcoder.wasm") }).then((basis) => {
  basis.initializeBasis();
  const file = new basis.KTX2File(new Uint8Array(fs.readFileSync(path)));
  const lv = Number(level);
  const info = file.getImageLevelInfo(lv, 0, 0);
  if (!file.startTranscoding()) throw new Error("startTranscoding failed");
  const format = Number(target);  // 13: RGBA32, 6: BC7 (what KTX2Loader asks where BPTC is)
  const dst = new Uint8Array(file.getImageTranscodedSizeInBytes(lv, 0, 0, format));
  if (!file.transcodeImage(dst, lv, 0, 0, format, 0, -1, -1)) throw new Error("transcode failed");
  fs.writeFileSync(out, dst);
  console.log(JSON.stringify({ width: info.origWidth, height: info.origHeight,
                               uastc: file.isUASTC(), levels: file.getLevels() }));
  file.close(); file.delete();
});
"""


def ktx_parse(path: Path, tmp_path: Path) -> dict:
    """The container as Khronos' ktx-parse reads it."""
    node, modules = need_node_package("ktx-parse/dist/ktx-parse.modern.js", "ktx-parse")
    script = tmp_path / "ktx_parse.mjs"
    script.write_text(KTX_PARSE_SCRIPT)
    out = subprocess.run([node, str(script), str(modules), str(path)], capture_output=True,
                         text=True, timeout=120, check=True)
    return json.loads(out.stdout)


def basis_transcode(path: Path, level: int, tmp_path: Path, bc7: bool = False
                    ) -> tuple[np.ndarray | bytes, dict]:
    """(h, w, 4) uint8 RGBA of one level of a UASTC KTX2, by three.js's Basis transcoder; with
    `bc7`, the BC7 blocks it transcodes to instead (as KTX2Loader does for a BPTC GPU)."""
    node = need_node_package("ktx-parse/dist/ktx-parse.modern.js", "the Basis transcoder")[0]
    if not (BASIS_DIR / "basis_transcoder.wasm").is_file():
        pytest.skip(f"three.js's Basis transcoder not found under {BASIS_DIR}")
    script, out = tmp_path / "basis.cjs", tmp_path / f"level{level}.rgba"
    script.write_text(BASIS_SCRIPT)
    result = subprocess.run([node, str(script), str(BASIS_DIR), str(path), str(level), str(out),
                             "6" if bc7 else "13"],
                            capture_output=True, text=True, timeout=300, check=True)
    info = json.loads(result.stdout.strip().splitlines()[-1])
    if bc7:
        return out.read_bytes(), info
    pixels = np.frombuffer(out.read_bytes(), dtype=np.uint8)
    return pixels.reshape(info["height"], info["width"], 4), info


def decode_blocks(codec: str, data: bytes, width: int, height: int) -> np.ndarray:
    """(h, w, 4) uint8 RGBA of one level's blocks, by texture2ddecoder (which returns BGRA)."""
    decoder = pytest.importorskip("texture2ddecoder", reason="texture2ddecoder not installed")
    if codec == "bc7":
        raw = decoder.decode_bc7(data, width, height)
    elif codec == "astc":
        raw = decoder.decode_astc(data, width, height, 6, 6)
    else:
        raise ValueError(codec)
    return np.frombuffer(raw, dtype=np.uint8).reshape(height, width, 4)[..., [2, 1, 0, 3]]


def read_dds(path: Path) -> tuple[list[np.ndarray], dict]:
    """Every level of a DDS as OpenImageIO reads it (uint8 RGBA, as stored), and its spec."""
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(str(path))
    assert inp is not None, oiio.geterror()
    spec = inp.spec()
    attributes = {a.name: a.value for a in spec.extra_attribs}
    levels = []
    level = 0
    while inp.seek_subimage(0, level):
        levels.append(np.asarray(inp.read_image("uint8")))
        level += 1
    inp.close()
    return levels, attributes
