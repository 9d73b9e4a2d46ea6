"""What `--model octaves` costs: its light pass against the `harris` light pass, one run.

Both run in one process on the same cloud and sun (the generator's cumulus, as the light-pass
benchmark uses), after one untimed run of each (the shaders compile there). The runs are
interleaved: each of `repeats` rounds times harris, then octaves at every K, so a change of
load hits all of them alike; the ratio is the median over the rounds of (octaves at K) /
(harris in the same round), and the seconds are each setting's median and best.
"""

from __future__ import annotations

import time

import numpy as np

from cloudbake.bench.light_pass import bench_scene
from cloudbake.gl.context import shared_context
from cloudbake.shading.model import MODELS, ModelParams
from cloudbake.shading.shade import shade


def _seconds(ctx, cloud, light, params: ModelParams) -> float:
    started = time.perf_counter()
    shade(ctx, cloud, [light], params)
    return time.perf_counter() - started


def bench_octaves(particles: int = 2000, ks: tuple[int, ...] = (1, 2, 3, 4),
                  repeats: int = 9, seed: int = 0, chords: bool = True) -> list[dict]:
    """Rows: model, K, seconds (median), best, ratio to harris (median of per-round ratios);
    with `chords`, last, the octaves lit by chords at the default K (model "chords")."""
    ctx = shared_context()
    cloud, light = bench_scene(particles, seed)
    settings = [("harris", 1, ModelParams.named("harris"))]
    settings += [("octaves", k, ModelParams.named("octaves", octaves=k)) for k in ks]
    if chords:
        settings.append(("chords", MODELS["octaves"]["octaves"],
                         ModelParams.named("octaves", octave_light="chords")))
    for _, _, params in settings:
        shade(ctx, cloud, [light], params)  # untimed: compiles the shaders
    times = np.empty((repeats, len(settings)))
    for r in range(repeats):
        for i, (_, _, params) in enumerate(settings):
            times[r, i] = _seconds(ctx, cloud, light, params)
    ratios = times / times[:, :1]
    return [{"model": model, "octaves": k, "seconds": float(np.median(times[:, i])),
             "best": float(times[:, i].min()), "ratio": float(np.median(ratios[:, i]))}
            for i, (model, k, _) in enumerate(settings)]


def format_octaves_table(rows: list[dict], particles: int, repeats: int) -> str:
    default_k = MODELS["octaves"]["octaves"]
    lines = [f"light pass, {particles} particles (generator cumulus), {repeats} interleaved "
             "rounds: median and best seconds, median of the per-round ratios to harris",
             f"{'model':<10} {'K':>2} {'median s':>9} {'best s':>9} {'× harris':>9}"]
    for r in rows:
        mark = "  (default K)" if r["model"] == "octaves" and r["octaves"] == default_k else ""
        lines.append(f"{r['model']:<10} {r['octaves']:>2} {r['seconds']:>9.4f} "
                     f"{r['best']:>9.4f} {r['ratio']:>9.2f}{mark}")
    return "\n".join(lines)
