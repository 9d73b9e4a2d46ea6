"""`--texture`: a cloud's atlas (and its maps) as GPU textures, and what the manifest and the
report say of them (README, "Engine textures"). The texture maths is cloudbake/textures/.

The colour atlas is sRGB, at the exposure of atlas.png; the six-way maps (any --maps map) are
linear data. Every texture is premultiplied, with its full chain, the same tiling as the atlas.
The depth map (--maps depth) is one channel: BC4 UNORM in the BC7 formats' containers, coded
as depth.png is, (depth + 1) / 2, with the same chain (its mean depths box-filtered); the
spread map (--maps spread) likewise, its value the spread itself.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from cloudbake.atlas.depth import DEPTH, SPREAD
from cloudbake.atlas.layout import AtlasLayout
from cloudbake.atlas.sixway import MAPS
from cloudbake.textures.choose import content_mask
from cloudbake.textures.formats import (
    FORMATS,
    ONE_CHANNEL,
    TextureFormat,
    astc_format,
    block_label,
    level_sizes,
    parse_block,
    texture_bytes,
    texture_file,
)
from cloudbake.textures.mips import bleed_per_level, box_chain, clean_level_count
from cloudbake.textures.write import ALPHA, make_chain, write_textures

COLOUR_STEM = "atlas"
MIP_RULE = ("per frame tile: 2×2 box filter in linear premultiplied light, level 0 down to 1×1; "
            "at each level where half a texel reaches past the gutter (and the tile still has "
            "4×4 texels) each tile's outermost ring of texels is cleared, so no bilinear read "
            "inside a content rect finds another frame's texels")
SAMPLER = ("bilinear (or trilinear) with clamp-to-edge, max LOD clean_levels − 1: a read anywhere "
           "inside a frame's content rect then touches no other frame's texels")
DEPTH_ENCODING = "value = (depth + 1) / 2 (as depth.png), depth = value × 2 − 1"
SPREAD_ENCODING = "value = spread (radii, as spread.png)"
#: The one-channel maps: BC4 in the BC7 formats' containers, no alpha.
ONE_CHANNEL_STEMS = (DEPTH, SPREAD)


def texture_stems(maps: Sequence[str]) -> dict[str, str]:
    """stem → colour space of every image a textured bake writes."""
    stems = {COLOUR_STEM: "srgb"}
    if "six-way" in maps:
        stems.update(dict.fromkeys(MAPS, "linear"))
    if DEPTH in maps:
        stems[DEPTH] = "linear"
    if SPREAD in maps:
        stems[SPREAD] = "linear"
    return stems


def has_stem(stem: str, name: str) -> bool:
    """Whether `--texture name` gets a texture of `stem`. The depth and spread maps are one
    channel, which cloudbake writes as BC4 (what engines keep one-channel maps in), in the
    BC7 formats' containers only: ASTC and UASTC bakes keep them in their EXR/PNG alone."""
    return stem not in ONE_CHANNEL_STEMS or name in ONE_CHANNEL


def stem_format(stem: str, name: str, blocks: dict | None = None) -> TextureFormat:
    """The block format of `stem` in `--texture name` (where has_stem): BC4 for depth and
    spread; ktx2-astc at the footprint `blocks` gives it (--vram-budget), else its own."""
    if stem in ONE_CHANNEL_STEMS:
        return ONE_CHANNEL[name]
    if blocks and name in blocks:
        return astc_format(blocks[name])
    return FORMATS[name]


def _file_entry(stem: str, name: str, colour: str, atlas: AtlasLayout, blocks: dict | None
                ) -> dict:
    fmt = stem_format(stem, name, blocks)
    entry = {"format": name, "color_space": "sRGB" if colour == "srgb" else "linear",
             "gpu_bytes": texture_bytes(fmt, atlas.width, atlas.height)}
    if stem in ONE_CHANNEL_STEMS:  # BC4_UNORM
        entry.update(block=block_label(fmt),
                     encoding=DEPTH_ENCODING if stem == DEPTH else SPREAD_ENCODING)
    elif fmt.codec == "astc":
        entry["block"] = block_label(fmt)  # the footprint: the budget may choose it
    return entry


def file_blocks(textures: dict) -> dict[str, tuple[int, int]]:
    """--texture name → footprint, from a manifest's `textures` entry (its ASTC files')."""
    return {e["format"]: parse_block(e["block"]) for e in textures.get("files", {}).values()
            if e["format"] == "ktx2-astc" and "block" in e}


def texture_section(atlas: AtlasLayout, names: Sequence[str], maps: Sequence[str],
                    blocks: dict | None = None) -> dict:
    """The manifest's `textures` entry: files, chain, clean levels, alpha, what a sampler needs
    (`blocks`: the footprints --vram-budget chose)."""
    count = len(level_sizes(atlas.width, atlas.height))
    files = {texture_file(stem, FORMATS[name]): _file_entry(stem, name, colour, atlas, blocks)
             for stem, colour in texture_stems(maps).items() for name in names
             if has_stem(stem, name)}
    return {
        "files": files, "alpha": ALPHA, "levels": count,
        "clean_levels": clean_level_count(atlas.cell, atlas.gutter, count),
        "mip_rule": MIP_RULE, "sampler": SAMPLER, "exposure": "atlas.png's (see exposure)",
        "png_clean_levels": atlas.mip_levels,
    }


def write_cloud_textures(folder: Path, shown: np.ndarray, maps: dict[str, np.ndarray],
                         cell: int, gutter: int, names: Sequence[str],
                         map_kinds: Sequence[str], depth: np.ndarray | None = None,
                         spread: np.ndarray | None = None, blocks: dict | None = None) -> dict:
    """Every texture of one cloud into `folder` (those texture_section declares for
    `map_kinds`, the --maps; `depth` the depth map and `spread` the spread map in radii); the
    report's facts (bytes on disk and GPU, measured bleed of each map with an alpha)."""
    stems = texture_stems(map_kinds)
    images = {COLOUR_STEM: (shown, "srgb"),
              **{m: (image, stems[m]) for m, image in maps.items() if m in stems}}
    if depth is not None and DEPTH in stems:
        images[DEPTH] = (np.clip((depth[..., None] + 1.0) * 0.5, 0.0, 1.0), "linear")
    if spread is not None and SPREAD in stems:
        images[SPREAD] = (np.clip(spread[..., None], 0.0, 1.0), "linear")
    files, bleed, clean = {}, {}, None
    for stem, (image, colour) in images.items():
        formats = [stem_format(stem, n, blocks) for n in names if has_stem(stem, n)]
        if not formats:
            continue
        chain = make_chain(image, cell, gutter)
        alpha = "opaque" if stem in ONE_CHANNEL_STEMS else ALPHA
        # The footprint a budget chose is measured as written (the probe only predicted it).
        measure = (content_mask(AtlasLayout(image.shape[1] // cell, image.shape[0] // cell,
                                            cell, gutter))
                   if blocks and stem == COLOUR_STEM else None)
        for name, facts in write_textures(folder, stem, chain, formats, colour, alpha,
                                          measure).items():
            files[name] = facts
        if stem not in ONE_CHANNEL_STEMS:  # the bleed measure reads alpha, which they have not
            bleed[stem] = [round(b, 6) for b in chain.bleed]
        clean = chain.clean_levels if clean is None else min(clean, chain.clean_levels)
    engine = bleed_per_level(box_chain(shown[..., 3:]), cell, gutter) if shown is not None else []
    return {"textures": {"files": files, "clean_levels": clean, "bleed": bleed,
                         "png_engine_mips_bleed": [round(b, 6) for b in engine]}}
