"""Where each frame sits in the atlas image: plain arithmetic, no GL (cf. moderngl-window's
atlas allocator). Rectangles are (x, y, w, h) in texels with y from the TOP (image row 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

Rect = tuple[int, int, int, int]


def bleed_free_levels(cell: int, gutter: int) -> int:
    """How many mip levels (0, 1, …) bilinear sampling inside every content rect keeps clean.

    Level m of a box-filtered chain has texels 2^m wide. They never straddle two cells while
    2^m divides the cell; bilinear reads reach half a level-m texel (2^(m−1)) beyond the point
    sampled, so a gutter g keeps them inside the cell while 2^(m−1) ≤ g (level 0: g ≥ 1/2).
    """
    if gutter < 1:
        return 0
    levels = 0
    while cell % (1 << levels) == 0 and (1 << levels) <= 2 * gutter and (1 << levels) <= cell:
        levels += 1
    return levels


@dataclass(frozen=True)
class AtlasLayout:
    """cols × rows cells of `cell` texels; each frame's content is inset by `gutter` texels."""

    cols: int
    rows: int
    cell: int
    gutter: int

    def __post_init__(self) -> None:
        if min(self.cols, self.rows, self.cell) < 1 or not 0 <= 2 * self.gutter < self.cell:
            raise ValueError(f"invalid atlas layout {self}")

    @property
    def width(self) -> int:
        return self.cols * self.cell

    @property
    def height(self) -> int:
        return self.rows * self.cell

    @property
    def content(self) -> int:
        """Texels across a frame's picture (cell − 2·gutter)."""
        return self.cell - 2 * self.gutter

    @property
    def mip_levels(self) -> int:
        """Mip levels 0 … mip_levels−1 are bleed-free when sampling inside a content rect."""
        return bleed_free_levels(self.cell, self.gutter)

    def frame_name(self, row: int, col: int) -> str:
        """`frame_r{row}_c{col}`, zero-padded so that names sort row-major from the top-left."""
        width = max(2, len(str(max(self.rows, self.cols) - 1)))
        return f"frame_r{row:0{width}d}_c{col:0{width}d}"

    def cells(self) -> list[tuple[int, int]]:
        """(row, col) of every frame, row-major from the top-left."""
        return [(row, col) for row in range(self.rows) for col in range(self.cols)]

    def cell_rect(self, row: int, col: int) -> Rect:
        return (col * self.cell, row * self.cell, self.cell, self.cell)

    def content_rect(self, row: int, col: int) -> Rect:
        x, y, _, _ = self.cell_rect(row, col)
        return (x + self.gutter, y + self.gutter, self.content, self.content)

    def gl_viewport(self, row: int, col: int) -> Rect:
        """The content rect in a GL framebuffer of the atlas' size, whose row 0 is the bottom.

        The caller sets this viewport, renders the frame with the camera's up as clip +y and
        reads the whole target top-down (FloatTarget.read flips GL's bottom-up rows once):
        frames then sit at `content_rect` upright, row 0 at the top, as the manifest says.
        """
        x, y, w, h = self.content_rect(row, col)
        return (x, self.height - y - h, w, h)

    def scaled(self, factor: int) -> AtlasLayout:
        """The same layout at `factor`× resolution, for supersampled rendering: box-filtering
        that atlas down by `factor` (images.downsample) gives exactly this layout's texels."""
        return AtlasLayout(self.cols, self.rows, self.cell * factor, self.gutter * factor)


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
