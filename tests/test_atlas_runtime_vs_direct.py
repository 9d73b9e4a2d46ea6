"""The reference runtime against a direct particle render (README, "Output"): the
reconstruction error at random directions falls as the grid grows, and at
`--frames auto` the achieved angular gap is within the tolerance with the smallest grid.

Metric: RMS over a frame's content texels of the premultiplied linear RGBA difference between
`runtime.reconstruct` and an eye-pass render from the same direction into a cell of the same
size and gutter; averaged (and maxed) over 20 seeded directions of the upper hemisphere.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cloudbake.atlas.layout import AtlasLayout
from cloudbake.atlas.runtime import reconstruct
from cloudbake.config import BakeOptions
from cloudbake.generate import generate
from cloudbake.gl.target import FloatTarget
from cloudbake.plan import plan_cloud
from cloudbake.records import cloud_manifest
from cloudbake.scene import Scene
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.frames import render_atlas
from cloudbake.shading.shade import shade
from cloudbake.tolerances import TOL
from cloudbake.views.camera import frame_up
from tests.clouds import random_directions
from tests.convergence import ConvergenceCheck

TILE = 64  #: cell texels; the default 8-texel gutter leaves 48 of content
VIEWS = 20


def _scene() -> Scene:
    clouds, lights = generate("cumulus", 3, 300)
    return Scene(source="generated", clouds=clouds, lights=lights)


def _direct(ctx, scene: Scene, shaded, directions: np.ndarray) -> list[np.ndarray]:
    """Each direction rendered straight from the particles, camera up = world up projected."""
    cloud, cell = scene.clouds[0], AtlasLayout(1, 1, TILE, 8)
    target = FloatTarget(ctx, TILE)
    eye = EyePass(ctx, cloud, scene.lights, shaded.lit, BakeOptions().model)
    x, y, w, h = cell.content_rect(0, 0)
    images = []
    try:
        for d in directions:
            target.clear()
            eye.render(target, cell.gl_viewport(0, 0), d, frame_up(d))
            images.append(target.read()[y : y + h, x : x + w].astype(np.float64))
    finally:
        eye.release()
        target.release()
    return images


def _bake(ctx, scene: Scene, shaded, n: int) -> tuple[np.ndarray, dict]:
    cloud = scene.clouds[0]
    options = BakeOptions(frames=n, tile=TILE)
    plan = plan_cloud(cloud, options)
    image = render_atlas(ctx, cloud, scene.lights, shaded.lit, options.model, plan.layout,
                         plan.atlas)
    return image, cloud_manifest(cloud, plan, scene, options)


def _rms(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((np.asarray(a, np.float64) - b) ** 2)))


def test_reconstruction_error_falls_as_the_grid_grows(ctx):
    scene = _scene()
    shaded = shade(ctx, scene.clouds[0], scene.lights, BakeOptions().model)
    views = random_directions(VIEWS, seed=2)
    direct = _direct(ctx, scene, shaded, views)
    signal = float(np.mean([np.sqrt(np.mean(image**2)) for image in direct]))
    mean, worst, atlases = {}, {}, {}
    for n in (4, 8, 16):
        atlases[f"atlas_{n}x{n}"], manifest = _bake(ctx, scene, shaded, n)
        errors = [_rms(reconstruct(atlases[f"atlas_{n}x{n}"], manifest, d), image)
                  for d, image in zip(views, direct, strict=True)]
        mean[n], worst[n] = float(np.mean(errors)), float(np.max(errors))
    print(f"RMS premultiplied RGBA vs direct (image RMS {signal:.4f}): mean {mean}, max {worst}")
    # The mean ends under half its start and under a fifth of the picture's own RMS.
    ConvergenceCheck("mean impostor error", bound=0.2 * signal, ratio=0.5).check(mean, atlases)
    ConvergenceCheck("worst impostor error").check(worst, atlases)


def test_direct_render_matches_the_bake_at_frame_directions(ctx):
    """The two sides of the comparison agree where no blending happens (same camera, cell)."""
    scene = _scene()
    shaded = shade(ctx, scene.clouds[0], scene.lights, BakeOptions().model)
    atlas, manifest = _bake(ctx, scene, shaded, 4)
    frames = [f for f in manifest["cloudbake"]["frames"] if f["direction"][1] > 0.01]
    directions = np.array([f["direction"] for f in frames])
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    for d, image in zip(directions, _direct(ctx, scene, shaded, directions), strict=True):
        assert image.max() > 0.1
        assert np.allclose(reconstruct(atlas, manifest, d), image, atol=TOL.eye_pass_atol)


# --- `--frames auto`: the gap re-measured here by dense sampling, not by views.metrics ---

def _hemi_octahedral_frames(n: int) -> np.ndarray:
    """(n², 3) frame directions by the hemi-octahedral rule (README, "`bake` options") (amplify)."""
    f = np.stack(np.meshgrid(np.arange(n), np.arange(n)), axis=-1).reshape(-1, 2) / (n - 1)
    p = 2.0 * f - 1.0
    o = np.stack([(p[:, 0] + p[:, 1]) / 2, (p[:, 0] - p[:, 1]) / 2], axis=-1)
    v = np.stack([o[:, 0], 1 - np.abs(o[:, 0]) - np.abs(o[:, 1]), o[:, 1]], axis=-1)
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _dense_samples() -> np.ndarray:
    """Uniform over the upper hemisphere plus a dense horizon ring (its edge, where gaps peak)."""
    t = np.linspace(0.0, 2 * math.pi, 7200, endpoint=False)
    ring = np.stack([np.cos(t), np.zeros_like(t), np.sin(t)], axis=-1)
    return np.concatenate([random_directions(150_000, seed=9), ring])


_SAMPLES = _dense_samples()


def _sampled_gap_deg(frames: np.ndarray) -> float:
    """Largest angle from a sample to its nearest frame (a lower bound of the true gap)."""
    best = np.full(_SAMPLES.shape[0], -1.0)
    for start in range(0, frames.shape[0], 64):
        best = np.maximum(best, (_SAMPLES @ frames[start : start + 64].T).max(axis=1))
    return math.degrees(math.acos(float(np.clip(best.min(), -1.0, 1.0))))


@pytest.mark.parametrize("tolerance", [
    pytest.param(5.0, marks=pytest.mark.slow),  # heavy: the largest grid, sampled in full
    9.5, 15.0, 25.0])
def test_frames_auto_meets_the_tolerance_with_the_smallest_grid(tolerance):
    cloud = _scene().clouds[0]
    plan = plan_cloud(cloud, BakeOptions(frames="auto", angle_tolerance=tolerance, tile=TILE))
    n = plan.layout.cols
    assert plan.layout.rows == n and plan.layout.name == "hemi-octahedral"
    frames = _hemi_octahedral_frames(n)
    assert np.allclose(plan.layout.frame_directions().reshape(-1, 3), frames, atol=TOL.float64)
    gap = _sampled_gap_deg(frames)
    smaller = _sampled_gap_deg(_hemi_octahedral_frames(n - 1))
    print(f"tolerance {tolerance}°: {n}×{n}, sampled gap {gap:.3f}° (manifest "
          f"{plan.coverage.nearest_deg:.3f}°), {n - 1}×{n - 1} {smaller:.3f}°")
    assert gap <= tolerance
    assert smaller > tolerance  # a sampled gap under-estimates: the smaller grid truly fails
    # The recorded figure is the true maximum: at least what sampling finds, and close to it.
    assert gap - TOL.angle_deg <= plan.coverage.nearest_deg <= gap + 0.3
