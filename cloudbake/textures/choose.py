"""The ASTC footprint of each cloud under `--vram-budget` (README, "Engine textures"): the
budget may store a cloud's ktx2-astc in a coarser block than the default 6×6 (fewer bytes)
only while its quality holds QUALITY_FLOOR_DB, and must store it finer where 6×6 does not.

Quality is measured on the cloud itself, before its atlas exists, on PROBE_FRAMES of its own
frames rendered at the tile the budget considers (evenly spaced through the layout's frames:
the same eye pass, light pass and exposure rule as the bake), each footprint encoded by
astcenc and decoded by astcenc: PSNR of premultiplied RGBA as stored (sRGB-encoded colour,
linear alpha, peak 1) over the frames' content, the measure of `bench --bake`'s texture table.
The bake then measures the written atlas the same way (report.json), so a probe that misjudged
is seen.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from cloudbake.atlas.exposure import choose_exposure, expose
from cloudbake.atlas.images import srgb_encode
from cloudbake.atlas.layout import AtlasLayout
from cloudbake.scene import Cloud, Light
from cloudbake.shading.colors import display_colors
from cloudbake.shading.frames import render_atlas
from cloudbake.shading.model import ModelParams
from cloudbake.textures.encode import encode_level, texel_codes
from cloudbake.textures.formats import ASTC_FOOTPRINTS, astc_format
from cloudbake.views.layouts import Layout, make_layout

#: The issue's (and the README's) floor for ASTC: below it banding shows on cloud gradients.
QUALITY_FLOOR_DB = 38.0
#: Frames rendered per (cloud, tile) probe.
PROBE_FRAMES = 4
DEFAULT_FOOTPRINT = (6, 6)
#: What report.json says of the rule.
FOOTPRINT_RULE = (f"ktx2-astc per cloud: {DEFAULT_FOOTPRINT[0]}×{DEFAULT_FOOTPRINT[1]} where "
                  f"it holds {QUALITY_FLOOR_DB:g} dB (PSNR of {PROBE_FRAMES} of the cloud's "
                  "frames at its tile), else the coarsest finer footprint that does; over "
                  "budget, a coarser footprint that still holds it before any tile is halved")

Probe = Callable[[int, int], dict[tuple[int, int], float]]


def psnr_db(decoded: np.ndarray, reference: np.ndarray, mask: np.ndarray) -> float:
    """PSNR of uint8 RGBA `decoded` against the float premultiplied `reference` as stored
    (sRGB-encoded colour, linear alpha), over `mask`."""
    stored = np.concatenate([srgb_encode(reference[..., :3]), reference[..., 3:]], axis=-1)
    mse = float(np.mean((decoded[mask].astype(np.float64) / 255.0 - stored[mask]) ** 2))
    return float(10.0 * np.log10(1.0 / max(mse, 1e-12)))


def astc_decode(data: bytes, width: int, height: int, block: tuple[int, int]) -> np.ndarray:
    """(h, w, 4) uint8 RGBA of ASTC blocks, by astcenc (sRGB profile, as encoded)."""
    import astc_encoder as astc

    from cloudbake.textures.encode import _astc_context

    image = astc.ASTCImage(astc.ASTCType.U8, width, height, 1)
    _astc_context(tuple(block), "srgb").decompress(data, image, astc.ASTCSwizzle())
    return np.frombuffer(image.data, dtype=np.uint8).reshape(height, width, 4)


def footprint_quality(rgba: np.ndarray, mask: np.ndarray,
                      footprints=tuple(ASTC_FOOTPRINTS)) -> dict[tuple[int, int], float]:
    """PSNR of each footprint's level 0 of `rgba` (float premultiplied, at its exposure)."""
    codes = texel_codes(rgba, "srgb")
    h, w = codes.shape[:2]
    out = {}
    for block in footprints:
        data = encode_level(codes, astc_format(block), "srgb")
        out[block] = round(psnr_db(astc_decode(data, w, h, block), rgba, mask), 3)
    return out


def content_mask(atlas: AtlasLayout) -> np.ndarray:
    mask = np.zeros((atlas.height, atlas.width), dtype=bool)
    for row, col in atlas.cells():
        x, y, w, h = atlas.content_rect(row, col)
        mask[y : y + h, x : x + w] = True
    return mask


def probe_quality(ctx, cloud: Cloud, lights: list[Light], shaded, params: ModelParams,
                  layout: Layout, cell: int, gutter: int, exposure: float | str = "auto"
                  ) -> dict[tuple[int, int], float]:
    """Each footprint's PSNR on PROBE_FRAMES of `layout`'s frames rendered at `cell` (`shaded`:
    the cloud's light pass, shading.shade's result)."""
    directions = layout.frame_directions().reshape(-1, 3)
    picks = np.unique(np.rint(np.linspace(0, len(directions) - 1, PROBE_FRAMES)).astype(int))
    probe = make_layout("explicit", directions[picks])
    atlas = AtlasLayout(probe.cols, probe.rows, cell, gutter)
    image = render_atlas(ctx, cloud, lights, shaded.eye_lit, params, probe, atlas)
    factor = choose_exposure(image, display_colors(cloud, shaded.lit, params), exposure).factor
    return footprint_quality(expose(image, factor), content_mask(atlas))


def choose_footprint(quality: dict[tuple[int, int], float],
                     start: tuple[int, int] = DEFAULT_FOOTPRINT) -> tuple[int, int]:
    """`start` where it holds the floor, else the coarsest finer footprint that does (the
    finest where none does)."""
    order = list(ASTC_FOOTPRINTS)  # finest first
    if quality[start] >= QUALITY_FLOOR_DB:
        return start
    finer = [b for b in order[: order.index(start)] if quality[b] >= QUALITY_FLOOR_DB]
    return finer[-1] if finer else order[0]


def coarser(quality: dict[tuple[int, int], float], block: tuple[int, int]
            ) -> tuple[int, int] | None:
    """The next coarser footprint than `block` that holds the floor, or None."""
    order = list(ASTC_FOOTPRINTS)
    nxt = order[order.index(block) + 1:] if block in order else []
    return nxt[0] if nxt and quality[nxt[0]] >= QUALITY_FLOOR_DB else None


def scene_probe(ctx, lights: list[Light], options) -> Callable:
    """plan_budget's probe for a bake's (or inspect's) options: each cloud's light pass once,
    then probe_quality at the cell asked (fit_budget asks each cell once)."""
    from cloudbake.shading.shade import shade

    shaded: dict[str, object] = {}

    def probe(cloud: Cloud, plan, cell: int) -> dict:
        if cloud.path not in shaded:
            shaded[cloud.path] = shade(ctx, cloud, lights, options.model, options.method)
        return probe_quality(ctx, cloud, lights, shaded[cloud.path], options.model,
                             plan.layout, cell, plan.atlas.gutter, options.exposure)
    return probe
