"""Bake benchmark: a bake's GL work vs a bare instanced-billboard draw (README, "Benchmarks").

Both draw the same particles into the same atlas layout in the same process. The bake is
timed whole, as `cloudbake bake` runs it on the device: the light pass, the upload, every frame
and the read-back of the float atlas to host memory. The bare draw is the fill-rate floor of
the GL implementation: the frames only, constant colour, no sort, no kernel, one instanced quad
per particle, nothing read back. (Encoding the PNG and EXR files is CPU work after the device is
done; `bake --timings` reports it as `files`.) Repeats alternate bake and bare so that load from
other processes falls on both alike; wall and process CPU seconds (llvmpipe's threads
included) are both kept.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from cloudbake.atlas.layout import AtlasLayout
from cloudbake.generate import generate
from cloudbake.gl.context import renderer_info, shared_context
from cloudbake.gl.target import FloatTarget
from cloudbake.scene import Cloud, Light
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.views.camera import frame_up
from cloudbake.views.layouts import make_layout


def _draw_frames(ctx, atlas: AtlasLayout, directions: np.ndarray,
                 draw: Callable[[object], EyePass | None], read_all: bool) -> tuple[float, float]:
    """(wall, CPU) seconds of `draw(fbo)` (which renders every frame) and the wait or read."""
    target = FloatTarget(ctx, atlas.width, atlas.height)
    target.clear()
    ctx.finish()
    started, cpu_started = time.perf_counter(), time.process_time()
    eye = draw(target)
    if read_all:
        target.read()  # the atlas to host memory, as a bake does
    else:
        target.finish()  # waits for the GPU
    seconds, cpu_seconds = time.perf_counter() - started, time.process_time() - cpu_started
    if eye is not None:
        eye.release()
    target.release()
    return seconds, cpu_seconds


def _every_frame(eye: EyePass, fbo, atlas: AtlasLayout, directions: np.ndarray) -> None:
    for row, col in atlas.cells():
        d = directions[row, col]
        eye.render(fbo, atlas.gl_viewport(row, col), d, frame_up(d))


def _bake(ctx, cloud: Cloud, lights: list[Light], params: ModelParams, atlas: AtlasLayout,
          directions: np.ndarray):
    """draw() for a whole bake: light pass, upload, frames (returns the EyePass to release)."""
    def draw(fbo) -> EyePass:
        shaded = shade(ctx, cloud, lights, params)
        eye = EyePass(ctx, cloud, lights, shaded.lit, params)
        _every_frame(eye, fbo, atlas, directions)
        return eye
    return draw


def bench_bake(particles: int = 10_000, frames: int = 16, cell: int = 256, gutter: int = 8,
               seed: int = 0, repeats: int = 3) -> dict:
    """Seconds of a bake's GL work and of the bare floor; the best of `repeats` each."""
    ctx = shared_context()
    clouds, lights = generate("cumulus", seed, particles)
    cloud: Cloud = clouds[0]
    params = ModelParams()
    layout = make_layout("hemi-octahedral", frames)
    atlas = AtlasLayout(layout.cols, layout.rows, cell, gutter)
    directions = layout.frame_directions()
    bake = _bake(ctx, cloud, lights, params, atlas, directions)
    bare = EyePass(ctx, cloud, [], np.zeros((0, len(cloud), 3)), params, bare=True)
    shade(ctx, cloud, lights, params)  # compile the light pass outside the timing
    bake_runs, bare_runs = [], []
    try:
        for _ in range(repeats):
            bake_runs.append(_draw_frames(ctx, atlas, directions, bake, read_all=True))
            bare_runs.append(_draw_frames(
                ctx, atlas, directions,
                lambda fbo: _every_frame(bare, fbo, atlas, directions), read_all=False))
    finally:
        bare.release()
    bake_s, bake_cpu = (min(run[i] for run in bake_runs) for i in (0, 1))
    bare_s, bare_cpu = (min(run[i] for run in bare_runs) for i in (0, 1))
    return {"particles": len(cloud), "frames": f"{layout.cols}x{layout.rows}", "tile": cell,
            "atlas": f"{atlas.width}x{atlas.height}", "bake_s": bake_s, "bare_s": bare_s,
            "ratio": bake_s / bare_s, "bake_cpu_s": bake_cpu, "bare_cpu_s": bare_cpu,
            "cpu_ratio": bake_cpu / bare_cpu, "repeats": repeats,
            "renderer": renderer_info(ctx)["renderer"]}


def format_bake_table(row: dict) -> str:
    return "\n".join([
        f"bake benchmark on {row['renderer']}",
        "particles  frames  tile  atlas       bake s   bare s   bake/bare   cpu: bake s   bare s"
        "   bake/bare",
        f"{row['particles']:>9}  {row['frames']:>6}  {row['tile']:>4}  {row['atlas']:<10}"
        f"  {row['bake_s']:7.3f}  {row['bare_s']:7.3f}  {row['ratio']:9.2f}"
        f"  {row['bake_cpu_s']:12.3f}  {row['bare_cpu_s']:7.3f}  {row['cpu_ratio']:10.2f}",
        f"(best of {row['repeats']}, bake and bare alternating; bake: light pass, upload, frames, "
        "read-back; bare: frames)",
    ])
