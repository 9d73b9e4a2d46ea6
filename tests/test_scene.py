"""The scene as plain arrays: a cloud's defaults, its bounding sphere, the default sun."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.scene import DEFAULT_ALBEDO, Cloud, default_sun


def test_from_arrays_fills_every_default_and_copies_its_inputs():
    positions = np.arange(6, dtype=np.float32).reshape(2, 3)
    cloud = Cloud.from_arrays("puffs", positions, 0.5)
    assert (len(cloud), cloud.path) == (2, "/puffs")
    assert cloud.positions.dtype == np.float64 and cloud.radii.tolist() == [0.5, 0.5]
    assert cloud.opacity.tolist() == [1.0, 1.0] and cloud.density.tolist() == [1.0, 1.0]
    assert cloud.albedo.tolist() == [DEFAULT_ALBEDO] * 2 and cloud.tint.shape == (2, 3)
    assert np.all(cloud.tint == 1.0)
    cloud.positions[0, 0] = 99.0
    cloud.radii[0] = 7.0  # a broadcast default must be the cloud's own array
    assert positions[0, 0] == 0.0 and cloud.radii[1] == 0.5


def test_per_particle_values_are_kept():
    cloud = Cloud.from_arrays("c", np.zeros((2, 3)), [1.0, 2.0], path="/World/C",
                              opacity=[0.2, 0.4], tint=[1.0, 0.5, 0.25], albedo=[0.5, 0.7],
                              density=[3.0, 4.0])
    assert cloud.path == "/World/C" and cloud.radii.tolist() == [1.0, 2.0]
    assert cloud.tint.tolist() == [[1.0, 0.5, 0.25]] * 2
    assert (cloud.opacity.tolist(), cloud.albedo.tolist(), cloud.density.tolist()) == (
        [0.2, 0.4], [0.5, 0.7], [3.0, 4.0])


def test_bounding_sphere_of_two_balls_by_hand():
    cloud = Cloud.from_arrays("c", [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]], 1.0)
    centre, radius = cloud.bounding_sphere()
    np.testing.assert_allclose(centre, [0.0, 0.0, 0.0])
    assert radius == pytest.approx(2.0)


def test_bounding_sphere_holds_every_ball_and_touches_one():
    rng = np.random.default_rng(4)
    cloud = Cloud.from_arrays("c", rng.normal(size=(200, 3)) * 10 + 1e5, rng.uniform(0.1, 3, 200))
    centre, radius = cloud.bounding_sphere()
    reach = np.linalg.norm(cloud.positions - centre, axis=1) + cloud.radii
    assert reach.max() == pytest.approx(radius, rel=1e-12)
    lo = (cloud.positions - cloud.radii[:, None]).min(axis=0)
    hi = (cloud.positions + cloud.radii[:, None]).max(axis=0)
    np.testing.assert_allclose(centre, (lo + hi) / 2)  # the box's centre, as documented


def test_the_default_sun_is_white_and_high_in_the_south_east():
    sun = default_sun()
    assert sun.name == "sun" and sun.path == "" and sun.color.tolist() == [1.0, 1.0, 1.0]
    assert np.linalg.norm(sun.direction) == pytest.approx(1.0)
    towards = -sun.direction  # README compass: north = −Z, east = +X, up = +Y
    assert towards[0] > 0 and towards[2] > 0  # east and south
    assert np.degrees(np.arcsin(towards[1])) > 45.0  # high
