"""`--texture`: a cloud's atlas (and its maps) as GPU textures, and what the manifest and the
report say of them (README, "Engine textures"). The texture maths is cloudbake/textures/.

The colour atlas is sRGB, at the exposure of atlas.png; the six-way maps (any --maps map) are
linear data. Every texture is premultiplied, with its full chain, the same tiling as the atlas.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from cloudbake.atlas.layout import AtlasLayout
from cloudbake.atlas.sixway import MAPS
from cloudbake.textures.formats import FORMATS, gpu_bytes, level_sizes, texture_file
from cloudbake.textures.mips import bleed_per_level, box_chain, clean_level_count
from cloudbake.textures.write import ALPHA, make_chain, write_textures

COLOUR_STEM = "atlas"
MIP_RULE = ("per frame tile: 2×2 box filter in linear premultiplied light, level 0 down to 1×1; "
            "at each level where half a texel reaches past the gutter (and the tile still has "
            "4×4 texels) each tile's outermost ring of texels is cleared, so no bilinear read "
            "inside a content rect finds another frame's texels")
SAMPLER = ("bilinear (or trilinear) with clamp-to-edge, max LOD clean_levels − 1: a read anywhere "
           "inside a frame's content rect then touches no other frame's texels")


def texture_stems(maps: Sequence[str]) -> dict[str, str]:
    """stem → colour space of every image a textured bake writes."""
    stems = {COLOUR_STEM: "srgb"}
    if "six-way" in maps:
        stems.update(dict.fromkeys(MAPS, "linear"))
    return stems


def texture_section(atlas: AtlasLayout, names: Sequence[str], maps: Sequence[str]) -> dict:
    """The manifest's `textures` entry: files, chain, clean levels, alpha, what a sampler needs."""
    count = len(level_sizes(atlas.width, atlas.height))
    files = {texture_file(stem, FORMATS[name]): {
        "format": name, "color_space": "sRGB" if colour == "srgb" else "linear",
        "gpu_bytes": gpu_bytes(name, atlas.width, atlas.height)}
        for stem, colour in texture_stems(maps).items() for name in names}
    return {
        "files": files, "alpha": ALPHA, "levels": count,
        "clean_levels": clean_level_count(atlas.cell, atlas.gutter, count),
        "mip_rule": MIP_RULE, "sampler": SAMPLER, "exposure": "atlas.png's (see exposure)",
        "png_clean_levels": atlas.mip_levels,
    }


def write_cloud_textures(folder: Path, shown: np.ndarray, maps: dict[str, np.ndarray],
                         cell: int, gutter: int, names: Sequence[str],
                         map_kinds: Sequence[str]) -> dict:
    """Every texture of one cloud into `folder` (those texture_section declares for
    `map_kinds`, the --maps); the report's facts (bytes on disk and GPU, measured bleed)."""
    formats = [FORMATS[n] for n in names]
    stems = texture_stems(map_kinds)
    images = {COLOUR_STEM: (shown, "srgb"),
              **{m: (image, stems[m]) for m, image in maps.items() if m in stems}}
    files, bleed, clean = {}, {}, None
    for stem, (image, colour) in images.items():
        chain = make_chain(image, cell, gutter)
        for name, facts in write_textures(folder, stem, chain, formats, colour).items():
            files[name] = facts
        bleed[stem] = [round(b, 6) for b in chain.bleed]
        clean = chain.clean_levels if clean is None else min(clean, chain.clean_levels)
    engine = bleed_per_level(box_chain(shown[..., 3:]), cell, gutter) if shown is not None else []
    return {"textures": {"files": files, "clean_levels": clean, "bleed": bleed,
                         "png_engine_mips_bleed": [round(b, 6) for b in engine]}}
