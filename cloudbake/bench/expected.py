"""The expected-error table that `inspect` quotes (cloudbake/expected_error.py; README, "Depth
maps and parallax blending"): the impostor panel's measurement of bench/accuracy.py and
bench/parallax.py — 24 seeded views at 256 px, colour against the direct render ss4, alpha
against the transmittance oracle ss4, the plain blend magnified bilinearly, parallax sampled
per displayed pixel — at 4, 8, 16 and 24 frames, tile 128, for one cloud of each generated
kind (cumulus, stratus, and the first member of a field), so that what a user reads is a
range over clouds of different character, not one cloud's figure.

`PYTHONPATH=. python benchmarks/expected_error.py` measures it and writes TABLE_FILE.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from cloudbake.atlas.preview import resample_linear
from cloudbake.atlas.runtime import reconstruct
from cloudbake.bench.accuracy import REFERENCE_SUPERSAMPLE, alpha_oracle, direct_frame
from cloudbake.bench.errors import relative_rms
from cloudbake.bench.sweep import FULL, view_directions
from cloudbake.config import BakeOptions
from cloudbake.expected_error import TABLE_FILE
from cloudbake.generate import generate
from cloudbake.plan import plan_cloud
from cloudbake.records import cloud_manifest
from cloudbake.scene import Cloud, Light, Scene
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.frames import render_atlas_and_half
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade

KINDS = ("cumulus", "stratus", "field")
FRAMES = (4, 8, 16, 24)
TILE = 128


def _judge(ctx, cloud: Cloud, lights: list[Light], params: ModelParams, shaded
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(directions, direct renders ss4, oracle alphas ss4) at FULL's seeded views."""
    directions = view_directions(FULL.views, FULL.seed + 1)
    eye = EyePass(ctx, cloud, lights, shaded.lit, params)
    try:
        direct = np.stack([direct_frame(ctx, eye, d, FULL.display, REFERENCE_SUPERSAMPLE)
                           for d in directions])
    finally:
        eye.release()
    alpha = np.stack([alpha_oracle(cloud, params, d, FULL.display, REFERENCE_SUPERSAMPLE)
                      for d in directions])
    return directions, direct, alpha


def cloud_rows(ctx, cloud: Cloud, lights: list[Light], frames=FRAMES, tile: int = TILE
               ) -> list[dict]:
    """One row per N: colour and alpha relative RMS, plain, with parallax and with
    volumetric parallax (--maps depth,spread)."""
    params = ModelParams()
    shaded = shade(ctx, cloud, lights, params)
    directions, direct, alpha = _judge(ctx, cloud, lights, params, shaded)
    scene = Scene(source="expected", clouds=[cloud], lights=lights)
    rows = []
    for n in frames:
        options = BakeOptions(frames=n, tile=tile)
        p = plan_cloud(cloud, options)
        atlas, _, maps = render_atlas_and_half(ctx, cloud, lights, shaded.lit, params,
                                               p.layout, p.atlas, half=False, depth=True,
                                               spread=True)
        depth = maps[..., 0]  # bit for bit the depth map of a bake without spread
        manifest = cloud_manifest(cloud, p, scene, options)
        plain = np.stack([resample_linear(reconstruct(atlas, manifest, d), FULL.display)
                          for d in directions])
        parallax = np.stack([reconstruct(atlas, manifest, d, depth=depth, size=FULL.display)
                             for d in directions])
        volume = np.stack([reconstruct(atlas, manifest, d, depth=depth, spread=maps[..., 1],
                                       size=FULL.display) for d in directions])
        rows.append({"frames": n,
                     "colour_plain": round(relative_rms(plain, direct), 4),
                     "colour_parallax": round(relative_rms(parallax, direct), 4),
                     "alpha_plain": round(relative_rms(plain[..., 3], alpha), 4),
                     "alpha_parallax": round(relative_rms(parallax[..., 3], alpha), 4),
                     "colour_volumetric": round(relative_rms(volume, direct), 4),
                     "alpha_volumetric": round(relative_rms(volume[..., 3], alpha), 4)})
    return rows


def expected_table(ctx, kinds=KINDS, frames=FRAMES) -> dict:
    """The whole table, as TABLE_FILE holds it."""
    clouds = {}
    for kind in kinds:
        generated, lights = generate(kind, FULL.seed, FULL.particles)
        clouds[kind] = {"cloud": f"{kind} seed {FULL.seed}, {len(generated[0])} particles"
                        + (" (the field's first member)" if kind == "field" else ""),
                        "rows": cloud_rows(ctx, generated[0], lights, frames)}
    return {"layout": "hemi-octahedral", "convention": "amplify", "tile": TILE,
            "views": FULL.views, "display": FULL.display,
            "reference": f"colour: the direct eye-pass render ss{REFERENCE_SUPERSAMPLE}; alpha: "
                         f"the transmittance oracle ss{REFERENCE_SUPERSAMPLE} "
                         "(bench --accuracy's impostor panel)",
            "metric": "relative RMS over the views (premultiplied RGBA; alpha)",
            "clouds": clouds}


def write_table(table: dict, path: Path = TABLE_FILE) -> Path:
    path.write_text(json.dumps(table, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    return path
