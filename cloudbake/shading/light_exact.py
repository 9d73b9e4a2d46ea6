"""The exact light pass: the sequential recurrence run on the device in one workgroup.

Why not dependency levels: in a cumulus the read patches (side sqrt(γ)·d, up to 0.6 R) overlap
most earlier splats, so even texel-exact read-after-write levels number 0.45–0.48 n at every
buffer size (measured at 1k and 10k particles, L = 64…256); one round trip per level would be
barely better than one per particle. Keeping the whole chain inside one compute workgroup costs
a workgroup barrier per particle instead of a host round trip: one round trip in all.
Sums are float32 over the texels, as the float light buffer holds them; I_k agree with the
float64 oracle to float rounding (tests/test_shading_exact.py).
"""

from __future__ import annotations

import moderngl
import numpy as np

from cloudbake.errors import CloudbakeError
from cloudbake.gl.context import check_error, load_shader
from cloudbake.shading.gl_programs import cached
from cloudbake.shading.light_upload import SortedParticles

#: Invocations of the one workgroup: each sums 1/GROUP_SIZE of a patch and of a splat.
GROUP_SIZE = 8
#: Mesa's llvmpipe quietly stops the loops of an invocation after 65535 iterations in all
#: (its hang guard, LP_MAX_TGSI_LOOP_ITERATIONS; each loop's exit counts one too, measured): so
#: the particles are cut into dispatches that stay under it; a dispatch boundary costs no round
#: trip.
LOOP_BUDGET = 65535


def dispatch_bounds(particles: SortedParticles, group: int = GROUP_SIZE) -> np.ndarray:
    """Light-order indices [b_0 = 0, b_1, …, n] of dispatches that keep every loop in budget."""
    n = len(particles)
    patch = particles.patches.astype(np.int64)
    box = particles.boxes.astype(np.int64)
    patch_area = (patch[:, 1] - patch[:, 0]) * (patch[:, 3] - patch[:, 2])
    box_area = (box[:, 1] - box[:, 0]) * (box[:, 3] - box[:, 2])
    # Loop iterations one invocation runs for each particle: patch + exit, splat + exit, itself.
    cost = -(-patch_area // group) - (-box_area // group) + 3
    budget = LOOP_BUDGET - 16 - int(cost.max())
    if budget <= 0:
        raise CloudbakeError(
            "the light buffer is too large for the exact light pass on this renderer "
            f"(a read patch needs {int(cost.max())} loop steps of {LOOP_BUDGET}); "
            "use a smaller light buffer or the slices method"
        )
    start_cost = np.cumsum(cost) - cost
    chunk = start_cost // budget
    firsts = np.flatnonzero(np.diff(chunk, prepend=-1))
    return np.append(firsts, n)


def _program(ctx: moderngl.Context) -> moderngl.ComputeShader:
    source = load_shader(__file__, "light_exact.comp.glsl")
    # The partial sums added in a fixed order, unrolled (no loop to count against LOOP_BUDGET).
    total = " + ".join(f"imageLoad(u_partial, ivec2({i}, 0)).r" for i in range(GROUP_SIZE))
    defines = f"#define GROUP_SIZE {GROUP_SIZE}\n#define SUM_PARTIALS ({total})\n"
    source = source.replace("#version 430\n", "#version 430\n" + defines, 1)
    return cached(ctx, "light_exact", lambda: ctx.compute_shader(source))


def exact_light_pass(
    ctx: moderngl.Context, particles: SortedParticles
) -> tuple[np.ndarray, int, int]:
    """(I_k in light order, round trips = 1, sequential steps = n)."""
    n = len(particles)
    size = particles.size
    program = _program(ctx)
    light = ctx.texture((size, size), 1, np.ones(size * size, dtype="f4").tobytes(), dtype="f4")
    partial = ctx.texture((GROUP_SIZE, 1), 1, dtype="f4")
    buffers = [
        ctx.buffer(particles.patches.tobytes()),
        ctx.buffer(particles.splats.tobytes()),
        ctx.buffer(particles.boxes.tobytes()),
        ctx.buffer(particles.colour_factor.tobytes()),
        ctx.buffer(reserve=4 * n),
    ]
    try:
        light.bind_to_image(0, read=True, write=True)
        partial.bind_to_image(1, read=True, write=True)
        for binding, buffer in enumerate(buffers, start=1):
            buffer.bind_to_storage_buffer(binding)
        bounds = dispatch_bounds(particles)
        for first, last in zip(bounds[:-1], bounds[1:], strict=True):
            program["u_first"] = int(first)
            program["u_count"] = int(last - first)
            program.run(1)
            ctx.memory_barrier(moderngl.SHADER_IMAGE_ACCESS_BARRIER_BIT)
        ctx.memory_barrier(moderngl.BUFFER_UPDATE_BARRIER_BIT)
        values = np.frombuffer(buffers[-1].read(), dtype="f4").astype(np.float64)
        check_error(ctx, "the exact light pass")
    finally:
        for obj in (light, partial, *buffers):
            obj.release()
    return values, 1, n
