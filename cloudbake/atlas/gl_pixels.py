"""atlas.png's 8-bit texels made by the GL from the float atlas already on it: exposure,
straight-alpha division, push-pull dilation into empty texels and sRGB encoding, then only the
8-bit RGBA read back (a quarter of the float atlas's bytes, and no numpy pass over it).

The values are those of images.png_pixels(exposure.expose(image, factor), alpha) bit for bit
(tests/test_atlas_gl_pixels.py): every step is one float32 operation in numpy's order, marked
`precise` so that the compiler neither fuses nor reorders it; each division is corrected to
IEEE's rounding where the GL's is not known exact (GLSL allows 2.5 ulp; the correction is
tested by pushing every quotient off on purpose; llvmpipe's is exact); and the sRGB code is
counted by numpy's own table (images._srgb8_buckets: an integer compare), not through pow.

Passes: push (level k from level k − 1, until 1 × 1), pull (from the top down, each empty texel
takes its parent's colour), encode (level 0: own straight colour, else level 1's pulled one).
"""

from __future__ import annotations

import moderngl
import numpy as np

from cloudbake.atlas.images import _EMPTY_ALPHA, ALPHA_MODES, _srgb8_buckets
from cloudbake.errors import CloudbakeError
from cloudbake.gl.context import check_error
from cloudbake.gl.shaders import build_compute_shader, load_shader, with_defines

_GROUP = 8  #: the passes' local size (gl_pixels.glsl)
_PASSES = ("push", "pull", "encode", "paeth")
_TABLE_SIDE = 128  #: the sRGB bucket table as a 128 × 128 texture (16257 buckets)


def _programs(ctx: moderngl.Context, division_error: bool = False
              ) -> dict[str, moderngl.ComputeShader]:
    """The passes, built once per context (and per `division_error`)."""
    extra = ctx.extra if isinstance(ctx.extra, dict) else {}
    key = "cloudbake_gl_pixels" + ("_division_error" if division_error else "")
    programs = extra.get(key)
    if programs is None:
        common = load_shader(__file__, "gl_pixels.glsl")
        defines = {"BUCKETS": f"{len(_srgb8_buckets()[0])}u"}
        if division_error:
            defines["DIVISION_ERROR"] = None
        elif _exact_division(ctx):
            defines["EXACT_DIVISION"] = None
        programs = {name: build_compute_shader(ctx, with_defines(
            common + "\n" + load_shader(__file__, f"gl_pixels_{name}.glsl"), defines))
            for name in _PASSES}
        ctx.extra = {**extra, key: programs}
    return programs


def _exact_division(ctx: moderngl.Context) -> bool:
    """Whether the GL's float division is IEEE's: llvmpipe's is (LLVM's fdiv), so the
    correction of gl_pixels.glsl's divide() is left out there (a third of the passes' CPU)."""
    return "llvmpipe" in ctx.info["GL_RENDERER"]


def _bucket_table(ctx: moderngl.Context) -> moderngl.Texture:
    """images._srgb8_buckets as a (base code, step) RG32UI texture, row-major by bucket."""
    base, step = _srgb8_buckets()
    table = np.zeros((_TABLE_SIDE * _TABLE_SIDE, 2), dtype=np.uint32)
    table[: len(base), 0], table[: len(base), 1] = base, step
    texture = ctx.texture((_TABLE_SIDE, _TABLE_SIDE), 2, table.tobytes(), dtype="u4")
    texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
    return texture


def level_sizes(width: int, height: int) -> list[tuple[int, int]]:
    """(width, height) of push-pull levels 1, 2, … down to 1 × 1 (odd sides round up, as
    images._push pads them)."""
    sizes = []
    while (width, height) != (1, 1):
        width, height = (width + 1) // 2, (height + 1) // 2
        sizes.append((width, height))
    return sizes


def _run(program: moderngl.ComputeShader, size: tuple[int, int]) -> None:
    program.run(-(-size[0] // _GROUP), -(-size[1] // _GROUP), 1)


def _set(program: moderngl.ComputeShader, **values) -> None:
    for name, value in values.items():
        if name in program:  # the compiler drops uniforms a pass does not use
            program[name] = value


def gl_png_pixels(ctx: moderngl.Context, source: moderngl.Texture, factor: float = 1.0,
                  alpha: str = "straight", *, bottom_up: bool = True, paeth: bool = False,
                  division_error: bool = False) -> np.ndarray:
    """(height, width, 4) uint8, row 0 on top: png_pixels(expose(atlas, factor), alpha) of the
    float32 RGBA texture `source` (its rows bottom-up, as a GL render, unless not `bottom_up`).
    With `paeth`: what PNG's Paeth filter makes of those bytes instead (each row of a PNG's
    filtered data but its leading filter-type byte; atlas/png_file.py). `division_error`
    (tests only): every GL quotient first pushed up to 2 ulp off, as GLSL allows."""
    if alpha not in ALPHA_MODES:
        raise CloudbakeError(f"unknown alpha mode {alpha!r}; use straight or premultiplied")
    programs = _programs(ctx, division_error)
    width, height = source.size
    common = {"source": 0, "buckets": 1, "flip": bottom_up, "factor": float(np.float32(factor)),
              "empty_alpha": float(np.float32(_EMPTY_ALPHA))}
    source.use(location=0)
    sizes = level_sizes(width, height) if alpha == "straight" else []
    levels = [ctx.texture(size, 4, dtype="f4") for size in sizes]
    codes = ctx.texture((width, height), 4, dtype="u1")
    residuals = ctx.texture((width, height), 4, dtype="u1") if paeth else None
    table = _bucket_table(ctx)
    try:
        _push_pull(ctx, programs, levels, (width, height), common)
        encode = programs["encode"]
        _set(encode, **common, premultiplied=alpha == "premultiplied", has_parent=bool(levels))
        codes.bind_to_image(0, read=False, write=True)
        (levels[0] if levels else codes).bind_to_image(1, read=True, write=False)
        table.use(location=1)
        _run(encode, (width, height))
        ctx.memory_barrier()
        if residuals is not None:
            residuals.bind_to_image(1, read=False, write=True)
            codes.bind_to_image(0, read=True, write=False)
            _run(programs["paeth"], (width, height))
            ctx.memory_barrier()
        pixels = np.empty((height, width, 4), dtype=np.uint8)
        (codes if residuals is None else residuals).read_into(pixels)
        check_error(ctx, "making atlas.png's texels")
    finally:
        for texture in (*levels, codes, table, *([residuals] if paeth else [])):
            texture.release()
    return pixels


def _push_pull(ctx: moderngl.Context, programs: dict, levels: list[moderngl.Texture],
               size: tuple[int, int], common: dict) -> None:
    """Fill `levels` (1, 2, … 1 × 1) with the pulled colour of every level's texels."""
    push, pull = programs["push"], programs["pull"]
    finer_size = size
    for k, level in enumerate(levels):
        _set(push, **common, from_source=k == 0, finer_size=finer_size)
        (levels[k - 1] if k else level).bind_to_image(0, read=True, write=False)
        level.bind_to_image(1, read=False, write=True)
        _run(push, level.size)
        ctx.memory_barrier()
        finer_size = level.size
    for k in range(len(levels) - 2, -1, -1):
        levels[k].bind_to_image(0, read=True, write=True)
        levels[k + 1].bind_to_image(1, read=True, write=False)
        _run(pull, levels[k].size)
        ctx.memory_barrier()
