"""Fitting `--model calibrated` to the path-traced references (README, "Model options").

benchmarks/calibrate.py runs the fit: PYTHONPATH=. python -m benchmarks.calibrate [--cache DIR]

The references are benchmarks/render_references.py's: the 300-particle reference cloud under the
default sun, four views, Mitsuba 3 volpath through the voxelised splat kernels with a
Henyey–Greenstein phase (g = 0.85) and albedo 0.9, black background, no sky. The Harris–Lastra
model is rendered for the same views with the GL eye pass at 4× and box-filtered to the
reference's pixels (the film's box filter). What is fitted, keeping the model's structure and
its light pass unchanged:

- the eye pass's phase: Henyey–Greenstein with asymmetry g (a grid over g);
- the scatter factor, through the albedo a (a grid over a; a·τ·γ/(4π));
- the ambient term, in closed form: the image is linear in the ambient (compositing is linear
  in the particle colours), so for each (g, a) the least-squares ambient ≥ 0 is one dot product.

The error weighs the four views alike: √(mean over views of Σ(C − R)² / ΣR²) over RGB. It prints
the grid's best, the paper's constants for comparison, and the entry for shading/model.py.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from cloudbake.atlas.images import downsample
from cloudbake.gl.target import FloatTarget
from cloudbake.reference.cache import (
    cache_path,
    load_or_render,
    reference_cloud,
    reference_set,
)
from cloudbake.reference.density import resolution_for
from cloudbake.scene import Cloud, Light, default_sun
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.views.camera import frame_up

SUPERSAMPLE = 4


def harris_image(ctx, cloud: Cloud, lights: list[Light], params: ModelParams,
                 direction: np.ndarray, size: int) -> np.ndarray:
    """(size, size, 4) premultiplied linear RGBA, row 0 at the top, box-filtered from 4×."""
    big = size * SUPERSAMPLE
    cloud = dataclasses.replace(cloud, albedo=np.full_like(cloud.albedo, params.albedo))
    shaded = shade(ctx, cloud, lights, params)
    target = FloatTarget(ctx, big)
    target.clear()
    eye = EyePass(ctx, cloud, lights, shaded.eye_lit, params)
    try:
        eye.render(target, (0, 0, big, big), direction, frame_up(direction))
        image = target.read()
    finally:
        eye.release()
        target.release()
    return downsample(image, SUPERSAMPLE).astype(np.float64)


def references(cache: Path, render_missing: bool = True
               ) -> tuple[Cloud, list[Light], list[tuple[np.ndarray, np.ndarray]]]:
    """The reference cloud, its sun, and (direction, image) per standard view; a view not in
    the cache is rendered (needs the `reference` extra) or, if not `render_missing`, raises
    FileNotFoundError."""
    cloud, lights, params = reference_cloud(), [default_sun()], ModelParams()
    resolution = resolution_for(cloud)
    views = []
    for view in reference_set():
        direction = np.asarray(view.direction) / np.linalg.norm(view.direction)
        inputs = (cloud, lights, params, direction, frame_up(direction), view.size, view.spp)
        options = dict(albedo=view.albedo, phase=view.phase, g=view.g, resolution=resolution,
                       **view.extra)
        path = cache_path(*inputs, cache_dir=cache, **options)
        if not render_missing and not path.exists():
            raise FileNotFoundError(f"{view.label} view not cached: {path}")
        image = load_or_render(*inputs, cache_dir=cache, **options)
        views.append((direction, np.asarray(image, dtype=np.float64)))
    return cloud, lights, views


def fit_ambient(unlit: list[np.ndarray], lit: list[np.ndarray],
                refs: list[np.ndarray]) -> tuple[float, float]:
    """(ambient ≥ 0 minimising the error below, the error at it).

    Each view weighs 1/ΣR² so that every view counts alike (the back-lit view is ~300× brighter
    than the others under a forward-peaked phase): weighted least squares in one unknown.
    """
    num = den = 0.0
    for a, s, r in zip(unlit, lit, refs, strict=True):
        a, s, r = (v[..., :3].ravel() for v in (a, s, r))
        weight = 1.0 / (r @ r)
        num += weight * ((r - s) @ a)
        den += weight * (a @ a)
    ambient = max(0.0, num / den)
    return ambient, view_error([ambient * a + s for a, s in zip(unlit, lit, strict=True)], refs)


def view_error(images: list[np.ndarray], refs: list[np.ndarray]) -> float:
    """√(mean over views of Σ(C − R)² / ΣR²): the RMS of each view's relative RMS error."""
    terms = [((c[..., :3] - r[..., :3]) ** 2).sum() / (r[..., :3] ** 2).sum()
             for c, r in zip(images, refs, strict=True)]
    return float(np.sqrt(np.mean(terms)))


def evaluate(ctx, cloud, lights, views, params: ModelParams) -> float:
    images = [harris_image(ctx, cloud, lights, params, d, ref.shape[0]) for d, ref in views]
    return view_error(images, [r for _, r in views])
