"""Test clouds shared by several test modules."""

from __future__ import annotations

import numpy as np

from cloudbake.scene import Cloud


def cumulus_cloud(count: int, seed: int = 0, size: float = 1000.0) -> Cloud:
    """A small cumulus-like test cloud: a few overlapping gaussian blobs, radii ≈ size/15.

    Its `size` sets the cloud's extent (the generator's clouds are ~1 km).
    """
    rng = np.random.default_rng(seed)
    blobs = 5
    centres = rng.uniform(-0.5, 0.5, (blobs, 3)) * np.array([0.5, 0.15, 0.3]) * size
    sigma = rng.uniform(0.08, 0.14, blobs) * size
    member = rng.integers(0, blobs, count)
    spread = rng.normal(size=(count, 3)) * np.array([1.0, 0.7, 1.0])
    positions = centres[member] + spread * sigma[member, None]
    radii = size / 15.0 * rng.uniform(0.6, 1.4, count)
    return Cloud.from_arrays("cumulus", positions, radii)
