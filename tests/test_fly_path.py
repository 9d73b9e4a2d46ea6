"""fly/path.py: the generated camera paths of a stage without a camera."""

from __future__ import annotations

import numpy as np

from cloudbake.fly.path import generated_views
from cloudbake.tolerances import TOL
from tests.fly_views import bounds


def test_through_path_passes_through_the_largest_cloud():
    clouds = [bounds((0, 0, -100.0), 10.0), bounds((50, 20, -300.0), 40.0)]
    views = generated_views("through", clouds, 21, 160, 90, 60.0)
    distances = [np.linalg.norm(v.eye - clouds[1].centre) for v in views]
    assert min(distances) < TOL.float64_far and distances[0] > clouds[1].radius
    assert distances[-1] > clouds[1].radius


def test_orbit_looks_at_the_field():
    clouds = [bounds((0, 0, 0.0), 10.0), bounds((40, 0, 0.0), 10.0)]
    for v in generated_views("orbit", clouds, 8, 160, 90, 60.0):
        to_centre = np.array([20.0, 0, 0]) - v.eye
        assert np.allclose(v.forward, to_centre / np.linalg.norm(to_centre))
