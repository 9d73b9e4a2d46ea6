"""Light-pass benchmark: the exact method against the readback baseline (spec/quality.md).

Both methods run in one process on the same cloud, the project generator's cumulus under its
sun (as the bake benchmark uses); their I_k are compared, and the table reports the largest
relative difference next to the times.
"""

from __future__ import annotations

import time

import moderngl
import numpy as np

from cloudbake.generate import generate
from cloudbake.gl.context import renderer_info, shared_context
from cloudbake.scene import Cloud, Light
from cloudbake.shading.light_pass import light_pass
from cloudbake.shading.model import ModelParams


def cumulus_cloud(count: int, seed: int = 0, size: float = 1000.0) -> Cloud:
    """A small cumulus-like test cloud: a few overlapping gaussian blobs, radii ≈ size/15.

    The benchmark uses the project's generator; tests use this for its size parameter.
    """
    rng = np.random.default_rng(seed)
    blobs = 5
    centres = rng.uniform(-0.5, 0.5, (blobs, 3)) * np.array([0.5, 0.15, 0.3]) * size
    sigma = rng.uniform(0.08, 0.14, blobs) * size
    member = rng.integers(0, blobs, count)
    spread = rng.normal(size=(count, 3)) * np.array([1.0, 0.7, 1.0])
    positions = centres[member] + spread * sigma[member, None]
    radii = size / 15.0 * rng.uniform(0.6, 1.4, count)
    return Cloud.from_arrays("cumulus", positions, radii)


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
                "max_rel_difference": float(np.max(difference / readback.transmittance)),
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
