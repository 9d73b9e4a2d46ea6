"""The depth map (`--maps depth`, atlas/depth.py) against the numpy transmittance oracle's
opacity-weighted depth (reference/transmittance.alpha_and_depth_image): the GL's second
attachment of the same eye pass, per frame; and the oracle itself on analytic cases."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.atlas.depth import decode_png, depth_map, png_codes
from cloudbake.atlas.images import dilate
from cloudbake.atlas.layout import AtlasLayout
from cloudbake.config import BakeOptions
from cloudbake.generate import generate
from cloudbake.plan import plan_cloud
from cloudbake.reference.kernel import splat_profile
from cloudbake.reference.transmittance import alpha_and_depth_image, alpha_image
from cloudbake.scene import Cloud
from cloudbake.shading.frames import frame_ups, render_atlas, render_atlas_and_half
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.tolerances import TOL
from cloudbake.views.camera import frame_up

FRONT = np.array([0.0, 0.0, 1.0])  # viewer on +z: right = +x, up = +y, depth = z / R
#: Texels whose alpha is at least this are compared as depths (below, as Σ depth·weight).
SOLID = 0.05


def test_two_splats_weigh_by_what_each_adds_to_alpha():
    params = ModelParams(splat_peak=0.6)
    # Two unit splats on the axis, at z = +1 (front) and z = −1 (back): R = 2, so ±0.5 radii.
    cloud = Cloud.from_arrays("two", [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]], [1.0, 1.0])
    alpha, weighted = alpha_and_depth_image(cloud, params, FRONT, frame_up(FRONT), 9)
    centre = cloud.bounding_sphere()[0]
    _, radius = cloud.bounding_sphere()
    f = np.hypot(*np.meshgrid(np.arange(9) - 4.0, np.arange(9) - 4.0)) * (2 * radius / 9)
    s = 0.6 * splat_profile(f)  # both splats cover the same pixels alike
    z_front, z_back = (1.0 - centre[2]) / radius, (-1.0 - centre[2]) / radius
    want = z_front * s + z_back * s * (1.0 - s)
    np.testing.assert_allclose(weighted, want, atol=TOL.float64)
    np.testing.assert_allclose(alpha, 1.0 - (1.0 - s) ** 2, atol=TOL.float64)
    # The front splat weighs more: the mean leans towards the viewer.
    assert weighted[4, 4] / alpha[4, 4] > 0.5 * (z_front + z_back)


def test_alpha_is_the_same_composited_front_to_back():
    clouds, _ = generate("field", 5, 120)
    d = np.array([0.3, 0.8, -0.52]) / np.linalg.norm([0.3, 0.8, -0.52])
    params = ModelParams()
    alpha, _ = alpha_and_depth_image(clouds[0], params, d, frame_up(d), 24)
    # The same product in another order: equal to rounding.
    np.testing.assert_allclose(alpha, alpha_image(clouds[0], params, d, frame_up(d), 24),
                               atol=TOL.float64)


@pytest.fixture
def baked(ctx):
    clouds, lights = generate("cumulus", 3, 300)
    cloud = clouds[0]
    options = BakeOptions(frames=3, tile=48, layout="octahedral")
    plan = plan_cloud(cloud, options)
    shaded = shade(ctx, cloud, lights, options.model)
    return cloud, lights, shaded, options, plan


@pytest.mark.parametrize("supersample", [1, 2])
def test_depth_map_is_the_oracles_weighted_depth(ctx, baked, supersample):
    cloud, lights, shaded, options, plan = baked
    image, _, depth = render_atlas_and_half(ctx, cloud, lights, shaded.eye_lit, options.model,
                                            plan.layout, plan.atlas, supersample, depth=True)
    directions, ups = plan.layout.frame_directions(), frame_ups(plan.layout)
    for row, col in plan.atlas.cells():
        x, y, w, h = plan.atlas.content_rect(row, col)
        s = supersample
        alpha, weighted = alpha_and_depth_image(cloud, options.model, directions[row, col],
                                                ups[row, col], w * s)
        if s > 1:
            alpha, weighted = (a.reshape(w, s, w, s).mean(axis=(1, 3)) for a in (alpha, weighted))
        got_alpha, got = image[y:y + h, x:x + w, 3], depth[y:y + h, x:x + w]
        np.testing.assert_allclose(got_alpha, alpha, atol=TOL.eye_pass_atol)
        filled = got_alpha > 0.5 / 255.0
        np.testing.assert_allclose((got * got_alpha)[filled], weighted[filled],
                                   atol=TOL.eye_pass_atol)
        solid = alpha > SOLID
        assert solid.sum() > 100  # the comparison sees the cloud, not the background
        np.testing.assert_allclose(got[solid], (weighted / np.where(solid, alpha, 1))[solid],
                                   atol=TOL.eye_pass_atol / SOLID)


def test_depth_leaves_the_colour_atlas_as_it_was(ctx, baked):
    cloud, lights, shaded, options, plan = baked
    plain = render_atlas(ctx, cloud, lights, shaded.eye_lit, options.model, plan.layout,
                         plan.atlas)
    image, _, depth = render_atlas_and_half(ctx, cloud, lights, shaded.eye_lit, options.model,
                                            plan.layout, plan.atlas, depth=True)
    assert np.array_equal(np.asarray(plain), np.asarray(image))
    assert np.isfinite(depth).all() and np.abs(depth).max() <= 1.0


def test_empty_texels_take_their_own_cells_depths():
    # Two cells: the left one's only filled texels at depth 0.5, the right one's at −0.5.
    atlas = AtlasLayout(2, 1, 8, 1)
    alpha = np.zeros((8, 16), dtype=np.float32)
    weighted = np.zeros_like(alpha)
    alpha[3, 2], weighted[3, 2] = 0.5, 0.25
    alpha[4, 12:14], weighted[4, 12:14] = 0.8, -0.4
    depth = depth_map(weighted, alpha, atlas)
    assert np.all(depth[:, :8] == np.float32(0.5)) and np.all(depth[:, 8:] == np.float32(-0.5))
    empty = depth_map(np.zeros_like(alpha), np.zeros_like(alpha), atlas)
    assert not empty.any()  # a cell with nothing in it: 0, the plane through the centre


def test_png_codes_span_minus_one_to_one():
    depth = np.array([[-1.0, 0.0, 1.0, 0.25]], dtype=np.float32)
    codes = png_codes(depth)
    assert codes[..., 0].tolist() == [[0, 32768, 65535, 40959]]  # 1.25 × 32767.5 = 40959.4
    np.testing.assert_allclose(decode_png(codes)[..., 0], depth,
                               atol=1.0 / 65535.0 + TOL.float32)  # half a code step


@pytest.mark.parametrize("cell", [8, 32, 12, 7])  # 8 and 32 take the whole-atlas pyramid
def test_cells_are_dilated_as_the_atlas_dilation_does_one_image(cell):
    # The batched push-pull of every cell against images.dilate run on each cell alone.
    atlas = AtlasLayout(3, 2, cell, 1)
    rng = np.random.default_rng(cell)
    alpha = np.where(rng.uniform(size=(atlas.height, atlas.width)) < 0.8, 0.0,
                     rng.uniform(0.1, 1.0, (atlas.height, atlas.width))).astype(np.float32)
    alpha[:cell, :cell] = 0.0  # one empty cell
    weighted = (alpha * rng.uniform(-1, 1, alpha.shape)).astype(np.float32)
    got = depth_map(weighted, alpha, atlas)
    filled = alpha > 0.5 / 255.0
    raw = np.where(filled, weighted / np.where(filled, alpha, 1.0), 0.0).astype(np.float32)
    for row, col in atlas.cells():
        x, y, w, h = atlas.cell_rect(row, col)
        cell_filled = filled[y:y + h, x:x + w]
        want = (dilate(raw[y:y + h, x:x + w, None], cell_filled)[..., 0] if cell_filled.any()
                else np.zeros((h, w)))
        np.testing.assert_allclose(got[y:y + h, x:x + w], want, rtol=TOL.float32,
                                   atol=TOL.float32)


@pytest.mark.parametrize("empty", [0.8, 0.999])
def test_the_whole_atlas_pyramid_gives_the_per_cell_push_pulls_bits(empty):
    # Power-of-two cells take one pyramid over the atlas; it must equal, bit for bit, the
    # per-cell push-pull that other cell sizes take (mostly empty cells: wisps).
    from cloudbake.atlas.depth import _push_pull

    atlas = AtlasLayout(4, 3, 16, 2)
    rng = np.random.default_rng(7)
    alpha = np.where(rng.uniform(size=(atlas.height, atlas.width)) < empty, 0.0,
                     rng.uniform(0.1, 1.0, (atlas.height, atlas.width))).astype(np.float32)
    weighted = (alpha * rng.uniform(-1, 1, alpha.shape)).astype(np.float32)
    got = depth_map(weighted, alpha, atlas)
    filled = alpha > 0.5 / 255.0
    raw = np.where(filled, weighted / np.where(filled, alpha, 1.0), 0.0).astype(np.float32)
    c = atlas.cell
    cells = raw.reshape(atlas.rows, c, atlas.cols, c).swapaxes(1, 2).reshape(-1, c, c)
    mask = filled.reshape(atlas.rows, c, atlas.cols, c).swapaxes(1, 2).reshape(-1, c, c)
    want = (_push_pull(cells, mask).reshape(atlas.rows, atlas.cols, c, c).swapaxes(1, 2)
            .reshape(raw.shape))
    assert got.dtype == np.float32 and np.array_equal(got, want)
