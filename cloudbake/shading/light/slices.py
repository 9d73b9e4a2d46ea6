"""An approximate light pass: K depth slices, each reading the buffer as it was before it.

Particles are split, in light order, into K groups of (nearly) equal count; for each group the
buffer is read back once, every I_k of the group is a patch mean from a float64 summed-area
table (4 look-ups), and the group's splats are drawn in one instanced draw in light order. A
particle therefore misses the shadow of earlier particles of its own slice: the error this
costs is measured against the exact pass (README, "Speed and accuracy").
"""

from __future__ import annotations

import moderngl
import numpy as np

from cloudbake.shading.light.readback import splat_draws
from cloudbake.shading.light.upload import SortedParticles


def patch_means(buffer: np.ndarray, patches: np.ndarray) -> np.ndarray:
    """Mean of buffer[y0:y1, x0:x1] for each row (x0, x1, y0, y1) of `patches`, by a float64 SAT."""
    sat = np.zeros((buffer.shape[0] + 1, buffer.shape[1] + 1))
    np.cumsum(np.cumsum(buffer, axis=0, dtype=np.float64), axis=1, out=sat[1:, 1:])
    x0, x1, y0, y1 = (patches[:, c].astype(np.int64) for c in range(4))
    total = sat[y1, x1] - sat[y0, x1] - sat[y1, x0] + sat[y0, x0]
    return total / ((x1 - x0) * (y1 - y0))


def sliced_light_pass(
    ctx: moderngl.Context, particles: SortedParticles, slices: int
) -> tuple[np.ndarray, int, int]:
    """(approximate I_k in light order, round trips = K, sequential steps = K)."""
    n = len(particles)
    size = particles.size
    bounds = np.linspace(0, n, max(1, min(int(slices), n)) + 1).round().astype(np.int64)
    values = np.empty(n)
    with splat_draws(ctx, particles, "the sliced light pass") as draws:
        for first, last in zip(bounds[:-1], bounds[1:], strict=True):
            raw = draws.fbo.read(components=1, dtype="f4")
            buffer = np.frombuffer(raw, dtype="f4").reshape(size, size)
            values[first:last] = patch_means(buffer, particles.patches[first:last])
            draws.splat(int(first), values[first:last])
    return values, len(bounds) - 1, len(bounds) - 1
