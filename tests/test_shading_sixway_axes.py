"""A frame's six-way basis and its six lights, against the convention stated by hand."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.shading.sixway.axes import AXES, axis_light_directions, sixway_basis, towards_light
from tests.clouds import random_directions


def test_a_frame_seen_from_the_front_has_the_screens_axes():
    # Seen from +z (cloud → viewer along +z) with +y up: right is +x, back (away) is −z.
    basis = sixway_basis(np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0]))
    np.testing.assert_allclose(basis, [[1, 0, 0], [0, 1, 0], [0, 0, -1]], atol=1e-15)


@pytest.mark.parametrize("index", range(5))
def test_every_basis_is_orthonormal_with_back_away_from_the_viewer(index):
    direction = random_directions(5, seed=11)[index]
    basis = sixway_basis(direction, np.array([0.0, 1.0, 0.0]))
    np.testing.assert_allclose(basis @ basis.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(basis[2], -direction, atol=1e-12)


def test_the_light_from_each_axis_travels_against_it_and_points_back_to_it():
    basis = sixway_basis(np.array([0.3, 0.5, 0.8]), np.array([0.0, 1.0, 0.0]))
    lights = axis_light_directions(basis)
    assert lights.shape == (6, 3) and AXES == ("+x", "+y", "+z", "-x", "-y", "-z")
    np.testing.assert_allclose(lights[0], -basis[0])  # "+x": arrives from the right
    np.testing.assert_allclose(lights[3], basis[0])
    for axis, light in enumerate(lights):  # towards that light, in the frame's basis: the axis
        sign = 1.0 if axis < 3 else -1.0
        np.testing.assert_allclose(towards_light(basis, light), sign * np.eye(3)[axis % 3],
                                   atol=1e-12)
