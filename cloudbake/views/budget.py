"""Video memory of a bake and `--vram-budget`: tile sizes across all clouds that fit a budget,
keeping the largest zoom error as small as it can be (docs: impostors.md, "Engine textures").

Harris's zoom rule gives each cloud its tile (metrics.choose_tile); halving a tile quarters its
bytes and more than doubles its zoom error (required / content texels). The plan halves, one at
a time, the tile whose zoom error after halving is the smallest, until the bake fits. Each
cloud's error only grows as its tile halves, so the first plan that fits has the smallest
largest error of all that fit: any plan with a smaller largest error keeps every tile at
least as large as this one's, so it would not fit either.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from cloudbake.errors import CloudbakeError
from cloudbake.textures.formats import FORMATS, depth_gpu_bytes, gpu_bytes

MIB = 1 << 20
BUDGET_RULE = ("tiles from Harris's zoom rule (powers of two), then, while the bake is over "
               "budget, halve the tile whose zoom error after halving is the smallest (ties: "
               "the prim path) — the smallest largest zoom error that fits; each cloud counted "
               "in the budget format with its full mip chain, maps (the depth map too) "
               "included")


@dataclass(frozen=True)
class BudgetCloud:
    """One cloud as the budget sees it: its grid, tile, and what its zoom rule asks."""

    key: str  #: the prim path (orders ties)
    cols: int
    rows: int
    cell: int
    gutter: int
    required_texels: float  #: Harris's zoom rule: texels across the cloud at the nearest view
    images: int = 1  #: the colour atlas and its maps, each a texture of the atlas' size
    depth: bool = False  #: a depth map too (one channel: formats.depth_gpu_bytes)
    spread: bool = False  #: a spread map too (--maps spread: one channel, as the depth map)

    def zoom_error(self, cell: int) -> float:
        return self.required_texels / (cell - 2 * self.gutter)


def cloud_vram(cols: int, rows: int, cell: int, images: int, formats: Sequence[str],
               depth: bool = False, spread: bool = False) -> dict[str, int]:
    """GPU bytes of one cloud in each format (png, exr, --texture names), full mip chains:
    `images` RGBA textures of the atlas' size, and with `depth` its depth map (with `spread`
    its spread map too, held as the depth map is)."""
    w, h = cols * cell, rows * cell
    one_channel = int(depth) + int(depth and spread)
    return {f: images * gpu_bytes(f, w, h) + one_channel * depth_gpu_bytes(f, w, h)
            for f in formats}


def budget_format(formats: Sequence[str], textures: Sequence[str]) -> str:
    """The format the budget counts: with --texture, the dearest of the block formats written
    (each is one platform's choice, and each must fit); without, the RGBA8 PNG."""
    if not textures:
        return "png"
    return max(textures, key=lambda name: (gpu_bytes(name, 4096, 4096), name))


def _bytes(cloud: BudgetCloud, cell: int, fmt: str) -> int:
    return cloud_vram(cloud.cols, cloud.rows, cell, cloud.images, [fmt], cloud.depth,
                      cloud.spread)[fmt]


def _can_halve(cloud: BudgetCloud, cell: int, fmt: str) -> bool:
    half = cell // 2
    block = FORMATS[fmt].block[0] if fmt in FORMATS else 1
    return cell % 2 == 0 and half - 2 * cloud.gutter >= 1 and (block != 4 or half % 4 == 0)


def fit_budget(clouds: Sequence[BudgetCloud], budget_mib: float, fmt: str) -> list[int]:
    """Each cloud's cell within `budget_mib` MiB of `fmt`; an error naming the smallest budget
    that can be met when even the smallest tiles are over it."""
    cells = [c.cell for c in clouds]
    budget = budget_mib * MIB
    total = sum(_bytes(c, cell, fmt) for c, cell in zip(clouds, cells, strict=True))
    while total > budget:
        options = [(c.zoom_error(cell // 2), c.key, i) for i, (c, cell)
                   in enumerate(zip(clouds, cells, strict=True)) if _can_halve(c, cell, fmt)]
        if not options:
            smallest = -(-total * 100 // MIB) / 100  # MiB, rounded up to 0.01
            raise CloudbakeError(
                f"--vram-budget {budget_mib:g} MiB cannot be met: the smallest tiles allowed "
                f"take {smallest:.2f} MiB of {fmt}; the smallest budget that can be met is "
                f"{smallest:.2f} MiB (or lower --frames or --gutter)")
        _, _, i = min(options)
        total -= _bytes(clouds[i], cells[i], fmt) - _bytes(clouds[i], cells[i] // 2, fmt)
        cells[i] //= 2
    return cells
