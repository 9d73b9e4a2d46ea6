"""Six-way benchmark (`cloudbake bench --sixway`; README, "Relightable frames").

- time: the same bake (the generator's cumulus, 16×16 hemi-octahedral frames × 256 px, files
  included) without and with `--maps six-way` (fast route), one after the other in one run: the
  ratio is what the target (≤ 3×) is about;
- error: on a smaller bake (8×8 frames × 64 px), each route's maps relit under 8 seeded suns
  against plain bakes with those suns (RMS of premultiplied RGBA over every frame's content,
  mean and max over the suns), and the fast maps against the exact ones (their documented
  tolerance, atlas/sixway.py: over it, the benchmark fails).
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from cloudbake.atlas.relight import relight
from cloudbake.atlas.runtime import frame_image, frame_rects
from cloudbake.atlas.sixway import FAST_MAX_TOLERANCE, FAST_RMS_TOLERANCE, MAPS, NEGATIVE, POSITIVE
from cloudbake.config import BakeOptions
from cloudbake.errors import CloudbakeError
from cloudbake.generate import generate, generate_stage
from cloudbake.gl.context import renderer_info, shared_context
from cloudbake.plan import plan_cloud
from cloudbake.records import cloud_manifest
from cloudbake.scene import Light, Scene
from cloudbake.shading.frames import render_atlas
from cloudbake.shading.shade import shade
from cloudbake.shading.sixway.render import render_sixway

SUNS = 8


def bench_sixway_time(particles: int = 10_000, frames: int = 16, tile: int = 256,
                      seed: int = 0) -> dict:
    """Seconds of one bake without and one with --maps six-way (fast), files included."""
    from cloudbake.bake import bake_stage

    options = BakeOptions(layout="hemi-octahedral", frames=frames, tile=tile)
    with tempfile.TemporaryDirectory(prefix="cloudbake-sixway-") as folder:
        stage = str(Path(folder) / "cloud.usda")
        generate_stage("cumulus", stage, seed=seed, particles=particles)
        bake_stage(stage, str(Path(folder) / "warm"), replace(options, frames=2, tile=32,
                                                              maps=("six-way",)))
        seconds = {}
        for name, chosen in (("plain", options), ("sixway", replace(options, maps=("six-way",)))):
            started = time.perf_counter()
            report = bake_stage(stage, str(Path(folder) / name), chosen)
            seconds[name] = time.perf_counter() - started
            if name == "sixway":
                maps_s = sum(v for k, v in report["timings"].items() if k.endswith(".maps"))
    return {"particles": particles, "frames": f"{frames}x{frames}", "tile": tile,
            "plain_s": seconds["plain"], "sixway_s": seconds["sixway"], "maps_s": maps_s,
            "ratio": seconds["sixway"] / seconds["plain"],
            "renderer": renderer_info(shared_context())["renderer"]}


def _rms(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((np.asarray(a, np.float64) - np.asarray(b, np.float64)) ** 2)))


def bench_sixway_errors(particles: int = 10_000, frames: int = 8, tile: int = 64,
                        seed: int = 0) -> dict:
    """Relit-vs-plain RMS per route under SUNS seeded suns; fast-vs-exact map differences."""
    ctx = shared_context()
    clouds, lights = generate("cumulus", seed, particles)
    cloud = clouds[0]
    options = BakeOptions(layout="hemi-octahedral", frames=frames, tile=tile)
    plan = plan_cloud(cloud, options)
    manifest = cloud_manifest(cloud, plan, Scene("bench", [cloud], lights), options)
    rects = frame_rects(manifest)
    params = options.model
    maps, seconds = {}, {}
    for route in ("exact", "fast"):
        started = time.perf_counter()
        maps[route] = render_sixway(ctx, cloud, params, plan.layout, plan.atlas, route=route)
        seconds[route] = time.perf_counter() - started
    rng = np.random.default_rng(seed + 15)
    suns = rng.normal(size=(SUNS, 3))
    suns[:, 1] = -np.abs(suns[:, 1])  # from above, as a sun is: its light travels down
    suns /= np.linalg.norm(suns, axis=1, keepdims=True)
    errors = {route: [] for route in maps}
    for sun in suns:
        light = Light("sun", "", sun, np.ones(3))
        plain = render_atlas(ctx, cloud, [light], shade(ctx, cloud, [light], params).lit,
                             params, plan.layout, plan.atlas)
        wanted = np.concatenate([frame_image(plain, r).reshape(-1, 4) for r in rects.values()])
        for route, pair in maps.items():
            relit = np.concatenate([relight(pair[POSITIVE], pair[NEGATIVE], manifest, sun,
                                            frame=rc).reshape(-1, 4) for rc in rects])
            errors[route].append(_rms(relit, wanted))
    difference = {name: (_rms(maps["fast"][name], maps["exact"][name]),
                         float(np.abs(maps["fast"][name] - maps["exact"][name]).max()))
                  for name in MAPS}
    return {"particles": particles, "frames": f"{frames}x{frames}", "tile": tile,
            "suns": SUNS, "seconds": seconds, "errors": errors, "fast_vs_exact": difference}


def check_fast_tolerance(result: dict) -> None:
    """Fail (CloudbakeError) where the fast maps are over their documented tolerance."""
    for name, (rms, worst) in result["fast_vs_exact"].items():
        if rms > FAST_RMS_TOLERANCE or worst > FAST_MAX_TOLERANCE:
            raise CloudbakeError(f"fast six-way {name} is {rms:.4f} RMS, {worst:.4f} max from "
                                 f"exact: over the documented {FAST_RMS_TOLERANCE} / "
                                 f"{FAST_MAX_TOLERANCE}")


def format_sixway_table(timing: dict | None, errors: dict) -> str:
    lines = []
    if timing:
        lines += [f"six-way bake benchmark on {timing['renderer']}",
                  "particles  frames  tile   plain s  six-way s  (maps s)  six-way/plain",
                  f"{timing['particles']:>9}  {timing['frames']:>6}  {timing['tile']:>4}"
                  f"  {timing['plain_s']:8.2f}  {timing['sixway_s']:9.2f}  {timing['maps_s']:8.2f}"
                  f"  {timing['ratio']:13.2f}",
                  "(one run each, files included; target: six-way/plain <= 3)", ""]
    lines += [f"relit vs plain bakes, {errors['suns']} seeded suns, {errors['particles']} "
              f"particles, {errors['frames']} frames x {errors['tile']} px "
              "(RMS of premultiplied RGBA over every frame)",
              "route   maps s   mean RMS   max RMS"]
    for route, values in errors["errors"].items():
        lines.append(f"{route:<6}  {errors['seconds'][route]:6.2f}  {np.mean(values):9.5f}"
                     f"  {np.max(values):8.5f}")
    lines.append("fast vs exact maps: " + "; ".join(
        f"{name} RMS {rms:.5f} max {worst:.4f}"
        for name, (rms, worst) in errors["fast_vs_exact"].items())
        + f" (tolerance RMS {FAST_RMS_TOLERANCE}, max {FAST_MAX_TOLERANCE})")
    return "\n".join(lines)
