"""Image files: stored values checked by reading them back as stored, determinism, sRGB."""

from __future__ import annotations

import numpy as np
import OpenImageIO as oiio
import pytest

from cloudbake.atlas.images import (
    dilate,
    downsample,
    png_pixels,
    read_image,
    srgb_decode,
    srgb_encode,
    write_exr,
    write_png,
)
from cloudbake.tolerances import TOL


def _blob_atlas() -> np.ndarray:
    """Premultiplied RGBA: a soft disc of one straight colour on transparent black."""
    yy, xx = np.mgrid[0:32, 0:48]
    alpha = np.clip(1.2 - np.hypot(xx - 20, yy - 14) / 9.0, 0.0, 1.0)
    straight = np.array([0.8, 0.35, 0.1])
    rgba = np.concatenate([straight * alpha[..., None], alpha[..., None]], axis=-1)
    return rgba.astype(np.float32)


def _header(path) -> dict:
    inp = oiio.ImageInput.open(str(path))
    attributes = {p.name: p.value for p in inp.spec().extra_attribs}
    inp.close()
    return attributes


def _srgb8(linear: np.ndarray) -> np.ndarray:
    """Independent sRGB encode to 8 bits (IEC 61966-2-1)."""
    x = np.clip(linear, 0, 1)
    encoded = np.where(x <= 0.0031308, x * 12.92, 1.055 * x ** (1 / 2.4) - 0.055)
    return np.rint(encoded * 255)


def test_srgb_reference_values_and_inverse():
    assert srgb_encode(0.5) == pytest.approx(0.735357, abs=TOL.printed)
    assert srgb_decode(0.5) == pytest.approx(0.214041, abs=TOL.printed)
    x = np.linspace(0, 1, 1001)
    assert np.allclose(srgb_decode(srgb_encode(x)), x, atol=TOL.float64)
    assert srgb_encode(np.float32([0.25])).dtype == np.float32


def test_downsample_is_a_box_filter():
    image = np.random.default_rng(1).random((6, 9, 4)).astype(np.float32)
    small = downsample(image, 3)
    assert small.shape == (2, 3, 4)
    assert np.allclose(small[1, 2], image[3:6, 6:9].mean(axis=(0, 1)))
    with pytest.raises(ValueError):
        downsample(image, 4)


def test_exr_is_half_premultiplied_and_deterministic(tmp_path):
    rgba = _blob_atlas()
    write_exr(tmp_path / "a.exr", rgba)
    write_exr(tmp_path / "b.exr", rgba)
    assert (tmp_path / "a.exr").read_bytes() == (tmp_path / "b.exr").read_bytes()
    stored = read_image(tmp_path / "a.exr")
    assert np.array_equal(stored, rgba.astype(np.float16).astype(np.float32))
    header = _header(tmp_path / "a.exr")
    assert header["compression"] == "zip" and "DateTime" not in header
    assert b"capDate" not in (tmp_path / "a.exr").read_bytes()


def test_straight_png_stores_unpremultiplied_srgb_and_dilates(tmp_path):
    rgba = _blob_atlas()
    write_png(tmp_path / "a.png", rgba, alpha="straight")
    stored = np.rint(read_image(tmp_path / "a.png") * 255)
    alpha = rgba[..., 3]
    filled = np.rint(alpha * 255) > 0
    assert np.array_equal(stored[..., 3], np.rint(alpha * 255))
    straight = rgba[filled][:, :3] / alpha[filled][:, None]
    assert np.abs(stored[filled][:, :3] - _srgb8(straight)).max() <= 1
    # One straight colour everywhere: push-pull fills the empty texels with that colour.
    assert np.all(stored[~filled][:, :3] == _srgb8(np.array([0.8, 0.35, 0.1])))
    assert not np.any(filled[0]) and np.all(stored[0, :, :3] > 0)


def test_without_the_attribute_oiio_would_multiply_on_read(tmp_path):
    write_png(tmp_path / "a.png", _blob_atlas(), alpha="straight")
    inp = oiio.ImageInput.open(str(tmp_path / "a.png"))
    associated = inp.read_image("float")
    inp.close()
    assert np.all(associated[0, :, :3] == 0)  # what the spec warns of: dilated colour lost
    assert np.all(read_image(tmp_path / "a.png")[0, :, :3] > 0)


def test_premultiplied_png_stores_encoded_premultiplied_colour(tmp_path):
    rgba = _blob_atlas()
    write_png(tmp_path / "p.png", rgba, alpha="premultiplied")
    stored = np.rint(read_image(tmp_path / "p.png") * 255)
    assert np.abs(stored[..., :3] - _srgb8(rgba[..., :3].astype(np.float64))).max() <= 1
    assert np.all(stored[rgba[..., 3] == 0][:, :3] == 0)


def test_png_is_deterministic_without_time_stamps(tmp_path):
    rgba = _blob_atlas()
    write_png(tmp_path / "a.png", rgba)
    write_png(tmp_path / "b.png", rgba)
    data = (tmp_path / "a.png").read_bytes()
    assert data == (tmp_path / "b.png").read_bytes()
    assert b"tIME" not in data and "DateTime" not in _header(tmp_path / "a.png")


def test_dilate_keeps_filled_texels_and_stays_within_their_colours():
    rng = np.random.default_rng(5)
    colour = rng.random((20, 30, 3)).astype(np.float32)
    filled = rng.random((20, 30)) < 0.05
    out = dilate(np.where(filled[..., None], colour, 0), filled)
    assert np.array_equal(out[filled], colour[filled])
    lo, hi = colour[filled].min(axis=0), colour[filled].max(axis=0)
    assert np.all(out >= lo - TOL.float32) and np.all(out <= hi + TOL.float32)


def test_png_pixels_rejects_unknown_alpha_modes():
    from cloudbake.errors import CloudbakeError

    with pytest.raises(CloudbakeError):
        png_pixels(_blob_atlas(), alpha="associated")


def test_a_short_write_on_a_full_disk_fails_and_says_so(tmp_path):
    """OIIO's PNG writer returns success on a short write (the disk full): the error is still
    raised, named as a full disk. A 64 KiB tmpfs (root only; else skipped, saying why)."""
    import subprocess

    from cloudbake.atlas.images import write_exr, write_png
    from cloudbake.errors import CloudbakeError

    disk = tmp_path / "disk"
    disk.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(disk)],
                             capture_output=True, text=True)
    if mounted.returncode:
        pytest.skip(f"a full disk needs a tmpfs mount (root): {mounted.stderr.strip()}")
    try:
        noise = np.random.default_rng(1).random((512, 512, 4), dtype=np.float32)
        for name, write in (("a.png", write_png), ("b.exr", write_exr)):
            with pytest.raises(CloudbakeError, match="cannot write image: .*No space left on dev"):
                write(disk / name, noise)
    finally:
        subprocess.run(["umount", "-l", str(disk)], check=True)
