"""The reconstruction error a bake measures on its own atlas (report.json, `reconstruction`;
README, "Depth maps and parallax"): with `--maps depth`, the runtime's impostor (plain and
with parallax; with `--maps spread` too, volumetric) at VIEWS directions spread over the
layout's domain, against a direct eye-pass render of the particles from each, both at the
frames' content size. Relative RMS over premultiplied RGBA, and over alpha alone, on a
lattice of every SAMPLE_EVERY-th pixel of each row and column.

The impostor is blended on the GL (atlas/gl_runtime.py: the page's parallax.glsl, what an
engine copies), which agrees with the numpy runtime (atlas/runtime.reconstruct) to float32's
rounding. Cost: VIEWS eye-pass frames (0.14 s, a few per cent of a 16 × 16 bake's) and the
blends: 0.06 s on the 2-core development machine (llvmpipe) for the default 4096² atlas, 0.19 s
with the spread map's march (numpy's took 0.25 s and 1.1 s). A bake without depth measures
nothing, so its report stays as it was.
"""

from __future__ import annotations

import numpy as np

from cloudbake.atlas.gl_runtime import blended_views
from cloudbake.gl.target import FloatTarget
from cloudbake.scene import Cloud, Light
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.views.camera import frame_up
from cloudbake.views.layouts import Layout

#: Directions judged (Layout.domain_samples: deterministic, near-uniform over the domain).
VIEWS = 12
#: The pixels measured: every SAMPLE_EVERY-th of each row and column of each view (a lattice
#: of a quarter of them: on llvmpipe the march's cost is per pixel; the errors of the bundled
#: and generated clouds are within 1 % of those over every pixel: tests/test_reconstruction.py).
SAMPLE_EVERY = 2
REFERENCE = ("direct eye-pass renders at the frames' content size, at the layout's "
             "domain_samples directions")


def _relative_rms(estimate: np.ndarray, reference: np.ndarray) -> float:
    diff = estimate.astype(np.float64) - reference
    return float(np.sqrt(np.sum(diff * diff) / max(np.sum(reference * reference), 1e-300)))


def direct_views(ctx, cloud: Cloud, lights: list[Light], lit: np.ndarray, params: ModelParams,
                 directions: np.ndarray, size: int) -> np.ndarray:
    """(views, size, size, 4) float64: the eye pass seen from each direction, as a frame."""
    eye = EyePass(ctx, cloud, lights, lit, params)
    images = []
    try:
        with FloatTarget(ctx, size) as target:
            for d in directions:
                target.clear()
                eye.render(target, (0, 0, size, size), d, frame_up(d))
                images.append(target.read().astype(np.float64))
    finally:
        eye.release()
    return np.stack(images)


def reconstruction_error(ctx, cloud: Cloud, lights: list[Light], lit: np.ndarray,
                         params: ModelParams, layout: Layout, image: np.ndarray,
                         depth: np.ndarray, manifest: dict, every: int = SAMPLE_EVERY,
                         spread: np.ndarray | None = None) -> dict:
    """The report's `reconstruction` entry of one cloud's atlas and depth map, over every
    `every`-th pixel of each row and column of the views (1: all of them); with `spread`
    (--maps spread), volumetric parallax's error too."""
    directions = layout.domain_samples(VIEWS)
    size = manifest["cloudbake"]["tile"]["content"]
    direct = direct_views(ctx, cloud, lights, lit, params, directions, size)[
        :, ::every, ::every]
    blends = blended_views(ctx, image, manifest, directions, depth, spread, every)
    measured = {"views": VIEWS, "reference": REFERENCE, "pixel_stride": every}
    for mode, prefix in (("plain", ""), ("parallax", "parallax_"), ("volumetric", "volumetric_")):
        if mode in blends:
            measured[f"{prefix}rel_rms"] = round(_relative_rms(blends[mode], direct), 6)
            measured[f"{prefix}alpha_rel_rms"] = round(
                _relative_rms(blends[mode][..., 3], direct[..., 3]), 6)
    return measured
