"""`--pack`: every cloud's block of cells in one atlas (README, "`bake` options", --pack).
Plain arithmetic, no GL, like layout.py: rectangles are (x, y, w, h), y from the TOP.

Each cloud keeps its own grid, cell and gutter (AtlasLayout); its whole block is placed by
shelf packing. A block's origin is a multiple of its own cell, so every cell boundary stays on
a multiple of 2^m for each mip level m the cloud declares, and the atlas' sides are multiples
of the coarsest declared mip texel: the bleed-free rule of layout.bleed_free_levels then holds
across cloud boundaries exactly as it does between cells of one cloud.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from cloudbake.atlas.layout import AtlasLayout, Rect

PACKING_METHOD = (
    "shelf packing: blocks in order of decreasing height, then width, then prim path; each "
    "block's origin on a multiple of its own cell; of the shelf widths tried (every prefix sum "
    "of the ordered block widths), the one giving the smallest longest side, then the smallest "
    "area, then the narrowest; sides padded to a multiple of the coarsest bleed-free mip texel"
)


@dataclass(frozen=True)
class Block:
    """One cloud's atlas, to be placed: `key` orders ties and names the cloud (its prim path)."""

    key: str
    atlas: AtlasLayout
    radius: float = 0.0  #: the cloud's bounding radius (m): larger clouds keep their tiles

    @property
    def width(self) -> int:
        return self.atlas.width

    @property
    def height(self) -> int:
        return self.atlas.height


@dataclass(frozen=True)
class Packing:
    """Where each block sits in the packed atlas of `width` × `height` texels."""

    width: int
    height: int
    regions: dict[str, Rect]  #: block key → its region (x, y, w, h), y from the top

    def frame_rect(self, key: str, atlas: AtlasLayout, row: int, col: int) -> Rect:
        """The content rect of frame (row, col) of block `key`, in packed-atlas texels."""
        x0, y0, _, _ = self.regions[key]
        x, y, w, h = atlas.content_rect(row, col)
        return (x0 + x, y0 + y, w, h)


def _align_up(value: int, step: int) -> int:
    return -(-value // step) * step


def mip_alignment(atlas: AtlasLayout) -> int:
    """Texels across one texel of the coarsest bleed-free mip level (1 when there is none)."""
    return 1 << max(0, atlas.mip_levels - 1)


def _order(blocks: Sequence[Block]) -> list[Block]:
    return sorted(blocks, key=lambda b: (-b.height, -b.width, b.key))


def _shelves(ordered: Sequence[Block], shelf_width: int) -> tuple[dict[str, Rect], int, int]:
    """Next-fit shelves no wider than `shelf_width` (one block always fits): regions, extent."""
    regions: dict[str, Rect] = {}
    shelf_y = shelf_bottom = x = 0
    used_w = 0
    for block in ordered:
        cell = block.atlas.cell
        bx = _align_up(x, cell)
        if bx + block.width > shelf_width and x > 0:
            shelf_y, bx = shelf_bottom, 0
        by = _align_up(shelf_y, cell)
        regions[block.key] = (bx, by, block.width, block.height)
        x = bx + block.width
        used_w = max(used_w, x)
        shelf_bottom = max(shelf_bottom, by + block.height)
    return regions, used_w, shelf_bottom


def shelf_pack(blocks: Sequence[Block]) -> Packing:
    """The packing of PACKING_METHOD: deterministic, whatever order `blocks` come in."""
    if not blocks:
        raise ValueError("nothing to pack")
    keys = [b.key for b in blocks]
    if len(set(keys)) != len(keys):
        raise ValueError(f"block keys must be unique, not {keys}")
    ordered = _order(blocks)
    step = max(mip_alignment(b.atlas) for b in blocks)
    widest = max(b.width for b in blocks)
    candidates, total = {widest}, 0
    for block in ordered:
        total = _align_up(total, block.atlas.cell) + block.width
        candidates.add(max(total, widest))
    best = None
    for shelf_width in sorted(candidates):
        regions, w, h = _shelves(ordered, shelf_width)
        w, h = _align_up(w, step), _align_up(h, step)
        score = (max(w, h), w * h, w)
        if best is None or score < best[0]:
            best = (score, Packing(w, h, regions))
    return best[1]


def fits(packing: Packing, max_atlas: int) -> bool:
    return max(packing.width, packing.height) <= max_atlas


def pack_within(blocks: Sequence[Block], max_atlas: int, *, shrink: bool
                ) -> tuple[list[Block], Packing]:
    """Shelf-pack `blocks`; with `shrink`, while the atlas is over `max_atlas`, halve the cell
    with the most texels per metre of cloud (cell / radius: ties, the smaller cloud, then the
    first key) that keeps content inside its gutter, and repack — what metrics.choose_tile
    does for one cloud. So the largest clouds keep their tiles longest (clouds seen from the
    same distances look larger the larger they are). Without radii, the largest cell goes
    first. Check `fits`: nothing may be left to halve."""
    current = list(blocks)
    packing = shelf_pack(current)
    while shrink and not fits(packing, max_atlas):
        halvable = [(-_density(b), b.radius, b.key, i) for i, b in enumerate(current)
                    if b.atlas.cell // 2 - 2 * b.atlas.gutter >= 1]
        if not halvable:
            break
        i = min(halvable)[-1]
        a = current[i].atlas
        current[i] = Block(current[i].key, AtlasLayout(a.cols, a.rows, a.cell // 2, a.gutter),
                           current[i].radius)
        packing = shelf_pack(current)
    return current, packing


def _density(block: Block) -> float:
    """Texels of one frame per metre of the cloud (the cell alone without a radius)."""
    return block.atlas.cell / block.radius if block.radius > 0 else float(block.atlas.cell)
