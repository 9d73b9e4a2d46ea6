"""The JSON records of a bake: each cloud's manifest and report entry, the report, the plans.

One serialiser, one rounding policy (atlas.manifest.rounded): floats at FLOAT_DIGITS places,
except the lights' inputs, echoed in report.json at LIGHT_DIGITS places.
"""

from __future__ import annotations

from pathlib import Path

from cloudbake import __version__
from cloudbake.atlas.depth import depth_section, spread_section
from cloudbake.atlas.gpu import texture_section
from cloudbake.atlas.manifest import build_manifest, rounded
from cloudbake.atlas.pack import PACKING_METHOD, Packing
from cloudbake.atlas.sixway import MAPS, sixway_section
from cloudbake.config import BakeOptions
from cloudbake.expected_error import expected_reconstruction
from cloudbake.gl.context import renderer_info
from cloudbake.plan import CloudPlan
from cloudbake.scene import Cloud, Light, Scene
from cloudbake.usd.describe import describe
from cloudbake.views.budget import BUDGET_RULE, budget_format, cloud_vram

#: Decimal places of the lights' directions and colours in report.json (as the user gave them).
LIGHT_DIGITS = 9


def cloud_manifest(cloud: Cloud, plan: CloudPlan, scene: Scene, options: BakeOptions) -> dict:
    """The manifest (atlas.json) of one cloud baked with `plan` from `scene`."""
    centre, radius = cloud.bounding_sphere()
    manifest = build_manifest(
        cloud_name=cloud.name, cloud_prim=cloud.path, centre=centre, radius=radius,
        layout=plan.layout, atlas=plan.atlas, tile=plan.tile, coverage=plan.coverage,
        angle_tolerance_deg=plan.angle_tolerance_deg, lights=scene.lights, model=options.model,
        alpha=options.alpha, formats=options.format, supersample=options.supersample,
        source_up_axis=scene.up_axis, source_meters_per_unit=scene.meters_per_unit,
    )
    maps = {}
    if "six-way" in options.maps:
        maps.update(sixway_section(options.format, options.alpha, options.maps_method))
    if "depth" in options.maps:
        maps.update(depth_section(options.format))
    if "spread" in options.maps:
        maps.update(spread_section(options.format))
    if maps:
        manifest["cloudbake"]["maps"] = maps
    if options.texture:
        manifest["cloudbake"]["textures"] = texture_section(plan.atlas, options.texture,
                                                            options.maps, plan.texture_blocks)
    return manifest


def light_records(lights: list[Light]) -> list[dict]:
    return [{"name": light.name, "path": light.path,
             "direction": [rounded(v, LIGHT_DIGITS) for v in light.direction],
             "color": [rounded(v, LIGHT_DIGITS) for v in light.color]} for light in lights]


def cloud_entry(cloud: Cloud, plan: CloudPlan, options: BakeOptions,
                round_trips, facts: dict) -> dict:
    """One cloud's entry of report.json; `facts`: what its writers reported (e.g. clipping)."""
    centre, radius = cloud.bounding_sphere()
    return {
        "name": cloud.name, "prim": cloud.path, "particles": len(cloud),
        "bounds": {"centre": [rounded(v) for v in centre], "radius": rounded(radius),
                   "units": "m"},
        "layout": plan.layout.name, "cols": plan.layout.cols, "rows": plan.layout.rows,
        "tile": plan.tile.cell, "content": plan.tile.content, "gutter": plan.tile.gutter,
        "atlas": {"w": plan.atlas.width, "h": plan.atlas.height},
        "angle_tolerance_deg": rounded(plan.angle_tolerance_deg),
        "angular_coverage_deg": rounded(plan.coverage.nearest_deg),
        "zoom_error": rounded(plan.tile.zoom_error), "clamped": plan.tile.clamped,
        "light_pass": {"method": options.method, "round_trips": [int(r) for r in round_trips]},
        "vram": plan_vram(plan, options),
        **footprint_record(plan),
        **facts,
    }


def footprint_record(plan: CloudPlan) -> dict:
    """--vram-budget with ktx2-astc: the footprint chosen and the probe that chose it."""
    if not plan.texture_blocks:
        return {}
    from cloudbake.textures.choose import FOOTPRINT_RULE, PROBE_FRAMES, QUALITY_FLOOR_DB
    from cloudbake.textures.formats import astc_label

    return {"footprints": {name: {
        "block": astc_label(block), "floor_db": QUALITY_FLOOR_DB, "probe_frames": PROBE_FRAMES,
        "probe_psnr_db": {astc_label(b): db for b, db in plan.texture_quality.items()},
        "rule": FOOTPRINT_RULE} for name, block in plan.texture_blocks.items()}}


def plan_vram(plan: CloudPlan, options: BakeOptions) -> dict[str, int]:
    """GPU bytes of one cloud's images (atlas and maps, the depth map included) in every
    format the bake writes."""
    images = 1 + len(MAPS) * ("six-way" in options.maps)
    return cloud_vram(plan.atlas.cols, plan.atlas.rows, plan.atlas.cell, images,
                      [*options.format, *options.texture], depth="depth" in options.maps,
                      spread="spread" in options.maps, blocks=plan.texture_blocks)


def vram_record(clouds: list[dict], options: BakeOptions) -> dict:
    """report.json's `vram`: the bake's GPU bytes per format, and the budget it was planned to."""
    totals: dict[str, int] = {}
    for entry in clouds:
        for name, size in entry["vram"].items():
            totals[name] = totals.get(name, 0) + size
    record: dict = {"bytes": totals}
    if options.vram_budget is not None:
        errors = [entry["zoom_error"] for entry in clouds]
        rule = BUDGET_RULE
        if any("footprints" in entry for entry in clouds):
            from cloudbake.textures.choose import FOOTPRINT_RULE

            rule = f"{BUDGET_RULE}; {FOOTPRINT_RULE}"
        record.update(budget_mib=options.vram_budget,
                      budget_format=budget_format(options.format, options.texture),
                      largest_zoom_error=max(errors, default=0.0), rule=rule)
    return record


def bake_report(input_path: str, digest: str, scene: Scene, options: BakeOptions,
                clouds: list[dict], ctx) -> dict:
    """report.json without its outputs, packing and timings (the bake adds those)."""
    return {
        "cloudbake": {"version": __version__},
        "input": {"file": Path(input_path).name, "sha256": digest, "up_axis": scene.up_axis,
                  "meters_per_unit": scene.meters_per_unit, "time": scene.time},
        "renderer": renderer_info(ctx),
        "settings": options.settings(),
        "lights": light_records(scene.lights),
        "default_light": scene.default_light,
        "clouds": clouds,
        "vram": vram_record(clouds, options),
        "skipped": [{"prim": p, "reason": why} for p, why in scene.skipped],
        "notes": list(scene.notes),
    }


#: Decimal places of wall-clock seconds (--timings).
TIMING_DIGITS = 4


def timing_record(timings: dict[str, float]) -> dict[str, float]:
    return {k: rounded(v, TIMING_DIGITS) for k, v in sorted(timings.items())}


def plan_record(cloud: Cloud, plan: CloudPlan, options: BakeOptions | None = None) -> dict:
    """What `inspect` says of one cloud's plan (unrounded: nothing is written)."""
    centre, radius = cloud.bounding_sphere()
    return {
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
        # Measured on reference clouds, not this one: inspect renders nothing.
        "expected_reconstruction": expected_reconstruction(
            plan.layout.name, plan.layout.convention, plan.layout.cols, plan.layout.rows,
            plan.tile.cell),
        **({} if options is None else {"vram": plan_vram(plan, options)}),
        **footprint_record(plan),
    }


def inspect_report(input_path: str, scene: Scene, clouds_plans, packing: Packing | None,
                   options: BakeOptions | None = None) -> dict:
    plans = []
    for cloud, plan in clouds_plans:
        plans.append(plan_record(cloud, plan, options))
        if packing is not None:
            plans[-1]["region"] = dict(zip("xywh", packing.regions[cloud.path], strict=True))
    report = {"input": {"file": str(input_path)}, "stage": describe(scene), "plans": plans}
    if options is not None:
        report["vram"] = vram_record(plans, options)
    if packing is not None:
        report["packing"] = {"atlas": {"w": packing.width, "h": packing.height},
                             "method": PACKING_METHOD}
    return report


def packing_record(packing: Packing, clouds: int, options: BakeOptions) -> dict:
    return {"manifest": "atlas.json", "images": [f"atlas.{f}" for f in options.format],
            "atlas": {"w": packing.width, "h": packing.height}, "clouds": clouds,
            "method": PACKING_METHOD}
