"""No frame bleeds into its neighbour at any declared mip level (README,
"Output"): box-filtered mips, bilinear sampling inside each content rect."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.atlas.layout import AtlasLayout, mip_chain
from cloudbake.tolerances import TOL


def _bilinear_taps(size: int, coordinate: float, level: int) -> list[tuple[int, float]]:
    """Texels (index, weight > 0) that GL_LINEAR reads along one axis at a level-0 texel
    coordinate (0 = the image's edge), clamp-to-edge."""
    t = coordinate / 2**level - 0.5
    i0 = int(np.floor(t))
    f = t - i0
    taps = [(i0, 1.0 - f), (i0 + 1, f)]
    return [(min(max(i, 0), size - 1), w) for i, w in taps if w > 0.0]


def _sample(image: np.ndarray, x: float, y: float, level: int) -> np.ndarray:
    h, w = image.shape[:2]
    value = np.zeros(image.shape[-1])
    for iy, wy in _bilinear_taps(h, y, level):
        for ix, wx in _bilinear_taps(w, x, level):
            value += wy * wx * image[iy, ix]
    return value


def _edge_to_edge_atlas(atlas: AtlasLayout) -> tuple[np.ndarray, dict]:
    """Every cell filled to its borders with its own colour."""
    rng = np.random.default_rng(3)
    image = np.zeros((atlas.height, atlas.width, 3))
    colours = {}
    for row, col in atlas.cells():
        x, y, w, h = atlas.cell_rect(row, col)
        colours[(row, col)] = rng.uniform(0.1, 0.9, size=3)
        image[y : y + h, x : x + w] = colours[(row, col)]
    return image, colours


def _bleeding_frames(atlas: AtlasLayout, chain: list[np.ndarray], level: int) -> int:
    """How many frames read another frame's colour somewhere inside their content rect."""
    _, colours = _edge_to_edge_atlas(atlas)
    bad = 0
    for (row, col), colour in colours.items():
        x, y, w, h = atlas.content_rect(row, col)
        xs = np.linspace(x, x + w, 9)  # edges included: the quad's UV range
        ys = np.linspace(y, y + h, 9)
        samples = [_sample(chain[level], sx, sy, level) for sx in xs for sy in ys]
        bad += any(not np.allclose(s, colour, atol=TOL.float64) for s in samples)
    return bad


@pytest.mark.parametrize("cols,rows,cell,gutter", [(4, 3, 32, 8), (3, 3, 16, 2), (2, 4, 64, 5)])
def test_declared_levels_are_bleed_free_and_the_next_one_is_not(cols, rows, cell, gutter):
    atlas = AtlasLayout(cols=cols, rows=rows, cell=cell, gutter=gutter)
    image, _ = _edge_to_edge_atlas(atlas)
    chain = mip_chain(image)
    assert atlas.mip_levels >= 1
    for level in range(atlas.mip_levels):
        assert _bleeding_frames(atlas, chain, level) == 0, f"bleed at level {level}"
    assert atlas.mip_levels < len(chain)  # the next level exists and does bleed
    assert _bleeding_frames(atlas, chain, atlas.mip_levels) > 0


def test_mip_chain_is_a_box_filter():
    image = np.random.default_rng(0).random((16, 8, 4))
    chain = mip_chain(image)
    assert [level.shape[:2] for level in chain] == [(16, 8), (8, 4), (4, 2), (2, 1)]
    assert np.allclose(chain[1][2, 1], image[4:6, 2:4].mean(axis=(0, 1)))
    assert np.allclose(chain[-1].mean(axis=(0, 1)), image.mean(axis=(0, 1)))
