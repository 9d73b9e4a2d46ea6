"""Bake benchmark: frames into the atlas vs a bare instanced-billboard draw (spec/quality.md).

Both draw the same particles into the same atlas layout in the same process; the bare draw
(constant colour, no sort, no kernel, one instanced quad per particle) is the fill-rate floor of
the GL implementation. Repeats alternate eye and bare so that load from other processes falls on
both alike; wall and process CPU seconds (llvmpipe's threads included) are both kept.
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


def _draw_all(ctx, eye: EyePass, atlas: AtlasLayout,
              directions: np.ndarray) -> tuple[float, float]:
    texture = ctx.texture((atlas.width, atlas.height), 4, dtype="f4")
    fbo = ctx.framebuffer(color_attachments=[texture])
    fbo.use()
    fbo.clear(0.0, 0.0, 0.0, 0.0)
    ctx.finish()
    started, cpu_started = time.perf_counter(), time.process_time()
    for row, col in atlas.cells():
        d = directions[row, col]
        eye.render(fbo, atlas.gl_viewport(row, col), d, frame_up(d))
    fbo.read(viewport=(0, 0, 1, 1), components=4, dtype="f4")  # waits for the GPU
    seconds, cpu_seconds = time.perf_counter() - started, time.process_time() - cpu_started
    release_framebuffer(ctx, fbo, texture)
    return seconds, cpu_seconds


def bench_bake(particles: int = 10_000, frames: int = 16, cell: int = 256, gutter: int = 8,
               seed: int = 0, repeats: int = 3) -> dict:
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
    eye_runs, bare_runs = [], []
    try:
        for _ in range(repeats):
            eye_runs.append(_draw_all(ctx, eye, atlas, directions))
            bare_runs.append(_draw_all(ctx, bare, atlas, directions))
    finally:
        eye.release()
        bare.release()
    frames_s, frames_cpu = (min(run[i] for run in eye_runs) for i in (0, 1))
    bare_s, bare_cpu = (min(run[i] for run in bare_runs) for i in (0, 1))
    return {"particles": len(cloud), "frames": f"{layout.cols}x{layout.rows}", "tile": cell,
            "atlas": f"{atlas.width}x{atlas.height}", "bake_s": frames_s, "bare_s": bare_s,
            "ratio": frames_s / bare_s, "bake_cpu_s": frames_cpu, "bare_cpu_s": bare_cpu,
            "cpu_ratio": frames_cpu / bare_cpu, "repeats": repeats,
            "renderer": renderer_info(ctx)["renderer"]}


def format_bake_table(row: dict) -> str:
    return "\n".join([
        f"bake benchmark on {row['renderer']}",
        "particles  frames  tile  atlas       bake s   bare s   bake/bare   cpu: bake s   bare s"
        "   bake/bare",
        f"{row['particles']:>9}  {row['frames']:>6}  {row['tile']:>4}  {row['atlas']:<10}"
        f"  {row['bake_s']:7.3f}  {row['bare_s']:7.3f}  {row['ratio']:9.2f}"
        f"  {row['bake_cpu_s']:12.3f}  {row['bare_cpu_s']:7.3f}  {row['cpu_ratio']:10.2f}",
        f"(best of {row['repeats']}, eye and bare alternating)",
    ])
