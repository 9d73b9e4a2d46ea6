"""Block sums of the light buffer for the exact light pass, as plain numpy (no GL).

The exact pass (light_exact.py) keeps, beside the L × L light buffer T, three images of sums
over B-texel runs (B = BLOCK, a power of two; the buffer is padded to Lp, a multiple of B):

- row sums     R(m, j) = Σ_{i<B} T(B·m + i, j)        (Lp/B × Lp)
- column sums  C(i, n) = Σ_{j<B} T(i, B·n + j)        (Lp × Lp/B)
- block sums   S(m, n) = Σ_{j<B} R(m, B·n + j)        (Lp/B × Lp/B)

A read patch [x0, x1) × [y0, y1) splits along each axis into edge runs and the whole blocks
between them (`split`): whole blocks × whole blocks come from S, edge columns beside whole
block rows from C, edge rows over whole block columns from R, and only the four corners from
T. Every sum is of non-negative terms, recomputed from the texels after each splat (never
updated by differences), so it carries float32 rounding only.

This module mirrors the shader's loop counts (llvmpipe stops an invocation after 65535 loop
iterations) and packs the per-particle record the shader reads.
"""

from __future__ import annotations

import numpy as np

from cloudbake.shading.light_upload import SortedParticles

#: log2 of the block side B, and B: 8 minimised patch + upkeep loop steps on the generator's
#: cumulus at 10k and 100k particles (a model of 4, 8, 16; measured 8 fastest of 4 and 8).
BLOCK_SHIFT = 3
BLOCK = 1 << BLOCK_SHIFT
#: log2 of the particles per row of the record image (4 rgba32i texels per particle).
RECORD_ROW_SHIFT = 10


def padded_size(size: int, block: int = BLOCK) -> int:
    """Lp: the light buffer side rounded up to whole blocks."""
    return -(-int(size) // block) * block


def split(lo: np.ndarray, hi: np.ndarray, block: int = BLOCK):
    """(mid0, mid1, first block, blocks): [lo, hi)'s whole blocks [mid0, mid1); none: both = hi."""
    first = -(-lo // block)
    last = hi // block
    whole = last > first
    mid0 = np.where(whole, first * block, hi)
    mid1 = np.where(whole, last * block, hi)
    return mid0, mid1, first, np.where(whole, last - first, 0)


def touched(lo: np.ndarray, hi: np.ndarray, block: int = BLOCK):
    """(first run, runs) of the B-aligned runs that [lo, hi) overlaps (none if empty)."""
    first = lo // block
    return first, np.where(hi > lo, (hi - 1) // block - first + 1, 0)


def patch_terms(patches: np.ndarray, block: int = BLOCK) -> dict[str, np.ndarray]:
    """Per patch, the look-ups of each kind its sum takes: blocks, columns, rows, texels."""
    x0, x1, y0, y1 = (patches[:, c].astype(np.int64) for c in range(4))
    mx0, mx1, _, bx = split(x0, x1, block)
    my0, my1, _, by = split(y0, y1, block)
    edge_w = (x1 - x0) - (mx1 - mx0)
    edge_h = (y1 - y0) - (my1 - my0)
    return {"blocks": bx * by, "columns": edge_w * by, "rows": bx * edge_h,
            "texels": edge_w * edge_h}


def upkeep_terms(boxes: np.ndarray, block: int = BLOCK) -> dict[str, np.ndarray]:
    """Per splat box, the texels it splats and the row, column and block sums it recomputes."""
    i0, i1, j0, j1 = (boxes[:, c].astype(np.int64) for c in range(4))
    _, runs_x = touched(i0, i1, block)
    _, runs_y = touched(j0, j1, block)
    return {"splat": (i1 - i0) * (j1 - j0), "row_sums": runs_x * (j1 - j0),
            "column_sums": (i1 - i0) * runs_y, "block_sums": runs_x * runs_y}


def loop_steps(particles: SortedParticles, group: int, block: int = BLOCK) -> np.ndarray:
    """Loop iterations one invocation runs per particle: each loop's steps + its exit, + 1."""
    terms = [*patch_terms(particles.patches, block).values(),
             *upkeep_terms(particles.boxes, block).values()]
    steps = sum(-(-t // group) + 1 for t in terms)
    return steps + 1  # the particle loop itself


def particle_records(particles: SortedParticles) -> np.ndarray:
    """(rows, 4·W, 4) int32: per particle the patch, the box, the splat and the colour factor.

    Particle k is texels 4·(k mod W) … +3 of row k div W (W = 2^RECORD_ROW_SHIFT, or n if
    fewer); floats are stored as their bits. An image, because llvmpipe loads a vec4 from an
    SSBO ~15× slower than from an image.
    """
    n = len(particles)
    per_row = min(1 << RECORD_ROW_SHIFT, max(n, 1))
    rows = -(-max(n, 1) // per_row)
    records = np.zeros((rows * per_row, 4, 4), dtype=np.int32)
    records[:n, 0] = particles.patches
    records[:n, 1] = particles.boxes
    records[:n, 2] = particles.splats.astype(np.float32).view(np.int32)
    records[:n, 3, 0] = particles.colour_factor.astype(np.float32).view(np.int32)
    return records.reshape(rows, per_row * 4, 4)
