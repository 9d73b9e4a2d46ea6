"""Drawing impostor textures: a quad through the cloud centre facing the capture eye (or the
viewer, for a baked atlas), or the whole screen (README, "Flying through the clouds").
Blending is premultiplied (ONE, ONE_MINUS_SRC_ALPHA), as SkyWorks's impostor material sets it."""

from __future__ import annotations

import math

import moderngl
import numpy as np

from cloudbake.gl.shaders import build_program, load_shader, shader_source
from cloudbake.views.camera import view_basis

#: Full-screen quad in clip coordinates (x, y, z) and its texture coordinates.
SCREEN_CORNERS = np.array([[-1, -1, 0], [1, -1, 0], [-1, 1, 0], [1, 1, 0]], dtype=np.float64)
UVS = np.array([[0, 0], [1, 0], [0, 1], [1, 1]], dtype=np.float64)


def capture_basis(capture_eye: np.ndarray, centre: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Rows right, up, back of the capture camera (it looks from the eye at the centre)."""
    return view_basis(np.asarray(capture_eye, float) - centre, up)


def fitted_fov_deg(distance: float, radius: float) -> float:
    """Full angle of the cone from the eye tangent to the sphere (frustum fitted tightly)."""
    return math.degrees(2.0 * math.asin(min(radius / distance, 1.0)))


def quad_corners(centre: np.ndarray, basis: np.ndarray, distance: float,
                 radius: float) -> np.ndarray:
    """(4, 3) corners of the plane through the centre that the capture frustum covers:
    half-size d·tan(asin(R/d)) = R·d/√(d² − R²)."""
    half = radius * distance / math.sqrt(max(distance * distance - radius * radius, 1e-300))
    return square_corners(centre, basis, half)


def square_corners(centre: np.ndarray, basis: np.ndarray, half: float) -> np.ndarray:
    """(4, 3) corners, in triangle-strip order, of the square 2·`half` across through
    `centre` in the plane of basis rows 0 (right) and 1 (up)."""
    right, up = basis[0] * half, basis[1] * half
    return np.array([centre - right - up, centre + right - up, centre - right + up,
                     centre + right + up])


def camera_vertex_shader(attribute: str, glsl_type: str) -> str:
    """camera.vert.glsl, passing the vertex attribute `attribute` (a GLSL `glsl_type`) on to the
    fragment shader as v_<attribute>: the one vertex shader of the runtime's drawers."""
    return shader_source(__file__, "camera.vert.glsl", {"PASSED_TYPE": glsl_type,
                                                        "PASSED": attribute,
                                                        "V_PASSED": f"v_{attribute}"})


class QuadDrawer:
    """One program and one small buffer for every quad a fragment shader of this folder
    fills: the dynamic impostors (quad.frag.glsl) and the baked atlases (atlas.frag.glsl).
    `samplers` name the shader's textures, bound to units 0, 1, … in that order."""

    def __init__(self, ctx: moderngl.Context, fragment_shader: str = "quad.frag.glsl",
                 samplers: tuple[str, ...] = ("image",), fragment_source: str | None = None):
        """`fragment_shader` names a file of this folder; `fragment_source`, given, is the
        shader's text itself (atlas.frag.glsl with the parallax steps put in)."""
        self.ctx, self.samplers = ctx, samplers
        source = fragment_source or load_shader(__file__, fragment_shader)
        self.program = build_program(ctx, vertex_shader=camera_vertex_shader("uv", "vec2"),
                                   fragment_shader=source)
        self.buffer = ctx.buffer(reserve=4 * 5 * 4)
        self.vao = ctx.vertex_array(self.program, [(self.buffer, "3f 2f", "position", "uv")])

    def draw(self, fbo: moderngl.Framebuffer, textures: list[moderngl.Texture],
             corners: np.ndarray, view_projection: np.ndarray) -> None:
        """Blend `textures` (one per sampler) over `fbo` on the quad `corners` (positions
        relative to the eye); the shader's other uniforms are the caller's to set."""
        self.buffer.write(np.hstack([corners, UVS]).astype("f4").tobytes())
        self.program["view_projection"].write(view_projection.T.astype("f4").tobytes())
        fbo.use()
        self.ctx.disable(moderngl.DEPTH_TEST)
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA
        for unit, (sampler, texture) in enumerate(zip(self.samplers, textures, strict=True)):
            texture.use(unit)  # its own filter and wrap: the pool or the loader sets them
            self.program[sampler].value = unit
        self.vao.render(moderngl.TRIANGLE_STRIP)

    def draw_screen(self, fbo: moderngl.Framebuffer, textures: list[moderngl.Texture]) -> None:
        """Blend `textures` over the whole of `fbo` (a screen impostor)."""
        self.draw(fbo, textures, SCREEN_CORNERS, np.eye(4))

    def release(self) -> None:
        self.vao.release()
        self.buffer.release()
        self.program.release()
