"""reference/suite_render.cloud_digest names a cloud: the last bit of a float64 (which numpy's
transcendental functions leave to the processor) does not change it; a moved particle does."""

from __future__ import annotations

import numpy as np

from cloudbake.reference.suite import suite_cloud
from cloudbake.reference.suite_render import cloud_digest
from cloudbake.scene import Cloud


def _with(cloud: Cloud, positions: np.ndarray, radii: np.ndarray) -> Cloud:
    return Cloud.from_arrays(cloud.name, positions, radii, opacity=cloud.opacity,
                             albedo=cloud.albedo, density=cloud.density)


def test_a_last_bit_apart_is_the_same_cloud():
    cloud = suite_cloud("heap")
    nudged = _with(cloud, np.nextafter(cloud.positions, np.inf), np.nextafter(cloud.radii, 0))
    assert not np.array_equal(nudged.positions, cloud.positions)  # the nudge is real
    assert cloud_digest(nudged) == cloud_digest(cloud)


def test_a_moved_particle_or_another_radius_is_another_cloud():
    cloud = suite_cloud("heap")
    moved = cloud.positions.copy()
    moved[17, 0] += 1e-3  # a millimetre
    bigger = cloud.radii.copy()
    bigger[3] *= 1.0001
    assert cloud_digest(_with(cloud, moved, cloud.radii)) != cloud_digest(cloud)
    assert cloud_digest(_with(cloud, cloud.positions, bigger)) != cloud_digest(cloud)
