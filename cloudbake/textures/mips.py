"""Mip chains of a tiled image that never bleed one tile into another, and the measure of bleed.

Arrays are (height, width, 4) float32 RGBA, linear and premultiplied, row 0 at the top; the
image is a grid of square tiles of `cell` texels whose content sits `gutter` texels inside.

Level m is the 2 × 2 box filter of level m − 1 (floor-halved sides, as GPUs size a chain). While
2^m divides the cell no level-m texel straddles two tiles. A bilinear read inside a content
rect reaches half a level-m texel (2^(m−1) level-0 texels) past it: within the gutter while
2^(m−1) ≤ gutter. Beyond that (and while a tile still has 4 × 4 texels) each tile's outermost
ring of level-m texels is cleared, so a read that crosses into a neighbour finds nothing of
it: the read reaches less than one level-m texel past the cell edge (docs: impostors.md,
"Atlas hygiene" and "Engine textures").
"""

from __future__ import annotations

import numpy as np

#: The smallest tile (texels across) whose ring is cleared: a smaller one would be all ring.
_SMALLEST_GUARDED = 4


def box_chain(rgba: np.ndarray) -> list[np.ndarray]:
    """The full box-filtered chain, level 0 (= rgba) down to 1 × 1; an odd side drops its last
    row or column (floor halving), as a GPU's generated mipmaps size the levels."""
    chain = [np.asarray(rgba, dtype=np.float32)]
    while chain[-1].shape[:2] != (1, 1):
        level = chain[-1]
        h, w = level.shape[:2]
        if h == 1 or w == 1:  # one side is done: average along the other alone
            flat = level.reshape(max(h, w), -1)[: max(h, w) // 2 * 2]
            half = flat.reshape(-1, 2, flat.shape[-1]).mean(axis=1, dtype=np.float64)
            chain.append(half.reshape(max(1, h // 2), max(1, w // 2), -1).astype(np.float32))
            continue
        even = level[: h // 2 * 2, : w // 2 * 2].astype(np.float64)
        chain.append(even.reshape(h // 2, 2, w // 2, 2, -1).mean(axis=(1, 3))
                     .astype(np.float32))
    return chain


def guarded_levels(cell: int, gutter: int, count: int) -> list[bool]:
    """For each of `count` levels, whether its tiles' outer ring is cleared (see the module)."""
    out = []
    for m in range(count):
        aligned = cell % (1 << m) == 0
        out.append(m >= 1 and aligned and (1 << (m - 1)) > gutter
                   and cell >> m >= _SMALLEST_GUARDED)
    return out


def clean_level_count(cell: int, gutter: int, count: int) -> int:
    """How many levels, 0 up, keep every bilinear read inside a content rect off other tiles:
    those aligned to the tile and within the gutter's reach or guarded by a cleared ring."""
    guarded = guarded_levels(cell, gutter, count)
    clean = 0
    for m in range(count):
        inside = cell % (1 << m) == 0 and (m == 0 and gutter >= 1 or
                                            m >= 1 and (1 << (m - 1)) <= gutter)
        if not (inside or guarded[m]):
            break
        clean += 1
    return clean


def clear_rings(level: np.ndarray, tile: int) -> np.ndarray:
    """A copy of `level` with each `tile`-texel tile's outermost ring of texels set to 0."""
    out = level.copy()
    h, w = out.shape[:2]
    rows, cols = h // tile, w // tile
    grid = out[: rows * tile, : cols * tile].reshape(rows, tile, cols, tile, -1)
    grid[:, 0], grid[:, -1] = 0.0, 0.0
    grid[:, :, :, 0], grid[:, :, :, -1] = 0.0, 0.0
    return out


def tile_chain(rgba: np.ndarray, cell: int, gutter: int) -> tuple[list[np.ndarray], int]:
    """The chain written into a texture (full, to 1 × 1), and how many of its levels are clean."""
    chain = box_chain(rgba)
    guarded = guarded_levels(cell, gutter, len(chain))
    levels = [clear_rings(level, cell >> m) if guarded[m] else level
              for m, level in enumerate(chain)]
    return levels, clean_level_count(cell, gutter, len(chain))


def _taps(u: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray]:
    """Bilinear taps along one axis at level coordinates u: indices (n, 2), clamped to the
    edge (clamp-to-edge sampling), and their weights (n, 2)."""
    i0 = np.floor(u - 0.5)
    t = u - 0.5 - i0
    index = np.clip(np.stack([i0, i0 + 1], axis=-1).astype(np.int64), 0, size - 1)
    return index, np.stack([1.0 - t, t], axis=-1)


def _candidates(lo: float, hi: float) -> np.ndarray:
    """Where a bilinear read's weights can peak on [lo, hi]: its ends and the texel centres
    inside (bilinear interpolation is bilinear between centres, so its max is at a corner)."""
    centres = np.arange(np.floor(lo - 0.5), np.ceil(hi) + 1) + 0.5
    return np.unique(np.concatenate([[lo, hi], centres[(centres > lo) & (centres < hi)]]))


def _near_edges(values: np.ndarray, lo: float, hi: float) -> np.ndarray:
    return values[(values <= lo + 2.0) | (values >= hi - 2.0)]


def _frame_bleed(alpha: np.ndarray, scale: tuple[float, float], cell_rect: tuple[int, int, int],
                 gutter: int) -> float:
    """The most alpha a bilinear read anywhere inside one content rect takes from texels not
    wholly inside its cell (level `alpha`, `scale` level-0 texels per level texel)."""
    (sx, sy), (x0, y0, cell) = scale, cell_rect
    h, w = alpha.shape
    lo_x, hi_x = (x0 + gutter) / sx, (x0 + cell - gutter) / sx
    lo_y, hi_y = (y0 + gutter) / sy, (y0 + cell - gutter) / sy
    xs, ys = _candidates(lo_x, hi_x), _candidates(lo_y, hi_y)
    worst = 0.0
    # Away from every edge all four taps are the frame's own: only the border strips can bleed.
    for px, py in ((_near_edges(xs, lo_x, hi_x), ys), (xs, _near_edges(ys, lo_y, hi_y))):
        ix, wx = _taps(px, w)
        iy, wy = _taps(py, h)
        own_x = (ix * sx >= x0 - 1e-9) & ((ix + 1) * sx <= x0 + cell + 1e-9)
        own_y = (iy * sy >= y0 - 1e-9) & ((iy + 1) * sy <= y0 + cell + 1e-9)
        taps = alpha[iy[:, None, :, None], ix[None, :, None, :]]  # (ny, nx, 2, 2)
        foreign = ~(own_y[:, None, :, None] & own_x[None, :, None, :])
        weight = wy[:, None, :, None] * wx[None, :, None, :]
        worst = max(worst, float((weight * taps * foreign).sum(axis=(2, 3)).max(initial=0.0)))
    return worst


def bleed_per_level(levels: list[np.ndarray], cell: int, gutter: int) -> list[float]:
    """For each level, the most alpha that a bilinear read inside any tile's content rect
    takes from another tile's texels (0 at a clean level); alpha is the last channel."""
    height, width = levels[0].shape[:2]
    cells = [(col * cell, row * cell, cell)
             for row in range(height // cell) for col in range(width // cell)]
    out = []
    for level in levels:
        h, w = level.shape[:2]
        scale = (width / w, height / h)
        alpha = np.asarray(level[..., -1], dtype=np.float64)  # RGBA, or alpha alone
        out.append(max(_frame_bleed(alpha, scale, c, gutter) for c in cells))
    return out
