"""Atlas image files through OpenImageIO, and the pixel arithmetic they need
(spec/impostors.md, "Atlas hygiene"; spec/product.md, outputs).

Arrays are (height, width, 4) RGBA with row 0 at the top. In memory, colour is linear and
premultiplied by alpha unless a name says otherwise.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import OpenImageIO as oiio

from cloudbake.errors import CloudbakeError

ALPHA_MODES = ("straight", "premultiplied")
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
    blocks = np.asarray(rgba, dtype=np.float64).reshape(h // k, k, w // k, k, c)
    return blocks.mean(axis=(1, 3)).astype(np.float32)


def unpremultiply(rgba: np.ndarray) -> np.ndarray:
    """Straight colour where alpha is non-empty; 0 elsewhere (to be dilated)."""
    alpha = rgba[..., 3:4]
    filled = alpha > _EMPTY_ALPHA
    colour = np.where(filled, rgba[..., :3] / np.where(filled, alpha, 1.0), 0.0)
    return np.concatenate([colour, alpha], axis=-1)


def dilate(colour: np.ndarray, filled: np.ndarray) -> np.ndarray:
    """Fill unfilled texels' colour by push-pull: average the filled texels into coarser
    levels, then pull the coarse averages back into the holes (filled texels unchanged)."""
    colour = np.asarray(colour, dtype=np.float32)
    weight = filled.astype(np.float32)
    if weight.all() or not weight.any():
        return colour
    h, w = weight.shape
    ph, pw = h + h % 2, w + w % 2
    sums = np.zeros((ph, pw, colour.shape[-1]), dtype=np.float32)
    counts = np.zeros((ph, pw), dtype=np.float32)
    sums[:h, :w] = colour * weight[..., None]
    counts[:h, :w] = weight
    sums = sums.reshape(ph // 2, 2, pw // 2, 2, -1).sum(axis=(1, 3))
    counts = counts.reshape(ph // 2, 2, pw // 2, 2).sum(axis=(1, 3))
    coarse_filled = counts > 0
    coarse = np.where(coarse_filled[..., None], sums / np.maximum(counts, 1.0)[..., None], 0.0)
    coarse = dilate(coarse, coarse_filled)
    pulled = np.repeat(np.repeat(coarse, 2, axis=0), 2, axis=1)[:h, :w]
    return np.where(filled[..., None], colour, pulled)


def _to_uint8(values: np.ndarray) -> np.ndarray:
    return np.rint(np.clip(values, 0.0, 1.0) * 255.0).astype(np.uint8)


def png_pixels(rgba_premultiplied: np.ndarray, alpha: str = "straight") -> np.ndarray:
    """The 8-bit values a PNG stores: sRGB-encoded colour, alpha straight or premultiplied.

    Straight: colour divided by alpha, then dilated into empty texels so filtering never pulls
    in black. Premultiplied: sRGB-encode(linear premultiplied colour), so an sRGB texture fetch
    returns the linear premultiplied value directly.
    """
    if alpha not in ALPHA_MODES:
        raise CloudbakeError(f"unknown alpha mode {alpha!r}; use straight or premultiplied")
    rgba = np.asarray(rgba_premultiplied, dtype=np.float32)
    if alpha == "premultiplied":
        colour = rgba[..., :3]
    else:
        straight = unpremultiply(rgba)
        colour = dilate(straight[..., :3], rgba[..., 3] > _EMPTY_ALPHA)
    encoded = srgb_encode(colour)
    return np.concatenate([_to_uint8(encoded), _to_uint8(rgba[..., 3:4])], axis=-1)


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
    ok = out.write_image(np.ascontiguousarray(pixels))
    out.close()
    if not ok:
        raise CloudbakeError(f"cannot write image: {out.geterror()}", file=str(path))


def write_exr(path: str | Path, rgba: np.ndarray) -> None:
    """Linear, premultiplied, half-float RGBA EXR; zip compression, no time stamp."""
    pixels = np.asarray(rgba, dtype=np.float32)
    _write(Path(path), pixels, "half", {"compression": "zip"})


def write_png(path: str | Path, rgba_premultiplied: np.ndarray, alpha: str = "straight") -> None:
    """8-bit sRGB PNG of a linear premultiplied image, alpha stored straight or premultiplied.

    `oiio:UnassociatedAlpha` = 1 tells OIIO the values are to be stored as given: without it
    OIIO would divide colour by alpha again on the way out (spec/impostors.md).
    """
    pixels = png_pixels(rgba_premultiplied, alpha)
    _write(Path(path), pixels, "uint8", {"oiio:UnassociatedAlpha": 1, "oiio:ColorSpace": "sRGB"})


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


def mip_chain(rgba: np.ndarray, levels: int | None = None) -> list[np.ndarray]:
    """Box-filtered mip levels [level 0 = rgba, 1, …], each half the size of the last, as a
    GPU's generated mipmaps; stops at `levels` or where a side can no longer halve evenly."""
    chain = [np.asarray(rgba, dtype=np.float64)]
    while levels is None or len(chain) < levels:
        h, w = chain[-1].shape[:2]
        if h % 2 or w % 2 or min(h, w) < 2:
            break
        chain.append(chain[-1].reshape(h // 2, 2, w // 2, 2, -1).mean(axis=(1, 3)))
    return chain


def write_rgba8(path: str | Path, pixels: np.ndarray) -> None:
    """An already-encoded (H, W, 4) uint8 sRGB image (e.g. the preview), stored as given."""
    _write(
        Path(path),
        np.asarray(pixels, dtype=np.uint8),
        "uint8",
        {"oiio:UnassociatedAlpha": 1, "oiio:ColorSpace": "sRGB"},
    )
