"""One tiled image → its texture files: the chain made once, each codec encoded once (DDS and
KTX2 of BC7 share the blocks), each container written whole into a given folder.

Always premultiplied: the chain is computed in linear premultiplied light, the encoders spend
no bits on colour under zero alpha, and an engine needs no dilation. The files declare it
(DDS miscFlags2, the KTX2 DFD flag).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cloudbake.textures.dds import dds_bytes
from cloudbake.textures.encode import encode_level, texel_codes
from cloudbake.textures.formats import TextureFormat, block_label, texture_bytes, texture_file
from cloudbake.textures.ktx2 import (
    SUPERCOMPRESSION_NONE,
    SUPERCOMPRESSION_ZSTD,
    data_format_descriptor,
    ktx2_bytes,
)
from cloudbake.textures.mips import bleed_per_level, tile_chain

ALPHA = "premultiplied"
#: Levels whose tiles are at most this many texels across (a few blocks, sharp edges) are
#: encoded with every BC7 mode; larger ones with mode 6 alone (encode.py).
THOROUGH_TILE = 32


@dataclass
class TextureSet:
    """An image's chain (as written) and the facts the report records of it."""

    levels: list[np.ndarray]
    clean_levels: int
    bleed: list[float]
    cell: int  #: texels across a tile of level 0
    seconds: dict[str, float] = field(default_factory=dict)  #: codec → encode seconds


def make_chain(rgba: np.ndarray, cell: int, gutter: int) -> TextureSet:
    levels, clean = tile_chain(rgba, cell, gutter)
    return TextureSet(levels, clean, bleed_per_level(levels, cell, gutter), cell)


def file_bytes(fmt: TextureFormat, width: int, height: int, blocks: Sequence[bytes],
               colour: str, alpha: str = ALPHA) -> bytes:
    """The container of `fmt` around the encoded levels; `alpha` "opaque" for data without
    an alpha channel (BC4)."""
    srgb = colour == "srgb"
    if fmt.container == "dds":
        return dds_bytes(fmt.dxgi_srgb if srgb else fmt.dxgi_linear, width, height, blocks,
                         alpha)
    dfd = data_format_descriptor(fmt.codec, fmt.block, colour, alpha == "premultiplied",
                                 fmt.block_bytes)
    scheme = SUPERCOMPRESSION_ZSTD if fmt.codec == "uastc" else SUPERCOMPRESSION_NONE
    return ktx2_bytes(fmt.vk_srgb if srgb else fmt.vk_linear, width, height, blocks, dfd,
                      scheme, fmt.block_bytes)


def write_textures(folder: Path, stem: str, chain: TextureSet, formats: Sequence[TextureFormat],
                   colour: str, alpha: str = ALPHA, measure: np.ndarray | None = None
                   ) -> dict[str, dict]:
    """`stem`.dds / `stem`.ktx2 of each format into `folder`; file name → its facts.
    `measure` (a content mask of level 0): each ASTC file's level 0 decoded and its PSNR
    recorded (textures/choose.psnr_db), as --vram-budget's probe predicted it."""
    codes = [texel_codes(level, colour) for level in chain.levels]
    height, width = codes[0].shape[:2]
    encoded: dict[str, list[bytes]] = {}
    facts = {}
    for fmt in formats:
        if fmt.codec not in encoded:
            t0 = time.perf_counter()
            encoded[fmt.codec] = [
                encode_level(c, fmt, colour, thorough=chain.cell >> m <= THOROUGH_TILE)
                for m, c in enumerate(codes)]
            chain.seconds[fmt.codec] = time.perf_counter() - t0
        name = texture_file(stem, fmt)
        data = file_bytes(fmt, width, height, encoded[fmt.codec], colour, alpha)
        (folder / name).write_bytes(data)
        facts[name] = {"format": fmt.name, "levels": len(codes), "bytes": len(data),
                       "gpu_bytes": texture_bytes(fmt, width, height)}
        if fmt.codec == "astc":
            facts[name]["block"] = block_label(fmt)
            if measure is not None:
                from cloudbake.textures.choose import astc_decode, psnr_db

                decoded = astc_decode(encoded[fmt.codec][0], width, height, fmt.block)
                facts[name]["psnr_db"] = round(psnr_db(decoded, chain.levels[0], measure), 3)
    return facts
