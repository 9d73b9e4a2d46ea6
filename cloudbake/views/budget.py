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

from collections.abc import Callable, Sequence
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
               depth: bool = False, spread: bool = False,
               blocks: dict[str, tuple[int, int]] | None = None) -> dict[str, int]:
    """GPU bytes of one cloud in each format (png, exr, --texture names), full mip chains:
    `images` RGBA textures of the atlas' size, and with `depth` its depth map (with `spread`
    its spread map too, held as the depth map is); `blocks`: a format's footprint where the
    budget chose another than its own (ktx2-astc)."""
    w, h = cols * cell, rows * cell
    one_channel = int(depth) + int(depth and spread)
    blocks = blocks or {}
    return {f: images * gpu_bytes(f, w, h, block=blocks.get(f))
            + one_channel * depth_gpu_bytes(f, w, h) for f in formats}


def budget_format(formats: Sequence[str], textures: Sequence[str]) -> str:
    """The format the budget counts: with --texture, the dearest of the block formats written
    (each is one platform's choice, and each must fit); without, the RGBA8 PNG."""
    if not textures:
        return "png"
    return max(textures, key=lambda name: (gpu_bytes(name, 4096, 4096), name))


def _bytes(cloud: BudgetCloud, cell: int, fmt: str, block: tuple[int, int] | None = None
           ) -> int:
    return cloud_vram(cloud.cols, cloud.rows, cell, cloud.images, [fmt], cloud.depth,
                      cloud.spread, {fmt: block} if block else None)[fmt]


def _can_halve(cloud: BudgetCloud, cell: int, fmt: str) -> bool:
    half = cell // 2
    block = FORMATS[fmt].block[0] if fmt in FORMATS else 1
    return cell % 2 == 0 and half - 2 * cloud.gutter >= 1 and (block != 4 or half % 4 == 0)


@dataclass
class BudgetChoice:
    """fit_budget's answer: each cloud's cell and (ktx2-astc with a quality probe) footprint
    with the probe's PSNR of it."""

    cells: list[int]
    blocks: list[tuple[int, int] | None]
    quality: list[dict | None]


def fit_budget(clouds: Sequence[BudgetCloud], budget_mib: float, fmt: str,
               quality: Callable[[int, int], dict] | None = None) -> BudgetChoice:
    """Each cloud's cell within `budget_mib` MiB of `fmt`; an error naming the smallest budget
    that can be met when even the smallest tiles are over it.

    `quality` (ktx2-astc only): (cloud index, cell) → {footprint: PSNR} (textures/choose.py).
    Each cloud then starts at the footprint choose_footprint gives at its tile; over budget, a
    cloud moves to a coarser footprint that still holds the floor (the one whose PSNR there is
    highest first) before any tile is halved, and a halved tile takes choose_footprint again
    from its footprint (a smaller tile's texels are sharper, so it may need a finer one). A
    halved tile never takes more bytes (a quarter of the texels at most 4× the bytes a texel,
    8×8 → 4×4), so the first plan that fits keeps the smallest largest zoom error (tested
    against brute force: tests/test_textures_footprints.py)."""
    from cloudbake.textures.choose import (
        DEFAULT_FOOTPRINT,
        QUALITY_FLOOR_DB,
        choose_footprint,
        coarser,
    )

    n = len(clouds)
    cells = [c.cell for c in clouds]
    probed: dict[tuple[int, int], dict] = {}

    def measured(i: int) -> dict:
        key = (i, cells[i])
        if key not in probed:
            probed[key] = quality(i, cells[i])
        return probed[key]

    blocks: list[tuple[int, int] | None] = [None] * n
    if quality is not None:
        blocks = [choose_footprint(measured(i), DEFAULT_FOOTPRINT) for i in range(n)]
    budget = budget_mib * MIB
    sizes = [_bytes(c, cell, fmt, b) for c, cell, b in zip(clouds, cells, blocks, strict=True)]
    while sum(sizes) > budget:
        cheaper = [] if quality is None else [
            (measured(i)[b], clouds[i].key, i, b) for i in range(n)
            if (b := coarser(measured(i), blocks[i])) is not None]
        if cheaper:
            _, _, i, blocks[i] = max(cheaper, key=lambda o: (o[0], o[1]))
            sizes[i] = _bytes(clouds[i], cells[i], fmt, blocks[i])
            continue
        options = [(c.zoom_error(cell // 2), c.key, i) for i, (c, cell)
                   in enumerate(zip(clouds, cells, strict=True)) if _can_halve(c, cell, fmt)]
        if not options:
            total = sum(sizes)
            smallest = -(-total * 100 // MIB) / 100  # MiB, rounded up to 0.01
            floor = "" if quality is None else (
                f" at the coarsest footprints holding {QUALITY_FLOOR_DB:g} dB")
            raise CloudbakeError(
                f"--vram-budget {budget_mib:g} MiB cannot be met: the smallest tiles allowed "
                f"take {smallest:.2f} MiB of {fmt}{floor}; the smallest budget that can be met "
                f"is {smallest:.2f} MiB (or lower --frames or --gutter)")
        _, _, i = min(options)
        cells[i] //= 2
        if quality is not None:
            blocks[i] = choose_footprint(measured(i), blocks[i])
        sizes[i] = _bytes(clouds[i], cells[i], fmt, blocks[i])
    return BudgetChoice(cells, blocks, [None if quality is None else measured(i)
                                        for i in range(n)])
