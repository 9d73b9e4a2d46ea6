"""The eye pass draws what the plain draw would: sort order, quad cover, kernel outside the disk."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from cloudbake.reference.eye_pass import eye_pass_oracle
from cloudbake.scene import Cloud, Light
from cloudbake.shading.eye_pass import EyePass, back_to_front
from cloudbake.shading.model import ModelParams
from cloudbake.tolerances import TOL

SIZE = 64
TOWARDS_Z = np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(-3, 3), min_size=0, max_size=40), st.booleans())
def test_back_to_front_is_the_stable_sort(levels, spread):
    depth = np.array(levels, dtype=np.float64)
    if spread:  # no ties: the fast path alone decides
        depth = depth + np.arange(len(depth)) * 1e-3
    assert np.array_equal(back_to_front(depth), np.argsort(depth, kind="stable"))


@pytest.fixture
def tile(float_target):
    return float_target(SIZE)


def _render(ctx, fbo, cloud: Cloud, lit: np.ndarray, lights: list[Light]) -> np.ndarray:
    eye = EyePass(ctx, cloud, lights, lit, ModelParams())
    try:
        eye.render(fbo, (0, 0, SIZE, SIZE), *TOWARDS_Z)
    finally:
        eye.release()
    return fbo.read(bottom_up=True).astype(np.float64)


def test_texels_outside_the_disk_keep_their_value(ctx, tile):
    # One particle filling the tile: the quad covers every texel, the disk only the inner ones.
    cloud = Cloud.from_arrays("one", [[0.0, 0.0, 0.0]], [2.0])
    background = (0.125, 0.25, 0.375, 0.5)
    tile.clear(background)
    image = _render(ctx, tile, cloud, np.zeros((0, 1, 3)), [])
    centre = (np.arange(SIZE) + 0.5) / (SIZE / 2) - 1.0
    outside = np.hypot(centre[None, :], centre[:, None]) >= 1.0
    assert outside.sum() > 0.2 * SIZE * SIZE
    assert np.all(image[outside] == np.array(background, dtype=np.float32))
    assert np.all(image[~outside][:, 3] > background[3])


def test_coincident_particles_blend_in_index_order(ctx, tile):
    # Equal depths: the stable order draws the later particle on top, as the reference does.
    positions = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [3.0, 1.0, 0.0]]
    tint = np.array([[1.0, 0.1, 0.1], [0.1, 0.1, 1.0], [0.2, 1.0, 0.2]])
    cloud = Cloud.from_arrays("ties", positions, [2.5, 2.5, 1.5], tint=tint)
    light = Light("sun", "", np.array([0.0, -0.6, -0.8]), np.ones(3))
    lit = np.array([[[0.5, 0.4, 0.3], [0.2, 0.3, 0.4], [0.6, 0.6, 0.6]]])
    tile.clear()
    image = _render(ctx, tile, cloud, lit, [light])
    expected = eye_pass_oracle(cloud, lit, ModelParams(), *TOWARDS_Z, SIZE, lights=[light])
    np.testing.assert_allclose(image, expected, rtol=TOL.eye_pass_rtol, atol=TOL.eye_pass_atol)
    swapped = Cloud.from_arrays("ties", positions, [2.5, 2.5, 1.5], tint=tint[[1, 0, 2]])
    other = eye_pass_oracle(swapped, lit[:, [1, 0, 2]], ModelParams(), *TOWARDS_Z, SIZE,
                             lights=[light])
    assert np.abs(other - expected).max() > 10 * TOL.eye_pass_atol  # the order is visible
