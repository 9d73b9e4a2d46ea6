"""Texture benchmark: each `--texture` format against the float atlas, on the bundled examples
(README, "Engine textures").

Each example is baked as `cloudbake bake` does by default; its atlas at atlas.png's exposure is
the reference. Every format is encoded from it on its own (nothing shared), timed with its mip
chain's texel codes and its container, beside the PNG write of the same atlas. Quality of level 0
over the frames' content rects: PSNR of premultiplied RGBA as stored (sRGB-encoded colour,
linear alpha; peak 1), relative RMS of the linear premultiplied colour, and mean HDR-FLIP of it
over the atlas' central 1024² texels (4 × 4 frames of a 4096² atlas).
Decoders: texture2ddecoder (BC7, ASTC), basisu's transcoder through alktx2 (UASTC).
"""

from __future__ import annotations

import json
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from cloudbake.atlas.exposure import expose
from cloudbake.atlas.images import read_image, srgb_decode, write_png
from cloudbake.bench.radiance import hdr_flip
from cloudbake.config import BakeOptions
from cloudbake.textures.choose import psnr_db
from cloudbake.textures.formats import FORMATS, gpu_bytes, texture_file
from cloudbake.textures.ktx2 import read_levels
from cloudbake.textures.write import make_chain, write_textures

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
BENCH_EXAMPLES = ("cumulus", "two_lights")
#: One container per codec: the DDS and KTX2 of BC7 hold the same blocks.
BENCH_FORMATS = ("dds-bc7", "ktx2-astc", "ktx2-uastc")
FLIP_WINDOW = 1024  #: texels across the centre window HDR-FLIP is measured on


def _decode(path: Path, name: str, width: int, height: int) -> np.ndarray:
    """Level 0 as (h, w, 4) uint8 RGBA."""
    fmt = FORMATS[name]
    if fmt.codec == "uastc":
        import alktx2

        png, _ = alktx2.decode_ktx2_to_bytes(path.read_bytes(), format="png")
        decoded = path.with_suffix(".decoded.png")
        decoded.write_bytes(png)
        return np.rint(read_image(decoded) * 255.0).astype(np.uint8)
    import texture2ddecoder

    if fmt.container == "dds":
        data = path.read_bytes()[148 : 148 + (width // 4) * (height // 4) * 16]
        raw = texture2ddecoder.decode_bc7(data, width, height)
    else:
        raw = texture2ddecoder.decode_astc(read_levels(path.read_bytes())[0], width, height,
                                           *fmt.block)
    return np.frombuffer(raw, dtype=np.uint8).reshape(height, width, 4)[..., [2, 1, 0, 3]]


def _content_mask(manifest: dict, height: int, width: int) -> np.ndarray:
    mask = np.zeros((height, width), dtype=bool)
    for frame in manifest["frames"].values():
        r = frame["frame"]
        mask[r["y"] : r["y"] + r["h"], r["x"] : r["x"] + r["w"]] = True
    return mask


def _quality(decoded: np.ndarray, reference: np.ndarray, mask: np.ndarray, flip: bool = True
             ) -> dict:
    """PSNR, relative RMS and (with `flip`) HDR-FLIP of level 0 over the content rects."""
    values = decoded.astype(np.float64) / 255.0
    linear = srgb_decode(values[..., :3])
    ref = np.asarray(reference[..., :3], dtype=np.float64)
    rel = float(np.sqrt(((linear[mask] - ref[mask]) ** 2).sum() / (ref[mask] ** 2).sum()))
    box = _flip_window(mask)
    return {"psnr_db": psnr_db(decoded, reference, mask), "rel_rms": rel,
            "hdr_flip": hdr_flip(linear[box], ref[box]) if flip else None}


def _flip_window(mask: np.ndarray):
    """At most FLIP_WINDOW² texels at the atlas' centre (HDR-FLIP of a whole 4096² atlas takes
    minutes on one core)."""
    h, w = mask.shape
    half_h, half_w = min(h, FLIP_WINDOW) // 2, min(w, FLIP_WINDOW) // 2
    return np.s_[h // 2 - half_h : h // 2 + half_h, w // 2 - half_w : w // 2 + half_w]


def _baked(example: str, folder: Path) -> tuple[np.ndarray, dict]:
    """The example's atlas at atlas.png's exposure (float), and its manifest."""
    from cloudbake.bake import bake_stage

    out = folder / example
    bake_stage(str(EXAMPLES / f"{example}.usda"), str(out), replace(BakeOptions(),
               format=("exr",)))
    cloud = next(p for p in out.iterdir() if (p / "atlas.json").is_file())
    manifest = json.loads((cloud / "atlas.json").read_text())
    image = read_image(cloud / "atlas.exr")
    return expose(image, manifest["cloudbake"]["exposure"]["factor"]), manifest


def bench_textures(examples=BENCH_EXAMPLES, formats=BENCH_FORMATS) -> list[dict]:
    """One row per example and format (and one for the PNG): quality, seconds, bytes."""
    rows = []
    with tempfile.TemporaryDirectory(prefix="cloudbake-textures-") as tmp:
        folder = Path(tmp)
        for example in examples:
            image, manifest = _baked(example, folder)
            h, w = image.shape[:2]
            tile = manifest["cloudbake"]["tile"]
            mask = _content_mask(manifest, h, w)
            t0 = time.perf_counter()
            write_png(folder / "atlas.png", image)
            png_seconds = time.perf_counter() - t0
            rows.append({"example": example, "format": "png", "size": w, "psnr_db": None,
                         "rel_rms": None, "hdr_flip": None, "encode_s": png_seconds,
                         "vs_png": 1.0, "bytes": (folder / "atlas.png").stat().st_size,
                         "gpu_bytes": gpu_bytes("png", w, h)})
            t0 = time.perf_counter()
            chain = make_chain(image, tile["cell"], tile["gutter"])
            chain_seconds = time.perf_counter() - t0
            for name in formats:
                fmt = FORMATS[name]
                t0 = time.perf_counter()
                write_textures(folder, "atlas", chain, [fmt], "srgb")
                seconds = time.perf_counter() - t0
                path = folder / texture_file("atlas", fmt)
                rows.append({"example": example, "format": name, "size": w,
                             **_quality(_decode(path, name, w, h), image, mask),
                             "encode_s": seconds, "vs_png": seconds / png_seconds,
                             "chain_s": chain_seconds, "bytes": path.stat().st_size,
                             "gpu_bytes": gpu_bytes(name, w, h)})
    return rows


def _number(value, digits: int) -> str:
    return "—" if value is None else f"{value:.{digits}f}"


def format_textures_table(rows: list[dict]) -> str:
    lines = ["example     format       size  PSNR dB  rel RMS  HDR-FLIP  encode s  ×PNG  "
             "MiB disk  MiB GPU"]
    for r in rows:
        lines.append(f"{r['example']:<11} {r['format']:<11} {r['size']:>5}  "
                     f"{_number(r['psnr_db'], 2):>7}  {_number(r['rel_rms'], 4):>7}  "
                     f"{_number(r['hdr_flip'], 4):>8}  {r['encode_s']:>8.2f}  "
                     f"{r['vs_png']:>4.2f}  {r['bytes'] / 2**20:>8.2f}  "
                     f"{r['gpu_bytes'] / 2**20:>7.2f}")
    chains = {r["example"]: r["chain_s"] for r in rows if "chain_s" in r}
    lines.append("mip chain + bleed measure (once per atlas, shared by the formats): "
                 + ", ".join(f"{k} {v:.2f} s" for k, v in chains.items()))
    return "\n".join(lines)
