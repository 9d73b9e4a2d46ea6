"""particles.glb: glTF 2.0 binary, one POINTS primitive (written by hand with struct and json).

Layout: POSITION (float VEC3, with min/max), COLOR_0 (float VEC4, linear RGBA) and `_RADIUS`
(float SCALAR, the custom attribute glTF allows with a leading underscore), each in its own
tightly packed buffer view. Positions are relative to the node's translation, the float64
centre of the points' box, so float32 keeps them precise far from the origin. glTF is Y up and
in metres, as baked space is. The glTF spec (and its validator) requires float COLOR_0 in
0..1, so colours are clipped into that range and the writer returns how many were.
"""

from __future__ import annotations

import json
import struct
from os import PathLike

import numpy as np

GLB_MAGIC = 0x46546C67  # "glTF"
CHUNK_JSON = 0x4E4F534A  # "JSON"
CHUNK_BIN = 0x004E4942  # "BIN\0"
FLOAT = 5126  # GL_FLOAT
ARRAY_BUFFER = 34962
POINTS = 0


def _pad(data: bytes, fill: bytes) -> bytes:
    """Chunks start and end on 4-byte boundaries (glTF 2.0, "GLB File Format")."""
    return data + fill * (-len(data) % 4)


def glb_bytes(
    positions: np.ndarray, colors_rgba: np.ndarray, radii: np.ndarray, name: str = "cloud"
) -> tuple[bytes, int]:
    """The .glb file's bytes and the number of colour components clipped; see write_glb."""
    p = np.asarray(positions, dtype=np.float64)
    n = p.shape[0] if p.ndim == 2 else 0
    if n == 0 or p.shape != (n, 3):
        raise ValueError(f"positions: shape {p.shape}, expected (n, 3) with n ≥ 1")
    colors = np.asarray(colors_rgba, dtype=np.float64)
    r = np.asarray(radii, dtype=np.float64)
    if colors.shape != (n, 4) or r.shape != (n,):
        raise ValueError(f"colors {colors.shape} / radii {r.shape}: expected ({n}, 4) / ({n},)")
    if not (np.isfinite(p).all() and np.isfinite(colors).all() and np.isfinite(r).all()):
        raise ValueError("positions, colours and radii must be finite")
    clipped = int(np.count_nonzero((colors < 0.0) | (colors > 1.0)))
    centre = 0.5 * (p.min(axis=0) + p.max(axis=0))
    local = (p - centre).astype("<f4")
    attributes = [
        ("POSITION", "VEC3", local),
        ("COLOR_0", "VEC4", np.clip(colors, 0.0, 1.0).astype("<f4")),
        ("_RADIUS", "SCALAR", r.astype("<f4")),
    ]
    binary, views, accessors = b"", [], []
    for index, (_, kind, array) in enumerate(attributes):
        data = array.tobytes()
        views.append(
            {
                "buffer": 0,
                "byteOffset": len(binary),
                "byteLength": len(data),
                "target": ARRAY_BUFFER,
            }
        )
        accessor = {"bufferView": index, "componentType": FLOAT, "count": n, "type": kind}
        if kind == "VEC3":
            accessor["min"] = [float(v) for v in local.min(axis=0)]
            accessor["max"] = [float(v) for v in local.max(axis=0)]
        accessors.append(accessor)
        binary += _pad(data, b"\0")
    document = {
        "asset": {"version": "2.0", "generator": "cloudbake"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": name, "mesh": 0, "translation": [float(v) for v in centre]}],
        "meshes": [
            {
                "name": name,
                "primitives": [
                    {"attributes": {a: i for i, (a, _, _) in enumerate(attributes)}, "mode": POINTS}
                ],
            }
        ],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(binary)}],
    }
    text = _pad(json.dumps(document, separators=(",", ":")).encode("utf-8"), b" ")
    chunks = (
        struct.pack("<II", len(text), CHUNK_JSON)
        + text
        + struct.pack("<II", len(binary), CHUNK_BIN)
    ) + binary
    return struct.pack("<III", GLB_MAGIC, 2, 12 + len(chunks)) + chunks, clipped


def write_glb(
    path: str | PathLike,
    positions: np.ndarray,
    colors_rgba: np.ndarray,
    radii: np.ndarray,
    name: str = "cloud",
) -> int:
    """Write baked-space particles (n, 3), linear RGBA (n, 4) and radii (n,) as a POINTS .glb.

    Returns the number of colour components clipped into 0..1 (for the bake report).
    """
    data, clipped = glb_bytes(positions, colors_rgba, radii, name)
    with open(path, "wb") as file:
        file.write(data)
    return clipped
