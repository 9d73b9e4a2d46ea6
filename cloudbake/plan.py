"""Planning: what a bake renders for each cloud, chosen by the error metrics before any GL.

README, "`bake` options": frames from the angular tolerance, the tile from Harris's zoom rule, the
atlas size limit; `--pack` fits every cloud's block into one atlas (atlas/pack.py).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from cloudbake.atlas.layout import AtlasLayout
from cloudbake.atlas.pack import Block, Packing, fits, pack_within
from cloudbake.atlas.sixway import MAPS
from cloudbake.config import BakeOptions
from cloudbake.errors import CloudbakeError
from cloudbake.scene import Cloud
from cloudbake.textures.formats import require_encoder, texture_format
from cloudbake.views.budget import BudgetCloud, budget_format, fit_budget
from cloudbake.views.layouts import DEFAULT_CONVENTION, Layout, make_layout
from cloudbake.views.metrics import (
    DEFAULT_ANGLE_TOLERANCE_DEG,
    Coverage,
    TileChoice,
    choose_frames,
    choose_tile,
    evaluate_tile,
    measure_coverage,
)


@dataclass
class CloudPlan:
    """What a bake of one cloud renders, and the error-metric numbers that chose it."""

    layout: Layout
    angle_tolerance_deg: float
    coverage: Coverage
    frames_reason: str
    tile: TileChoice
    tile_reason: str
    atlas: AtlasLayout
    #: --vram-budget with ktx2-astc: the footprint chosen ({"ktx2-astc": (w, h)}; else none)
    texture_blocks: dict = field(default_factory=dict)
    #: and the probe's PSNR of every footprint at the chosen tile (textures/choose.py)
    texture_quality: dict = field(default_factory=dict)


def plan_cloud(cloud: Cloud, options: BakeOptions) -> CloudPlan:
    """Frames and tile for one cloud from Harris's error metrics (README, "`bake` options")."""
    k = options.supersample
    if isinstance(k, bool) or not isinstance(k, int) or k < 1:
        raise CloudbakeError(f"--supersample must be a whole number ≥ 1, not {k!r}",
                             prim=cloud.path)
    tolerance = options.angle_tolerance or DEFAULT_ANGLE_TOLERANCE_DEG
    convention = options.convention or DEFAULT_CONVENTION
    if options.layout == "explicit":
        layout = make_layout("explicit", np.array(options.directions), convention)
        frames_reason = f"{len(options.directions)} directions listed in the config"
    elif options.frames == "auto":
        layout, _ = choose_frames(options.layout, tolerance, convention=convention)
        frames_reason = "the smallest grid within the tolerance"
    else:
        layout = make_layout(options.layout, options.frames, convention)
        frames_reason = "grid given by --frames"
    _, radius = cloud.bounding_sphere()
    view = options.view
    if options.tile == "auto":
        tile = choose_tile(radius, view.near_distance, view.screen_height, view.fov,
                           layout.cols, layout.rows, options.max_atlas, options.gutter)
        tile_reason = (f"the cloud spans {tile.required_texels:.1f} px at "
                       f"{tile.near_distance:.4g} m on a {view.screen_height} px, "
                       f"{view.fov:g}° screen (Harris's zoom rule, next power of two)")
        if tile.clamped:
            tile_reason += f"; halved to fit the {options.max_atlas} px atlas limit"
    else:
        tile = evaluate_tile(int(options.tile), radius, view.near_distance, view.screen_height,
                             view.fov, options.max_atlas, options.gutter)
        tile_reason = f"tile given by --tile; zoom error {tile.zoom_error:.2f}×"
    atlas = AtlasLayout(layout.cols, layout.rows, tile.cell, tile.gutter)
    if max(atlas.width, atlas.height) > options.max_atlas and options.tile != "auto":
        raise CloudbakeError(
            f"a {layout.cols}×{layout.rows} grid of {tile.cell} px tiles is "
            f"{atlas.width}×{atlas.height}, over --max-atlas {options.max_atlas}",
            prim=cloud.path)
    _check_supersampled_size(cloud, atlas, options)
    _check_textures(cloud, atlas, options)
    check_spread(options)
    return CloudPlan(layout, tolerance, measure_coverage(layout), frames_reason, tile,
                     tile_reason, atlas)


def check_spread(options: BakeOptions) -> None:
    """--maps spread: it describes the depth map's texels, so depth is baked beside it
    (README, "Volumetric parallax")."""
    if "spread" not in options.maps:
        return
    if "depth" not in options.maps:
        raise CloudbakeError("--maps spread is the spread of the depth map's texels: bake the "
                             "depth map beside it (--maps depth,spread)")


def _check_supersampled_size(cloud: Cloud, atlas: AtlasLayout, options: BakeOptions) -> None:
    """--supersample K renders the atlas at K×: that render must also stay within --max-atlas
    (a 16384² float target is 4 GiB before read-back); an error, not a silent smaller tile."""
    k = options.supersample
    if k > 1 and max(atlas.width, atlas.height) * k > options.max_atlas:
        raise CloudbakeError(
            f"--supersample {k} renders the {atlas.width}×{atlas.height} atlas at "
            f"{atlas.width * k}×{atlas.height * k}, over --max-atlas {options.max_atlas}; lower "
            "--supersample, --tile or --frames, or raise --max-atlas", prim=cloud.path)


def _check_textures(cloud: Cloud, atlas: AtlasLayout, options: BakeOptions) -> None:
    """--texture: its encoders are installed, and 4×4 blocks never straddle two frames (a tile
    that is not a multiple of 4 is refused, not padded: padding would move the frames)."""
    if not options.texture:
        return
    if options.pack:
        raise CloudbakeError("--texture does not take --pack yet: bake the clouds unpacked")
    for name in options.texture:
        fmt = texture_format(name)
        require_encoder(fmt)
        if fmt.block == (4, 4) and atlas.cell % 4:
            raise CloudbakeError(
                f"--texture {name}: a {atlas.cell} px tile is not a multiple of 4, so its 4×4 "
                "blocks would straddle two frames; use --tile auto or a multiple of 4",
                prim=cloud.path)


def plan_budget(clouds: list[Cloud], plans: list[CloudPlan], options: BakeOptions,
                probe: Callable[[Cloud, CloudPlan, int], dict] | None = None
                ) -> list[CloudPlan]:
    """--vram-budget: tiles halved across the clouds until their textures fit (views/budget.py);
    a tile the user gave (--tile) is never changed, so then an unmet budget is an error. When
    the budget counts ktx2-astc, `probe(cloud, plan, cell)` gives each footprint's PSNR on the
    cloud's own frames at that cell (textures/choose.py), and the footprints are chosen too."""
    if options.vram_budget is None:
        return plans
    fmt = budget_format(options.format, options.texture)
    quality = None
    if fmt == "ktx2-astc" and probe is not None:
        def quality(i: int, cell: int) -> dict:
            return probe(clouds[i], plans[i], cell)
    items = [BudgetCloud(c.path, p.atlas.cols, p.atlas.rows, p.atlas.cell, p.atlas.gutter,
                         p.tile.required_texels, 1 + len(MAPS) * ("six-way" in options.maps),
                         depth="depth" in options.maps, spread="spread" in options.maps)
             for c, p in zip(clouds, plans, strict=True)]
    if options.tile != "auto":
        items = [replace(item, gutter=item.cell) for item in items]  # nothing may halve
    try:
        choice = fit_budget(items, options.vram_budget, fmt, quality)
    except CloudbakeError as exc:
        if options.tile == "auto":
            raise
        raise CloudbakeError(f"{exc}; --tile {options.tile} is kept as given: use --tile "
                             "auto to let the budget choose tiles") from None
    chosen = [_shrunk_tile(c, p, cell, options, f"--vram-budget {options.vram_budget:g} MiB")
              for c, p, cell in zip(clouds, plans, choice.cells, strict=True)]
    if quality is None:
        return chosen
    return [replace(p, texture_blocks={fmt: block}, texture_quality=q)
            for p, block, q in zip(chosen, choice.blocks, choice.quality, strict=True)]


def _shrunk_tile(cloud: Cloud, plan: CloudPlan, cell: int, options: BakeOptions,
                 why: str = "") -> CloudPlan:
    """The plan with a smaller cell, recording the zoom error accepted (as choose_tile does)."""
    if cell == plan.atlas.cell:
        return plan
    _, radius = cloud.bounding_sphere()
    t = plan.tile
    tile = replace(evaluate_tile(cell, radius, t.near_distance, t.screen_height, t.fov_deg,
                                 t.max_atlas, t.gutter), clamped=True)
    why = why or f"all clouds in one {options.max_atlas} px atlas (--pack)"
    reason = f"{plan.tile_reason}; halved to {cell} px to fit {why}"
    return replace(plan, tile=tile, tile_reason=reason,
                   atlas=AtlasLayout(plan.layout.cols, plan.layout.rows, tile.cell, tile.gutter))


def plan_pack(clouds: list[Cloud], plans: list[CloudPlan], options: BakeOptions
              ) -> tuple[list[CloudPlan], Packing]:
    """--pack: every cloud's block in one atlas within --max-atlas (atlas/pack.py).

    Like the single-cloud path: with `--tile auto` the cell with the most texels per metre of
    cloud (the smaller cloud's, when cells are equal) is halved until the blocks fit, and the
    plans record the zoom error accepted; a tile the user gave is never changed, so then it
    is an error that names the clouds.
    """
    auto = options.tile == "auto"
    blocks, packing = pack_within([Block(c.path, p.atlas, c.bounding_sphere()[1])
                                   for c, p in zip(clouds, plans, strict=True)],
                                  options.max_atlas, shrink=auto)
    if not fits(packing, options.max_atlas):
        sizes = ", ".join(f"{c.path} ({b.width}×{b.height})"
                          for c, b in zip(clouds, blocks, strict=True))
        fix = ("lower --frames or --gutter" if auto else "lower --tile or --frames")
        raise CloudbakeError(
            f"--pack: the clouds {sizes} need a {packing.width}×{packing.height} atlas, over "
            f"--max-atlas {options.max_atlas}; {fix}, raise --max-atlas, or bake without --pack")
    shrunk = [_shrunk_tile(c, p, b.atlas.cell, options)
              for c, p, b in zip(clouds, plans, blocks, strict=True)]
    return shrunk, packing


def describe_plan(cloud: Cloud, plan: CloudPlan, options: BakeOptions) -> str:
    """-vv: what a bake of `cloud` renders and why, in one line."""
    return (f"{cloud.path}: {plan.layout.name} {plan.layout.cols}×{plan.layout.rows} frames "
            f"({plan.frames_reason}; largest gap {plan.coverage.nearest_deg:.2f}° against "
            f"{plan.angle_tolerance_deg:g}°); tile {plan.tile.cell} px ({plan.tile_reason}); "
            f"light pass {options.method}, phase {options.model.phase}, exposure "
            f"{options.exposure}")
