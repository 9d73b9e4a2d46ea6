"""The depth map (`--maps depth`): per texel, the opacity-weighted mean depth of its splats.

spec/impostors.md, "Depth and parallax blending": composited front to back, each splat weighs
T_front · s (what it adds to the texel's alpha); the eye pass accumulates depth · s with the
colour's own blend (premultiplied, back to front), so the map is that sum over the texel's
alpha. Depth is along the frame's direction d (cloud → viewer, + towards the viewer), in
bounding radii from the plane through the centre: the texel at (x, y) ∈ [−1, 1]² of its
content rect shows the point centre + R·(x·right + y·up + depth·d).

Files, tiled exactly like the colour atlas: depth.exr (half, one channel "Y", the depth
itself) and depth.png (16-bit grey, [−1, 1] → [0, 65535]). Empty texels hold the push-pull
dilation of their own cell's filled texels (so a sampler or a parallax step never reads a
hole, nor another frame's depth); a cell with none holds 0.

`--maps spread` adds, from the same draws (the attachment's second channel: depth²·s), the
spread map: the weighted standard deviation of the texel's depths, in spread.exr / spread.png
(16-bit grey, [0, 1] → [0, 65535]), dilated alike: what volumetric parallax marches through
(atlas/parallax.marched).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import partial
from pathlib import Path

import numpy as np

from cloudbake.atlas.images import _EMPTY_ALPHA, write_exr
from cloudbake.atlas.layout import AtlasLayout
from cloudbake.atlas.png_file import png_threads, write_grey16_png
from cloudbake.errors import CloudbakeError

DEPTH = "depth"
#: The manifest's one line on what +depth means, for engines (and cloudbake/textures).
DIRECTION_RULE = ("+depth points towards the viewer: along the frame's direction d (cloud → "
                  "viewer), the opposite of the six-way basis' z (back); the texel at (x, y) "
                  "∈ [-1, 1]² of the content rect (x right, y up) shows the point centre + "
                  "R·(x·right + y·up + depth·d), R the bounding radius")
DEFINITION = ("opacity-weighted mean of the splats' centre depths: each splat weighs "
              "T_front·s, what it adds to the texel's alpha (spec/impostors.md)")
EMPTY_RULE = ("texels of alpha ≤ 0.5/255 hold the push-pull dilation of their own cell's "
              "filled texels (never another frame's); a cell with none holds 0")
PNG_ENCODING = "code = round((depth + 1) / 2 × 65535), depth = code / 65535 × 2 − 1"
SPREAD = "spread"
SPREAD_DEFINITION = ("opacity-weighted standard deviation of the splats' centre depths about "
                     "the depth map's mean, the same weights: √(Σ w·depth² / Σ w − mean²)")
SPREAD_USE = ("volumetric parallax: each texel's optical depth −ln(1 − alpha) spread along d "
              "as a normal distribution (mean: the depth map; σ: this map) and marched along "
              "the view's ray (atlas/parallax.marched)")
SPREAD_PNG_ENCODING = "code = round(spread × 65535), spread = code / 65535"


def depth_map(weighted: np.ndarray, alpha: np.ndarray, atlas: AtlasLayout) -> np.ndarray:
    """(H, W) float32 depth in radii from the eye pass's Σ depth·weight and the atlas' alpha;
    empty texels dilated within their cell."""
    alpha = np.asarray(alpha, dtype=np.float32)
    filled = alpha > _EMPTY_ALPHA
    depth = np.zeros(alpha.shape, dtype=np.float32)
    np.divide(np.asarray(weighted, dtype=np.float32), alpha, out=depth, where=filled)
    np.clip(depth, -1.0, 1.0, out=depth)  # rounding only: every centre lies in the sphere
    return _dilated(depth, filled, atlas)


def spread_map(squares: np.ndarray, depth: np.ndarray, alpha: np.ndarray, atlas: AtlasLayout
               ) -> np.ndarray:
    """(H, W) float32 spread in radii (--maps spread): the weighted standard deviation of the
    texel's splat depths, √(Σ depth²·weight / alpha − depth²), from the eye pass's Σ
    depth²·weight, the depth map and the atlas' alpha; empty texels dilated as the depth
    map's are. In float64 (the difference of two near squares would lose float32's digits),
    over the filled texels only (a third of a cloud atlas)."""
    alpha = np.asarray(alpha, dtype=np.float32)
    filled = alpha > _EMPTY_ALPHA
    where = np.flatnonzero(filled)
    mean = np.asarray(depth).ravel()[where].astype(np.float64)
    variance = np.asarray(squares).ravel()[where].astype(np.float64)
    variance /= alpha.ravel()[where]
    variance -= mean * mean
    np.maximum(variance, 0.0, out=variance)  # rounding only: a variance is never negative
    np.sqrt(variance, out=variance)
    np.minimum(variance, 1.0, out=variance)  # every centre lies in [-1, 1]: σ ≤ 1
    spread = np.zeros(alpha.shape, dtype=np.float32)
    spread.ravel()[where] = variance
    return _dilated(spread, filled, atlas)


def _dilated(values: np.ndarray, filled: np.ndarray, atlas: AtlasLayout) -> np.ndarray:
    """(H, W) float32 `values` (0 where not `filled`), empty texels the push-pull dilation
    of their own cell's filled texels."""
    if filled.all():
        return values
    c = atlas.cell
    if c & (c - 1) == 0:  # a power of two: the pyramid's blocks never straddle two cells
        return _push_pull_aligned(values, filled, c.bit_length() - 1)
    # Every cell at once: (rows · cols, cell, cell), dilated within itself.
    cells = values.reshape(atlas.rows, c, atlas.cols, c).swapaxes(1, 2).reshape(-1, c, c)
    mask = filled.reshape(atlas.rows, c, atlas.cols, c).swapaxes(1, 2).reshape(-1, c, c)
    out = _push_pull(cells, mask)
    return np.ascontiguousarray(out.reshape(atlas.rows, atlas.cols, c, c).swapaxes(1, 2)
                                .reshape(values.shape))


def _push_pull_aligned(values: np.ndarray, filled: np.ndarray, levels: int) -> np.ndarray:
    """_push_pull of every 2^levels cell of (H, W) `values` at once, in place: the same sums
    in the same order (so the same bits), with no per-cell copies. `values` is 0 where not
    `filled` (as depth_map makes it)."""
    pyramid = [(values, filled)]
    for _ in range(levels):
        v, f = pyramid[-1]
        if f.all():
            break
        sums = v[0::2, 0::2] + v[0::2, 1::2] + v[1::2, 0::2] + v[1::2, 1::2]
        counts = (f[0::2, 0::2].astype(np.uint8) + f[0::2, 1::2] + f[1::2, 0::2]
                  + f[1::2, 1::2])
        sums /= np.maximum(counts, 1).astype(np.float32)
        pyramid.append((sums, counts > 0))
    # A cell's top level (one texel) holds 0 where it has nothing: `sums` is already 0 there.
    for (fine, fine_filled), (coarse, _) in zip(pyramid[-2::-1], pyramid[:0:-1], strict=True):
        h, w = fine.shape
        np.copyto(fine.reshape(h // 2, 2, w // 2, 2), coarse[:, None, :, None],
                  where=~fine_filled.reshape(h // 2, 2, w // 2, 2))
    return values


def _push_pull(values: np.ndarray, filled: np.ndarray) -> np.ndarray:
    """(n, h, w) values where filled, elsewhere the mean of the filled texels of the smallest
    2^k block around them that has any (images.dilate's push-pull, per cell); 0 in a cell
    with none."""
    n, h, w = values.shape
    if h == 1 and w == 1 or filled.all():
        return np.where(filled, values, 0.0).astype(np.float32)
    weight = np.zeros((n, h + h % 2, w + w % 2), dtype=np.float32)
    weight[:, :h, :w] = filled
    weighted = np.zeros_like(weight)
    weighted[:, :h, :w] = np.where(filled, values, 0.0)
    sums = (weighted[:, 0::2, 0::2] + weighted[:, 0::2, 1::2] + weighted[:, 1::2, 0::2]
            + weighted[:, 1::2, 1::2])
    counts = (weight[:, 0::2, 0::2] + weight[:, 0::2, 1::2] + weight[:, 1::2, 0::2]
              + weight[:, 1::2, 1::2])
    coarse = _push_pull(sums / np.maximum(counts, 1.0), counts > 0)
    pulled = np.repeat(np.repeat(coarse, 2, axis=1), 2, axis=2)[:, :h, :w]
    return np.where(filled, values, pulled).astype(np.float32)


def check_depth_file(file: Path, manifest: dict, name: str = DEPTH) -> str:
    """`file`'s name, once it is there and an image of the manifest's atlas size (else one
    CloudbakeError naming it): what a runtime that reads the depth map (`name` "depth") or
    the spread map ("spread") checks first."""
    import OpenImageIO as oiio

    what = f"{name} map"
    if not file.is_file():
        again = "depth,spread" if name == SPREAD else name
        raise CloudbakeError(f"the manifest declares this {what}, which is missing (bake "
                             f"with --maps {again} again, or remove cloudbake.maps.{name})",
                             file=str(file))
    size = manifest["meta"]["size"]
    image = oiio.ImageInput.open(str(file))
    if image is None:
        raise CloudbakeError(f"cannot read the {what}: {oiio.geterror()}", file=str(file))
    spec = image.spec()
    image.close()
    if (spec.width, spec.height) != (size["w"], size["h"]):
        raise CloudbakeError(f"the {what} is {spec.width}×{spec.height}, the atlas "
                             f"{size['w']}×{size['h']}: it must be tiled as the atlas is "
                             "(bake them together)", file=str(file))
    return file.name


def depth_section(formats: Sequence[str]) -> dict:
    """The manifest's `maps.depth` entry (cloudbake.maps, beside six-way)."""
    images = {}
    if "exr" in formats:
        images["depth.exr"] = {"pixel_type": "half", "channels": ["Y"], "encoding": "linear",
                               "color_space": "linear"}
    if "png" in formats:
        images["depth.png"] = {"bits": 16, "channels": ["Y"], "encoding": PNG_ENCODING,
                               "color_space": "linear"}
    return {DEPTH: {"images": images, "units": "bounding radii", "range": [-1.0, 1.0],
                    "direction": DIRECTION_RULE, "definition": DEFINITION,
                    "empty": EMPTY_RULE}}


def spread_section(formats: Sequence[str]) -> dict:
    """The manifest's `maps.spread` entry (--maps spread, beside depth)."""
    images = {}
    if "exr" in formats:
        images["spread.exr"] = {"pixel_type": "half", "channels": ["Y"], "encoding": "linear",
                                "color_space": "linear"}
    if "png" in formats:
        images["spread.png"] = {"bits": 16, "channels": ["Y"], "encoding": SPREAD_PNG_ENCODING,
                                "color_space": "linear"}
    return {SPREAD: {"images": images, "units": "bounding radii", "range": [0.0, 1.0],
                     "definition": SPREAD_DEFINITION, "use": SPREAD_USE, "empty": EMPTY_RULE}}


def spread_png_codes(spread: np.ndarray) -> np.ndarray:
    """(H, W, 1) uint16 of spread.png."""
    scaled = np.clip(np.asarray(spread, dtype=np.float64), 0.0, 1.0) * 65535.0
    return np.rint(scaled).astype(np.uint16)[..., None]


def png_codes(depth: np.ndarray) -> np.ndarray:
    """(H, W, 1) uint16 of depth.png: float64 arithmetic (exact for float32 depths: the
    rounding is of the true value), in place in one buffer."""
    scaled = np.array(depth, dtype=np.float64)
    np.clip(scaled, -1.0, 1.0, out=scaled)
    scaled += 1.0
    scaled *= 65535.0 / 2.0
    np.rint(scaled, out=scaled)
    return scaled.astype(np.uint16)[..., None]


def decode_png(codes: np.ndarray) -> np.ndarray:
    """depth in radii from depth.png's codes (uint16, or OIIO's 0..1 floats of them)."""
    codes = np.asarray(codes)
    unit = codes / 65535.0 if codes.dtype == np.uint16 else codes.astype(np.float64)
    return unit * 2.0 - 1.0


def write_depth_exr(folder: Path, depth: np.ndarray) -> None:
    """depth.exr: one half channel "Y", zip, written as atlas.exr is (images.write_exr)."""
    write_exr(folder / "depth.exr", np.asarray(depth)[..., None])


def write_depth_png(folder: Path, depth: np.ndarray) -> None:
    write_grey16_png(folder / "depth.png", png_codes(depth), png_threads())


def write_spread_exr(folder: Path, spread: np.ndarray) -> None:
    write_exr(folder / "spread.exr", np.asarray(spread)[..., None])


def write_spread_png(folder: Path, spread: np.ndarray) -> None:
    write_grey16_png(folder / "spread.png", spread_png_codes(spread), png_threads())


def depth_jobs(folder: Path, depth: np.ndarray, formats: Sequence[str],
               spread: np.ndarray | None = None) -> list[Callable[[], object]]:
    """The depth files of one atlas (and its spread files) into `folder`, as independent
    jobs."""
    jobs: list[Callable[[], object]] = []
    if "png" in formats:
        jobs.append(partial(write_depth_png, folder, depth))
    if "exr" in formats:
        jobs.append(partial(write_depth_exr, folder, depth))
    if spread is not None and "png" in formats:
        jobs.append(partial(write_spread_png, folder, spread))
    if spread is not None and "exr" in formats:
        jobs.append(partial(write_spread_exr, folder, spread))
    return jobs
