"""Orchestration of a bake: stage → shading → frames → atlas → files (spec/product.md)."""

from __future__ import annotations

import hashlib
import logging
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cloudbake import __version__
from cloudbake.atlas.images import downsample, write_exr, write_png
from cloudbake.atlas.layout import AtlasLayout
from cloudbake.atlas.manifest import build_manifest, write_manifest
from cloudbake.atlas.preview import compose_preview
from cloudbake.config import BakeOptions
from cloudbake.export.gltf import write_glb
from cloudbake.gl.context import check_error, renderer_info, shared_context
from cloudbake.output import file_safe, staged_directory, staged_file, write_json
from cloudbake.progress import ProgressBar
from cloudbake.scene import Cloud, Scene
from cloudbake.shading.colors import display_colors, display_opacity
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.shade import ShadeResult, shade
from cloudbake.usd.read import read_stage
from cloudbake.usd.write import write_shade_layer
from cloudbake.views.layouts import Layout, make_layout
from cloudbake.views.metrics import (
    DEFAULT_ANGLE_TOLERANCE,
    TileChoice,
    angular_coverage,
    choose_frames,
    choose_tile,
)

log = logging.getLogger("cloudbake")


@dataclass
class CloudPlan:
    """What a bake of one cloud will render, and the error-metric numbers behind it."""

    layout: Layout
    angular_coverage_deg: float
    tile: TileChoice
    atlas: AtlasLayout


def plan_cloud(cloud: Cloud, options: BakeOptions) -> CloudPlan:
    """Choose frames and tile size for one cloud with Harris's metrics (spec/impostors.md)."""
    tolerance = options.angle_tolerance or DEFAULT_ANGLE_TOLERANCE
    if options.frames == "auto" and options.layout != "explicit":
        layout, achieved = choose_frames(options.layout, tolerance, convention=options.convention)
    else:
        layout = make_layout(options.layout, options.directions or options.frames,
                             convention=options.convention)
        achieved = angular_coverage(layout)
    _, radius = cloud.bounding_sphere()
    near = options.view.near_distance or 8.0 * radius
    tile = choose_tile(radius, near, options.view.screen_height, options.view.fov,
                       layout.cols, layout.rows, options.max_atlas, options.gutter,
                       fixed_cell=None if options.tile == "auto" else int(options.tile))
    atlas = AtlasLayout(layout.cols, layout.rows, tile.cell, tile.gutter)
    return CloudPlan(layout, achieved, tile, atlas)


def input_digest(path: str) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def render_atlas(ctx, cloud: Cloud, scene: Scene, shaded: ShadeResult, plan: CloudPlan,
                 options: BakeOptions, progress) -> np.ndarray:
    """All frames straight into one float framebuffer (viewport = tile); (H, W, 4), row 0 top."""
    k = options.supersample
    atlas = plan.atlas
    size = (atlas.width * k, atlas.height * k)
    colour = ctx.texture(size, 4, dtype="f4")
    fbo = ctx.framebuffer(color_attachments=[colour])
    try:
        fbo.use()
        fbo.clear(0.0, 0.0, 0.0, 0.0)
        eye = EyePass(ctx, cloud, scene.lights, shaded.lit, options.model)
        directions = plan.layout.frame_directions()
        for frame in atlas.frames():
            x, y, w, h = atlas.gl_viewport(frame.row, frame.col)
            d = directions[frame.row, frame.col]
            eye.render(fbo, (x * k, y * k, w * k, h * k), d, plan.layout.frame_up(frame.row,
                                                                                     frame.col))
            progress(1)
        pixels = np.frombuffer(fbo.read(components=4, dtype="f4"), dtype=np.float32)
        check_error(ctx, f"rendering the frames of {cloud.path}")
        eye.release()
    finally:
        fbo.release()
        colour.release()
    image = pixels.reshape(size[1], size[0], 4)[::-1]  # GL row 0 is the bottom
    return downsample(image, k) if k > 1 else np.ascontiguousarray(image)
