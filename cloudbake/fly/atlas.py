"""`--mode atlas`: each cloud drawn from its baked atlas with the runtime's 3-frame blend, as
a game engine draws it (atlas/runtime.py is the numpy version of the same lookup)."""

from __future__ import annotations

import json
from pathlib import Path

import moderngl
import numpy as np

from cloudbake.atlas.depth import check_depth_file
from cloudbake.atlas.images import read_image
from cloudbake.atlas.runtime import frame_bases, frame_rects, layout_from_manifest
from cloudbake.errors import CloudbakeError
from cloudbake.fly.quads import UVS, camera_vertex_shader
from cloudbake.gl.shaders import build_program, load_shader
from cloudbake.scene import Cloud
from cloudbake.views.camera import frame_up, view_basis

#: The parallax steps' GLSL, shared with the page (cloudbake/view/static/parallax.glsl).
PARALLAX_GLSL = Path(__file__).resolve().parent.parent / "view" / "static" / "parallax.glsl"


class BakedCloud:
    """One cloud's atlas texture, layout and frame rectangles."""

    def __init__(self, ctx: moderngl.Context, folder: Path):
        manifest_path = folder / "atlas.json"
        if not (manifest_path.is_file() and (folder / "atlas.exr").is_file()):
            raise CloudbakeError("no atlas.json and atlas.exr here (a `cloudbake bake` output "
                                 "folder holds one per cloud)", file=str(folder))
        manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
        self.layout = layout_from_manifest(manifest)
        self.rects = frame_rects(manifest)
        bounds = manifest["cloudbake"]["bounds"]
        self.centre, self.radius = np.array(bounds["centre"]), float(bounds["radius"])
        pixels = read_image(folder / "atlas.exr")  # linear, premultiplied
        self.size = (pixels.shape[1], pixels.shape[0])
        # Row 0 (the top) first: texture t = 0 is the atlas's top row, as the rects count.
        self.texture = ctx.texture(self.size, 4, pixels.astype("f2").tobytes(), dtype="f2")
        # The bake's gutters keep `mip_levels` levels free of neighbours' texels (atlas/layout).
        levels = int(manifest["cloudbake"]["tile"]["mip_levels"])
        self.texture.build_mipmaps(0, max(levels - 1, 0))
        self.texture.filter = moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR
        self.bases = frame_bases(manifest)
        self.depth = _depth_texture(ctx, folder, manifest)  # None: the plain blend

    def blend(self, eye: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(3, 4) rects, (3,) weights, the quad's basis and (3, 3, 3) the frames' bases for a
        viewer at `eye`."""
        direction = eye - self.centre
        direction = direction / np.linalg.norm(direction)
        nodes, weights = self.layout.blend_frames(direction[None])
        rects = np.array([self.rects[(int(row), int(col))] for col, row in nodes[0]], float)
        bases = np.array([self.bases[(int(row), int(col))] for col, row in nodes[0]])
        return rects, weights[0], view_basis(direction, frame_up(direction)), bases


def _depth_texture(ctx: moderngl.Context, folder: Path, manifest: dict
                   ) -> moderngl.Texture | None:
    """depth.exr as a one-channel texture where the manifest declares a depth map."""
    if "depth" not in manifest["cloudbake"].get("maps", {}):
        return None
    check_depth_file(folder / "depth.exr", manifest)
    pixels = read_image(folder / "depth.exr")
    return ctx.texture((pixels.shape[1], pixels.shape[0]), 1,
                       np.ascontiguousarray(pixels[..., 0], dtype="f4").tobytes(), dtype="f4")


def _fragment_shader() -> str:
    """atlas.frag.glsl with the page's parallax.glsl after its #version line (one twin)."""
    version, _, rest = load_shader(__file__, "atlas.frag.glsl").partition("\n")
    return "\n".join([version, PARALLAX_GLSL.read_text(encoding="utf-8"), "#line 2", rest])


class AtlasDrawer:
    """Every cloud's baked atlas, drawn as a camera-facing quad 2R across through its centre."""

    def __init__(self, ctx: moderngl.Context, bake_dir: str | Path, clouds: list[Cloud]):
        self.ctx = ctx
        folder = Path(bake_dir)
        self.baked = [BakedCloud(ctx, folder / cloud.name) for cloud in clouds]
        self.program = build_program(ctx, vertex_shader=camera_vertex_shader("uv", "vec2"),
                                   fragment_shader=_fragment_shader())
        self.buffer = ctx.buffer(reserve=4 * 5 * 4)
        self.vao = ctx.vertex_array(self.program, [(self.buffer, "3f 2f", "position", "uv")])

    def draw(self, fbo: moderngl.Framebuffer, index: int, eye: np.ndarray,
             view_projection: np.ndarray) -> None:
        baked = self.baked[index]
        rects, weights, basis, bases = baked.blend(eye)
        right, up = basis[0] * baked.radius, basis[1] * baked.radius
        c = baked.centre - eye
        corners = np.array([c - right - up, c + right - up, c - right + up, c + right + up])
        self.buffer.write(np.hstack([corners, UVS]).astype("f4").tobytes())
        self.program["view_projection"].write(view_projection.T.astype("f4").tobytes())
        self.program["rects"].write(rects.astype("f4").tobytes())
        self.program["weights"].write(np.asarray(weights, dtype="f4").tobytes())
        self.program["atlas_size"].value = tuple(float(s) for s in baked.size)
        self.program["parallax"].value = baked.depth is not None
        if baked.depth is not None:  # rows right, up, direction: GLSL's columns (column-major)
            self.program["frames"].write(bases.astype("f4").tobytes())
            self.program["view_basis"].write(basis.astype("f4").tobytes())
            self.program["depthCode"].value = (1.0, 0.0)
            baked.depth.use(1)
            self.program["depth_map"].value = 1
        fbo.use()
        self.ctx.disable(moderngl.DEPTH_TEST)
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA
        baked.texture.use(0)
        self.program["atlas"].value = 0
        self.vao.render(moderngl.TRIANGLE_STRIP)

    def release(self) -> None:
        for baked in self.baked:
            baked.texture.release()
            if baked.depth is not None:
                baked.depth.release()
        self.vao.release()
        self.buffer.release()
        self.program.release()
