"""atlas.png's texels made by the GL (atlas/gl_pixels.py) are numpy's (images.png_pixels of
exposure.expose) bit for bit: odd sizes, empty and opaque atlases, the emptiness threshold,
colour past 1, exposure factors, both alpha modes, both row orders of the float texture."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cloudbake.atlas.exposure import expose
from cloudbake.atlas.gl_pixels import gl_png_pixels, level_sizes
from cloudbake.atlas.images import _EMPTY_ALPHA, png_pixels
from cloudbake.errors import CloudbakeError


def _atlas(h: int, w: int, seed: int, fraction: float) -> np.ndarray:
    """Premultiplied float32 RGBA: a `fraction` of texels non-empty, some exactly at the
    emptiness threshold or just above it, some colour past 1."""
    rng = np.random.default_rng(seed)
    alpha = np.where(rng.random((h, w)) < fraction, rng.random((h, w)), 0.0).astype("f4")
    alpha[rng.random((h, w)) < 0.02] = np.float32(_EMPTY_ALPHA)
    alpha[rng.random((h, w)) < 0.02] = np.nextafter(np.float32(_EMPTY_ALPHA), np.float32(1))
    straight = (rng.random((h, w, 3)) * 1.5).astype("f4")
    return np.concatenate([straight * alpha[..., None], alpha[..., None]], -1).astype("f4")


def _through_gl(ctx, rgba: np.ndarray, factor: float, alpha: str, bottom_up: bool,
                division_error: bool = False):
    h, w = rgba.shape[:2]
    rows = rgba[::-1] if bottom_up else rgba  # a GL render's rows run bottom-up
    texture = ctx.texture((w, h), 4, np.ascontiguousarray(rows).tobytes(), dtype="f4")
    try:
        return gl_png_pixels(ctx, texture, factor, alpha, bottom_up=bottom_up,
                             division_error=division_error)
    finally:
        texture.release()


def _numpy(rgba: np.ndarray, factor: float, alpha: str) -> np.ndarray:
    return png_pixels(expose(rgba, factor), alpha)


SIZES = [(64, 96, 0.05), (48, 48, 0.6), (37, 50, 0.1), (64, 31, 0.3), (1, 1, 1.1), (1, 1, 0.0),
         (1, 7, 0.5), (9, 1, 0.5), (33, 65, 0.002), (16, 16, 1.1), (16, 16, 0.0),
         (256, 256, 0.2)]


@pytest.mark.parametrize(("h", "w", "fraction"), SIZES)
@pytest.mark.parametrize("alpha", ["straight", "premultiplied"])
def test_gl_texels_equal_numpys(ctx, h, w, fraction, alpha):
    rgba = _atlas(h, w, h * 1000 + w, fraction)
    for factor in (1.0, 0.61803):
        for bottom_up in (True, False):
            got = _through_gl(ctx, rgba, factor, alpha, bottom_up)
            assert got.shape == (h, w, 4) and got.dtype == np.uint8
            assert np.array_equal(got, _numpy(rgba, factor, alpha)), (factor, bottom_up)


def test_an_opaque_atlas_and_a_sky_over_every_texel(ctx):
    rng = np.random.default_rng(3)
    rgba = np.concatenate([rng.random((40, 24, 3)), np.ones((40, 24, 1))], -1).astype("f4")
    assert np.array_equal(_through_gl(ctx, rgba, 1.0, "straight", True),
                          _numpy(rgba, 1.0, "straight"))


def test_a_blob_atlas_dilates_as_numpy_does(ctx):
    """Round soft blobs in tiles, mostly empty: the shape of a real atlas, where the dilated
    colour crosses many push-pull levels."""
    y, x = np.mgrid[0:192, 0:320].astype(np.float32)
    cells = ((x % 64 - 32) ** 2 + (y % 64 - 32) ** 2) / 24.0**2
    alpha = np.clip(1.0 - cells, 0.0, 1.0) ** 1.5
    colour = np.stack([0.9 + 0.2 * np.sin(x / 9), 0.8 + 0.1 * np.cos(y / 7),
                       np.full_like(x, 0.7)], -1)
    rgba = np.concatenate([colour * alpha[..., None], alpha[..., None]], -1).astype("f4")
    for factor in (1.0, 0.5):
        assert np.array_equal(_through_gl(ctx, rgba, factor, "straight", True),
                              _numpy(rgba, factor, "straight"))


def test_special_values_encode_as_numpy_does(ctx):
    """-0, negatives, huge, tiny, NaN colour; alpha at 0, 1, above 1 and ties of 255 · a."""
    colour = np.float32([0.0, -0.0, -1.0, 3e38, 1e-30, np.nan, 0.5, 1.0, 2.0, 0.0031308])
    ties = (np.arange(10, dtype=np.float32) + np.float32(0.5)) / np.float32(255.0)
    alpha = np.concatenate([np.float32([0.0, 1.0, 1.5, _EMPTY_ALPHA]), ties])
    grid = np.zeros((len(alpha), len(colour), 4), dtype=np.float32)
    grid[..., :3] = colour[None, :, None] * np.float32(0.25)
    grid[..., 3] = alpha[:, None]
    with np.errstate(invalid="ignore", over="ignore"):
        for alpha_mode in ("straight", "premultiplied"):
            assert np.array_equal(_through_gl(ctx, grid, 1.0, alpha_mode, True),
                                  _numpy(grid, 1.0, alpha_mode))


@pytest.mark.parametrize(("h", "w", "fraction"), [(64, 96, 0.3), (37, 50, 0.1), (1, 1, 1.1),
                                                  (256, 256, 0.2)])
def test_a_gl_whose_division_is_off_by_two_ulp_is_corrected(ctx, h, w, fraction):
    """GLSL allows a division 2.5 ulp off: each quotient pushed −2…2 ulp off on purpose,
    then corrected by divide() (gl_pixels.glsl), gives numpy's texels again."""
    rgba = _atlas(h, w, 7 * h + w, fraction)
    for factor in (1.0, 0.61803):
        assert np.array_equal(_through_gl(ctx, rgba, factor, "straight", True, True),
                              _numpy(rgba, factor, "straight")), factor


def test_the_pushed_quotients_would_change_texels_uncorrected(ctx, monkeypatch):
    """The check above can fail: without the correction the pushed quotients show."""
    import cloudbake.atlas.gl_pixels as gl_pixels

    rgba = _atlas(256, 256, 3, 0.3)
    assert gl_pixels._exact_division(ctx)  # llvmpipe: the test's premise
    monkeypatch.setattr(gl_pixels, "load_shader", lambda here, name: Path(here).with_name(
        name).read_text(encoding="utf-8").replace("#ifndef EXACT_DIVISION", "#if 0"))
    ctx.extra = {k: v for k, v in ctx.extra.items() if not k.startswith("cloudbake_gl_pix")}
    try:
        pushed = _through_gl(ctx, rgba, 1.0, "straight", True, True)
    finally:
        ctx.extra = {k: v for k, v in ctx.extra.items() if not k.startswith("cloudbake_gl_pix")}
    assert not np.array_equal(pushed, _numpy(rgba, 1.0, "straight"))


def test_level_sizes_round_odd_sides_up_to_one_by_one():
    assert level_sizes(5, 3) == [(3, 2), (2, 1), (1, 1)]
    assert level_sizes(1, 1) == []
    assert level_sizes(4096, 4096)[-1] == (1, 1) and len(level_sizes(4096, 4096)) == 12


def test_unknown_alpha_modes_are_refused(ctx):
    texture = ctx.texture((2, 2), 4, dtype="f4")
    try:
        with pytest.raises(CloudbakeError, match="alpha mode"):
            gl_png_pixels(ctx, texture, alpha="associated")
    finally:
        texture.release()
