"""`--mode atlas`: each cloud drawn from its baked atlas with the runtime's 3-frame blend, as
a game engine draws it (atlas/runtime.py is the numpy version of the same lookup)."""

from __future__ import annotations

import json
from pathlib import Path

import moderngl
import numpy as np

from cloudbake.atlas.depth import check_depth_file
from cloudbake.atlas.images import read_image
from cloudbake.atlas.parallax import with_parallax_glsl
from cloudbake.atlas.runtime import frame_bases, frame_rects, layout_from_manifest
from cloudbake.errors import CloudbakeError
from cloudbake.fly.quads import QuadDrawer, square_corners
from cloudbake.gl.shaders import load_shader
from cloudbake.scene import Cloud
from cloudbake.views.camera import frame_up, view_basis


def check_baked(bake_dir: str | Path, clouds: list[Cloud]) -> None:
    """Refuse a `--bake` folder that lacks a cloud's atlas.json and atlas.exr (before any work)."""
    for cloud in clouds:
        folder = Path(bake_dir) / cloud.name
        if not ((folder / "atlas.json").is_file() and (folder / "atlas.exr").is_file()):
            raise CloudbakeError("no atlas.json and atlas.exr here (a `cloudbake bake` output "
                                 "folder holds one per cloud)", file=str(folder))


class BakedCloud:
    """One cloud's atlas texture, layout and frame rectangles."""

    def __init__(self, ctx: moderngl.Context, folder: Path):
        manifest = json.loads((folder / "atlas.json").read_text(encoding="utf-8"))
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
        # None: the fixed point (or the plain blend); else volumetric parallax.
        self.spread = _depth_texture(ctx, folder, manifest, "spread") if self.depth else None

    def blend(self, eye: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(3, 4) rects, (3,) weights, the quad's basis and (3, 3, 3) the frames' bases for a
        viewer at `eye`."""
        direction = eye - self.centre
        direction = direction / np.linalg.norm(direction)
        nodes, weights = self.layout.blend_frames(direction[None])
        rects = np.array([self.rects[(int(row), int(col))] for col, row in nodes[0]], float)
        bases = np.array([self.bases[(int(row), int(col))] for col, row in nodes[0]])
        return rects, weights[0], view_basis(direction, frame_up(direction)), bases


def _depth_texture(ctx: moderngl.Context, folder: Path, manifest: dict, kind: str = "depth"
                   ) -> moderngl.Texture | None:
    """depth.exr (`kind` "depth") or spread.exr ("spread") as a one-channel texture where
    the manifest declares that map."""
    if kind not in manifest["cloudbake"].get("maps", {}):
        return None
    check_depth_file(folder / f"{kind}.exr", manifest, kind)
    pixels = read_image(folder / f"{kind}.exr")
    return ctx.texture((pixels.shape[1], pixels.shape[0]), 1,
                       np.ascontiguousarray(pixels[..., 0], dtype="f4").tobytes(), dtype="f4")


def fragment_shader() -> str:
    """atlas.frag.glsl with the page's parallax.glsl after its #version line (one twin)."""
    return with_parallax_glsl(load_shader(__file__, "atlas.frag.glsl"))


class AtlasDrawer:
    """Every cloud's baked atlas, drawn as a camera-facing quad 2R across through its centre."""

    def __init__(self, ctx: moderngl.Context, bake_dir: str | Path, clouds: list[Cloud]):
        check_baked(bake_dir, clouds)
        self.baked = [BakedCloud(ctx, Path(bake_dir) / cloud.name) for cloud in clouds]
        self.quads = QuadDrawer(ctx, samplers=("atlas", "depth_map", "spread_map"),
                                fragment_source=fragment_shader())
        # What the depth sampler holds for a cloud baked without a depth map (never read).
        self._no_depth = ctx.texture((1, 1), 1, np.zeros(1, "f4").tobytes(), dtype="f4")

    def draw(self, fbo: moderngl.Framebuffer, index: int, eye: np.ndarray,
             view_projection: np.ndarray) -> None:
        baked, program = self.baked[index], self.quads.program
        rects, weights, basis, bases = baked.blend(eye)
        program["rects"].write(rects.astype("f4").tobytes())
        program["weights"].write(np.asarray(weights, dtype="f4").tobytes())
        program["atlas_size"].value = tuple(float(s) for s in baked.size)
        program["parallax"].value = baked.depth is not None
        program["volumetric"].value = baked.spread is not None
        if baked.depth is not None:  # rows right, up, direction: GLSL's columns (column-major)
            program["frames"].write(bases.astype("f4").tobytes())
            program["view_basis"].write(basis.astype("f4").tobytes())
            program["depthCode"].value = (1.0, 0.0)
        corners = square_corners(baked.centre - eye, basis, baked.radius)
        self.quads.draw(fbo, [baked.texture, baked.depth or self._no_depth,
                              baked.spread or self._no_depth], corners, view_projection)

    def release(self) -> None:
        for baked in self.baked:
            baked.texture.release()
            for texture in (baked.depth, baked.spread):
                if texture is not None:
                    texture.release()
        self._no_depth.release()
        self.quads.release()
