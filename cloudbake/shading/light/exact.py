"""The exact light pass: the sequential recurrence run on the device in one workgroup.

The chain of particles in light order stays inside one compute workgroup of GROUP_SIZE
invocations, with a workgroup barrier per step instead of a host round trip: one round trip in
all. Read patches overlap most earlier splats, so dependency levels would not save many steps
(README, "Benchmarks", has the figures behind this design).

Beside the light buffer one image keeps sums over 4-texel row and column runs and 4 × 4 blocks
(light/blocks.py), so a patch sum is whole blocks, the edge columns' and rows' runs and the
corner texels rather than every texel. Per particle k, in light order, with a workgroup
barrier after each step:

1. patch: each invocation sums a share of patch k's look-ups (one loop over the whole block
   rows, one over the edge rows, the column picking the kind of look-up); the shares are
   added in a fixed order and I_k = Σ / area (Harris & Lastra 2001, the light pass);
2. splat: each invocation takes whole row runs of k's splat box, splats their texels,
   dst = c·s + (1 − s)·dst where f < 1, and stores each run's new sum;
3. columns: it recomputes the column runs over the box and the blocks (from the fresh row
   runs): both are a sum of 4 values up a column, so one loop does both.

Every sum is a float32 sum of non-negative terms recomputed from the current values (never
updated by differences, whose rounding would pile up over a deep cloud), so I_k agree with the
float64 oracle to float rounding (tests/test_shading_exact*.py). Particle data is read from an
image, not an SSBO (README, "Benchmarks"); splat boxes drop the spare row and column
splat_boxes leaves (blocks.tight_boxes). Device memory is the (5L/4)² image plus one
48-byte record (rows rounded up to a power of two) and one float per particle: linear in n
(tests/test_shading_light_blocks.py).
"""

from __future__ import annotations

import moderngl
import numpy as np

from cloudbake.errors import CloudbakeError
from cloudbake.gl.context import check_error
from cloudbake.gl.shaders import build_compute_shader, shader_source
from cloudbake.shading.gl_programs import cached
from cloudbake.shading.light.blocks import (
    BLOCK,
    BLOCK_SHIFT,
    RECORD_ROW_SHIFT,
    initial_atlas,
    loop_steps,
    padded_size,
    particle_records,
    tight_boxes,
)
from cloudbake.shading.light.upload import SortedParticles

#: Invocations of the one workgroup: each takes 1/GROUP_SIZE of every loop of a step.
GROUP_SIZE = 8
#: Mesa's llvmpipe quietly stops the loops of an invocation after 65535 iterations in all
#: (its hang guard, LP_MAX_TGSI_LOOP_ITERATIONS; each loop's exit counts one too, measured): so
#: the particles are cut into dispatches that stay under it; a dispatch boundary costs no round
#: trip.
LOOP_BUDGET = 65535


def dispatch_bounds(
    patches: np.ndarray, boxes: np.ndarray, group: int = GROUP_SIZE, budget: int = LOOP_BUDGET
) -> np.ndarray:
    """Light-order indices [b_0 = 0, b_1, …, n] of dispatches that keep every loop in budget."""
    n = len(patches)
    cost = loop_steps(patches, boxes, group)
    room = budget - 16 - int(cost.max())
    if room <= 0:
        raise CloudbakeError(
            "the light buffer is too large for the exact light pass on this renderer "
            f"(a particle needs {int(cost.max())} loop steps of {budget}); "
            "use a smaller light buffer or the slices method"
        )
    start_cost = np.cumsum(cost) - cost
    chunk = start_cost // room
    firsts = np.flatnonzero(np.diff(chunk, prepend=-1))
    return np.append(firsts, n)


def exact_shader_source(padded: int, extra_defines: tuple[str, ...] = ()) -> str:
    """The compute shader's text for a light buffer padded to `padded` texels."""
    # Sums added in a fixed order, unrolled (no loop to count against LOOP_BUDGET).
    # CH(v): v.r, or all of v with CHANNELS4 (light_exact.comp.glsl).
    partials = " + ".join(f"CH(imageLoad(u_partial, ivec2({i}, 0)))" for i in range(GROUP_SIZE))
    run = " + ".join(f"CH(imageLoad(u_atlas, (at) + {i} * (dir)))" for i in range(BLOCK))
    texel = "splat_texel((at) + ivec2({}, 0), b, sp, colour)"
    splat_run = " + ".join(texel.format(i) for i in range(BLOCK))
    defines = {
        "GROUP_SIZE": GROUP_SIZE, "BLOCK_SHIFT": BLOCK_SHIFT, "PADDED": padded,
        "RECORD_ROW_SHIFT": RECORD_ROW_SHIFT, "SUM_PARTIALS": f"({partials})",
        "SUM_RUN(at, dir)": f"({run})", "SPLAT_RUN(at)": f"({splat_run})",
        **{name: None for name in extra_defines},
    }
    return shader_source(__file__, "light_exact.comp.glsl", defines)


def exact_program(ctx: moderngl.Context, padded: int,
                  extra_defines: tuple[str, ...] = ()) -> moderngl.ComputeShader:
    """The compiled shader (once per context); `extra_defines` make a benchmark's variants."""
    key = f"light_exact_{padded}" + "".join(extra_defines)
    return cached(ctx, key,
                  lambda: build_compute_shader(ctx, exact_shader_source(padded, extra_defines)))


def exact_light_pass(
    ctx: moderngl.Context,
    particles: SortedParticles,
    *,
    budget: int = LOOP_BUDGET,
    extra_defines: tuple[str, ...] = (),
    exponents: tuple[float, ...] | None = None,
    colour_mask: tuple[float, ...] | None = None,
    final: list | None = None,
) -> tuple[np.ndarray, int, int]:
    """(I_k in light order, round trips = 1, sequential steps = n).

    `budget`: loop steps allowed per dispatch (smaller only to test the dispatch cuts).
    `extra_defines`: compile with these too (cloudbake/bench/light_pass.py leaves stages out).
    `exponents`: up to 4 opacity exponents, one light pass per channel of one buffer (the
    octaves of --model octaves); I_k is then (n, len(exponents)). `colour_mask`: with
    `exponents`, per channel 1 (the splat colour) or 0 (pure extinction); default all 1.
    `final`: a list to append the (L, L, channels) float32 buffer after the whole pass to (one
    more read-back, counted in the round trips).
    """
    n = len(particles)
    channels = 1 if exponents is None else 4
    if exponents is not None and not 1 <= len(exponents) <= 4:
        raise ValueError(f"1 to 4 channels' exponents, got {len(exponents)}")
    if n == 0:
        return np.zeros((0,) if exponents is None else (0, len(exponents))), 0, 0
    exponent = particles.opacity_exponent != 1.0 and exponents is None
    if exponent:
        extra_defines = (*extra_defines, "OPACITY_EXPONENT")
    if exponents is not None:
        extra_defines = (*extra_defines, "CHANNELS4")
    program = exact_program(ctx, padded_size(particles.size), extra_defines)
    if exponent:
        program["u_opacity_exponent"] = float(particles.opacity_exponent)
    if exponents is not None:
        program["u_exponents"] = tuple(float(e) for e in (*exponents, 1.0, 1.0, 1.0)[:4])
        mask = (1.0,) * len(exponents) if colour_mask is None else colour_mask
        program["u_colour_mask"] = tuple(float(m) for m in (*mask, 1.0, 1.0, 1.0)[:4])
    atlas = initial_atlas(particles.size)
    if channels > 1:
        atlas = np.ascontiguousarray(np.repeat(atlas[..., None], channels, axis=-1))
    boxes = tight_boxes(particles)
    records = particle_records(particles, boxes)
    images = [
        ctx.texture(atlas.shape[:2][::-1], channels, atlas, dtype="f4"),
        ctx.texture((GROUP_SIZE, 1), channels, dtype="f4"),
        ctx.texture((records.shape[1], records.shape[0]), 4, records, dtype="i4"),
    ]
    transmittance = ctx.buffer(reserve=4 * channels * n)
    try:
        for unit, image in enumerate(images):
            image.bind_to_image(unit, read=True, write=unit < len(images) - 1)
        transmittance.bind_to_storage_buffer(1)
        bounds = dispatch_bounds(particles.patches, boxes, budget=budget)
        for first, last in zip(bounds[:-1], bounds[1:], strict=True):
            program["u_first"] = int(first)
            program["u_count"] = int(last - first)
            program.run(1)
            ctx.memory_barrier(moderngl.SHADER_IMAGE_ACCESS_BARRIER_BIT)
        ctx.memory_barrier(moderngl.BUFFER_UPDATE_BARRIER_BIT)
        values = np.frombuffer(transmittance.read(), dtype="f4").astype(np.float64)
        if exponents is not None:
            values = values.reshape(n, channels)[:, :len(exponents)]
        if final is not None:
            ctx.memory_barrier(moderngl.TEXTURE_UPDATE_BARRIER_BIT)
            side = atlas.shape[0]
            raw = np.frombuffer(images[0].read(), dtype="f4").reshape(side, side, channels)
            final.append(raw[:particles.size, :particles.size].copy())
        check_error(ctx, "the exact light pass")
    finally:
        for obj in (*images, transmittance):
            obj.release()
    return values, 1 + (final is not None), n
