"""What the GPU light passes upload: every particle's light-buffer data, nearest the light first."""

from __future__ import annotations

import numpy as np

from cloudbake.scene import Light
from cloudbake.shading.light.buffer import geometry_patches, light_geometry
from cloudbake.shading.light.upload import sorted_particles, unsort
from cloudbake.shading.model import ModelParams
from tests.clouds import cumulus_cloud

LIGHT = Light("l", "", np.array([0.48, -0.6, 0.64]), np.ones(3))
PARAMS = ModelParams(light_buffer=64)


def test_particles_are_in_light_order_with_their_own_rows():
    cloud = cumulus_cloud(200, seed=8)
    sorted_ = sorted_particles(cloud, LIGHT, PARAMS)
    assert len(sorted_) == 200 and sorted_.size == 64
    assert sorted(sorted_.order.tolist()) == list(range(200))  # a permutation
    depth = cloud.positions[sorted_.order] @ LIGHT.direction  # along the light's travel
    assert np.all(np.diff(depth) >= 0.0)  # nearest to the light first
    patches = np.stack(geometry_patches(light_geometry(cloud, LIGHT, PARAMS), PARAMS), axis=1)
    np.testing.assert_array_equal(sorted_.patches, patches[sorted_.order])
    assert sorted_.patches.dtype == np.int32 and sorted_.splats.dtype == np.float32
    assert np.all(sorted_.splats[:, 3] > 0) and np.all(sorted_.splats[:, 3] <= PARAMS.splat_peak)


def test_unsort_puts_light_order_values_back_in_the_clouds_order():
    order = np.array([2, 0, 3, 1])
    values = np.array([10.0, 20.0, 30.0, 40.0])  # for particles 2, 0, 3, 1
    np.testing.assert_array_equal(unsort(values, order), [20.0, 40.0, 10.0, 30.0])
