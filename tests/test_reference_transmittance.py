"""The alpha oracle (cloudbake.reference.transmittance.alpha_image): analytic cases."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.reference.kernel import PEAK_OPACITY_CAP
from cloudbake.reference.transmittance import alpha_image, sample_offsets
from cloudbake.scene import Cloud
from cloudbake.shading.model import ModelParams
from cloudbake.tolerances import TOL
from cloudbake.views.camera import frame_up

FRONT = np.array([0.0, 0.0, 1.0])  # viewer on +z: right = +x, up = +y


def one_particle(**arrays) -> Cloud:
    return Cloud.from_arrays("one", [[3.0, -2.0, 7.0]], [1.5], **arrays)


def test_single_particle_centre_pixel_is_the_peak_opacity():
    params = ModelParams()
    alpha = alpha_image(one_particle(), params, FRONT, frame_up(FRONT), 9)
    # An odd image puts a pixel centre on the particle's centre: alpha = v0 · w, w = 1.
    assert alpha[4, 4] == pytest.approx(params.splat_peak, rel=TOL.float64)
    assert alpha.max() == pytest.approx(params.splat_peak, rel=TOL.float64)


def test_single_particle_profile_matches_the_splat_polynomial():
    params = ModelParams(splat_peak=0.7)
    size = 33
    alpha = alpha_image(one_particle(), params, FRONT, frame_up(FRONT), size)
    # The sphere is the particle itself, so pixel centres sample f = r / R on [-1, 1]².
    x = sample_offsets(size, 1.0)
    f = np.hypot(x[None, :], x[:, None])
    expected = np.where(f < 1, 0.7 * (1 - 3 * f**2 + 2 * f**3), 0.0)
    np.testing.assert_allclose(alpha, expected, atol=TOL.float64)


def test_two_coincident_particles_compose_as_one_minus_the_square_of_transmittance():
    params = ModelParams()
    two = Cloud.from_arrays("two", [[0.0, 0.0, 0.0]] * 2, [1.0, 1.0])
    one = Cloud.from_arrays("one", [[0.0, 0.0, 0.0]], [1.0])
    direction = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    up = frame_up(direction)
    single = alpha_image(one, params, direction, up, 15)
    double = alpha_image(two, params, direction, up, 15)
    np.testing.assert_allclose(double, 1 - (1 - single) ** 2, atol=TOL.float64)
    assert double[7, 7] == pytest.approx(1 - (1 - params.splat_peak) ** 2, rel=TOL.float64)


def test_opacity_and_density_scale_the_peak_as_the_spec_says():
    params = ModelParams(extinction=3.0)
    cloud = one_particle(opacity=[0.5], density=[0.2])
    alpha = alpha_image(cloud, params, FRONT, frame_up(FRONT), 9)
    w = 0.5 * (1 - np.exp(-3.0 * 0.2)) / (1 - np.exp(-3.0))
    assert alpha[4, 4] == pytest.approx(params.splat_peak * w, rel=TOL.float64)


def test_peak_opacity_is_capped_so_alpha_stays_below_one():
    alpha = alpha_image(one_particle(opacity=[10.0]), ModelParams(), FRONT, frame_up(FRONT), 9)
    assert alpha.max() == pytest.approx(PEAK_OPACITY_CAP)
    assert np.all((alpha >= 0) & (alpha <= 1))


def test_image_orientation_right_is_right_and_row_zero_is_the_top():
    # A big particle at the origin and a small one up and to the right (+x, +y seen from +z).
    cloud = Cloud.from_arrays("pair", [[0.0, 0.0, 0.0], [2.0, 2.0, 0.0]], [1.0, 0.4])
    size = 40
    alpha = alpha_image(cloud, ModelParams(), FRONT, frame_up(FRONT), size)
    centre, radius = cloud.bounding_sphere()
    column = int((2.0 - centre[0] + radius) / (2 * radius) * size)
    row = int((radius - (2.0 - centre[1])) / (2 * radius) * size)
    assert alpha[row, column] > 0.3
    # The mirror images of that spot (left, or bottom) hold no particle.
    assert alpha[row, size - 1 - column] == 0.0
    assert alpha[size - 1 - row, column] == 0.0


def test_far_from_the_origin_gives_the_same_image():
    rng = np.random.default_rng(3)
    positions = rng.normal(size=(20, 3))
    radii = rng.uniform(0.3, 0.8, 20)
    direction = np.array([0.2, 0.9, -0.3]) / np.linalg.norm([0.2, 0.9, -0.3])
    up = frame_up(direction)
    near = alpha_image(Cloud.from_arrays("n", positions, radii), ModelParams(), direction, up, 32)
    far = alpha_image(Cloud.from_arrays("f", positions + 1e5, radii), ModelParams(), direction,
                      up, 32)
    np.testing.assert_allclose(far, near, atol=TOL.float64_far)
