"""Orchestration: stage → light pass → frames → atlas → files (README, "Outputs").

Data flows one way. Every choice is made (and every input checked) before the output folder
is touched; the folder then appears whole or not at all. What is computed lives in shading/
and atlas/, what is recorded in records.py, what is written in writers.py.
"""

from __future__ import annotations

import logging
import time
from concurrent.futures import Future
from dataclasses import replace
from pathlib import Path

import numpy as np

from cloudbake.atlas.exposure import Exposure, choose_exposure, warn_clipping
from cloudbake.atlas.gl_pixels import gl_png_pixels
from cloudbake.config import BakeOptions
from cloudbake.digest import input_digest
from cloudbake.gl.context import shared_context
from cloudbake.output import check_output_file, relative_path, staged_directory, staged_file
from cloudbake.plan import CloudPlan, describe_plan, plan_budget, plan_cloud, plan_pack
from cloudbake.progress import ProgressBar, StageLog
from cloudbake.reconstruction import reconstruction_error
from cloudbake.records import (
    bake_report,
    cloud_entry,
    cloud_manifest,
    inspect_report,
    light_records,
    packing_record,
    timing_record,
)
from cloudbake.scene import Cloud, Scene
from cloudbake.shading.colors import display_colors, display_opacity
from cloudbake.shading.frames import render_atlas_and_half
from cloudbake.shading.shade import ShadeResult, shade
from cloudbake.shading.sixway.render import render_sixway
from cloudbake.usd.read import read_stage
from cloudbake.usd.write import check_layer_path, write_shade_layer
from cloudbake.write_queue import WriteQueue
from cloudbake.writers import (
    EARLY_WRITERS,
    LATE_WRITERS,
    CloudResult,
    PackedAtlas,
    merged_facts,
    submit_cloud,
    with_exposure,
    write_report,
    write_shading,
    writes_own_exr,
)

log = logging.getLogger("cloudbake")


def _read(input_path: str, options: BakeOptions) -> Scene:
    # The model's albedo applies where the stage authored none.
    scene = read_stage(input_path, list(options.prims) or None, options.time,
                       options.default_radius, options.model.albedo,
                       skip_invalid=options.skip_invalid)
    for note in scene.notes:
        log.info("%s", note)
    for path, why in scene.skipped:
        log.info("skipped %s: %s", path, why)
    return scene


def _shade(ctx, scene: Scene, cloud: Cloud, options: BakeOptions):
    """The light pass of one cloud and its particles' display colour and opacity (once)."""
    shaded = shade(ctx, cloud, scene.lights, options.model, options.method)
    colour = display_colors(cloud, shaded.lit, options.model)
    return shaded, colour, display_opacity(cloud, options.model)


def _footprint_probe(scene: Scene, options: BakeOptions):
    """--vram-budget with ktx2-astc: the probe that measures each cloud's footprints on a few
    of its frames (textures/choose.py); else None (nothing rendered while planning)."""
    if options.vram_budget is None or "ktx2-astc" not in options.texture:
        return None
    from cloudbake.textures.choose import scene_probe

    return scene_probe(shared_context(), scene.lights, options)


def bake_stage(input_path: str, out: str, options: BakeOptions, *, overwrite: bool = False,
               record_timings: bool = False, show_progress: bool = False) -> dict:
    """Read → shade → bake every cloud; write the outputs of the README into `out`."""
    started = time.perf_counter()
    timings: dict[str, float] = StageLog(log)  # -v: each stage and its time as it is done
    scene = _read(input_path, options)
    plans = plan_budget(scene.clouds, [plan_cloud(cloud, options) for cloud in scene.clouds],
                        options, _footprint_probe(scene, options))
    packing = None
    if options.pack:
        plans, packing = plan_pack(scene.clouds, plans, options)
    for cloud, plan in zip(scene.clouds, plans, strict=True):
        log.debug("%s", describe_plan(cloud, plan, options))
    timings["read_and_plan"] = time.perf_counter() - started
    ctx = shared_context()
    passes = 2 if "six-way" in options.maps else 1  # the six-way maps draw every frame again
    bar = ProgressBar(passes * sum(len(p.atlas.cells()) for p in plans), "baking", show_progress)
    try:
        with (staged_directory(out, overwrite=overwrite, inputs=[input_path]) as staging,
              WriteQueue() as writes):
            written, results, last = [], [], []
            packed = None if packing is None else PackedAtlas(packing)
            for cloud, plan in zip(scene.clouds, plans, strict=True):
                result, shaded, early = _bake_cloud(ctx, scene, cloud, plan, options, staging,
                                                    bar, timings, writes,
                                                    packed=packed is not None)
                t0 = time.perf_counter()
                writes.wait(last)  # the last cloud's files, written while this one rendered
                region = {} if packed is None else {"region": packed.add(result)}
                last = early + submit_cloud(result, options, writes, LATE_WRITERS)
                region.update(_measure(ctx, scene, plan, shaded, result, options, timings))
                written.append((cloud, plan, shaded, last, region))
                timings[f"{cloud.name}.files"] = time.perf_counter() - t0
                results.append(replace(result, image=None, display=None, maps={}, half=None,
                                       depth=None, png_residuals=None))
            if packed is not None:
                packed.write(staging, options, writes)
            write_shading(staging, scene, results)
            t0 = time.perf_counter()
            writes.wait()
            timings["waiting_for_writes"] = time.perf_counter() - t0
            entries = [cloud_entry(cloud, plan, options, shaded.round_trips,
                                   {**merged_facts(jobs), **region})
                       for cloud, plan, shaded, jobs, region in written]
            timings["total"] = time.perf_counter() - started
            report = bake_report(input_path, input_digest(input_path), scene, options,
                                 entries, ctx)
            if packing is not None:
                report["packing"] = packing_record(packing, len(results), options)
            if record_timings:
                report["timings"] = timing_record(timings)
            report = write_report(staging, report)
    finally:
        bar.close()
    return dict(report, output=str(out), timings=timing_record(timings))


def _bake_cloud(ctx, scene: Scene, cloud: Cloud, plan: CloudPlan, options: BakeOptions,
                staging: Path, progress, timings: dict, writes: WriteQueue, packed: bool
                ) -> tuple[CloudResult, ShadeResult, list[Future]]:
    """The light pass and frames of one cloud: everything its writers need, and the jobs of
    EARLY_WRITERS, submitted as soon as the atlas is read back (the EXR encodes while the
    six-way maps render and the exposure is chosen)."""
    t0 = time.perf_counter()
    shaded, colour, opacity = _shade(ctx, scene, cloud, options)
    t1 = time.perf_counter()
    folder = staging / cloud.name
    folder.mkdir()
    manifest = cloud_manifest(cloud, plan, scene, options)
    result = CloudResult(cloud=cloud, folder=folder, image=None, manifest=manifest,
                         lit=shaded.lit, colour=colour, opacity=opacity, packed=packed)
    read_back = _ReadBack(ctx, result, options, writes)
    image, half, depth = render_atlas_and_half(ctx, cloud, scene.lights, shaded.eye_lit,
                                               options.model, plan.layout, plan.atlas,
                                               options.supersample, progress,
                                               half=writes_own_exr(options, packed),
                                               depth="depth" in options.maps, on_gpu=read_back,
                                               spread="spread" in options.maps)
    timings[f"{cloud.name}.light_pass"] = t1 - t0
    timings[f"{cloud.name}.frames"] = time.perf_counter() - t1
    if read_back.result is None:  # supersampled: the atlas was box-filtered on the host
        read_back.submit(replace(result, image=image, half=half))
    spread = None
    if depth is not None and depth.ndim == 3:  # --maps spread: (depth, spread) of one draw
        depth, spread = np.ascontiguousarray(depth[..., 0]), np.ascontiguousarray(depth[..., 1])
    result = replace(read_back.result, depth=depth, spread=spread)
    maps = {}
    if "six-way" in options.maps:
        t2 = time.perf_counter()
        maps = render_sixway(ctx, cloud, options.model, plan.layout, plan.atlas,
                             route=options.maps_method, method=options.method,
                             supersample=options.supersample, progress=progress)
        timings[f"{cloud.name}.maps"] = time.perf_counter() - t2
    exposure = read_back.exposure or choose_exposure(image, colour, options.exposure)
    warn_clipping(cloud.path, exposure, log)
    # A new manifest, not an edit of the one the early jobs were handed.
    manifest = dict(manifest, cloudbake=dict(manifest["cloudbake"],
                                             exposure=exposure.manifest_entry()))
    return (with_exposure(replace(result, manifest=manifest, maps=maps), exposure), shaded,
            read_back.early)


def _measure(ctx, scene: Scene, plan: CloudPlan, shaded: ShadeResult, result: CloudResult,
             options: BakeOptions, timings: dict) -> dict:
    """With a depth map, the runtime's error with and without parallax (the report's
    `reconstruction`), measured while the cloud's files encode on the writer threads."""
    if result.depth is None:
        return {}
    t0 = time.perf_counter()
    measured = reconstruction_error(ctx, result.cloud, scene.lights, shaded.eye_lit,
                                    options.model, plan.layout, result.image, result.depth,
                                    result.manifest, spread=result.spread)
    timings[f"{result.cloud.name}.reconstruction"] = time.perf_counter() - t0
    return {"reconstruction": measured}


class _ReadBack:
    """frames.OnGpu for one cloud: once its atlas is read back, the EARLY_WRITERS' jobs are
    submitted, then (for its own atlas.png) the exposure is chosen and atlas.png's texels are
    made from the float atlas still on the GL, Paeth-filtered there (atlas/gl_pixels.py)."""

    def __init__(self, ctx, result: CloudResult, options: BakeOptions, writes: WriteQueue):
        self.ctx, self.options, self.writes, self.base = ctx, options, writes, result
        self.result: CloudResult | None = None
        self.early: list[Future] = []
        self.exposure: Exposure | None = None

    def submit(self, result: CloudResult) -> None:
        self.result = result
        self.early = [self.writes.submit(w, result, self.options) for w in EARLY_WRITERS]

    def __call__(self, texture, image, half) -> None:
        self.submit(replace(self.base, image=image, half=half))
        if "png" not in self.options.format or self.base.packed:
            return
        self.exposure = choose_exposure(image, self.base.colour, self.options.exposure)
        residuals = gl_png_pixels(self.ctx, texture, self.exposure.factor, self.options.alpha,
                                  paeth=True)
        self.result = replace(self.result, png_residuals=residuals)


def shade_stage(input_path: str, out_layer: str, options: BakeOptions, *,
                overwrite: bool = False, show_progress: bool = False) -> dict:
    """The light pass only: write per-particle colours as a USD layer over the input (which
    it sublayers, by its path relative to the layer)."""
    check_layer_path(out_layer)
    check_output_file(out_layer, overwrite=overwrite, inputs=[input_path])
    stages, started = StageLog(log), time.perf_counter()  # -v: each stage and its time
    scene = _read(input_path, options)
    stages["read"] = time.perf_counter() - started
    ctx = shared_context()
    lit, colours, opacities, clouds = {}, {}, {}, []
    bar = ProgressBar(len(scene.clouds), "light pass", show_progress)
    for cloud in scene.clouds:
        t0 = time.perf_counter()
        shaded, colours[cloud.path], opacities[cloud.path] = _shade(ctx, scene, cloud, options)
        stages[f"{cloud.name}.light_pass"] = time.perf_counter() - t0
        lit[cloud.path] = shaded.lit
        clouds.append({"name": cloud.name, "prim": cloud.path, "particles": len(cloud),
                       "round_trips": [int(r) for r in shaded.round_trips]})
        bar(1)
    bar.close()
    sublayer = relative_path(input_path, Path(out_layer).parent)
    t0 = time.perf_counter()
    with staged_file(out_layer, overwrite=overwrite, inputs=[input_path]) as staging:
        write_shade_layer(staging, scene, lit, colours, opacities, sublayer=sublayer)
    stages["write"] = time.perf_counter() - t0
    return {"output": str(out_layer), "input": {"file": Path(input_path).name},
            "method": options.method, "lights": light_records(scene.lights), "clouds": clouds,
            "skipped": [{"prim": p, "reason": why} for p, why in scene.skipped],
            "notes": list(scene.notes)}


def inspect_stage(input_path: str, options: BakeOptions) -> dict:
    """What the stage holds and what a bake would choose, and why; nothing is rendered (but,
    with --vram-budget and ktx2-astc, the few frames a bake probes to choose footprints).
    A bad cloud does not stop it: it is listed under `skipped` with the reason."""
    scene = _read(input_path, replace(options, skip_invalid=True))
    chosen = plan_budget(scene.clouds, [plan_cloud(cloud, options) for cloud in scene.clouds],
                         options, _footprint_probe(scene, options))
    packing = None
    if options.pack:  # the tiles a packed bake would use
        chosen, packing = plan_pack(scene.clouds, chosen, options)
    return inspect_report(input_path, scene, zip(scene.clouds, chosen, strict=True), packing,
                          options)
