"""The GL eye pass against the numpy reference (cloudbake/reference/eye_pass.py)."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.reference.eye_pass import eye_pass_oracle
from cloudbake.scene import Cloud, Light, default_sun
from cloudbake.shading.eye_pass import EyePass, bare_billboards
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.tolerances import TOL
from cloudbake.views.camera import frame_up
from tests.clouds import cumulus_cloud

LIGHTS = [default_sun(), Light("rim", "", np.array([0.6, 0.0, 0.8]), np.array([0.5, 0.4, 0.3]))]
DIRECTIONS = [np.array([0.3, 0.2, 0.9]), np.array([0.0, 1.0, 0.0]), np.array([-0.5, -0.7, 0.1])]


@pytest.fixture
def atlas(float_target):
    """A 2 × 1 tile RGBA float target cleared to 0."""
    return float_target(192, 96)


def read_tiles(target) -> tuple[np.ndarray, np.ndarray]:
    image = target.read(bottom_up=True)
    return image[:, :96].astype(np.float64), image[:, 96:].astype(np.float64)


# g = 0.2 keeps p(0)·scatter < 1; beyond g ≈ 0.3 the model brightens the light along its path.
@pytest.mark.parametrize("params", [ModelParams(light_buffer=64),
                                    ModelParams(light_buffer=64, phase="henyey-greenstein", g=0.2)])
@pytest.mark.parametrize("direction", DIRECTIONS, ids=["oblique", "above", "below"])
def test_eye_pass_matches_the_reference_in_its_viewport_only(ctx, atlas, params, direction):
    cloud = cumulus_cloud(250, seed=7, size=50.0)
    shaded = shade(ctx, cloud, LIGHTS, params)
    d = direction / np.linalg.norm(direction)
    eye = EyePass(ctx, cloud, LIGHTS, shaded.lit, params)
    eye.render(atlas, (96, 0, 96, 96), d, frame_up(d))
    eye.release()
    untouched, tile = read_tiles(atlas)
    expected = eye_pass_oracle(cloud, shaded.lit, params, d, frame_up(d), 96, lights=LIGHTS)
    assert np.all(untouched == 0.0)
    assert np.all(np.isfinite(tile))
    assert np.all((tile[..., 3] >= 0.0) & (tile[..., 3] <= 1.0))
    assert expected[..., 3].max() > 0.9  # the view is actually covered
    np.testing.assert_allclose(tile, expected, rtol=TOL.eye_pass_rtol, atol=TOL.eye_pass_atol)


def test_a_cloud_far_from_the_origin_renders_as_at_the_origin(ctx, atlas):
    params = ModelParams(light_buffer=64)
    near = cumulus_cloud(200, seed=8, size=50.0)
    far = Cloud.from_arrays("far", near.positions + 1e5, near.radii)
    d = DIRECTIONS[0] / np.linalg.norm(DIRECTIONS[0])
    for tile, cloud in ((0, near), (96, far)):
        lit = shade(ctx, cloud, LIGHTS, params).lit
        eye = EyePass(ctx, cloud, LIGHTS, lit, params)
        eye.render(atlas, (tile, 0, 96, 96), d, frame_up(d))
        eye.release()
    left, right = read_tiles(atlas)
    np.testing.assert_allclose(right, left, rtol=TOL.eye_pass_rtol, atol=TOL.eye_pass_atol)


def test_a_single_opaque_particle_has_the_splat_profile_in_alpha(ctx, atlas):
    cloud = Cloud.from_arrays("one", [[0.0, 0.0, 0.0]], [2.0])
    lit = shade(ctx, cloud, LIGHTS, ModelParams()).lit
    eye = EyePass(ctx, cloud, LIGHTS, lit, ModelParams())
    eye.render(atlas, (0, 0, 96, 96), np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0]))
    eye.release()
    tile, _ = read_tiles(atlas)
    centre = (np.arange(96) + 0.5) / 48 - 1.0  # the sphere (radius 2) fills the tile
    f = np.hypot(centre[None, :], centre[:, None])
    expected_alpha = np.where(f < 1, 0.4 * (2 * f**3 - 3 * f**2 + 1), 0.0)
    np.testing.assert_allclose(tile[..., 3], expected_alpha, atol=TOL.eye_pass_one_splat)


def test_bare_billboards_cover_the_same_squares(ctx, atlas):
    cloud = Cloud.from_arrays("one", [[0.0, 0.0, 0.0]], [2.0])
    bare_billboards(ctx, cloud, atlas, (96, 0, 96, 96), np.array([0.0, 0.0, 1.0]),
                    np.array([0.0, 1.0, 0.0]))
    untouched, tile = read_tiles(atlas)
    assert np.all(untouched == 0.0)
    assert np.all(tile[..., 3] == np.float32(0.25))  # one quad over the whole tile
