"""Light-pass benchmark: the exact method against the readback baseline (README, "Benchmarks").

Both methods run in one process on the same cloud, the project generator's cumulus under its
sun (as the bake benchmark uses); their I_k are compared, and the table reports the largest
relative difference next to the times (over LIGHT_PASS_RTOL, the benchmark fails).
"""

from __future__ import annotations

import time

import moderngl
import numpy as np

from cloudbake.errors import CloudbakeError
from cloudbake.generate import generate
from cloudbake.gl.context import renderer_info, shared_context
from cloudbake.scene import Cloud, Light
from cloudbake.shading.light.dispatch import light_pass
from cloudbake.shading.model import ModelParams
from cloudbake.tolerances import LIGHT_PASS_RTOL

#: Steps of light_exact.comp.glsl a profile may leave out, each by defining SKIP_<name> (its
#: I_k are then wrong: for timing the stages only).
STAGES = ("PATCH", "SPLAT", "COLUMNS")


def bench_scene(count: int, seed: int) -> tuple[Cloud, Light]:
    """The generator's cumulus of `count` particles and its sun (cloudbake.generate)."""
    clouds, lights = generate("cumulus", seed, count)
    return clouds[0], lights[0]


def _timed(ctx: moderngl.Context, scene: tuple[Cloud, Light], params: ModelParams, method: str):
    start = time.perf_counter()
    result = light_pass(ctx, *scene, params, method)
    return result, time.perf_counter() - start


def bench_light_pass(
    counts: tuple[int, ...] = (1000, 10000, 100000),
    params: ModelParams = ModelParams(),  # noqa: B008 - frozen dataclass, never mutated
    seed: int = 0,
    ctx: moderngl.Context | None = None,
) -> list[dict]:
    """One row per particle count: round trips, seconds and speed-up of exact vs readback."""
    ctx = ctx or shared_context()
    _timed(ctx, bench_scene(64, seed), params, "exact")  # compile the shaders outside the timing
    _timed(ctx, bench_scene(64, seed), params, "readback")
    rows = []
    for count in counts:
        scene = bench_scene(count, seed)
        exact, exact_s = _timed(ctx, scene, params, "exact")
        readback, readback_s = _timed(ctx, scene, params, "readback")
        difference = np.abs(exact.transmittance - readback.transmittance)
        worst = float(np.max(difference / readback.transmittance))
        if not worst <= LIGHT_PASS_RTOL:  # the comparison is one of speed only if they agree
            raise CloudbakeError(f"exact and readback disagree at {count} particles: largest "
                                 f"relative difference {worst:.3g} > {LIGHT_PASS_RTOL}")
        rows.append(
            {
                "particles": count,
                "light_buffer": params.light_buffer,
                "readback_round_trips": readback.round_trips,
                "exact_round_trips": exact.round_trips,
                "exact_sequential_steps": exact.levels,
                "readback_s": readback_s,
                "exact_s": exact_s,
                "speedup": readback_s / exact_s,
                "max_rel_difference": worst,
                "renderer": renderer_info(ctx)["renderer"],
            }
        )
    return rows


def format_table(rows: list[dict]) -> str:
    """The rows as a fixed-width text table."""
    head = (
        f"{'particles':>10} {'L':>5} {'readback trips':>14} {'exact trips':>11} "
        f"{'readback s':>11} {'exact s':>9} {'speed-up':>9} {'max rel diff':>12}"
    )
    lines = [head]
    for r in rows:
        lines.append(
            f"{r['particles']:>10} {r['light_buffer']:>5} {r['readback_round_trips']:>14} "
            f"{r['exact_round_trips']:>11} {r['readback_s']:>11.3f} {r['exact_s']:>9.3f} "
            f"{r['speedup']:>8.1f}× {r['max_rel_difference']:>12.2e}"
        )
    return "\n".join(lines)


def _mean_area(rectangles: np.ndarray) -> float:
    r = rectangles.astype(np.int64)
    return float(np.mean((r[:, 1] - r[:, 0]) * (r[:, 3] - r[:, 2])))


def _best_cpu_seconds(repeats: int, run, *args, **kwargs) -> float:
    # CPU seconds of this process: llvmpipe's threads run in it, and other processes' load on a
    # shared machine inflates them far less than wall time.
    best = float("inf")
    for _ in range(repeats):
        start = time.process_time()
        run(*args, **kwargs)
        best = min(best, time.process_time() - start)
    return best


def profile_exact_light_pass(
    counts: tuple[int, ...] = (10000, 100000),
    params: ModelParams = ModelParams(),  # noqa: B008 - frozen dataclass, never mutated
    seed: int = 0,
    repeats: int = 3,
    ctx: moderngl.Context | None = None,
) -> list[dict]:
    """Where the exact pass's time goes, per particle, on the benchmark's cloud.

    Footprints (means): texels of a read patch and of a splat box (as splat_boxes gives it and
    as the pass splats it), look-ups per patch by kind, loop steps per particle. Times (µs per
    particle, best of `repeats`, CPU time): the whole light_pass call, the shader alone, and
    each shader stage as the time it adds to a shader with every stage left out.
    """
    from cloudbake.shading.light.blocks import patch_terms, tight_boxes
    from cloudbake.shading.light.exact import GROUP_SIZE, dispatch_bounds, exact_light_pass
    from cloudbake.shading.light.upload import sorted_particles

    ctx = ctx or shared_context()
    rows = []
    for count in counts:
        scene = bench_scene(count, seed)
        particles = sorted_particles(*scene, params)
        patch, tight = particles.patches, tight_boxes(particles)
        row = {
            "particles": count,
            "light_buffer": params.light_buffer,
            "patch_area": _mean_area(patch),
            "box_area": _mean_area(particles.boxes),
            "tight_box_area": _mean_area(tight),
            **{f"lookups_{kind}": float(np.mean(v)) for kind, v in patch_terms(patch).items()},
            "dispatches": len(dispatch_bounds(patch, tight, GROUP_SIZE)) - 1,
        }
        light_pass(ctx, *scene, params, "exact")  # warm
        row["light_pass_us"] = _best_cpu_seconds(
            repeats, light_pass, ctx, *scene, params, "exact") / count * 1e6
        variants = {"none": STAGES, "full": ()}
        variants |= {s.lower(): tuple(t for t in STAGES if t != s) for s in STAGES}
        seconds = {name: _best_cpu_seconds(repeats, exact_light_pass, ctx, particles,
                                           extra_defines=tuple(f"SKIP_{s}" for s in sorted(skip)))
                   for name, skip in variants.items()}
        row["shader_us"] = seconds["full"] / count * 1e6
        row["per_particle_us"] = seconds["none"] / count * 1e6
        for stage in STAGES:
            row[f"{stage.lower()}_us"] = (seconds[stage.lower()] - seconds["none"]) / count * 1e6
        rows.append(row)
    return rows


def format_profile(rows: list[dict]) -> str:
    """The profile rows as text: footprints, then µs per particle by stage."""
    lines = []
    for r in rows:
        lines += [
            f"{r['particles']} particles, L = {r['light_buffer']}: read patch "
            f"{r['patch_area']:.0f} texels, splat box {r['box_area']:.1f} (splatted "
            f"{r['tight_box_area']:.1f}); patch look-ups: blocks {r['lookups_blocks']:.1f}, "
            f"column runs {r['lookups_columns']:.1f}, row runs {r['lookups_rows']:.1f}, texels "
            f"{r['lookups_texels']:.1f}; {r['dispatches']} dispatches",
            f"  µs/particle (CPU, best of N): light_pass {r['light_pass_us']:.2f}, shader "
            f"{r['shader_us']:.2f}: per-particle overhead {r['per_particle_us']:.2f}, patch "
            f"{r['patch_us']:.2f}, splat with row runs {r['splat_us']:.2f}, columns and blocks "
            f"{r['columns_us']:.2f} (each stage alone over the overhead)",
        ]
    return "\n".join(lines)
