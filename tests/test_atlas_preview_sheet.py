"""The contact sheet's box filter: padded_downsample equals downsample() of a zero-padded copy
of the atlas, bit for bit (the copy it no longer makes is the oracle)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cloudbake.atlas.images import downsample
from cloudbake.atlas.preview import padded_downsample


def _padded_copy(atlas: np.ndarray, k: int) -> np.ndarray:
    h, w, c = atlas.shape
    padded = np.zeros((math.ceil(h / k) * k, math.ceil(w / k) * k, c), dtype=np.float32)
    padded[:h, :w] = atlas
    return padded


@pytest.mark.parametrize(("h", "w", "k"), [(512, 512, 11), (100, 37, 3), (64, 64, 4),
                                           (65, 130, 9), (10, 10, 12), (7, 300, 2)])
def test_equals_the_downsample_of_a_padded_copy(h, w, k):
    atlas = np.random.default_rng(h * w + k).uniform(0.0, 1.0, (h, w, 4)).astype(np.float32)
    for view in (atlas, np.flipud(atlas)):  # contiguous, and a read-back seen upside down
        expected = downsample(_padded_copy(view, k), k)
        assert np.array_equal(padded_downsample(view, k).view(np.uint32), expected.view(np.uint32))
