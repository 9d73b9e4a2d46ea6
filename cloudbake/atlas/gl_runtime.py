"""The runtime's blend on the GL: atlas/runtime.reconstruct's three-frame blend of a view,
plain, with parallax and (with a spread map) volumetric, computed by a compute shader from the
page's own parallax.glsl (what an engine copies), for the measure every bake with a depth
map makes of itself (cloudbake/reconstruction.py).

The numpy runtime stays the reference: the two agree to float32's rounding
(tests/test_reconstruction.py). On llvmpipe (2 cores) the 12 views of a 16 × 16 atlas take
0.06 s, 0.19 s with the spread map's march, on a lattice of a quarter of the pixels (numpy:
0.25 s and 1.1 s); on a GPU, next to nothing.
"""

from __future__ import annotations

import moderngl
import numpy as np

from cloudbake.atlas.parallax import with_parallax_glsl
from cloudbake.atlas.runtime import frame_bases, frame_image, frame_rects, layout_from_manifest
from cloudbake.gl.context import check_error
from cloudbake.gl.shaders import build_compute_shader, load_shader
from cloudbake.views.camera import frame_up, view_basis

_GROUP = 8  #: gl_runtime.glsl's local size


def _program(ctx: moderngl.Context) -> moderngl.ComputeShader:
    """gl_runtime.glsl with parallax.glsl after its #version line, built once per context."""
    extra = ctx.extra if isinstance(ctx.extra, dict) else {}
    program = extra.get("cloudbake_gl_runtime")
    if program is None:
        program = build_compute_shader(ctx, with_parallax_glsl(
            load_shader(__file__, "gl_runtime.glsl")))
        program["depthCode"].value = (1.0, 0.0)  # radii as stored (depth.exr's values)
        ctx.extra = {**extra, "cloudbake_gl_runtime": program}
    return program


def blended_views(ctx: moderngl.Context, atlas: np.ndarray, manifest: dict,
                  directions: np.ndarray, depth: np.ndarray, spread: np.ndarray | None = None,
                  every: int = 1) -> dict[str, np.ndarray]:
    """{"plain", "parallax"[, "volumetric"]} → (views, size, size, 4) float32: what
    reconstruct(atlas, manifest, d), reconstruct(…, depth=depth) and reconstruct(…,
    depth=depth, spread=spread) give for each unit direction d (cloud → viewer), at the frames'
    content size. `atlas`: (H, W, 4) as stored; `depth`, `spread`: (H, W) radii, tiled alike.
    One cloud's manifest (not a packed one)."""
    layout = layout_from_manifest(manifest)
    rects, bases = frame_rects(manifest), frame_bases(manifest)
    w, h = next(iter(rects.values()))[2:]
    if w != h:
        raise ValueError(f"the frames' content is {w}×{h}: the runtime's views are square")
    modes = ["plain", "parallax"] + (["volumetric"] if spread is not None else [])
    program = _program(ctx)
    colours = ctx.texture((3 * w, h), 4, dtype="f4")
    maps = [ctx.texture((3 * w, h), 1, dtype="f4") for _ in range(2)]
    n = -(-w // every)
    result = ctx.texture((len(modes) * n, n), 4, dtype="f4")
    views = np.empty((len(modes), len(directions), n, n, 4), dtype=np.float32)
    try:
        for texture in (colours, *maps):
            texture.filter = moderngl.NEAREST, moderngl.NEAREST  # texelFetch only
        colours.use(0)
        maps[0].use(1)
        maps[1].use(2)
        result.bind_to_image(0, read=False, write=True)
        program["colours"].value, program["depth_map"].value = 0, 1
        program["spread_map"].value, program["size"].value = 2, w
        program["every"].value = every
        program["volumetric"].value = spread is not None
        program["rects"].write(np.array([(k * w, 0, w, h) for k in range(3)], "f4").tobytes())
        nodes, weights = layout.blend_frames(np.asarray(directions, dtype=np.float64))
        for v, direction in enumerate(np.asarray(directions, dtype=np.float64)):
            cells = [(int(row), int(col)) for col, row in nodes[v]]
            # Row 0 (the top) first: texel row 0 is the content's top row, as the rects count.
            colours.write(_side_by_side(atlas, rects, cells, np.float32))
            maps[0].write(_side_by_side(depth, rects, cells, np.float32))
            if spread is not None:
                maps[1].write(_side_by_side(spread, rects, cells, np.float32))
            program["weights"].write(np.asarray(weights[v], dtype="f4").tobytes())
            # Rows right, up, direction: GLSL's columns (column-major), as fly/atlas.py writes.
            program["frames"].write(np.array([bases[c] for c in cells], "f4").tobytes())
            program["view_basis"].write(
                view_basis(direction, frame_up(direction)).astype("f4").tobytes())
            program.run(-(-n // _GROUP), -(-n // _GROUP))
            ctx.memory_barrier(moderngl.TEXTURE_UPDATE_BARRIER_BIT)  # imageStore → read()
            image = np.frombuffer(result.read(), dtype=np.float32).reshape(n, len(modes), n, 4)
            views[:, v] = image.swapaxes(0, 1)
        check_error(ctx, "blending the views of the atlas on the GL")
    finally:
        for texture in (colours, *maps, result):
            texture.release()
    return dict(zip(modes, views, strict=True))


def _side_by_side(image: np.ndarray, rects: dict, cells: list[tuple[int, int]],
                  dtype) -> bytes:
    """The content of the frames `cells` of `image` ((H, W) or (H, W, C)), left to right."""
    return np.ascontiguousarray(np.concatenate(
        [frame_image(image, rects[c]) for c in cells], axis=1), dtype=dtype).tobytes()

