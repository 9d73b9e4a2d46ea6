"""The speed–accuracy sweep (README, "Speed and accuracy").

Every setting of a knob that trades speed for accuracy is timed and judged against a reference
that does not use the method it judges:

- light pass (light-buffer size L; exact, readback, slices with K): I_k against the float64
  sequential recurrence (reference/light_pass.py) at L = plan.oracle_light_buffer; the
  difference from the recurrence at the setting's own L is recorded too (the method's error alone);
- bake (frame count N, tile size, supersampling): the impostor atlas/runtime.reconstruct
  rebuilds at seeded random view directions against a direct eye-pass render at that direction,
  both shown at plan.display px, and at seeded frame directions (one frame shown: what tile
  size and supersampling cost alone); its alpha against the numpy transmittance through the
  particle kernels (reference/transmittance.alpha_image), which also checks the direct render;
- radiance: the eye pass of the path-traced reference cloud, for every light-pass setting,
  against the cached Mitsuba renders of its voxelised density (benchmarks/render_references.py).

Times vary from run to run; errors do not (seeded directions, deterministic renders).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import moderngl
import numpy as np

from cloudbake.atlas.images import downsample
from cloudbake.atlas.preview import resample_linear
from cloudbake.atlas.runtime import reconstruct
from cloudbake.bench.errors import radiance_errors, relative_rms
from cloudbake.bench.parallax import format_parallax_table, parallax_notes, parallax_rows
from cloudbake.bench.sweep import (
    FULL,
    RADIANCE_NOTE,
    LightSetting,
    SweepPlan,
    SweepResult,
    best_of,
    frame_sample,
    light_base,
    sweep_row,
    view_directions,
)
from cloudbake.config import BakeOptions
from cloudbake.generate import generate
from cloudbake.gl.context import shared_context
from cloudbake.gl.target import FloatTarget
from cloudbake.plan import plan_cloud
from cloudbake.records import cloud_manifest
from cloudbake.reference.light_pass import light_pass_oracle
from cloudbake.reference.transmittance import alpha_image
from cloudbake.scene import Cloud, Light, Scene
from cloudbake.shading.colors import lit_colors
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.frames import render_atlas
from cloudbake.shading.light.dispatch import light_pass
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.views.camera import frame_up

#: Sub-samples per axis of the direct renders and alpha oracle that judge a bake (box filter).
REFERENCE_SUPERSAMPLE = 4
#: Frame directions (seeded) at which a bake's frames alone are judged.
FRAME_SAMPLES = 8
#: The path tracer's film is a box filter over each pixel: the eye pass is box-filtered alike.
RADIANCE_SUPERSAMPLE = 4


def direct_frame(ctx: moderngl.Context, eye: EyePass, direction: np.ndarray, size: int,
                 supersample: int = 1) -> np.ndarray:
    """(size, size, 4) float32 premultiplied RGBA of one eye-pass frame, row 0 at the top."""
    side = size * supersample
    with FloatTarget(ctx, side) as target:
        target.clear()
        eye.render(target, (0, 0, side, side), direction, frame_up(direction))
        image = target.read()
    return downsample(image, supersample) if supersample > 1 else image


def alpha_oracle(cloud: Cloud, params: ModelParams, direction: np.ndarray, size: int,
                 supersample: int = 1) -> np.ndarray:
    """(size, size) the transmittance oracle's alpha, box-filtered over s × s sub-pixels."""
    fine = alpha_image(cloud, params, direction, frame_up(direction), size * supersample)
    s = supersample
    return fine.reshape(size, s, size, s).mean(axis=(1, 3)) if s > 1 else fine


def _light_values(ctx, cloud: Cloud, lights: list[Light], setting: LightSetting,
                  repeats: int, params: ModelParams | None = None) -> tuple[np.ndarray, float]:
    """((n_lights, n) I_k of every light, best seconds for all the lights' passes)."""
    params = params or ModelParams(light_buffer=setting.light_buffer)

    def run() -> np.ndarray:
        return np.stack([light_pass(ctx, cloud, light, params, setting.method,
                                    slices=setting.slices or 1).transmittance
                         for light in lights])
    values, seconds = best_of(repeats, run)
    return values, seconds


def light_rows(ctx, cloud: Cloud, lights: list[Light], plan: SweepPlan) -> list[dict]:
    """One row per light-pass setting: seconds and I_k error against the oracle recurrence."""
    reference = np.stack([light_pass_oracle(cloud, light,
                                               ModelParams(light_buffer=plan.oracle_light_buffer))
                          for light in lights])
    same_l: dict[int, np.ndarray] = {}
    rows = []
    for knob, setting in plan.light:
        values, seconds = _light_values(ctx, cloud, lights, setting, plan.repeats)
        size = setting.light_buffer
        if size not in same_l:
            same_l[size] = np.stack([light_pass_oracle(cloud, light,
                                                          ModelParams(light_buffer=size))
                                     for light in lights])
        exact = same_l[size]
        rows.append(sweep_row(
            "light pass", knob, setting.label, f"light pass ({len(cloud)} particles)", seconds,
            method=setting.method, light_buffer=size, slices=setting.slices,
            light_rel_rms=relative_rms(values, reference),
            light_max_rel_same_L=float(np.max(np.abs(values - exact) / exact))))
    return rows


@dataclass
class _Judge:
    """What judges every bake: view directions, direct renders (cached) and oracle alphas."""

    ctx: moderngl.Context
    eye: EyePass
    display: int
    directions: np.ndarray
    alpha: list[np.ndarray]
    _direct: dict = field(default_factory=dict)

    def keep(self, direction: np.ndarray, image: np.ndarray) -> None:
        """Remember a direct render made elsewhere (same direction, size, supersampling)."""
        self._direct.setdefault(tuple(np.round(direction, 12)), image)

    def direct(self, direction: np.ndarray) -> np.ndarray:
        """The direct eye-pass render at `direction`, ss REFERENCE_SUPERSAMPLE, display px."""
        key = tuple(np.round(direction, 12))
        if key not in self._direct:
            self._direct[key] = direct_frame(self.ctx, self.eye, direction, self.display,
                                             REFERENCE_SUPERSAMPLE)
        return self._direct[key]


def _judge(ctx, cloud: Cloud, eye: EyePass, params: ModelParams, plan: SweepPlan) -> _Judge:
    directions = view_directions(plan.views, plan.seed + 1)
    alpha = [alpha_oracle(cloud, params, d, plan.display, REFERENCE_SUPERSAMPLE)
             for d in directions]
    return _Judge(ctx, eye, plan.display, directions, alpha)


def eye_rows(ctx, cloud: Cloud, eye: EyePass, params: ModelParams, judge: _Judge,
             plan: SweepPlan) -> list[dict]:
    """The direct eye pass's alpha against the transmittance oracle, plain and supersampled."""
    rows = []
    for s in (1, REFERENCE_SUPERSAMPLE):
        deltas, seconds = [], []
        for i, d in enumerate(judge.directions):
            image, took = best_of(plan.repeats, lambda d=d, s=s: direct_frame(
                ctx, eye, d, plan.display, s))
            if s == REFERENCE_SUPERSAMPLE:
                judge.keep(d, image)
            oracle = judge.alpha[i] if s == REFERENCE_SUPERSAMPLE else \
                alpha_oracle(cloud, params, d, plan.display)
            deltas.append(np.abs(image[..., 3] - oracle))
            seconds.append(took)
        delta = np.stack(deltas)
        label = f"direct {plan.display}px" + (f" ss{s}" if s > 1 else "")
        rows.append(sweep_row("eye pass", "supersample", label, "one direct frame",
                              min(seconds), supersample=s, alpha_mean_abs=float(delta.mean()),
                              alpha_max_abs=float(delta.max())))
    return rows


def bake_rows(ctx, cloud: Cloud, lights: list[Light], plan: SweepPlan,
              judge: _Judge, shaded) -> list[dict]:
    """One row per bake setting: frame-rendering seconds, reconstruction and alpha errors."""
    scene = Scene(source="sweep", clouds=[cloud], lights=lights)
    rows = []
    for index, (knob, setting) in enumerate(plan.bake):
        options = BakeOptions(frames=setting.frames, tile=setting.tile,
                              supersample=setting.supersample)
        cloud_plan = plan_cloud(cloud, options)
        if index == 0:  # untimed: the first bake of a run measured slower than its repeats
            render_atlas(ctx, cloud, scene.lights, shaded.lit, options.model,
                         cloud_plan.layout, cloud_plan.atlas, options.supersample)
        atlas, seconds = best_of(plan.repeats, lambda o=options, p=cloud_plan: render_atlas(
            ctx, cloud, scene.lights, shaded.lit, o.model, p.layout, p.atlas, o.supersample))
        manifest = cloud_manifest(cloud, cloud_plan, scene, options)
        shown = [resample_linear(reconstruct(atlas, manifest, d), plan.display)
                 for d in judge.directions]
        alpha = np.stack([np.abs(s[..., 3] - a) for s, a in zip(shown, judge.alpha,
                                                                  strict=True)])
        # At frame directions the runtime shows one frame: tile and supersampling alone.
        frames = frame_sample(cloud_plan.layout.frame_directions(), FRAME_SAMPLES,
                              plan.seed + 2)
        at_frames = [resample_linear(reconstruct(atlas, manifest, d), plan.display)
                     for d in frames]
        rows.append(sweep_row(
            "bake", knob, setting.label,
            f"render_atlas ({setting.frames}×{setting.frames} frames)", seconds,
            method="exact", frames=setting.frames, tile=setting.tile,
            supersample=setting.supersample,
            recon_rel_rms=relative_rms(np.stack(shown),
                                       np.stack([judge.direct(d) for d in judge.directions])),
            frame_rel_rms=relative_rms(np.stack(at_frames),
                                       np.stack([judge.direct(d) for d in frames])),
            alpha_mean_abs=float(alpha.mean()), alpha_max_abs=float(alpha.max()),
            alpha_rel_rms=relative_rms(np.stack(shown)[..., 3], np.stack(judge.alpha))))
    return rows


def _radiance(ctx, references, cloud: Cloud, lights: list[Light], setting: LightSetting,
              params: ModelParams, repeats: int) -> dict:
    """The eye pass of the reference cloud under one setting, judged by the path tracer."""
    # As a bake does (bake._read): the model's albedo where the cloud authored none.
    cloud = replace(cloud, albedo=np.full(len(cloud), params.albedo))
    values, seconds = _light_values(ctx, cloud, lights, setting, repeats, params)
    eye = EyePass(ctx, cloud, lights, lit_colors(cloud, lights, values, params), params)
    try:
        images = [direct_frame(ctx, eye, r.direction, r.image.shape[0], RADIANCE_SUPERSAMPLE)
                  for r in references]
    finally:
        eye.release()
    alpha = np.stack([np.abs(i[..., 3] - r.image[..., 3])
                      for i, r in zip(images, references, strict=True)])
    return dict(radiance_seconds=seconds,
                **radiance_errors(images, [r.image for r in references]),
                pt_alpha_mean_abs=float(alpha.mean()), pt_alpha_max_abs=float(alpha.max()))


def radiance_measurements(ctx, plan: SweepPlan, cache_dir: str | Path | None
                          ) -> tuple[dict[str, dict], list[dict], str | None]:
    """(errors against the path tracer per light setting label, model rows, why not measured)."""
    from cloudbake.reference import cache as refs

    references, why = refs.cached_references(cache_dir or refs.DEFAULT_CACHE)
    if why:
        return {}, [], why
    cloud, lights, _ = refs.reference_inputs()
    by_label = {setting.label: _radiance(ctx, references, cloud, lights, setting,
                                         ModelParams(light_buffer=setting.light_buffer),
                                         plan.repeats)
                for _, setting in plan.light}
    base = light_base(plan)
    models = []
    for name, params in plan.models:
        params = replace(params, light_buffer=base.light_buffer)
        values = _radiance(ctx, references, cloud, lights, base, params, plan.repeats)
        models.append(sweep_row("model", "model option", name,
                                f"light pass ({len(cloud)} particles)",
                                values["radiance_seconds"], method=base.method,
                                light_buffer=base.light_buffer, **values))
    return by_label, models, None


def _ratios(rows: list[dict], plan: SweepPlan) -> None:
    """time_ratio: seconds over the stage's base setting's, both timed in this run.

    Light passes: over light_base's; model options (timed on the reference cloud): over
    light_base's time on that cloud; other stages: over their first setting's.
    """
    base_label = light_base(plan).label
    light = next(r for r in rows if r["stage"] == "light pass" and r["setting"] == base_label)
    base: dict[str, float | None] = {"light pass": light["seconds"],
                                     "model": light["radiance_seconds"]}
    for row in rows:
        base.setdefault(row["stage"], row["seconds"])
        row["time_ratio"] = row["seconds"] / base[row["stage"]] if base[row["stage"]] else None


def accuracy_sweep(plan: SweepPlan = FULL, *, cache_dir: str | Path | None = None,
                   ctx: moderngl.Context | None = None) -> SweepResult:
    """Run the sweep: one row per setting (COLUMNS), and notes on the references used."""
    ctx = ctx or shared_context()
    clouds, lights = generate("cumulus", plan.seed, plan.particles)
    cloud = clouds[0]
    params = ModelParams()
    for method in ("exact", "slices", "readback"):  # compile the shaders outside the timings
        light_pass(ctx, cloud, lights[0], params, method, slices=2)
    rows = light_rows(ctx, cloud, lights, plan)
    shaded = shade(ctx, cloud, lights, params)
    eye = EyePass(ctx, cloud, lights, shaded.lit, params)
    try:
        judge = _judge(ctx, cloud, eye, params, plan)
        rows += eye_rows(ctx, cloud, eye, params, judge, plan)
        rows += bake_rows(ctx, cloud, lights, plan, judge, shaded)
        rows += parallax_rows(ctx, cloud, lights, plan, judge, shaded)
    finally:
        eye.release()
    notes = [
        f"light: I_k vs the float64 sequential recurrence (reference/light_pass.py) at "
        f"L = {plan.oracle_light_buffer}; cumulus seed {plan.seed}, {len(cloud)} particles",
        f"reconstruction: atlas/runtime.reconstruct at {plan.views} seeded random views (and "
        f"at {FRAME_SAMPLES} seeded frame directions) vs a direct eye-pass render "
        f"(ss{REFERENCE_SUPERSAMPLE}), both at {plan.display} px; x: seconds of render_atlas",
        f"alpha: vs the numpy transmittance through the kernels (reference/transmittance.py), "
        f"ss{REFERENCE_SUPERSAMPLE} box filter", *parallax_notes(rows),
    ]
    if plan.radiance:
        radiance, models, why = radiance_measurements(ctx, plan, cache_dir)
        for row in rows:
            row.update(radiance.get(row["setting"], {}) if row["stage"] == "light pass" else {})
        rows += models
        notes.append(f"radiance not measured: {why}" if why else RADIANCE_NOTE)
    else:
        notes.append("radiance not measured: switched off in this sweep plan")
    _ratios(rows, plan)
    return SweepResult(rows, notes, plan)


def format_accuracy_table(result: SweepResult) -> str:
    """The rows as a fixed-width table, then the notes.

    light: vs the oracle at the finest L; recon / frame: impostor vs direct render at random
    views / at frame directions; α: vs the transmittance oracle; radiance: vs the path
    tracer, after one exposure ("as is": without).
    """
    def num(value, spec: str) -> str:
        return "—" if value is None else format(value, spec)

    lines = [f"{'stage':<11} {'setting':<24} {'seconds':>8} {'×base':>6} {'light':>9} "
             f"{'recon':>9} {'frame':>9} {'α mean':>9} {'α max':>9} {'radiance':>9} "
             f"{'rad. as is':>10}"]
    for r in result.rows:
        lines.append(
            f"{r['stage']:<11} {r['setting']:<24} {r['seconds']:>8.3f} "
            f"{num(r['time_ratio'], '.2f'):>6} {num(r['light_rel_rms'], '.2e'):>9} "
            f"{num(r['recon_rel_rms'], '.2e'):>9} {num(r['frame_rel_rms'], '.2e'):>9} "
            f"{num(r['alpha_mean_abs'], '.2e'):>9} "
            f"{num(r['alpha_max_abs'], '.2e'):>9} {num(r['radiance_rel_rms_scaled'], '.3f'):>9} "
            f"{num(r['radiance_rel_rms'], '.3f'):>10}")
    lines += format_parallax_table(result.rows)
    return "\n".join(lines + [f"note: {n}" for n in result.notes])
