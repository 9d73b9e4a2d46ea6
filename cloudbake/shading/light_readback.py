"""The seed's light pass, kept as the baseline: per particle, read its patch back, then splat.

A float32 framebuffer (not the seed's 8 bits), so it agrees with the oracle to float rounding;
one host round trip per particle.
"""

from __future__ import annotations

import moderngl
import numpy as np

from cloudbake.gl.context import check_error, load_shader
from cloudbake.shading.gl_programs import cached
from cloudbake.shading.light_upload import SortedParticles


def light_splat_program(ctx: moderngl.Context) -> moderngl.Program:
    """Instanced splats into the light buffer (light_splat.vert.glsl / .frag.glsl)."""
    return cached(
        ctx,
        "light_splat",
        lambda: ctx.program(
            vertex_shader=load_shader(__file__, "light_splat.vert.glsl"),
            fragment_shader=load_shader(__file__, "light_splat.frag.glsl"),
        ),
    )


def light_framebuffer(ctx: moderngl.Context, size: int) -> moderngl.Framebuffer:
    """The context's L × L single-channel float32 light buffer, bound and cleared to I0 = 1.

    Kept for the context's life: moderngl re-binds its last used framebuffer when it makes a new
    one, which is a GL error once that framebuffer has been released.
    """
    fbo = cached(
        ctx,
        f"light_framebuffer_{size}",
        lambda: ctx.framebuffer(color_attachments=[ctx.texture((size, size), 1, dtype="f4")]),
    )
    fbo.use()
    fbo.viewport = (0, 0, size, size)
    fbo.clear(1.0, 1.0, 1.0, 1.0)
    return fbo


def readback_light_pass(
    ctx: moderngl.Context, particles: SortedParticles
) -> tuple[np.ndarray, int, int]:
    """(I_k in light order, round trips = n, sequential steps = n)."""
    n = len(particles)
    size = particles.size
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
        for k in range(n):
            x0, x1, y0, y1 = (int(v) for v in particles.patches[k])
            patch = fbo.read(viewport=(x0, y0, x1 - x0, y1 - y0), components=1, dtype="f4")
            values[k] = np.frombuffer(patch, dtype="f4").astype(np.float64).mean()
            colour = np.float32(particles.colour_factor[k] * values[k])
            colours.write(colour.tobytes(), offset=4 * k)
            program["u_first"] = k
            vao.render(moderngl.TRIANGLE_STRIP, vertices=4, instances=1)
        check_error(ctx, "the readback light pass")
    finally:
        ctx.disable(moderngl.BLEND)
        for obj in (vao, splats, colours):
            obj.release()
    return values, n, n
