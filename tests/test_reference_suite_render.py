"""The committed reference set read back: every view of the design in tests/references, each a
finite premultiplied image, and the digest that ties a view to its cloud."""

from __future__ import annotations

import dataclasses

import numpy as np

from cloudbake.bench.radiance import SUITE
from cloudbake.reference.suite import SIZE, suite_cloud, suite_views
from cloudbake.reference.suite_render import cloud_digest, read_suite


def test_every_view_of_the_design_is_committed_as_a_finite_premultiplied_image():
    index, images = read_suite(SUITE)
    assert sorted(i.view.label for i in images) == sorted(v.label for v in suite_views())
    for item in images:
        assert item.image.shape == (SIZE, SIZE, 4) and np.all(np.isfinite(item.image))
        alpha = item.image[..., 3]
        assert alpha.min() >= 0.0 and alpha.max() <= 1.0 + 1e-3
    assert set(index["clouds"]) == {i.view.cloud for i in images}


def test_the_digest_follows_every_particle_array():
    cloud = suite_cloud("wisp")
    digest = cloud_digest(cloud)
    assert len(digest) == 24 and digest == cloud_digest(suite_cloud("wisp"))
    for field in ("positions", "radii", "opacity", "density", "albedo"):
        changed = dataclasses.replace(cloud, **{field: getattr(cloud, field) * 1.001})
        assert cloud_digest(changed) != digest, field
