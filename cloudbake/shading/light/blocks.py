"""The light buffer with its run and block sums, as the exact light pass keeps it (no GL here).

Beside the L × L light buffer T (padded to Lp, a multiple of the block side B = 2^BLOCK_SHIFT)
the exact pass (light/exact.py) keeps, in ONE float32 image of (Lp + K)² texels, K = Lp / B:

    T(i, j)                                 at (i, j)            the light buffer
    R(m, j) = Σ_{t<B} T(B·m + t, j)         at (Lp + m, j)       row runs
    C(i, n) = Σ_{t<B} T(i, B·n + t)         at (i, Lp + n)       column runs
    S(m, n) = Σ_{t<B} R(m, B·n + t)         at (Lp + m, Lp + n)  B × B blocks

A read patch [x0, x1) × [y0, y1) splits along each axis into its whole blocks and the edge
texels beside them (`split`): whole × whole comes from S, edge columns × whole block rows from
C, whole block columns × edge rows from R, and edge × edge (the corners) from T: all four are
look-ups into the one image (one image unit, one upload). Every sum has non-negative terms and
is recomputed from the texels after each splat, never updated by differences: it carries
float32 rounding only.

This module also mirrors the shader's loop counts (llvmpipe stops an invocation after 65535
loop iterations) and packs the per-particle records the shader reads.
"""

from __future__ import annotations

import numpy as np

from cloudbake.shading.light.upload import SortedParticles

#: log2 of the block side B: 4 beat 8 by 7% at 10k and 12% at 100k particles (CPU time,
#: generator's cumulus, L = 256), as a splat's row runs overhang its box less.
BLOCK_SHIFT = 2
BLOCK = 1 << BLOCK_SHIFT
#: log2 of the particles per row of the record image (RECORD_TEXELS rgba32i texels each).
RECORD_TEXELS = 3
RECORD_ROW_SHIFT = 10


def padded_size(size: int, block: int = BLOCK) -> int:
    """Lp: the light buffer's side rounded up to whole blocks."""
    return -(-int(size) // block) * block


def initial_atlas(size: int, block: int = BLOCK) -> np.ndarray:
    """The (Lp + K)² image [row j, column i] for a buffer cleared to I0 = 1, with its sums."""
    side = padded_size(size, block)
    atlas = np.full((side + side // block,) * 2, float(block), dtype=np.float32)
    atlas[:side, :side] = 1.0
    atlas[side:, side:] = float(block * block)
    return atlas


def split(lo: np.ndarray, hi: np.ndarray, shift: int = BLOCK_SHIFT):
    """(mid0, mid1, first, count): the whole blocks of [lo, hi) span [mid0, mid1) = blocks
    first … first + count − 1; with none, mid0 = mid1 = hi (every texel is an edge texel)."""
    first = (lo + ((1 << shift) - 1)) >> shift
    last = hi >> shift
    whole = last > first
    return (np.where(whole, first << shift, hi), np.where(whole, last << shift, hi), first,
            np.where(whole, last - first, 0))


def touched(lo: np.ndarray, hi: np.ndarray, shift: int = BLOCK_SHIFT):
    """(first, count) of the B-aligned runs that [lo, hi) overlaps (count 0 if it is empty)."""
    first = lo >> shift
    return first, np.where(hi > lo, ((hi - 1) >> shift) - first + 1, 0)


def patch_terms(patches: np.ndarray, shift: int = BLOCK_SHIFT) -> dict[str, np.ndarray]:
    """Per patch, the look-ups of each kind its sum takes: blocks, columns, rows, texels."""
    x0, x1, y0, y1 = patches.T
    mx0, mx1, _, bx = split(x0, x1, shift)
    my0, my1, _, by = split(y0, y1, shift)
    edge_w = (x1 - x0) - (mx1 - mx0)
    edge_h = (y1 - y0) - (my1 - my0)
    return {"blocks": bx * by, "columns": edge_w * by, "rows": bx * edge_h,
            "texels": edge_w * edge_h}


def upkeep_terms(boxes: np.ndarray, shift: int = BLOCK_SHIFT) -> dict[str, np.ndarray]:
    """Per splat box, the row runs it splats (and sums), then the column runs and blocks."""
    i0, i1, j0, j1 = boxes.T
    _, runs_x = touched(i0, i1, shift)
    _, runs_y = touched(j0, j1, shift)
    return {"row_runs": runs_x * (j1 - j0), "columns_and_blocks": (i1 - i0 + runs_x) * runs_y}


def tight_boxes(particles: SortedParticles) -> np.ndarray:
    """(n, 4) int32 splat boxes i0, i1, j0, j1 without splat_boxes' spare lower row and column.

    splat_boxes starts at floor(c − ρ − ½), whose texel centre lies ρ or more from the splat
    centre c (f ≥ 1, never splatted): starting one later drops ~20% of a small splat's box.
    """
    boxes = particles.boxes.copy()
    size = particles.size
    for lo, hi, axis in ((0, 1, 0), (2, 3, 1)):
        centre = particles.splats[:, axis].astype(np.float64)
        start = np.floor(centre - particles.splats[:, 2] - 0.5) + 1.0
        boxes[:, lo] = np.minimum(np.clip(start, 0, size).astype(np.int32), boxes[:, hi])
    return boxes


def loop_steps(
    patches: np.ndarray, boxes: np.ndarray, group: int, shift: int = BLOCK_SHIFT
) -> np.ndarray:
    """Loop iterations (int64) one invocation runs per particle: each loop's steps + its exit.

    The shader's loops, one per particle each: two for the patch (the whole block rows: blocks
    and column runs; the edge rows: row runs and texels), the splat by row runs, the column
    runs and blocks; and the particle loop itself (+1). The texel coordinates are < 2^15, so
    every term fits the int32 the records hold.
    """
    group_shift = group.bit_length() - 1
    assert group == 1 << group_shift, "the workgroup size is a power of two"
    patch = patch_terms(patches, shift)
    terms = [patch["blocks"] + patch["columns"], patch["rows"] + patch["texels"],
             *upkeep_terms(boxes, shift).values()]
    steps = np.full(len(patches), len(terms) + 1, dtype=np.int64)
    for term in terms:
        steps += (term + (group - 1)) >> group_shift
    return steps


def particle_records(particles: SortedParticles, boxes: np.ndarray) -> np.ndarray:
    """(rows, 3·W, 4) int32: per particle three texels, floats stored as their bits:

        patch x0, x1, y0, y1 | box i0 + 2^16·i1, j0 + 2^16·j1, colour factor, 0 | x, y, 1/ρ, w·v0

    Particle k is texels 3·(k mod W) … +2 of row k div W (W = 2^RECORD_ROW_SHIFT); texel
    coordinates are < 2^15. An image, because llvmpipe loads a vec4 from an SSBO ~15× slower
    than from an image; 1/ρ, because a product is cheaper than a quotient per texel. Its rows
    are a power of two (under 2× the n needed, so memory stays linear in n): llvmpipe compiles
    a shader variant per power-of-two-ness of each image's sides (~0.3 s each), so every
    cloud then shares one.
    """
    n = len(particles)
    per_row = 1 << RECORD_ROW_SHIFT
    rows = 1 << (max(-(-n // per_row), 1) - 1).bit_length()
    records = np.empty((rows * per_row, RECORD_TEXELS, 4), dtype=np.int32)
    records[:n, 0] = particles.patches
    records[:n, 1, 0] = boxes[:, 0] | (boxes[:, 1] << 16)
    records[:n, 1, 1] = boxes[:, 2] | (boxes[:, 3] << 16)
    records[:n, 1, 2] = particles.colour_factor.view(np.int32)
    records[:n, 1, 3] = 0
    splats = particles.splats.copy()
    splats[:, 2] = (1.0 / particles.splats[:, 2].astype(np.float64)).astype(np.float32)
    records[:n, 2] = splats.view(np.int32)
    records[n:] = 0
    return records.reshape(rows, per_row * RECORD_TEXELS, 4)
