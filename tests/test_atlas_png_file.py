"""atlas.png from the GL's Paeth residuals (atlas/gl_pixels.py + atlas/png_file.py): the
residuals are libpng's filtered rows (the oracle: the IDAT of OIIO's file, which libpng wrote,
inflated by Python's zlib), the file decodes to the texels in OpenImageIO, Pillow and a reader
written here, its bytes do not depend on the threads, and its size is OIIO's within 5 %."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np
import pytest

from cloudbake.atlas.gl_pixels import gl_png_pixels
from cloudbake.atlas.images import _write, read_image, write_rgba8
from cloudbake.atlas.png_file import STRIP_ROWS, write_grey16_png, write_png_residuals


def _chunks(path: Path) -> list[tuple[bytes, bytes]]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    chunks, pos = [], 8
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos : pos + 4])
        kind, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + n]
        (crc,) = struct.unpack(">I", data[pos + 8 + n : pos + 12 + n])
        assert crc == zlib.crc32(body, zlib.crc32(kind)), kind
        chunks.append((kind, body))
        pos += 12 + n
    return chunks


def _filtered_rows(path: Path) -> bytes:
    return zlib.decompress(b"".join(body for kind, body in _chunks(path) if kind == b"IDAT"))


def _unfilter(rows: bytes, h: int, w: int) -> np.ndarray:
    """An independent PNG reader's last step: undo each row's filter (all Paeth here)."""
    stride = 1 + 4 * w
    data = np.frombuffer(rows, dtype=np.uint8).reshape(h, stride)
    assert np.all(data[:, 0] == 4)
    out = np.zeros((h + 1, 4 * (w + 1)), dtype=np.int32)  # a zero row above, zero texel left
    for y in range(h):
        for x in range(4, 4 * (w + 1)):
            a, b, c = out[y + 1, x - 4], out[y, x], out[y, x - 4]
            pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
            pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            out[y + 1, x] = (int(data[y, x - 3]) + pred) & 255
    return out[1:, 4:].reshape(h, w, 4).astype(np.uint8)


def _blobs(h: int, w: int) -> np.ndarray:
    """A premultiplied float atlas shaped like a real one: soft round blobs, mostly empty."""
    y, x = np.mgrid[0:h, 0:w].astype(np.float32)
    alpha = np.clip(1.0 - ((x % 96 - 48) ** 2 + (y % 96 - 48) ** 2) / 40.0**2, 0, 1) ** 1.5
    colour = np.stack([0.9 + 0.2 * np.sin(x / 13), 0.8 + 0.1 * np.cos(y / 11),
                       0.7 + 0.05 * np.sin((x + y) / 17)], -1)
    return np.concatenate([colour * alpha[..., None], alpha[..., None]], -1).astype("f4")


@pytest.fixture
def atlas_on_gl(ctx):
    made = []

    def upload(rgba: np.ndarray):
        h, w = rgba.shape[:2]
        texture = ctx.texture((w, h), 4, np.ascontiguousarray(rgba[::-1]).tobytes(), dtype="f4")
        made.append(texture)
        return gl_png_pixels(ctx, texture), gl_png_pixels(ctx, texture, paeth=True)

    yield upload
    for texture in made:
        texture.release()


def test_gl_residuals_are_libpngs_filtered_rows(atlas_on_gl, tmp_path):
    rng = np.random.default_rng(5)
    for rgba in (_blobs(70, 45), rng.random((33, 17, 4)).astype("f4")):
        texels, residuals = atlas_on_gl(rgba)
        write_rgba8(tmp_path / "oiio.png", texels)  # libpng, Paeth on every row
        h, w = texels.shape[:2]
        rows = np.frombuffer(_filtered_rows(tmp_path / "oiio.png"), np.uint8).reshape(h, -1)
        assert np.all(rows[:, 0] == 4)
        assert np.array_equal(rows[:, 1:].reshape(h, w, 4), residuals)


def test_the_file_decodes_to_the_texels_in_three_readers(atlas_on_gl, tmp_path):
    texels, residuals = atlas_on_gl(_blobs(STRIP_ROWS + 37, 29))  # two strips
    path = tmp_path / "a.png"
    write_png_residuals(path, residuals, threads=2)
    assert np.array_equal(np.rint(read_image(path) * 255).astype(np.uint8), texels)  # OIIO
    h, w = texels.shape[:2]
    assert np.array_equal(_unfilter(_filtered_rows(path), h, w), texels)
    image = pytest.importorskip("PIL.Image", reason="Pillow is the third, optional reader")
    with image.open(path) as png:
        assert png.mode == "RGBA" and np.array_equal(np.asarray(png), texels)


def test_bytes_do_not_depend_on_threads_and_chunks_are_oiios(atlas_on_gl, tmp_path):
    texels, residuals = atlas_on_gl(_blobs(3 * STRIP_ROWS + 5, 300))
    for threads in (1, 2, 5, 1):
        write_png_residuals(tmp_path / f"{threads}.png", residuals, threads)
    first = (tmp_path / "1.png").read_bytes()
    assert all((tmp_path / f"{t}.png").read_bytes() == first for t in (2, 5))
    write_rgba8(tmp_path / "oiio.png", texels)
    ours = [c for c in _chunks(tmp_path / "1.png") if c[0] != b"IDAT"]
    assert ours == [c for c in _chunks(tmp_path / "oiio.png") if c[0] != b"IDAT"]
    assert [len(b) for k, b in _chunks(tmp_path / "1.png") if k == b"IDAT"][0] == 8192


def test_size_is_oiios_within_five_percent(atlas_on_gl, tmp_path):
    texels, residuals = atlas_on_gl(_blobs(1024, 768))
    write_png_residuals(tmp_path / "ours.png", residuals, threads=2)
    write_rgba8(tmp_path / "oiio.png", texels)
    ratio = (tmp_path / "ours.png").stat().st_size / (tmp_path / "oiio.png").stat().st_size
    print(f"size: {ratio:.4f}× OIIO's")
    assert 0.95 <= ratio <= 1.05


def test_residuals_of_the_wrong_shape_are_refused(tmp_path):
    with pytest.raises(ValueError, match="residuals"):
        write_png_residuals(tmp_path / "a.png", np.zeros((4, 4, 3), np.uint8))


# --- depth.png: 16-bit grey, Up-filtered (atlas/png_file.write_grey16_png) -----------------

def _depth_codes(h: int, w: int) -> np.ndarray:
    """Smooth depth codes with steps, as a dilated depth map has, over the full 16 bits."""
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    depth = 0.8 * np.sin(x / 23.0) * np.cos(y / 31.0) + 0.15 * ((x // 40 + y // 40) % 2)
    return np.rint((np.clip(depth, -1, 1) + 1) * 32767.5).astype(np.uint16)


def test_depth_png_decodes_to_its_codes_in_three_readers(tmp_path):
    from cloudbake.atlas.depth import decode_png, png_codes, write_depth_png

    codes = _depth_codes(STRIP_ROWS + 37, 29)
    codes[0, :3] = [0, 65535, 1]  # both ends of the range
    path = tmp_path / "d.png"
    write_grey16_png(path, codes, threads=2)
    assert np.array_equal(np.rint(read_image(path)[..., 0] * 65535).astype(np.uint16), codes)
    rows = np.frombuffer(_filtered_rows(path), np.uint8).reshape(codes.shape[0], -1)
    assert np.all(rows[:, 0] == 2)  # Up: undone by a running sum down the columns, mod 256
    raw = np.cumsum(rows[:, 1:].astype(np.int64), axis=0) % 256
    assert np.array_equal(raw[:, 0::2] * 256 + raw[:, 1::2], codes)  # big-endian samples
    image = pytest.importorskip("PIL.Image", reason="Pillow is the third, optional reader")
    with image.open(path) as png:
        assert png.mode.startswith("I") and np.array_equal(np.asarray(png), codes)
    depth = decode_png(codes).astype(np.float32)  # what the bake's writer is handed
    write_depth_png(tmp_path, depth)
    assert (tmp_path / "depth.png").read_bytes() == path.read_bytes()
    assert np.array_equal(png_codes(depth)[..., 0], codes)


def test_depth_png_bytes_do_not_depend_on_threads_and_chunks_are_oiios(tmp_path):
    codes = _depth_codes(2 * STRIP_ROWS + 3, 70)
    for threads in (1, 3):
        write_grey16_png(tmp_path / f"{threads}.png", codes, threads)
    assert (tmp_path / "1.png").read_bytes() == (tmp_path / "3.png").read_bytes()
    oiio = tmp_path / "oiio.png"
    _write(oiio, codes[..., None], "uint16", {"oiio:ColorSpace": "linear"})  # what it replaced
    ours = [c for c in _chunks(tmp_path / "1.png") if c[0] != b"IDAT"]
    assert ours == [c for c in _chunks(oiio) if c[0] != b"IDAT"]  # IHDR, gAMA 1.0, …
    ratio = (tmp_path / "1.png").stat().st_size / oiio.stat().st_size
    print(f"size: {ratio:.3f}× OIIO's (libpng, Paeth)")
    assert ratio < 1.5  # Up costs some bytes against Paeth on smooth depth, never a blow-up


def test_depth_png_codes_of_the_wrong_type_are_refused(tmp_path):
    with pytest.raises(ValueError, match="uint16"):
        write_grey16_png(tmp_path / "a.png", np.zeros((4, 4), np.float32))
