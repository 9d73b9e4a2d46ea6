"""The six-way PNG values (atlas/sixway.py) against the atlas's own dilation (images.dilate)."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.atlas.images import dilate
from cloudbake.atlas.sixway import NEGATIVE, POSITIVE, _straight_dilated, sixway_pixels
from cloudbake.tolerances import TOL


def _maps(h: int, w: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    opacity = np.where(rng.uniform(size=(h, w)) < 0.4, 0.0, rng.uniform(0.05, 1.0, (h, w)))
    colour = opacity[..., None] * rng.uniform(0.0, 0.9, (h, w, 6))
    return colour.astype(np.float32), opacity.astype(np.float32)


@pytest.mark.parametrize("shape", [(16, 24), (15, 9), (8, 8)])
def test_straight_dilation_is_the_atlas_dilation(shape):
    colour, opacity = _maps(*shape, seed=sum(shape))
    filled = opacity > 0.5 / 255.0
    straight = np.where(filled[..., None], colour / np.where(filled, opacity, 1.0)[..., None], 0)
    expected = dilate(straight.astype(np.float32), filled)
    got = _straight_dilated(colour.copy(), opacity)
    assert np.allclose(got, expected, rtol=TOL.float32, atol=0.0)
    assert np.isfinite(got).all() and (got[~filled] > 0).any()  # the holes are filled


def test_png_values_straight_and_premultiplied():
    colour, opacity = _maps(8, 8, seed=3)
    maps = {POSITIVE: np.concatenate([colour[..., :3], opacity[..., None]], -1),
            NEGATIVE: np.concatenate([colour[..., 3:], np.zeros_like(opacity)[..., None]], -1)}
    straight, clipped = sixway_pixels(maps, "straight")
    premultiplied, _ = sixway_pixels(maps, "premultiplied")
    assert clipped == 0
    solid = opacity > 0.5
    for name, channels in ((POSITIVE, slice(0, 3)), (NEGATIVE, slice(3, 6))):
        want = colour[..., channels] / np.where(solid, opacity, 1.0)[..., None]
        assert np.allclose(straight[name][solid][:, :3] / 65535.0, want[solid],
                           atol=TOL.png16)
        assert np.allclose(premultiplied[name][..., :3] / 65535.0, colour[..., channels],
                           atol=TOL.png16)
    assert np.array_equal(straight[POSITIVE][..., 3], np.rint(opacity * 65535.0))
    assert not straight[NEGATIVE][..., 3].any() and not premultiplied[NEGATIVE][..., 3].any()
