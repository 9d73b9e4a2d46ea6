"""An approximate light pass: K depth slices, each reading the buffer as it was before it.

Particles are split, in light order, into K groups of (nearly) equal count; for each group the
buffer is read back once, every I_k of the group is a patch mean from a float64 summed-area
table (4 look-ups), and the group's splats are drawn in one instanced draw in light order. A
particle therefore misses the shadow of earlier particles of its own slice: the error this
costs is measured against the exact pass (the speed–accuracy chart, spec/quality.md).
"""

from __future__ import annotations

import moderngl
import numpy as np

from cloudbake.gl.context import check_error
from cloudbake.shading.light_readback import light_framebuffer, light_splat_program
from cloudbake.shading.light_upload import SortedParticles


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
    program = light_splat_program(ctx)
    splats = ctx.buffer(particles.splats.tobytes())
    colours = ctx.buffer(reserve=4 * n)
    vao = ctx.vertex_array(program, [])
    fbo = light_framebuffer(ctx, size)
    values = np.empty(n)
    try:
        splats.bind_to_storage_buffer(0)
        colours.bind_to_storage_buffer(1)
        program["u_size"] = float(size)
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA
        for first, last in zip(bounds[:-1], bounds[1:], strict=True):
            raw = fbo.read(components=1, dtype="f4")
            buffer = np.frombuffer(raw, dtype="f4").reshape(size, size)
            values[first:last] = patch_means(buffer, particles.patches[first:last])
            colour = (particles.colour_factor[first:last] * values[first:last]).astype("f4")
            colours.write(colour.tobytes(), offset=4 * int(first))
            program["u_first"] = int(first)
            vao.render(moderngl.TRIANGLE_STRIP, vertices=4, instances=int(last - first))
        check_error(ctx, "the sliced light pass")
    finally:
        ctx.disable(moderngl.BLEND)
        for obj in (vao, splats, colours):
            obj.release()
    return values, len(bounds) - 1, len(bounds) - 1
