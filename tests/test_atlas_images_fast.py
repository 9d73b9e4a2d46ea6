"""The fast paths of the atlas writers give the values of the plain computations, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.atlas.images import _EMPTY_ALPHA, downsample, png_pixels, srgb8, srgb_encode


def _curve8(linear: np.ndarray) -> np.ndarray:
    """The plain computation: the sRGB curve in float32, then rint(255 · x)."""
    encoded = srgb_encode(np.asarray(linear, dtype=np.float32))
    return np.rint(np.clip(encoded, 0.0, 1.0) * 255.0).astype(np.uint8)


def _push_pull_reference(colour: np.ndarray, filled: np.ndarray) -> np.ndarray:
    """Push-pull dilation written the plain way (2 × 2 reshape-sums, nearest pull)."""
    weight = filled.astype(np.float32)
    if weight.all() or not weight.any():
        return colour
    h, w = weight.shape
    ph, pw = h + h % 2, w + w % 2
    sums = np.zeros((ph, pw, 3), dtype=np.float32)
    counts = np.zeros((ph, pw), dtype=np.float32)
    sums[:h, :w] = colour * weight[..., None]
    counts[:h, :w] = weight
    sums = sums.reshape(ph // 2, 2, pw // 2, 2, 3).sum(axis=(1, 3))
    counts = counts.reshape(ph // 2, 2, pw // 2, 2).sum(axis=(1, 3))
    coarse = np.where((counts > 0)[..., None], sums / np.maximum(counts, 1.0)[..., None], 0.0)
    coarse = _push_pull_reference(coarse.astype(np.float32), counts > 0)
    pulled = np.repeat(np.repeat(coarse, 2, axis=0), 2, axis=1)[:h, :w]
    return np.where(filled[..., None], colour, pulled)


def _straight_reference(rgba: np.ndarray) -> np.ndarray:
    alpha = rgba[..., 3:4]
    filled = alpha[..., 0] > _EMPTY_ALPHA
    straight = np.where(filled[..., None], rgba[..., :3] / np.where(filled[..., None], alpha, 1),
                        0).astype(np.float32)
    colour = _push_pull_reference(straight, filled)
    alpha8 = np.rint(np.clip(alpha, 0, 1) * 255).astype(np.uint8)
    return np.concatenate([_curve8(colour), alpha8], axis=-1)


def _around_code_steps() -> np.ndarray:
    """Every float32 between the samples either side of each step of the plain 8-bit code
    (a dense scan of 0..1 brackets the steps), and a margin of 1000 bit patterns."""
    x = np.linspace(0.0, 1.0, 2_000_001, dtype=np.float32)
    up = np.flatnonzero(np.diff(_curve8(x).astype(int)) > 0)
    assert len(up) == 255
    bits = x.view(np.uint32).astype(np.int64)
    spans = [np.arange(bits[i] - 1000, bits[i + 1] + 1000) for i in up]
    return np.concatenate(spans).astype(np.uint32).view(np.float32)


def test_srgb8_equals_the_curve_around_every_code_step():
    x = _around_code_steps()
    assert np.array_equal(srgb8(x), _curve8(x))


def test_srgb8_equals_the_curve_on_random_and_out_of_range_values():
    rng = np.random.default_rng(11)
    x = np.concatenate([rng.random(300_000, dtype=np.float32) ** 3,
                        np.float32([-1.0, -0.0, 0.0, 1.0, 1.5, 3e38, -3e38, 1e-30])])
    assert np.array_equal(srgb8(x), _curve8(x))
    assert srgb8(x.reshape(-1, 2)).shape == (len(x) // 2, 2)


def _sparse_atlas(h: int, w: int, seed: int, fraction: float) -> np.ndarray:
    rng = np.random.default_rng(seed)
    alpha = np.where(rng.random((h, w)) < fraction, rng.random((h, w)), 0.0)
    alpha[rng.random((h, w)) < 0.02] = 0.5 / 255.0  # exactly the emptiness threshold
    straight = rng.random((h, w, 3)) * 1.2  # some colour past 1: clipped by the encode
    return np.concatenate([straight * alpha[..., None], alpha[..., None]], -1).astype("f4")


@pytest.mark.parametrize(("h", "w", "fraction"), [(64, 96, 0.05), (48, 48, 0.6), (37, 50, 0.1),
                                                  (64, 31, 0.3), (16, 16, 1.1), (16, 16, 0.0),
                                                  (512, 512, 0.7)])
def test_straight_png_pixels_equal_the_plain_push_pull(h, w, fraction):
    rgba = _sparse_atlas(h, w, seed=h * w, fraction=fraction)
    assert np.array_equal(png_pixels(rgba, "straight"), _straight_reference(rgba))


def test_premultiplied_png_pixels_equal_the_plain_encode():
    rgba = _sparse_atlas(40, 60, seed=3, fraction=0.4)
    expected = np.concatenate([_curve8(rgba[..., :3]), np.rint(rgba[..., 3:] * 255)], -1)
    assert np.array_equal(png_pixels(rgba, "premultiplied"), expected.astype(np.uint8))


@pytest.mark.parametrize("k", [2, 3, 11])
def test_downsample_equals_the_float64_block_mean(k):
    rgba = np.random.default_rng(k).random((4 * k, 6 * k, 4)).astype(np.float32) ** 4
    blocks = rgba.astype(np.float64).reshape(4, k, 6, k, 4)
    expected = blocks.mean(axis=(1, 3)).astype(np.float32)
    assert np.array_equal(downsample(rgba, k), expected)


@pytest.mark.parametrize(("h", "w"), [(72, 128), (37, 50)])
def test_an_opaque_image_gives_the_plain_values(h, w):
    """A fly frame over its sky: every alpha exactly 1 (the fast path) against the plain
    division and encode, flipped read-backs included."""
    rng = np.random.default_rng(h * w)
    rgba = np.concatenate([rng.random((h, w, 3)) * 1.1, np.ones((h, w, 1))], -1).astype("f4")
    for image in (rgba, np.flipud(rgba)):
        assert np.array_equal(png_pixels(image), _straight_reference(image))
