"""Mip chains of a tiled atlas: the bleed measure against brute-force bilinear sampling, and
the chain a --texture bake writes clean down to a 4 × 4-texel tile."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.atlas.layout import bleed_free_levels
from cloudbake.textures.mips import bleed_per_level, box_chain, clean_level_count, tile_chain


def _atlas(cell: int, grid: int, gutter: int, seed: int = 3) -> np.ndarray:
    """Every content rect full of random opaque-ish texels (the worst case for bleed)."""
    rng = np.random.default_rng(seed)
    image = np.zeros((cell * grid, cell * grid, 4), dtype=np.float32)
    for row in range(grid):
        for col in range(grid):
            y, x = row * cell + gutter, col * cell + gutter
            content = cell - 2 * gutter
            alpha = rng.uniform(0.5, 1.0, (content, content))
            image[y:y + content, x:x + content, 3] = alpha
            image[y:y + content, x:x + content, :3] = alpha[..., None] * rng.uniform(0, 1, 3)
    return image


def _sampled_bleed(level: np.ndarray, width: int, cell: int, gutter: int, samples: int,
                   rng) -> float:
    """Brute force: bilinear reads (clamp to edge) at random points of random content rects,
    half of them within a texel of an edge; the most alpha read from texels outside the cell."""
    h, w = level.shape[:2]
    scale = width / w
    grid = width // cell
    frames = rng.integers(0, grid, size=(samples, 2))
    lo, hi = gutter, cell - gutter
    u = rng.uniform(lo, hi, size=(samples, 2))
    edge = rng.uniform(0, scale, size=(samples, 2))
    near = rng.random((samples, 2)) < 0.5
    u = np.where(near, np.where(rng.random((samples, 2)) < 0.5, lo + edge, hi - edge), u)
    u = np.clip(u, lo, hi)
    point = (frames * cell + u) / scale  # level texel coordinates (x, y)
    worst = 0.0
    for k in range(samples):
        total = 0.0
        ix0, iy0 = np.floor(point[k] - 0.5).astype(int)
        tx, ty = point[k] - 0.5 - np.floor(point[k] - 0.5)
        for dy, wy in ((0, 1 - ty), (1, ty)):
            for dx, wx in ((0, 1 - tx), (1, tx)):
                ix, iy = min(max(ix0 + dx, 0), w - 1), min(max(iy0 + dy, 0), h - 1)
                x0, y0 = frames[k] * cell
                own = (ix * scale >= x0 and (ix + 1) * scale <= x0 + cell
                       and iy * scale >= y0 and (iy + 1) * scale <= y0 + cell)
                if not own:
                    total += wx * wy * level[iy, ix, 3]
        worst = max(worst, total)
    return worst


@pytest.mark.parametrize("cell,gutter", [(64, 8), (32, 2)])
def test_bleed_measure_bounds_brute_force_sampling(cell, gutter):
    image = _atlas(cell, 4, gutter)
    chain = box_chain(image)
    measured = bleed_per_level(chain, cell, gutter)
    rng = np.random.default_rng(7)
    for level, exact in zip(chain, measured, strict=True):
        sampled = _sampled_bleed(level, image.shape[1], cell, gutter, 3000, rng)
        assert sampled <= exact + 1e-9
        assert sampled >= 0.8 * exact  # dense sampling near the edges comes close to the max


def test_engine_mips_of_the_default_layout_bleed_from_level_5():
    """docs/spec: the default 8-px gutter of a 256-px tile keeps levels 0–4 clean."""
    image = _atlas(256, 3, 8)
    measured = bleed_per_level(box_chain(image), 256, 8)
    assert measured[:5] == [0.0] * 5
    assert measured[5] > 0.05 and measured[6] > measured[5]
    assert bleed_free_levels(256, 8) == 5


@pytest.mark.parametrize("cell,gutter", [(256, 8), (128, 8), (64, 4), (32, 2)])
def test_texture_chain_is_clean_down_to_a_4_texel_tile(cell, gutter):
    image = _atlas(cell, 3, gutter)
    levels, clean = tile_chain(image, cell, gutter)
    assert clean == int(np.log2(cell // 4)) + 1  # levels 0 … log2(tile / 4)
    measured = bleed_per_level(levels, cell, gutter)
    assert measured[:clean] == [0.0] * clean
    rng = np.random.default_rng(11)
    for level in levels[:clean]:
        assert _sampled_bleed(level, image.shape[1], cell, gutter, 1500, rng) == 0.0
    assert max(measured[clean:], default=1.0) > 0.0  # past that the frames do mix


def test_texture_chain_is_the_box_chain_but_for_cleared_rings():
    cell, gutter = 64, 4
    image = _atlas(cell, 2, gutter)
    plain, (levels, _) = box_chain(image), tile_chain(image, cell, gutter)
    assert len(levels) == len(plain) == 8  # 128² → 1²
    for m, (a, b) in enumerate(zip(plain, levels, strict=True)):
        tile = cell >> m
        if m <= 3 or tile < 4:  # within the gutter's reach, or too small to guard
            np.testing.assert_array_equal(a, b)
            continue
        inner = (np.arange(a.shape[0]) % tile != 0) & (np.arange(a.shape[0]) % tile != tile - 1)
        np.testing.assert_array_equal(a[np.ix_(inner, inner)], b[np.ix_(inner, inner)])
        ring = ~inner
        assert not b[ring].any() and not b[:, ring].any()


def test_clean_level_count_edge_cases():
    assert clean_level_count(256, 0, 9) == 0  # no gutter: level 0 already reads neighbours
    assert clean_level_count(200, 8, 9) == 4  # 200 = 8 · 25: tiles stop halving at level 3
    assert clean_level_count(256, 64, 9) == 8  # a 64-px gutter reaches to the 2-texel tile
