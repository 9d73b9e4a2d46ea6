"""`preview.png`: a picture a person looks at (README, "Output") — a few reconstructed views
over a sky gradient beside a contact sheet of the whole atlas.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from cloudbake.atlas.images import srgb_encode, write_rgba8
from cloudbake.atlas.runtime import layout_from_manifest, reconstruct

VIEW_SIZE = 192  #: texels per reconstructed view
GAP = 8  #: texels between panels
#: (azimuth°, elevation°): four round the horizon, one from 40° up, one from (almost) overhead.
DEFAULT_VIEWS = ((0, 10), (90, 10), (180, 10), (270, 10), (45, 40), (0, 85))
_BACKGROUND = np.array([0.05, 0.05, 0.06])
_ZENITH = np.array([0.10, 0.25, 0.60])  #: linear sky colour at the top of a view
_HORIZON = np.array([0.55, 0.70, 0.90])  #: and at its bottom


def _direction(azimuth_deg: float, elevation_deg: float) -> np.ndarray:
    az, el = math.radians(azimuth_deg), math.radians(elevation_deg)
    return np.array([math.cos(el) * math.cos(az), math.sin(el), math.cos(el) * math.sin(az)])


def resample_linear(image: np.ndarray, size: int) -> np.ndarray:
    """(size, size, C): bilinear resampling on pixel centres (edges clamped), as a GPU magnifies."""
    def axis(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        x = np.clip((np.arange(size) + 0.5) * n / size - 0.5, 0.0, n - 1.0)
        lo = np.floor(x).astype(int)
        return lo, np.minimum(lo + 1, n - 1), (x - lo)

    src = np.asarray(image, dtype=np.float64)
    r0, r1, fr = axis(src.shape[0])
    c0, c1, fc = axis(src.shape[1])
    rows = src[r0] * (1 - fr)[:, None, None] + src[r1] * fr[:, None, None]
    return rows[:, c0] * (1 - fc)[None, :, None] + rows[:, c1] * fc[None, :, None]


def _sky(size: int) -> np.ndarray:
    t = np.linspace(0.0, 1.0, size)[:, None, None]
    return np.broadcast_to(_ZENITH * (1 - t) + _HORIZON * t, (size, size, 3))


def _checker(h: int, w: int, square: int = 8) -> np.ndarray:
    yy, xx = np.mgrid[0:h, 0:w]
    dark = ((yy // square + xx // square) % 2).astype(bool)
    return np.where(dark[..., None], 0.18, 0.30) * np.ones(3)


def _over(rgba: np.ndarray, background: np.ndarray) -> np.ndarray:
    """Premultiplied `rgba` over an opaque background (linear)."""
    return rgba[..., :3] + (1.0 - rgba[..., 3:4]) * background


def _contact_sheet(atlas: np.ndarray, height: int) -> np.ndarray:
    """The atlas box-filtered down by a whole factor to at most `height` texels, over a checker."""
    k = max(1, math.ceil(atlas.shape[0] / height))
    return _over(padded_downsample(atlas, k).astype(np.float64), _checker(*_blocks(atlas, k)))


def _blocks(atlas: np.ndarray, k: int) -> tuple[int, int]:
    return math.ceil(atlas.shape[0] / k), math.ceil(atlas.shape[1] / k)


def padded_downsample(atlas: np.ndarray, k: int) -> np.ndarray:
    """downsample() of the atlas padded with zeros to whole k × k blocks, value for value,
    without a padded copy of the atlas: the rows are summed first (a partial block of rows
    padded on its own), then only the k-times-smaller row sums are padded to whole columns."""
    h, w, c = atlas.shape
    bh, bw = _blocks(atlas, k)
    full = h // k * k
    rows = np.zeros((bh, bw * k, c), dtype=np.float64)
    rows[: full // k, :w] = atlas[:full].reshape(full // k, k, w, c).sum(axis=1, dtype=np.float64)
    if full < h:
        rest = np.zeros((k, w, c), dtype=np.float32)
        rest[: h - full] = atlas[full:]
        rows[-1, :w] = rest.sum(axis=0, dtype=np.float64)
    return (rows.reshape(bh, bw, k, c).sum(axis=2) / (k * k)).astype(np.float32)


def view_over_sky(atlas: np.ndarray, manifest: dict, direction: np.ndarray,
                  size: int = VIEW_SIZE) -> np.ndarray:
    """(size, size, 3) linear: the impostor reconstructed for `direction`, over the sky."""
    view = resample_linear(reconstruct(atlas, manifest, direction).astype(np.float64), size)
    return _over(view, _sky(size))


def compose_preview(
    atlas: np.ndarray, manifest: dict, directions: np.ndarray | None = None
) -> np.ndarray:
    """(H, W, 4) uint8 sRGB: up to six views (3 × 2) on the left, the contact sheet right.

    `atlas` is linear premultiplied (H, W, 4) float (the EXR's values); `directions` (m, 3)
    defaults to DEFAULT_VIEWS, keeping those the layout covers.
    """
    atlas = np.asarray(atlas, dtype=np.float32)
    layout = layout_from_manifest(manifest)
    if directions is None:
        directions = np.array([_direction(a, e) for a, e in DEFAULT_VIEWS])
        directions = directions[layout.covers(directions)]
    directions = np.asarray(directions, dtype=np.float64).reshape(-1, 3)[:6]
    panel = 2 * VIEW_SIZE + GAP
    sheet = _contact_sheet(atlas, panel)
    width = GAP + 3 * (VIEW_SIZE + GAP) + sheet.shape[1] + GAP
    height = GAP + max(panel, sheet.shape[0]) + GAP
    canvas = np.broadcast_to(_BACKGROUND, (height, width, 3)).copy()
    for k, d in enumerate(directions):
        y = GAP + (k // 3) * (VIEW_SIZE + GAP)
        x = GAP + (k % 3) * (VIEW_SIZE + GAP)
        canvas[y : y + VIEW_SIZE, x : x + VIEW_SIZE] = view_over_sky(atlas, manifest, d)
    x0 = GAP + 3 * (VIEW_SIZE + GAP)
    canvas[GAP : GAP + sheet.shape[0], x0 : x0 + sheet.shape[1]] = sheet
    encoded = np.rint(srgb_encode(canvas) * 255.0).astype(np.uint8)
    alpha = np.full((height, width, 1), 255, dtype=np.uint8)
    return np.concatenate([encoded, alpha], axis=-1)


def write_preview(path: str | Path, atlas: np.ndarray, manifest: dict) -> None:
    """compose_preview written as an 8-bit PNG."""
    write_rgba8(path, compose_preview(atlas, manifest))
