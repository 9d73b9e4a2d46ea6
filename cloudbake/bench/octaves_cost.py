"""What `--model octaves` costs: its light pass against the `harris` light pass, one run.

Both run in one process on the same cloud and sun (the generator's cumulus, as the light-pass
benchmark uses), each the best of `repeats` after one untimed run (the shaders compile there);
the ratio is octaves at each K over harris.
"""

from __future__ import annotations

import time

from cloudbake.bench.light_pass import bench_scene
from cloudbake.gl.context import shared_context
from cloudbake.shading.model import MODELS, ModelParams
from cloudbake.shading.shade import shade


def _best(ctx, cloud, light, params: ModelParams, repeats: int) -> float:
    shade(ctx, cloud, [light], params)
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        shade(ctx, cloud, [light], params)
        times.append(time.perf_counter() - started)
    return min(times)


def bench_octaves(particles: int = 2000, ks: tuple[int, ...] = (1, 2, 3, 4),
                  repeats: int = 3, seed: int = 0) -> list[dict]:
    """Rows: model, K, seconds (best of `repeats`), ratio to harris on the same cloud."""
    ctx = shared_context()
    cloud, light = bench_scene(particles, seed)
    harris = _best(ctx, cloud, light, ModelParams.named("harris"), repeats)
    rows = [{"model": "harris", "octaves": 1, "seconds": harris, "ratio": 1.0}]
    for k in ks:
        seconds = _best(ctx, cloud, light, ModelParams.named("octaves", octaves=k), repeats)
        rows.append({"model": "octaves", "octaves": k, "seconds": seconds,
                     "ratio": seconds / harris})
    return rows


def format_octaves_table(rows: list[dict], particles: int) -> str:
    default_k = MODELS["octaves"]["octaves"]
    lines = [f"light pass, {particles} particles (generator cumulus), best of the repeats",
             f"{'model':<10} {'K':>2} {'seconds':>9} {'× harris':>9}"]
    for r in rows:
        mark = "  (default K)" if r["model"] == "octaves" and r["octaves"] == default_k else ""
        lines.append(f"{r['model']:<10} {r['octaves']:>2} {r['seconds']:>9.4f} "
                     f"{r['ratio']:>9.2f}{mark}")
    return "\n".join(lines)
