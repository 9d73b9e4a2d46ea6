"""The reconstruction error a bake measures on its own atlas (report.json, `reconstruction`;
README, "Depth maps and parallax"): with `--maps depth`, the runtime's impostor
(atlas/runtime.reconstruct, plain and with parallax) at VIEWS directions spread over the
layout's domain, against a direct eye-pass render of the particles from each, both at the
frames' content size. Relative RMS over premultiplied RGBA, and over alpha alone, on a
lattice of every SAMPLE_EVERY-th pixel of each row and column.

Cost: VIEWS eye-pass frames (a few per cent of a 16 × 16 bake's) and 2 × VIEWS numpy
reconstructions of a quarter of their pixels (0.2 s on the 2-core development machine for
the default 4096² atlas, 0.8 s over every pixel). A bake without depth measures nothing, so
its report stays as it was.
"""

from __future__ import annotations

import numpy as np

from cloudbake.atlas.runtime import reconstruct
from cloudbake.gl.target import FloatTarget
from cloudbake.scene import Cloud, Light
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.views.camera import frame_up
from cloudbake.views.layouts import Layout

#: Directions judged (Layout.domain_samples: deterministic, near-uniform over the domain).
VIEWS = 12
#: The pixels measured: every SAMPLE_EVERY-th of each row and column of each view (a lattice
#: of a quarter of them, where the numpy runtime's cost lies; the errors of the bundled and
#: generated clouds are within 1 % of those over every pixel: tests/test_reconstruction.py).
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
    plain = np.stack([reconstruct(image, manifest, d, every=every) for d in directions])
    parallax = np.stack([reconstruct(image, manifest, d, depth=depth, every=every)
                         for d in directions])
    measured = {"views": VIEWS, "reference": REFERENCE, "pixel_stride": every,
                "rel_rms": round(_relative_rms(plain, direct), 6),
                "alpha_rel_rms": round(_relative_rms(plain[..., 3], direct[..., 3]), 6),
                "parallax_rel_rms": round(_relative_rms(parallax, direct), 6),
                "parallax_alpha_rel_rms": round(_relative_rms(parallax[..., 3],
                                                              direct[..., 3]), 6)}
    if spread is not None:
        volume = np.stack([reconstruct(image, manifest, d, depth=depth, spread=spread,
                                       every=every) for d in directions])
        measured.update(volumetric_rel_rms=round(_relative_rms(volume, direct), 6),
                        volumetric_alpha_rel_rms=round(_relative_rms(volume[..., 3],
                                                                     direct[..., 3]), 6))
    return measured
