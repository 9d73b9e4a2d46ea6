"""Atlas layout: rects tile the image, names sort row-major, GL viewports land in place."""

from __future__ import annotations

import re

import numpy as np
import pytest

from cloudbake.atlas.images import downsample
from cloudbake.atlas.layout import AtlasLayout, bleed_free_levels


def test_cells_tile_the_atlas_exactly_once():
    atlas = AtlasLayout(cols=5, rows=3, cell=16, gutter=2)
    assert (atlas.width, atlas.height, atlas.content) == (80, 48, 12)
    hits = np.zeros((atlas.height, atlas.width), dtype=int)
    for row, col in atlas.cells():
        x, y, w, h = atlas.cell_rect(row, col)
        hits[y : y + h, x : x + w] += 1
        cx, cy, cw, ch = atlas.content_rect(row, col)
        assert (cx - x, cy - y, x + w - (cx + cw), y + h - (cy + ch)) == (2, 2, 2, 2)
    assert np.all(hits == 1)


def test_frame_names_carry_the_grid_index_and_sort_row_major():
    atlas = AtlasLayout(cols=12, rows=3, cell=8, gutter=1)
    names = [atlas.frame_name(r, c) for r, c in atlas.cells()]
    assert names == sorted(names) and names[0] == "frame_r00_c00"
    for (row, col), name in zip(atlas.cells(), names, strict=True):
        match = re.fullmatch(r"frame_r(\d+)_c(\d+)", name)
        assert (int(match[1]), int(match[2])) == (row, col)
    wide = AtlasLayout(cols=101, rows=1, cell=8, gutter=1)
    assert wide.frame_name(0, 100) == "frame_r000_c100"


def test_gl_viewport_then_one_flip_puts_the_frame_at_its_content_rect():
    atlas = AtlasLayout(cols=3, rows=2, cell=8, gutter=1)
    for row, col in atlas.cells():
        framebuffer = np.zeros((atlas.height, atlas.width))  # GL: index 0 = bottom row
        x, y, w, h = atlas.gl_viewport(row, col)
        framebuffer[y : y + h, x : x + w] = 1.0
        framebuffer[y + h - 1, x : x + w] = 2.0  # clip +y (the camera's up) = viewport top
        image = np.flipud(framebuffer)
        cx, cy, cw, ch = atlas.content_rect(row, col)
        assert np.all(image[cy : cy + ch, cx : cx + cw] > 0) and image.sum() == 1.0 * w * h + w
        assert np.all(image[cy, cx : cx + cw] == 2.0)  # up is at the top of the frame


def test_supersampled_layout_downsamples_onto_this_one():
    atlas = AtlasLayout(cols=2, rows=2, cell=8, gutter=2)
    big = atlas.scaled(3)
    image = np.zeros((big.height, big.width, 4), dtype=np.float32)
    for row, col in big.cells():
        x, y, w, h = big.content_rect(row, col)
        image[y : y + h, x : x + w] = 1.0
    small = downsample(image, 3)
    for row, col in atlas.cells():
        x, y, w, h = atlas.content_rect(row, col)
        assert np.all(small[y : y + h, x : x + w] == 1.0)
    assert small.sum() == 4 * 4 * atlas.content**2


@pytest.mark.parametrize(
    "cell,gutter,levels", [(256, 8, 5), (256, 0, 0), (256, 1, 2), (32, 16, 6), (24, 8, 4)]
)
def test_declared_mip_levels(cell, gutter, levels):
    # Level m is clean while 2^m divides the cell and half a level-m texel fits the gutter.
    assert bleed_free_levels(cell, gutter) == levels


def test_invalid_layouts_are_rejected():
    with pytest.raises(ValueError):
        AtlasLayout(cols=2, rows=2, cell=8, gutter=4)
    with pytest.raises(ValueError):
        AtlasLayout(cols=0, rows=2, cell=8, gutter=1)
