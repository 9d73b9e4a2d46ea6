"""`bench --bake`'s files column: what a bake costs beside its frames, from an atlas already
rendered (README, "Benchmarks"): the float and half read-backs, the exposure, atlas.png's
texels and Paeth filter on the GL, and every file of the cloud (PNG, EXR, preview, glb,
manifest) written on `threads` writer threads with `threads` deflate and EXR threads each.

On a machine whose GPU draws the frames in a fraction of a second these seconds are the bake.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from cloudbake.atlas.exposure import choose_exposure, expose
from cloudbake.atlas.exr_file import write_half_exr
from cloudbake.atlas.gl_pixels import gl_png_pixels
from cloudbake.atlas.images import _write, write_png, write_rgba8
from cloudbake.atlas.manifest import write_manifest
from cloudbake.atlas.png_file import write_png_residuals
from cloudbake.atlas.preview import compose_preview
from cloudbake.config import BakeOptions
from cloudbake.export.gltf import write_glb
from cloudbake.gl.context import release_framebuffer, shared_context
from cloudbake.plan import plan_cloud
from cloudbake.records import cloud_manifest
from cloudbake.shading.frames import render_atlas_and_half
from cloudbake.write_queue import WriteQueue

#: The ways timed: (name, threads, route). "host" is the way before the GL texels: numpy's
#: png_pixels and OpenImageIO's PNG and EXR writers (on 2 writer threads, as the bake had them).
WAYS = (("1 thread", 1, "gl"), ("2 threads", 2, "gl"), ("host", 2, "host"))


def files_seconds(stage: Path, frames: int | str = "auto", tile: int | str = "auto",
                  repeats: int = 3) -> dict[str, tuple[float, float]]:
    """way → (wall, CPU) seconds of the files of the stage's first cloud baked at `frames`
    × `frames` of `tile` px, the best of `repeats`, the ways alternating; the atlas is rendered
    once, outside the timing."""
    from cloudbake.bake import _read, _shade

    ctx, options = shared_context(), BakeOptions(frames=frames, tile=tile)
    scene = _read(str(stage), options)
    cloud = scene.clouds[0]
    plan = plan_cloud(cloud, options)
    shaded, colour, opacity = _shade(ctx, scene, cloud, options)
    manifest = cloud_manifest(cloud, plan, scene, options)
    runs: dict[str, list[tuple[float, float]]] = {name: [] for name, _, _ in WAYS}

    def timed(texture, image, half) -> None:
        with tempfile.TemporaryDirectory(prefix="cloudbake-files-") as folder:
            for _ in range(repeats):
                for name, threads, route in WAYS:
                    started, cpu = time.perf_counter(), time.process_time()
                    _files(ctx, texture, Path(folder), threads, route == "gl", cloud, colour,
                           opacity, manifest)
                    runs[name].append((time.perf_counter() - started,
                                       time.process_time() - cpu))

    render_atlas_and_half(ctx, cloud, scene.lights, shaded.eye_lit, options.model,
                          plan.layout, plan.atlas, on_gpu=timed)
    return {n: (min(r[0] for r in rs), min(r[1] for r in rs)) for n, rs in runs.items()}


def _files(ctx, texture, folder: Path, threads: int, on_gl: bool, cloud, colour: np.ndarray,
           opacity: np.ndarray, manifest: dict) -> None:
    """What the bake does once the frames are drawn, for one cloud, into `folder`."""
    width, height = texture.size
    image = np.empty((height, width, 4), dtype=np.float32)
    half = np.empty((height, width, 4), dtype=np.float16)
    fbo = ctx.framebuffer(color_attachments=[texture])
    try:  # the read-backs of FloatTarget.read_view, top-down views
        fbo.read_into(image, components=4, dtype="f4")
        fbo.read_into(half, components=4, dtype="f2")
    finally:
        release_framebuffer(ctx, fbo)
    image, half = np.flipud(image), np.flipud(half)
    with WriteQueue(threads) as writes:
        if on_gl:
            writes.submit(write_half_exr, folder / "atlas.exr", half, threads)
        else:
            writes.submit(_write, folder / "atlas.exr", half, "half", {"compression": "zip"})
        exposure = choose_exposure(image, colour)
        if on_gl:
            residuals = gl_png_pixels(ctx, texture, exposure.factor, paeth=True)
            writes.submit(write_png_residuals, folder / "atlas.png", residuals, threads)
        else:
            writes.submit(write_png, folder / "atlas.png", expose(image, exposure.factor))
        writes.submit(lambda: write_rgba8(folder / "preview.png", compose_preview(
            expose(image, exposure.factor), manifest)))
        writes.submit(write_glb, folder / "particles.glb", cloud.positions,
                      np.concatenate([colour * exposure.factor, opacity[:, None]], axis=1),
                      cloud.radii, name=cloud.name)
        writes.submit(write_manifest, folder / "atlas.json", manifest)


def format_files_table(rows: list[dict]) -> str:
    """The files column of `bench --bake`'s rows (those that timed it), as a table."""
    timed = [row for row in rows if row.get("files")]
    if not timed:
        return ""
    lines = ["files of an already-rendered atlas (wall s / CPU s, all threads):",
             "particles  " + "  ".join(f"{name:>17}" for name, _, _ in WAYS)
             + "  CPU gl 2 threads / host"]
    for row in timed:
        cells = [f"{row['files'][name][0]:7.3f} / {row['files'][name][1]:7.3f}"
                 for name, _, _ in WAYS]
        ratio = row["files"]["2 threads"][1] / row["files"]["host"][1]
        lines.append(f"{row['particles']:>9}  " + "  ".join(cells) + f"  {ratio:24.2f}")
    lines.append("(read-backs, exposure, atlas.png's texels, PNG, EXR, preview, glb, manifest; "
                 "gl: texels and Paeth filter on the GL, zlib-ng strips, OpenEXR; host: numpy "
                 "texels, OpenImageIO's PNG and EXR)")
    return "\n".join(lines)
