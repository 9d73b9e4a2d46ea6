"""Bake benchmark: frames into the atlas vs a bare instanced-billboard draw (spec/quality.md).

Both draw the same particles into the same atlas layout in the same process; the bare draw
(constant colour, no sort, no kernel) is the fill-rate floor of the GL implementation.
"""

from __future__ import annotations

import time

import numpy as np

from cloudbake.atlas.layout import AtlasLayout
from cloudbake.generate import generate
from cloudbake.gl.context import release_framebuffer, renderer_info, shared_context
from cloudbake.scene import Cloud
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.views.camera import frame_up
from cloudbake.views.layouts import make_layout


def _draw_all(ctx, eye: EyePass, atlas: AtlasLayout, directions: np.ndarray) -> float:
    texture = ctx.texture((atlas.width, atlas.height), 4, dtype="f4")
    fbo = ctx.framebuffer(color_attachments=[texture])
    fbo.use()
    fbo.clear(0.0, 0.0, 0.0, 0.0)
    ctx.finish()
    started = time.perf_counter()
    for row, col in atlas.cells():
        d = directions[row, col]
        eye.render(fbo, atlas.gl_viewport(row, col), d, frame_up(d))
    fbo.read(viewport=(0, 0, 1, 1), components=4, dtype="f4")  # waits for the GPU
    seconds = time.perf_counter() - started
    release_framebuffer(ctx, fbo, texture)
    return seconds


def bench_bake(particles: int = 10_000, frames: int = 16, cell: int = 256, gutter: int = 8,
               seed: int = 0, repeats: int = 2) -> dict:
    """Seconds to draw every frame (eye pass) and the bare floor; the best of `repeats`."""
    ctx = shared_context()
    clouds, lights = generate("cumulus", seed, particles)
    cloud: Cloud = clouds[0]
    params = ModelParams()
    shaded = shade(ctx, cloud, lights, params)
    layout = make_layout("hemi-octahedral", frames)
    atlas = AtlasLayout(layout.cols, layout.rows, cell, gutter)
    directions = layout.frame_directions()
    eye = EyePass(ctx, cloud, lights, shaded.lit, params)
    bare = EyePass(ctx, cloud, [], np.zeros((0, len(cloud), 3)), params, bare=True)
    try:
        frames_s = min(_draw_all(ctx, eye, atlas, directions) for _ in range(repeats))
        bare_s = min(_draw_all(ctx, bare, atlas, directions) for _ in range(repeats))
    finally:
        eye.release()
        bare.release()
    return {"particles": len(cloud), "frames": f"{layout.cols}x{layout.rows}", "tile": cell,
            "atlas": f"{atlas.width}x{atlas.height}", "bake_s": frames_s, "bare_s": bare_s,
            "ratio": frames_s / bare_s, "renderer": renderer_info(ctx)["renderer"]}


def format_bake_table(row: dict) -> str:
    return "\n".join([
        f"bake benchmark on {row['renderer']}",
        "particles  frames  tile  atlas       bake s   bare s   bake/bare",
        f"{row['particles']:>9}  {row['frames']:>6}  {row['tile']:>4}  {row['atlas']:<10}"
        f"  {row['bake_s']:7.3f}  {row['bare_s']:7.3f}  {row['ratio']:9.2f}",
    ])
