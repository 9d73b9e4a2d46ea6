"""Parallax blending in the reference runtime (atlas/parallax.py, runtime.reconstruct with
depth): without depth today's blend bit for bit; with it, frames exact at their directions,
points where the target view sees them, and nothing read outside a frame's content rect."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.atlas.layout import AtlasLayout
from cloudbake.atlas.runtime import frame_rects, layout_from_manifest, reconstruct
from cloudbake.config import BakeOptions
from cloudbake.plan import plan_cloud
from cloudbake.records import cloud_manifest
from cloudbake.reference.transmittance import alpha_image
from cloudbake.scene import Cloud, Scene, default_sun
from cloudbake.shading.frames import render_atlas_and_half
from cloudbake.shading.shade import shade
from cloudbake.tolerances import TOL
from cloudbake.views.camera import frame_up, view_basis
from cloudbake.views.layouts import make_layout
from tests.clouds import random_directions, synthetic_manifest

CELL, GUTTER = 12, 2
#: Views at the hemi-octahedral rim (on and below the horizon) and at the poles.
EDGE_VIEWS = np.array([[1.0, 0.0, 0.0], [0.6, -0.3, 0.74], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0],
                       [1e-4, 1.0, 0.0], [-0.7071, 0.0, -0.7071]])


def _random_bake(layout, seed: int, gutter_value: float = 0.0):
    """Random RGBA frames (alpha in [0, 1]) and depths in [−1, 1] that jump texel to texel;
    everything outside the content rects is `gutter_value`."""
    atlas = AtlasLayout(layout.cols, layout.rows, CELL, GUTTER)
    rng = np.random.default_rng(seed)
    image = np.full((atlas.height, atlas.width, 4), gutter_value, dtype=np.float32)
    depth = np.full((atlas.height, atlas.width), gutter_value, dtype=np.float32)
    for row, col in atlas.cells():
        x, y, w, h = atlas.content_rect(row, col)
        alpha = rng.uniform(0, 1, (h, w, 1))
        image[y:y + h, x:x + w] = np.concatenate([alpha * rng.uniform(0, 1, (h, w, 3)), alpha],
                                                 axis=-1)
        depth[y:y + h, x:x + w] = rng.choice([-0.9, 0.9], (h, w)) * rng.uniform(0.5, 1, (h, w))
    return image, depth, synthetic_manifest(layout, atlas)


@pytest.mark.parametrize("name", ["hemi-octahedral", "octahedral", "latlong"])
def test_without_depth_it_is_the_three_frame_blend_bit_for_bit(name):
    layout = make_layout(name, 5)
    image, _, manifest = _random_bake(layout, seed=1)
    rects = frame_rects(manifest)
    for d in random_directions(12, seed=3, upper=False):
        nodes, weights = layout_from_manifest(manifest).blend_frames(d[None])
        want = None
        for (col, row), w in zip(nodes[0], weights[0], strict=True):
            if w != 0.0:
                x, y, cw, ch = rects[(int(row), int(col))]
                term = w * image[y:y + ch, x:x + cw]
                want = term.astype(np.float64) if want is None else want + term
        assert np.array_equal(reconstruct(image, manifest, d), want.astype(np.float32))


def test_with_depth_frame_directions_show_their_frame():
    layout = make_layout("octahedral", 4)
    image, depth, manifest = _random_bake(layout, seed=2)
    rects = frame_rects(manifest)
    directions = layout.frame_directions()
    for row, col in ((1, 1), (1, 2), (2, 2), (2, 1)):  # the corners are all one pole
        x, y, w, h = rects[(row, col)]
        got = reconstruct(image, manifest, directions[row, col], depth=depth)
        np.testing.assert_allclose(got, image[y:y + h, x:x + w], atol=TOL.float32)


@pytest.mark.parametrize("name", ["hemi-octahedral", "octahedral"])
def test_no_read_outside_a_frames_rect_and_no_nan(name):
    # NaN in every gutter: one read outside a content rect would make its pixel NaN.
    layout = make_layout(name, 4)
    image, depth, manifest = _random_bake(layout, seed=4, gutter_value=np.nan)
    views = np.concatenate([EDGE_VIEWS, random_directions(12, seed=5, upper=False)])
    for d in views / np.linalg.norm(views, axis=1, keepdims=True):
        got = reconstruct(image, manifest, d, depth=depth[..., None])
        assert np.isfinite(got).all(), d
        assert got[..., 3].min() >= 0.0 and got[..., 3].max() <= 1.0 + TOL.float32
        finer = reconstruct(image, manifest, d, depth=depth, size=3 * got.shape[0])
        assert finer.shape == (3 * got.shape[0],) * 2 + (4,) and np.isfinite(finer).all()


def _two_splats(ctx):
    """Two small splats far apart, baked with depth (8 × 8 hemi-octahedral, tile 64)."""
    points = np.array([[1.0, 0.4, 0.2], [-0.8, -0.3, -0.5]])
    cloud = Cloud.from_arrays("two", points, [0.15, 0.15])
    return (cloud, *_baked_with_depth(ctx, cloud, BakeOptions(frames=8, tile=64))[:3])


def _baked_with_depth(ctx, cloud: Cloud, options: BakeOptions):
    """(image, depth, manifest, plan) of `cloud` baked with a depth map under the default sun."""
    lights = [default_sun()]
    plan = plan_cloud(cloud, options)
    shaded = shade(ctx, cloud, lights, options.model)
    image, _, depth = render_atlas_and_half(ctx, cloud, lights, shaded.eye_lit, options.model,
                                            plan.layout, plan.atlas, depth=True)
    manifest = cloud_manifest(cloud, plan, Scene(source="t", clouds=[cloud], lights=lights),
                              options)
    return image, depth, manifest, plan


def _centroid_error(alpha: np.ndarray, expected_px: np.ndarray, window: float) -> float:
    """Pixels between the alpha-weighted centroid within `window` px of `expected_px` (x, y)
    and that point."""
    size = alpha.shape[0]
    ys, xs = np.mgrid[0:size, 0:size] + 0.5
    near = np.hypot(xs - expected_px[0], ys - expected_px[1]) <= window
    w = np.where(near, alpha, 0.0)
    centroid = np.array([(w * xs).sum(), (w * ys).sum()]) / w.sum()
    return float(np.linalg.norm(centroid - expected_px))


def test_each_splat_lands_where_the_view_sees_it(ctx):
    cloud, image, depth, manifest = _two_splats(ctx)
    centre, radius = cloud.bounding_sphere()
    size = next(iter(frame_rects(manifest).values()))[2]
    worst, residual = 0.0, {"parallax": 0.0, "plain": 0.0}
    for d in random_directions(8, seed=6):
        basis = view_basis(d, frame_up(d))  # the target view's own basis (the direct render's)
        seen = {"parallax": reconstruct(image, manifest, d, depth=depth)[..., 3],
                "plain": reconstruct(image, manifest, d)[..., 3]}
        oracle = alpha_image(cloud, BakeOptions().model, d, frame_up(d), size)
        for kind, alpha in seen.items():
            residual[kind] += float(np.sum((alpha - oracle) ** 2))
        for point in cloud.positions:
            x, y = basis[:2] @ (point - centre) / radius
            expected = np.array([(x + 1.0) * size / 2.0, (1.0 - y) * size / 2.0])
            window = 4.0 * 0.15 / radius * size / 2.0
            worst = max(worst, _centroid_error(seen["parallax"], expected, window))
    # Each splat where the view sees it, to its rasterisation (≲ 1/3 px) and bilinear reads;
    # and against the transmittance oracle, the plain blend's ghosts cost far more.
    assert worst < 0.5
    assert residual["parallax"] < 0.25 * residual["plain"], residual


def test_wisps_at_the_rim_and_poles_hold_together(ctx):
    # Forty small puffs scattered through a ball: most texels empty, depth jumping puff to puff.
    rng = np.random.default_rng(7)
    points = rng.normal(size=(40, 3)) * [1.5, 0.6, 1.5]
    cloud = Cloud.from_arrays("wisps", points, rng.uniform(0.1, 0.3, 40))
    options = BakeOptions(frames=8, tile=48)
    image, depth, manifest, plan = _baked_with_depth(ctx, cloud, options)
    size = plan.atlas.content
    residual = {"parallax": 0.0, "plain": 0.0}
    for d in EDGE_VIEWS[[0, 2, 4, 5]] / np.linalg.norm(EDGE_VIEWS[[0, 2, 4, 5]], axis=1)[:, None]:
        parallax = reconstruct(image, manifest, d, depth=depth)
        assert np.isfinite(parallax).all()
        oracle = alpha_image(cloud, options.model, d, frame_up(d), size)
        residual["parallax"] += float(np.sum((parallax[..., 3] - oracle) ** 2))
        residual["plain"] += float(np.sum((reconstruct(image, manifest, d)[..., 3] - oracle) ** 2))
    assert residual["parallax"] < residual["plain"], residual
