"""Atlas image files through OpenImageIO, and the pixel arithmetic they need
(README, "Output").

Arrays are (height, width, 4) RGBA with row 0 at the top. In memory, colour is linear and
premultiplied by alpha unless a name says otherwise.
"""

from __future__ import annotations

import errno
import functools
import os
from collections.abc import Callable
from pathlib import Path

import numpy as np
import OpenImageIO as oiio

from cloudbake.errors import CloudbakeError

ALPHA_MODES = ("straight", "premultiplied")
_SRGB8_CHUNK = 1 << 16  #: values per srgb8 table look-up (its index temporary: 512 KiB)
#: zlib's run-length strategy after libpng's Paeth filter: on atlases (mostly empty, smooth
#: colour) ~5× faster to write than the default (level 6, adaptive filters) and ~10% smaller.
_PNG_ATTRIBUTES = {"compression": "rle", "png:filter": 0x80, "png:compressionLevel": 1}
#: Texels whose 8-bit alpha rounds to 0 count as empty: their colour is dilated, not divided.
_EMPTY_ALPHA = 0.5 / 255.0


def _floating(values) -> np.ndarray:
    """float32 arrays stay float32 (atlas-sized work); everything else becomes float64."""
    array = np.asarray(values)
    return array if array.dtype == np.float32 else array.astype(np.float64)


def srgb_encode(linear: np.ndarray) -> np.ndarray:
    """Linear → sRGB-encoded values (IEC 61966-2-1 piecewise curve), clipped to 0..1."""
    x = np.clip(_floating(linear), 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1.0 / 2.4) - 0.055)


def srgb_decode(encoded: np.ndarray) -> np.ndarray:
    """sRGB-encoded values → linear (the inverse of srgb_encode on 0..1)."""
    x = np.clip(_floating(encoded), 0.0, 1.0)
    return np.where(x <= 0.04045, x / 12.92, np.power((x + 0.055) / 1.055, 2.4))


def downsample(rgba: np.ndarray, k: int) -> np.ndarray:
    """Box-filter by an integer factor k (supersampled render → atlas resolution)."""
    h, w, c = rgba.shape
    if h % k or w % k:
        raise ValueError(f"{w} × {h} is not a multiple of {k}")
    # Rows of each block, then columns, summed in float64 without a float64 copy of the image.
    rows = np.asarray(rgba).reshape(h // k, k, w, c).sum(axis=1, dtype=np.float64)
    return (rows.reshape(h // k, w // k, k, c).sum(axis=2) / (k * k)).astype(np.float32)


def unpremultiply(rgba: np.ndarray) -> np.ndarray:
    """Straight colour where alpha is non-empty; 0 elsewhere (to be dilated)."""
    alpha = rgba[..., 3:4]
    filled = alpha > _EMPTY_ALPHA
    colour = np.where(filled, rgba[..., :3] / np.where(filled, alpha, 1.0), 0.0)
    return np.concatenate([colour, alpha], axis=-1)


def _push(colour: np.ndarray, filled: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One level coarser: the mean colour of each 2 × 2 block's filled texels, and which
    blocks had any (odd sides padded with unfilled texels)."""
    h, w = filled.shape
    weight = filled.astype(np.float32)
    weighted = colour * weight[..., None]
    if h % 2 or w % 2:
        padded = np.zeros((h + h % 2, w + w % 2, colour.shape[-1]), dtype=np.float32)
        padded[:h, :w] = weighted
        weighted = padded
        padded_weight = np.zeros(padded.shape[:2], dtype=np.float32)
        padded_weight[:h, :w] = weight
        weight = padded_weight
    # ((a + b) + c) + d: the order of a (2, 2) reshape-sum, so the means are bit-for-bit those.
    sums = weighted[0::2, 0::2] + weighted[0::2, 1::2]
    sums += weighted[1::2, 0::2]
    sums += weighted[1::2, 1::2]
    counts = weight[0::2, 0::2] + weight[0::2, 1::2]
    counts += weight[1::2, 0::2]
    counts += weight[1::2, 1::2]
    coarse_filled = counts > 0
    coarse = np.where(coarse_filled[..., None], sums / np.maximum(counts, 1.0)[..., None], 0.0)
    return coarse.astype(np.float32, copy=False), coarse_filled


def _push_pull(colour: np.ndarray, filled: np.ndarray,
               encode: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """encode(colour) where filled; elsewhere encode of the push-pull fill. encode is applied
    per value, so encoding each level before pulling it down equals encoding the result."""
    if filled.all() or not filled.any():
        return encode(colour)
    coarse = _push_pull(*_push(colour, filled), encode)
    out = np.empty(filled.shape + coarse.shape[-1:], dtype=coarse.dtype)
    _pull(coarse, out)
    out[filled] = encode(colour[filled])
    return out


def _pull(coarse: np.ndarray, out: np.ndarray) -> None:
    """Each coarse texel onto its 2 × 2 block of `out` (the blocks cut by odd sides clipped)."""
    for dy in (0, 1):
        for dx in (0, 1):
            block = out[dy::2, dx::2]
            block[...] = coarse[: block.shape[0], : block.shape[1]]


def _straight_srgb8(rgba: np.ndarray, filled: np.ndarray, pixels: np.ndarray) -> None:
    """pixels[..., :3] ← 8-bit sRGB of the straight colour, push-pull dilated into unfilled
    texels (the values of _push_pull(unpremultiply(rgba), filled, srgb8), bit for bit).

    The full-size level touches only the filled texels, one 2 × 2 position at a time, so no
    full-size float array is made: they are most of the cost of an atlas-sized image.
    """
    h, w = filled.shape
    if filled.all() and np.all(rgba[..., 3] == 1.0):  # opaque (a frame over a sky): x / 1 = x
        pixels[..., :3] = srgb8(rgba[..., :3])
        return
    if (h % 2 or w % 2 or filled.all() or not filled.any() or not pixels.flags.c_contiguous
            or pixels.shape[-1] != 4 or not _contiguous_either_way(rgba)):
        straight = unpremultiply(rgba)[..., :3].astype(np.float32)
        pixels[..., :3] = _push_pull(straight, filled, srgb8)
        return
    ch, cw = h // 2, w // 2
    upside_down = rgba.strides[0] < 0  # a GL read-back seen flipped: gather from its rows
    # Each texel one 16-byte item, so a gather moves whole texels (the fast take).
    texel_items = (rgba[::-1] if upside_down else rgba).view(np.complex128).reshape(-1)
    sums = np.zeros((3, ch * cw), dtype=np.float32)  # planar: 1-D scatters are the fast ones
    counts = np.zeros(ch * cw, dtype=np.float32)
    codes = []
    for dy, dx in ((0, 0), (0, 1), (1, 0), (1, 1)):  # the order of _push's sums
        blocks = np.flatnonzero(filled[dy::2, dx::2])
        rows, cols = blocks // cw * 2 + dy, blocks % cw * 2 + dx
        texels = rows * w + cols
        picked = texel_items.take((h - 1 - rows) * w + cols if upside_down else texels)
        picked = picked.view(np.float32).reshape(-1, 4)
        straight = picked[:, :3] / picked[:, 3:4]
        for channel in range(3):  # at most one texel per block here: a plain add
            sums[channel, blocks] += straight[:, channel]
        counts[blocks] += 1.0
        codes.append((texels, _rgb_words(srgb8(straight))))
    coarse_filled = counts > 0
    sums /= np.maximum(counts, 1.0)  # the means; empty blocks have sums 0, so they stay 0
    dilated = _push_pull(np.stack(list(sums), axis=-1).reshape(ch, cw, 3),
                         coarse_filled.reshape(ch, cw), srgb8)
    # Whole 32-bit texels (R | G << 8 | B << 16, on any machine; alpha is the caller's):
    # each block's dilated colour into its 2 × 2 texels, then the filled texels' own codes.
    words = pixels.view("<u4").reshape(h, w)
    words.reshape(ch, 2, cw, 2)[...] = _rgb_words(dilated)[:, None, :, None]
    for texels, values in codes:
        words.reshape(-1)[texels] = values


def _rgb_words(rgb: np.ndarray) -> np.ndarray:
    """(..., 3) uint8 codes as little-endian 32-bit words R | G << 8 | B << 16 (alpha 0)."""
    padded = np.zeros(rgb.shape[:-1] + (4,), dtype=np.uint8)
    padded[..., :3] = rgb
    return padded.view("<u4")[..., 0]


def dilate(colour: np.ndarray, filled: np.ndarray) -> np.ndarray:
    """Fill unfilled texels' colour by push-pull: average the filled texels into coarser
    levels, then pull the coarse averages back into the holes (filled texels unchanged)."""
    colour = np.asarray(colour, dtype=np.float32)
    return np.ascontiguousarray(_push_pull(colour, np.asarray(filled, dtype=bool), _as_is))


def _as_is(values: np.ndarray) -> np.ndarray:
    return values


@functools.lru_cache(maxsize=1)
def _srgb8_buckets() -> tuple[np.ndarray, np.ndarray]:
    """The 8-bit sRGB code of every float32 in 0..1, as a table over its top 16 bits.

    A bucket of 2^16 bit patterns holds at most one step of the code, so a texel's code is the
    code at its bucket's start, plus one from the bucket's step on. The steps are found by
    bisection on _srgb8_direct itself, so the table gives the same codes bit for bit.
    """
    one = int(np.float32(1.0).view(np.uint32))
    target = np.arange(1, 256)
    low = np.zeros(255, dtype=np.int64)  # code(low) < target <= code(high)
    high = np.full(255, one, dtype=np.int64)
    while np.any(high - low > 1):
        middle = (low + high) // 2
        above = _srgb8_direct(middle.astype(np.uint32).view(np.float32)) >= target
        high, low = np.where(above, middle, high), np.where(above, low, middle)
    starts = np.arange((one >> 16) + 1, dtype=np.int64) << 16
    base = _srgb8_direct(starts.astype(np.uint32).view(np.float32))
    step = np.full(len(starts), np.iinfo(np.uint32).max, dtype=np.uint32)
    inside = high % (1 << 16) != 0  # a step exactly at a bucket's start is in `base`
    buckets = high[inside] >> 16
    if len(np.unique(buckets)) != len(buckets):
        raise AssertionError("two sRGB code steps in one float32 bucket")
    step[buckets] = high[inside]
    return base, step


def _srgb8_direct(linear: np.ndarray) -> np.ndarray:
    """8-bit sRGB codes of float32 linear values, computed through the curve."""
    return _to_uint8(srgb_encode(np.asarray(linear, dtype=np.float32)))


def srgb8(linear: np.ndarray) -> np.ndarray:
    """8-bit sRGB codes of linear values (clipped to 0..1): rint(255 · srgb_encode(x)) of
    float32 x, by table, a chunk at a time (its temporaries stay in cache)."""
    values = np.asarray(linear, dtype=np.float32)
    flat = values.reshape(-1)
    codes = np.empty(flat.shape, dtype=np.uint8)
    for start in range(0, len(flat), _SRGB8_CHUNK):
        chunk = slice(start, start + _SRGB8_CHUNK)
        codes[chunk] = _srgb8_by_table(flat[chunk])
    return codes.reshape(values.shape)


def _srgb8_by_table(values: np.ndarray) -> np.ndarray:
    base, step = _srgb8_buckets()
    x = np.clip(values, 0.0, 1.0)
    bits = x.view(np.uint32)
    bits &= np.uint32(0x7FFFFFFF)  # -0.0 is 0
    bucket = np.right_shift(bits, 16, dtype=np.intp)  # intp: the index type take() wants
    np.minimum(bucket, len(base) - 1, out=bucket)  # NaN: the last bucket
    codes = base.take(bucket)
    codes += bits >= step.take(bucket)
    return codes


def _to_uint8(values: np.ndarray) -> np.ndarray:
    scaled = np.clip(values, 0.0, 1.0)
    scaled *= 255.0  # in place: one temporary for an atlas-sized channel, not three
    return np.rint(scaled, out=scaled).astype(np.uint8)


def png_pixels(rgba_premultiplied: np.ndarray, alpha: str = "straight") -> np.ndarray:
    """The 8-bit values a PNG stores: sRGB-encoded colour, alpha straight or premultiplied.

    Straight: colour divided by alpha, then dilated into empty texels so filtering never pulls
    in black. Premultiplied: sRGB-encode(linear premultiplied colour), so an sRGB texture fetch
    returns the linear premultiplied value directly.
    """
    if alpha not in ALPHA_MODES:
        raise CloudbakeError(f"unknown alpha mode {alpha!r}; use straight or premultiplied")
    rgba = np.asarray(rgba_premultiplied, dtype=np.float32)
    pixels = np.empty(rgba.shape[:2] + (4,), dtype=np.uint8)
    if alpha == "premultiplied":
        pixels[..., :3] = srgb8(rgba[..., :3])
    else:
        if not _contiguous_either_way(rgba):
            rgba = np.ascontiguousarray(rgba)
        _straight_srgb8(rgba, rgba[..., 3] > _EMPTY_ALPHA, pixels)
    pixels[..., 3] = _to_uint8(rgba[..., 3])
    return pixels


def _contiguous_either_way(pixels: np.ndarray) -> bool:
    """Whether `pixels` is a contiguous image, or one seen upside down (a GL read-back)."""
    return pixels.flags.c_contiguous or (pixels.strides[0] < 0
                                         and pixels[::-1].flags.c_contiguous)


def _write(path: Path, pixels: np.ndarray, fmt: str, attributes: dict) -> None:
    h, w, c = pixels.shape
    spec = oiio.ImageSpec(w, h, c, fmt)
    # OIIO stamps files with the current time unless DateTime is set empty (determinism).
    spec.attribute("DateTime", "")
    for key, value in attributes.items():
        spec.attribute(key, value)
    out = oiio.ImageOutput.create(str(path))
    if out is None or not out.open(str(path), spec):
        raise CloudbakeError(f"cannot write image: {oiio.geterror()}", file=str(path))
    # OIIO reads strided memory itself (same bytes), so a flipped read-back is not copied.
    if not _contiguous_either_way(pixels):
        pixels = np.ascontiguousarray(pixels)
    ok = out.write_image(pixels)
    error = out.geterror()  # OIIO's PNG writer reports a short write here only, not in `ok`
    if not out.close() or not ok or error:
        raise CloudbakeError(f"cannot write image: {_write_error(path, error)}",
                             file=str(path))


def _write_error(path: Path, error: str) -> str:
    """OIIO's error, first line; OIIO keeps no errno, so a full disk is told by the folder
    having no space left at the moment of the failure (bake-many tells it by these words)."""
    lines = error.strip().splitlines()
    first = lines[0].strip() if lines else "the writer failed"
    try:
        full = os.statvfs(Path(path).parent).f_bavail == 0
    except OSError:
        full = False
    return f"{os.strerror(errno.ENOSPC)} ({first})" if full else first


def write_exr(path: str | Path, rgba: np.ndarray) -> None:
    """Linear, premultiplied, half-float RGBA EXR ((H, W, 1): one channel Y, the depth map);
    zip compression, no time stamp, through OpenEXR (atlas/exr_file.py). float16 values are
    stored as they are; anything else is rounded to half (to nearest even)."""
    from cloudbake.atlas.exr_file import write_half_exr  # only a bake that writes EXR

    pixels = np.asarray(rgba)
    if pixels.dtype != np.float16:
        with np.errstate(over="ignore"):  # above 65504: inf, as OpenEXR's own conversion
            pixels = np.asarray(pixels, dtype=np.float32).astype(np.float16)
    write_half_exr(path, pixels)


def write_png(path: str | Path, rgba_premultiplied: np.ndarray, alpha: str = "straight") -> None:
    """8-bit sRGB PNG of a linear premultiplied image, alpha stored straight or premultiplied.

    `oiio:UnassociatedAlpha` = 1 tells OIIO the values are to be stored as given: without it
    OIIO would divide colour by alpha again on the way out (README, "Output").
    """
    pixels = png_pixels(rgba_premultiplied, alpha)
    _write(Path(path), pixels, "uint8",
           {"oiio:UnassociatedAlpha": 1, "oiio:ColorSpace": "sRGB", **_PNG_ATTRIBUTES})


def read_image(path: str | Path) -> np.ndarray:
    """(height, width, channels) float32 of the values as stored: no colour conversion, no
    alpha (un)association (8-bit files come back in 0..1)."""
    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)
    inp = oiio.ImageInput.open(str(path), config)
    if inp is None:
        raise CloudbakeError(f"cannot read image: {oiio.geterror()}", file=str(path))
    pixels = inp.read_image("float")
    inp.close()
    if pixels is None:
        raise CloudbakeError("cannot read image pixels", file=str(path))
    return np.asarray(pixels, dtype=np.float32)


def write_rgba8(path: str | Path, pixels: np.ndarray) -> None:
    """An already-encoded (H, W, 4) uint8 sRGB image (e.g. the preview), stored as given; a
    PNG with atlas.png's settings (a 1000 × 400 preview: 4× faster than zlib's default)."""
    path = Path(path)
    _write(path, np.asarray(pixels, dtype=np.uint8), "uint8",
           {"oiio:UnassociatedAlpha": 1, "oiio:ColorSpace": "sRGB",
            **(_PNG_ATTRIBUTES if path.suffix.lower() == ".png" else {})})
