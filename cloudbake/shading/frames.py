"""Impostor frames: every frame of a layout rendered by the eye pass into its atlas tile."""

from __future__ import annotations

from collections.abc import Callable

import moderngl
import numpy as np

from cloudbake.atlas.depth import depth_map, spread_map
from cloudbake.atlas.images import downsample
from cloudbake.atlas.layout import AtlasLayout
from cloudbake.errors import CloudbakeError
from cloudbake.gl.context import check_error, release_framebuffer
from cloudbake.gl.target import FloatTarget
from cloudbake.progress import no_progress
from cloudbake.scene import Cloud, Light
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.views.camera import frame_up
from cloudbake.views.layouts import Layout

#: A look at the rendered atlas while it is still on the GL: (its texture, its read-back, the
#: half-float read-back or None).
OnGpu = Callable[[moderngl.Texture, np.ndarray, np.ndarray | None], None]


def frame_ups(layout: Layout) -> np.ndarray:
    """(rows, cols, 3): each frame's up vector (world up projected onto its view plane)."""
    directions = layout.frame_directions()
    return np.apply_along_axis(frame_up, 2, directions)


def render_atlas(ctx, cloud: Cloud, lights: list[Light], lit: np.ndarray, params: ModelParams,
                 layout: Layout, atlas: AtlasLayout, supersample: int = 1,
                 progress=no_progress) -> np.ndarray:
    """Every frame straight into its tile of one float target; (H, W, 4), row 0 on top.

    Rendered at `supersample`× the atlas and box-filtered down to it.
    """
    return _render(ctx, cloud, lights, lit, params, layout, atlas, supersample, progress,
                   half=False, depth=False)[0]


def render_atlas_and_half(ctx, cloud: Cloud, lights: list[Light], lit: np.ndarray,
                          params: ModelParams, layout: Layout, atlas: AtlasLayout,
                          supersample: int = 1, progress=no_progress, half: bool = True,
                          depth: bool = False, on_gpu: OnGpu | None = None,
                          spread: bool = False
                          ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """render_atlas, and (with `half`) the same atlas as float16 read back by the GL (what
    atlas.exr stores, bit for bit astype(float16)); None without `half` or when supersampled
    (numpy's box filter makes that atlas). With `depth`, the (H, W) depth map of the same
    draws (atlas/depth.py), else None; with `spread` too, (H, W, 2): that depth map and the
    spread map of the same draws (atlas/depth.spread_map). `on_gpu(texture, image, half)`,
    unless supersampled, is called with the atlas's float texture (rows bottom-up) and its
    read-backs before the texture is released (the bake makes atlas.png's texels there)."""
    return _render(ctx, cloud, lights, lit, params, layout, atlas, supersample, progress,
                   half=half and supersample == 1, depth=depth or spread,
                   on_gpu=None if supersample > 1 else on_gpu, spread=spread)


def _render(ctx, cloud: Cloud, lights: list[Light], lit: np.ndarray, params: ModelParams,
            layout: Layout, atlas: AtlasLayout, supersample: int, progress, half: bool,
            depth: bool, on_gpu: OnGpu | None = None, spread: bool = False
            ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    k = supersample
    scaled = atlas.scaled(k)
    limit = int(ctx.info["GL_MAX_TEXTURE_SIZE"])
    if max(scaled.width, scaled.height) > limit:
        raise CloudbakeError(f"a {scaled.width}×{scaled.height} render is over this OpenGL's "
                             f"{limit} px texture limit; lower --supersample, --tile or --frames",
                             prim=cloud.path)
    target = FloatTarget(ctx, scaled.width, scaled.height)
    eye = EyePass(ctx, cloud, lights, lit, params, depth=depth)
    # --maps depth: a second, one-channel attachment of the same draws (no second draw);
    # with spread, two channels (the weighted depth and its square).
    channels = 2 if spread else 1
    weighted = ctx.texture(target.size, channels, dtype="f4") if depth else None
    fbo = (ctx.framebuffer(color_attachments=[target.texture, weighted]) if depth
           else target.fbo)
    try:
        fbo.use()
        fbo.clear(0.0, 0.0, 0.0, 0.0)
        directions, ups = layout.frame_directions(), frame_ups(layout)
        for row, col in scaled.cells():
            eye.render(fbo, scaled.gl_viewport(row, col), directions[row, col], ups[row, col])
            progress(1)
        image = target.read_view()  # no flipped copy: the writers take the view as it is
        halves = target.read_view("f2") if half else None
        sums = _read_weighted(fbo, target.size, channels) if depth else None
        check_error(ctx, f"rendering the frames of {cloud.path}")
        if on_gpu is not None:
            on_gpu(target.texture, image, halves)
    finally:
        eye.release()
        if depth:
            release_framebuffer(ctx, fbo, weighted)
        target.release()
    if k > 1:
        image = downsample(image, k)
        sums = None if sums is None else downsample(sums, k)
    if sums is None:
        return image, halves, None
    mean = depth_map(sums[..., 0], image[..., 3], atlas)
    if not spread:
        return image, halves, mean
    return image, halves, np.stack([mean, spread_map(sums[..., 1], mean, image[..., 3], atlas)],
                                   axis=-1)


def _read_weighted(fbo, size: tuple[int, int], channels: int = 1) -> np.ndarray:
    """(h, w, channels) float32 of the depth attachment, row 0 on top: Σ depth·weight, and
    with two channels Σ depth²·weight beside it."""
    pixels = np.empty((size[1], size[0], channels), dtype=np.float32)
    fbo.read_into(pixels, attachment=1, components=channels, dtype="f4")
    return np.flipud(pixels)
