"""The numpy eye-pass oracle itself on what its compositing implies by hand: one splat's alpha is
its kernel, two make 1 − Π(1 − s), the colour is the ambient with no light, the far one is under."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.reference.eye_pass import eye_pass_oracle
from cloudbake.scene import Cloud
from cloudbake.shading.colors import display_opacity
from cloudbake.shading.light.buffer import splat_kernel
from cloudbake.shading.model import ModelParams

FRONT, UP = np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])  # viewer on +z
PARAMS = ModelParams()
SIZE = 16


def _render(cloud: Cloud) -> np.ndarray:
    return eye_pass_oracle(cloud, np.zeros((0, len(cloud), 3)), PARAMS, FRONT, UP, SIZE,
                           lights=[])


def test_one_splat_is_its_kernel_and_the_ambient_colour():
    cloud = Cloud.from_arrays("one", [[0.0, 0.0, 0.0]], 1.0, tint=[1.0, 0.5, 0.25])
    image = _render(cloud)
    peak = display_opacity(cloud, PARAMS)[0]
    centres = ((np.arange(SIZE) + 0.5) / SIZE * 2.0 - 1.0)  # the sphere's radius is 1
    f = np.hypot(centres[None, :], centres[:, None])
    np.testing.assert_allclose(image[..., 3], peak * splat_kernel(f), rtol=1e-12)
    colour = image[..., :3] / np.maximum(image[..., 3:], 1e-300)
    inside = image[..., 3] > 0
    expected = np.broadcast_to(PARAMS.ambient * np.array([1.0, 0.5, 0.25]), colour[inside].shape)
    np.testing.assert_allclose(colour[inside], expected, rtol=1e-12)
    assert image[0, 0, 3] == 0.0  # a corner lies outside the disc


def test_two_splats_in_line_composite_as_one_minus_the_product():
    cloud = Cloud.from_arrays("two", [[0.0, 0.0, -0.5], [0.0, 0.0, 0.5]], 1.0,
                              tint=[[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    image = _render(cloud)
    # The view fits the bounding sphere, radius 1.5 here: pixel centres at 1.5·(2(i + ½)/S − 1).
    centres = 1.5 * ((np.arange(SIZE) + 0.5) / SIZE * 2.0 - 1.0)
    s = display_opacity(cloud, PARAMS)[0] * splat_kernel(np.hypot(centres[None, :],
                                                                  centres[:, None]))
    np.testing.assert_allclose(image[..., 3], 1.0 - (1.0 - s) ** 2, rtol=1e-12)
    # The near (blue, z = +0.5) splat is over the far (red) one: more blue than red shows.
    centre = image[SIZE // 2, SIZE // 2]
    assert centre[2] > centre[0] > 0.0


def test_no_particles_is_a_transparent_image():
    empty = Cloud.from_arrays("none", np.zeros((0, 3)), 1.0)
    assert not _render(empty).any()


@pytest.mark.parametrize("size", [8, 9])
def test_the_image_is_symmetric_about_a_centred_splat(size):
    cloud = Cloud.from_arrays("one", [[0.0, 0.0, 0.0]], 1.0)
    image = eye_pass_oracle(cloud, np.zeros((0, 1, 3)), PARAMS, FRONT, UP, size, lights=[])
    np.testing.assert_allclose(image, image[::-1], atol=1e-15)
    np.testing.assert_allclose(image, image[:, ::-1], atol=1e-15)
