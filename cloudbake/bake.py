"""Orchestration: stage → light pass → frames → atlas → files (spec/product.md).

Data flows one way. Every choice is made (and every input checked) before the output folder
is touched; the folder then appears whole or not at all.
"""

from __future__ import annotations

import hashlib
import logging
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from cloudbake import __version__
from cloudbake.atlas.exposure import choose_exposure, expose, warn_clipping
from cloudbake.atlas.images import downsample, write_exr, write_png, write_rgba8
from cloudbake.atlas.manifest import build_manifest, build_packed_manifest, write_manifest
from cloudbake.atlas.pack import PACKING_METHOD, Packing
from cloudbake.atlas.preview import compose_preview
from cloudbake.config import BakeOptions
from cloudbake.errors import CloudbakeError
from cloudbake.export.gltf import write_glb
from cloudbake.gl.context import (
    check_error,
    release_framebuffer,
    renderer_info,
    shared_context,
)
from cloudbake.output import (
    check_output_file,
    relative_path,
    staged_directory,
    staged_file,
    write_json,
)
from cloudbake.plan import CloudPlan, describe_plan, plan_cloud, plan_pack
from cloudbake.progress import ProgressBar, StageLog, no_progress
from cloudbake.scene import Cloud, Scene
from cloudbake.shading.colors import display_colors, display_opacity
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.shade import ShadeResult, shade
from cloudbake.usd.describe import describe
from cloudbake.usd.read import read_stage
from cloudbake.usd.write import check_layer_path, write_shade_layer
from cloudbake.views.camera import frame_up
from cloudbake.views.layouts import Layout

log = logging.getLogger("cloudbake")


def frame_ups(layout: Layout) -> np.ndarray:
    """(rows, cols, 3): each frame's up vector (world up projected onto its view plane)."""
    directions = layout.frame_directions()
    return np.apply_along_axis(frame_up, 2, directions)


def render_atlas(ctx, cloud: Cloud, scene: Scene, shaded: ShadeResult, plan: CloudPlan,
                 options: BakeOptions, progress=no_progress) -> np.ndarray:
    """Every frame straight into its tile of one float framebuffer; (H, W, 4), row 0 on top."""
    k = options.supersample
    atlas = plan.atlas.scaled(k)
    limit = int(ctx.info["GL_MAX_TEXTURE_SIZE"])
    if max(atlas.width, atlas.height) > limit:
        raise CloudbakeError(f"a {atlas.width}×{atlas.height} render is over this OpenGL's "
                             f"{limit} px texture limit; lower --supersample, --tile or --frames",
                             prim=cloud.path)
    colour = ctx.texture((atlas.width, atlas.height), 4, dtype="f4")
    fbo = ctx.framebuffer(color_attachments=[colour])
    eye = EyePass(ctx, cloud, scene.lights, shaded.lit, options.model)
    try:
        fbo.use()
        fbo.clear(0.0, 0.0, 0.0, 0.0)
        directions, ups = plan.layout.frame_directions(), frame_ups(plan.layout)
        for row, col in atlas.cells():
            eye.render(fbo, atlas.gl_viewport(row, col), directions[row, col], ups[row, col])
            progress(1)
        pixels = np.frombuffer(fbo.read(components=4, dtype="f4"), dtype=np.float32)
        check_error(ctx, f"rendering the frames of {cloud.path}")
    finally:
        eye.release()
        release_framebuffer(ctx, fbo, colour)
    image = np.flipud(pixels.reshape(atlas.height, atlas.width, 4))
    return downsample(image, k) if k > 1 else np.ascontiguousarray(image)


def input_digest(path: str) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _read(input_path: str, options: BakeOptions) -> Scene:
    scene = read_stage(input_path, list(options.prims) or None, options.time,
                       options.default_radius, skip_invalid=options.skip_invalid)
    for cloud in scene.clouds:  # the model's albedo applies where the stage authored none
        if "cloudbake:albedo" not in scene.primvars_used.get(cloud.path, []):
            cloud.albedo[:] = options.model.albedo
    for note in scene.notes:
        log.info("%s", note)
    for path, why in scene.skipped:
        log.info("skipped %s: %s", path, why)
    return scene


def _light_entries(scene: Scene) -> list[dict]:
    return [{"name": light.name, "path": light.path,
             "direction": [round(float(v), 9) for v in light.direction],
             "color": [round(float(v), 9) for v in light.color]} for light in scene.lights]


def _particle_colours(cloud: Cloud, shaded: ShadeResult, options: BakeOptions):
    colour = display_colors(cloud, shaded.lit, options.model)
    opacity = display_opacity(cloud, options.model)
    return colour, opacity


def bake_stage(input_path: str, out: str, options: BakeOptions, *, overwrite: bool = False,
               record_timings: bool = False, show_progress: bool = False) -> dict:
    """Read → shade → bake every cloud; write the outputs of spec/product.md into `out`."""
    started = time.perf_counter()
    timings: dict[str, float] = StageLog(log)
    scene = _read(input_path, options)
    plans = [plan_cloud(cloud, options) for cloud in scene.clouds]
    packing = None
    if options.pack:
        plans, packing = plan_pack(scene.clouds, plans, options)
    for cloud, plan in zip(scene.clouds, plans, strict=True):
        log.debug("%s", describe_plan(cloud, plan, options))
    timings["read_and_plan"] = time.perf_counter() - started
    ctx = shared_context()
    clouds_report = []
    lit, colours, opacities = {}, {}, {}
    bar = ProgressBar(sum(len(p.atlas.cells()) for p in plans), "baking", show_progress)
    try:
        with staged_directory(out, overwrite=overwrite, inputs=[input_path]) as staging:
            packed = None if packing is None else _PackedAtlas(packing)
            for cloud, plan in zip(scene.clouds, plans, strict=True):
                entry, shaded = _bake_cloud(ctx, scene, cloud, plan, options, staging, bar,
                                            timings, packed)
                clouds_report.append(entry)
                lit[cloud.path] = shaded.lit
                colours[cloud.path], opacities[cloud.path] = _particle_colours(
                    cloud, shaded, options)
            if packed is not None:
                packed.write(staging, options)
            write_shade_layer(staging / "particles.usda", scene, lit, colours, opacities)
            timings["total"] = time.perf_counter() - started
            report = _bake_report(input_path, scene, options, clouds_report, ctx)
            if packed is not None:
                report["packing"] = packed.report_entry(options)
            if record_timings:
                report["timings"] = {k: round(v, 4) for k, v in sorted(timings.items())}
            report["outputs"] = sorted(
                str(p.relative_to(staging)) for p in staging.rglob("*") if p.is_file()
            ) + ["report.json"]
            report["outputs"].sort()
            write_json(staging / "report.json", report)
    finally:
        bar.close()
    report = dict(report, output=str(out),
                  timings={k: round(v, 4) for k, v in sorted(timings.items())})
    return report


class _PackedAtlas:
    """--pack: each cloud's atlas, rendered as it would be alone, copied into its region of
    one image; the manifests are merged once every cloud is in."""

    def __init__(self, packing: Packing):
        self.packing = packing
        self.image = np.zeros((packing.height, packing.width, 4), dtype=np.float32)
        self.manifests: list[dict] = []
        self.regions: list[tuple[int, int, int, int]] = []
        self.exposures: list[float] = []

    def add(self, cloud: Cloud, image: np.ndarray, manifest: dict, exposure: float) -> dict:
        """Copy one cloud's atlas in; its region as a report entry."""
        x, y, w, h = self.packing.regions[cloud.path]
        self.image[y : y + h, x : x + w] = image
        self.manifests.append(manifest)
        self.regions.append((x, y, w, h))
        self.exposures.append(exposure)
        return {"x": x, "y": y, "w": w, "h": h}

    def write(self, staging: Path, options: BakeOptions) -> None:
        manifest = build_packed_manifest(self.manifests, self.regions,
                                         (self.packing.width, self.packing.height),
                                         PACKING_METHOD)
        display = self.image
        if any(f != 1.0 for f in self.exposures):  # each region at its own cloud's exposure
            display = self.image.copy()
            for (x, y, w, h), factor in zip(self.regions, self.exposures, strict=True):
                display[y : y + h, x : x + w] = expose(self.image[y : y + h, x : x + w], factor)
        _write_atlas(staging, self.image, manifest, options, display)

    def report_entry(self, options: BakeOptions) -> dict:
        return {"manifest": "atlas.json",
                "images": [f"atlas.{f}" for f in options.format],
                "atlas": {"w": self.packing.width, "h": self.packing.height},
                "clouds": len(self.manifests), "method": PACKING_METHOD}


def _write_atlas(folder: Path, image: np.ndarray, manifest: dict, options: BakeOptions,
                 display: np.ndarray) -> None:
    """atlas.json and the atlas images of one manifest into `folder`: the EXR the exact
    linear bake, the PNG `display` (the bake at its exposure)."""
    write_manifest(folder / "atlas.json", manifest)
    if "exr" in options.format:
        write_exr(folder / "atlas.exr", image)
    if "png" in options.format:
        write_png(folder / "atlas.png", display, alpha=options.alpha)


def _bake_cloud(ctx, scene: Scene, cloud: Cloud, plan: CloudPlan, options: BakeOptions,
                staging: Path, progress, timings: dict, packed: _PackedAtlas | None = None
                ) -> tuple[dict, ShadeResult]:
    t0 = time.perf_counter()
    shaded = shade(ctx, cloud, scene.lights, options.model, options.method)
    t1 = time.perf_counter()
    image = render_atlas(ctx, cloud, scene, shaded, plan, options, progress)
    t2 = time.perf_counter()
    folder = staging / cloud.name
    folder.mkdir()
    centre, radius = cloud.bounding_sphere()
    manifest = build_manifest(
        cloud_name=cloud.name, cloud_prim=cloud.path, centre=centre, radius=radius,
        layout=plan.layout, atlas=plan.atlas, tile=plan.tile, coverage=plan.coverage,
        angle_tolerance_deg=plan.angle_tolerance_deg, lights=scene.lights, model=options.model,
        alpha=options.alpha, formats=options.format, supersample=options.supersample,
        source_up_axis=scene.up_axis, source_meters_per_unit=scene.meters_per_unit,
    )
    colour, opacity = _particle_colours(cloud, shaded, options)
    exposure = choose_exposure(image, colour, options.exposure)
    warn_clipping(cloud.path, exposure, log)
    manifest["cloudbake"]["exposure"] = exposure.manifest_entry()
    display = expose(image, exposure.factor)
    region = None
    if packed is None:
        _write_atlas(folder, image, manifest, options, display)
    else:
        region = packed.add(cloud, image, manifest, exposure.factor)
    clipped = write_glb(folder / "particles.glb", cloud.positions,
                        np.concatenate([colour * exposure.factor, opacity[:, None]], axis=1),
                        cloud.radii, name=cloud.name)
    write_rgba8(folder / "preview.png", compose_preview(display, manifest))
    timings[f"{cloud.name}.light_pass"] = t1 - t0
    timings[f"{cloud.name}.frames"] = t2 - t1
    timings[f"{cloud.name}.files"] = time.perf_counter() - t2
    entry = {
        "name": cloud.name, "prim": cloud.path, "particles": len(cloud),
        "bounds": {"centre": [round(float(v), 6) for v in centre], "radius": round(radius, 6),
                   "units": "m"},
        "layout": plan.layout.name, "cols": plan.layout.cols, "rows": plan.layout.rows,
        "tile": plan.tile.cell, "content": plan.tile.content, "gutter": plan.tile.gutter,
        "atlas": {"w": plan.atlas.width, "h": plan.atlas.height},
        "angle_tolerance_deg": round(plan.angle_tolerance_deg, 6),
        "angular_coverage_deg": round(plan.coverage.nearest_deg, 6),
        "zoom_error": round(plan.tile.zoom_error, 6), "clamped": plan.tile.clamped,
        "light_pass": {"method": options.method,
                       "round_trips": [int(r) for r in shaded.round_trips]},
        "glb_clipped_components": int(clipped),
        "exposure": {"factor": exposure.factor, "rule": exposure.rule,
                     "clipped_share": round(exposure.clipped_texels, 6)},
    }
    if region is not None:
        entry["region"] = region
    return entry, shaded


def _bake_report(input_path: str, scene: Scene, options: BakeOptions, clouds: list[dict],
                 ctx) -> dict:
    return {
        "cloudbake": {"version": __version__},
        "input": {"file": Path(input_path).name, "sha256": input_digest(input_path),
                  "up_axis": scene.up_axis, "meters_per_unit": scene.meters_per_unit,
                  "time": scene.time},
        "renderer": renderer_info(ctx),
        "settings": options.settings(),
        "lights": _light_entries(scene),
        "default_light": scene.default_light,
        "clouds": clouds,
        "skipped": [{"prim": p, "reason": why} for p, why in scene.skipped],
        "notes": list(scene.notes),
    }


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
        shaded = shade(ctx, cloud, scene.lights, options.model, options.method)
        stages[f"{cloud.name}.light_pass"] = time.perf_counter() - t0
        lit[cloud.path] = shaded.lit
        colours[cloud.path], opacities[cloud.path] = _particle_colours(cloud, shaded, options)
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
            "method": options.method, "lights": _light_entries(scene), "clouds": clouds,
            "skipped": [{"prim": p, "reason": why} for p, why in scene.skipped],
            "notes": list(scene.notes)}


def inspect_stage(input_path: str, options: BakeOptions) -> dict:
    """What the stage holds and what a bake would choose, and why; nothing is rendered.
    A bad cloud does not stop it: it is listed under `skipped` with the reason."""
    scene = _read(input_path, replace(options, skip_invalid=True))
    chosen = [plan_cloud(cloud, options) for cloud in scene.clouds]
    packing = None
    if options.pack:  # the tiles a packed bake would use
        chosen, packing = plan_pack(scene.clouds, chosen, options)
    plans = []
    for cloud, plan in zip(scene.clouds, chosen, strict=True):
        centre, radius = cloud.bounding_sphere()
        plans.append({
            "cloud": cloud.name,
            "bounds": {"centre": [float(v) for v in centre], "radius": radius, "units": "m"},
            "layout": plan.layout.name, "convention": plan.layout.convention,
            "cols": plan.layout.cols, "rows": plan.layout.rows,
            "angle_tolerance_deg": plan.angle_tolerance_deg,
            "angular_coverage_deg": plan.coverage.nearest_deg,
            "blend_coverage_deg": plan.coverage.blend_deg,
            "frames_reason": plan.frames_reason,
            "tile": plan.tile.cell, "content": plan.tile.content, "gutter": plan.tile.gutter,
            "required_texels": plan.tile.required_texels, "near_distance": plan.tile.near_distance,
            "zoom_error": plan.tile.zoom_error, "clamped": plan.tile.clamped,
            "tile_reason": plan.tile_reason,
            "atlas": {"w": plan.atlas.width, "h": plan.atlas.height},
            "mip_levels": plan.atlas.mip_levels,
        })
        if packing is not None:
            plans[-1]["region"] = dict(zip("xywh", packing.regions[cloud.path], strict=True))
    report = {"input": {"file": str(input_path)}, "stage": describe(scene), "plans": plans}
    if packing is not None:
        report["packing"] = {"atlas": {"w": packing.width, "h": packing.height},
                             "method": PACKING_METHOD}
    return report


#: Extra lights for `generate --lights N` beyond the generator's sun: (direction it travels,
#: colour) — a warm low evening sun from the west, then a cool sky fill from the north.
EXTRA_LIGHTS = (
    ((0.93, -0.30, 0.20), (1.0, 0.62, 0.35)),
    ((0.10, -0.60, 0.79), (0.35, 0.45, 0.65)),
)


def generate_stage(kind: str, out: str, *, seed: int = 0, particles: int = 2000,
                   lights: int = 1, up_axis: str = "Y", meters_per_unit: float = 1.0,
                   overwrite: bool = False, show_progress: bool = False) -> dict:
    """A procedural cloud stage (cloudbake.generate) written as UsdGeom.Points."""
    from cloudbake.generate import generate
    from cloudbake.scene import Light
    from cloudbake.usd.write import write_points_stage

    check_layer_path(out)
    check_output_file(out, overwrite=overwrite)
    bar = ProgressBar(2, "generating", show_progress)  # millions of particles take seconds
    clouds, base = generate(kind, seed, particles)
    bar(1)
    chosen = list(base[:lights])
    for i in range(max(0, lights - len(chosen))):
        direction, colour = EXTRA_LIGHTS[i % len(EXTRA_LIGHTS)]
        d = np.asarray(direction) / np.linalg.norm(direction)
        chosen.append(Light(name=f"light_{i + 2}", path=f"/World/light_{i + 2}",
                            direction=d, color=np.asarray(colour, dtype=np.float64)))
    with staged_file(out, overwrite=overwrite) as staging:
        write_points_stage(staging, clouds, chosen, up_axis, meters_per_unit)
    bar(1)
    bar.close()
    return {"output": str(out), "kind": kind, "seed": seed, "clouds": len(clouds),
            "particles": int(sum(len(c) for c in clouds)), "lights": len(chosen)}
