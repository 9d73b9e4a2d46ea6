"""cross3, the cameras' cross product, against numpy's own np.cross (the oracle)."""

from __future__ import annotations

import numpy as np

from cloudbake.views.camera import cross3


def test_cross3_is_np_cross_bit_for_bit():
    rng = np.random.default_rng(20261220)
    scale = 10.0 ** rng.uniform(-30, 30, (20000, 2, 3))
    pairs = rng.normal(size=(20000, 2, 3)) * scale
    pairs[:100, 1] = pairs[:100, 0]  # parallel: exact zeros
    for a, b in pairs:
        assert cross3(a, b).tobytes() == np.cross(a, b).tobytes(), (a, b)
