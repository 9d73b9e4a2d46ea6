"""The eye pass: one impostor frame of the shaded cloud (spec/shading.md, "Eye pass").

Particles are uploaded once (positions relative to the bounding-sphere centre, so a cloud far
from the origin keeps its float32 precision, colours premultiplied by the splat's peak opacity);
each frame uploads only its back-to-front order and one phase value per light. Each particle is
one point sprite covering its billboard (a quad where a sprite would pass GL's point-size limit).
"""

from __future__ import annotations

import moderngl
import numpy as np

from cloudbake.errors import CloudbakeError
from cloudbake.gl.context import load_shader
from cloudbake.scene import Cloud, Light
from cloudbake.shading.colors import display_opacity
from cloudbake.shading.model import ModelParams
from cloudbake.shading.phase import phase
from cloudbake.views.camera import ortho_view_projection, view_basis

MAX_LIGHTS = 8
#: Two triangles per particle over its 4 vertices (4k … 4k + 3, the corners of a strip).
_QUAD_INDICES = np.array([0, 1, 2, 2, 1, 3], dtype="u4")
#: Pixels a sprite is made wider than its billboard: llvmpipe snaps a sprite's edges to its
#: 1/256 px grid; the texels this may add lie outside the disk, where the kernel is 0.
POINT_MARGIN_PX = 1.0 / 32.0


def _define(source: str, name: str) -> str:
    version, rest = source.split("\n", 1)
    return f"{version}\n#define {name} 1\n{rest}"


def _program(ctx: moderngl.Context, fragment: str, *, instanced: bool = False,
             points: bool = False) -> moderngl.Program:
    vertex = load_shader(__file__, "eye_pass.vert.glsl")
    fragment_source = load_shader(__file__, fragment)
    if instanced:  # the bare floor: one instance of a 4-vertex strip per particle
        vertex = _define(vertex, "INSTANCED")
    if points:
        vertex, fragment_source = _define(vertex, "POINTS"), _define(fragment_source, "POINTS")
    return ctx.program(vertex_shader=vertex, fragment_shader=fragment_source)


def back_to_front(depth: np.ndarray) -> np.ndarray:
    """Indices by ascending depth (towards the viewer), equal depths in index order.

    Introsort is ~4× faster than the stable sort; it only differs where depths tie, and there
    the stable sort decides (so the order, and the image, are those of a stable sort).
    """
    order = np.argsort(depth)
    ranked = depth[order]
    if np.any(ranked[1:] == ranked[:-1]):
        order = np.argsort(depth, kind="stable")
    return order


class EyePass:
    """Renders frames of one shaded cloud into viewports of a float RGBA framebuffer."""

    def __init__(self, ctx: moderngl.Context, cloud: Cloud, lights: list[Light],
                 lit: np.ndarray, params: ModelParams, *, bare: bool = False):
        if len(lights) > MAX_LIGHTS:
            raise CloudbakeError(f"at most {MAX_LIGHTS} lights are supported, the stage has "
                                 f"{len(lights)}", prim=cloud.path)
        self.ctx = ctx
        self.n = len(cloud)
        centre, self.radius = cloud.bounding_sphere()
        relative = cloud.positions - centre  # float64, then float32 for the GPU
        self._depth_basis = relative
        self._largest_radius = float(cloud.radii.max(initial=0.0))
        self._max_point_px = float(ctx.info["GL_POINT_SIZE_RANGE"][1])
        packed = np.concatenate([relative, cloud.radii[:, None]], axis=1).astype("f4")
        opacity = display_opacity(cloud, params)
        # Premultiplied by the peak opacity a = v0·w: the fragment scales all four by the kernel.
        ambient = np.concatenate([params.ambient * cloud.tint * opacity[:, None],
                                  opacity[:, None]], axis=1)
        n_lights = 0 if bare else len(lights)
        lit4 = np.zeros((max(n_lights, 1), self.n, 4), dtype="f4")
        lit4[:n_lights, :, :3] = np.asarray(lit[:n_lights]) * opacity[None, :, None]
        self._buffers = [ctx.buffer(packed.tobytes()), ctx.buffer(ambient.astype("f4").tobytes()),
                         ctx.buffer(lit4.tobytes()), ctx.buffer(reserve=max(4 * self.n, 4))]
        self.order = self._buffers[3]
        self.sort = not bare
        self.order.write(np.arange(self.n, dtype="u4").tobytes())
        self._light_dirs = np.array([light.direction for light in lights[:n_lights]],
                                    dtype=np.float64).reshape(-1, 3)
        self._params = params
        self._n_lights = n_lights
        self.bare = bare
        self._indices = None
        self._draws: dict[str, tuple[moderngl.Program, moderngl.VertexArray]] = {}
        if bare:  # the bare floor: an instanced quad per particle, as before
            self.program = _program(ctx, "bare.frag.glsl", instanced=True)
            self._add_draw("bare", self.program, ctx.vertex_array(self.program, []))
        else:
            self.program = _program(ctx, "eye_pass.frag.glsl", points=True)
            self._add_draw("points", self.program, ctx.vertex_array(self.program, []))

    def _add_draw(self, kind: str, program: moderngl.Program, vao: moderngl.VertexArray) -> None:
        self._draws[kind] = (program, vao)
        self.vao = vao
        self._set(program, "n_particles", self.n)
        self._set(program, "n_lights", self._n_lights)

    def _quad_draw(self) -> tuple[moderngl.Program, moderngl.VertexArray]:
        """Indexed quads (4 vertices per particle), made the first time a frame needs them."""
        if "quads" not in self._draws:
            program = _program(self.ctx, "eye_pass.frag.glsl")
            quads = np.arange(self.n, dtype="u4")[:, None] * 4 + _QUAD_INDICES
            self._indices = (self.ctx.buffer(quads.tobytes()) if self.n
                             else self.ctx.buffer(reserve=4))
            self._add_draw("quads", program, self.ctx.vertex_array(
                program, [], index_buffer=self._indices, index_element_size=4))
        return self._draws["quads"]

    def _frame_draw(self, viewport: tuple[int, int, int, int]) -> tuple[str, float]:
        """Which draw this viewport takes, and its viewport pixels per world unit."""
        pixels_per_unit = viewport[2] / (2.0 * self.radius) if self.radius > 0 else 0.0
        if self.bare:
            return "bare", pixels_per_unit
        sprite = 2.0 * self._largest_radius * pixels_per_unit + POINT_MARGIN_PX
        square = viewport[2] == viewport[3]
        return ("points" if square and sprite <= self._max_point_px else "quads"), pixels_per_unit

    @staticmethod
    def _set(program: moderngl.Program, name: str, value) -> None:
        if name not in program:
            return  # optimised away (e.g. in the bare variant)
        if isinstance(value, bytes):
            program[name].write(value)
        else:
            program[name].value = value

    def render(self, fbo: moderngl.Framebuffer, viewport: tuple[int, int, int, int],
               direction: np.ndarray, up: np.ndarray) -> None:
        """Draw the cloud seen from `direction` (cloud → viewer) into `viewport` of `fbo`."""
        basis = view_basis(direction, up)
        if self.sort:
            # Back to front: ascending distance along the direction towards the viewer.
            depth = self._depth_basis @ basis[2]
            self.order.write(back_to_front(depth).astype("u4").tobytes())
        kind, pixels_per_unit = self._frame_draw(viewport)
        program, vao = self._quad_draw() if kind == "quads" else self._draws[kind]
        matrix = ortho_view_projection(basis[2], basis[1], np.zeros(3), self.radius)
        self._set(program, "view_projection", matrix.T.astype("f4").tobytes())
        self._set(program, "right", tuple(float(v) for v in basis[0]))
        self._set(program, "up", tuple(float(v) for v in basis[1]))
        if len(self._light_dirs):
            self._set(program, "phases", self._frame_phases(basis[2]).tobytes())
        if kind == "points":
            self._set(program, "viewport_size", (float(viewport[2]), float(viewport[3])))
            self._set(program, "viewport_origin", (float(viewport[0]), float(viewport[1])))
            self._set(program, "pixels_per_unit", pixels_per_unit)
            self._set(program, "point_margin", POINT_MARGIN_PX)
        ctx = self.ctx
        fbo.use()
        fbo.viewport = viewport
        fbo.scissor = viewport
        ctx.enable(moderngl.BLEND)
        ctx.disable(moderngl.DEPTH_TEST)
        ctx.blend_func = moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA
        for binding, buffer in enumerate(self._buffers):
            buffer.bind_to_storage_buffer(binding)
        if kind == "bare":
            vao.render(moderngl.TRIANGLE_STRIP, vertices=4, instances=self.n)
        elif kind == "quads":
            vao.render(moderngl.TRIANGLES, vertices=6 * self.n)
        else:
            ctx.enable(moderngl.PROGRAM_POINT_SIZE)
            vao.render(moderngl.POINTS, vertices=self.n)
            ctx.disable(moderngl.PROGRAM_POINT_SIZE)
        fbo.scissor = (0, 0, *fbo.size)

    def _frame_phases(self, towards_eye: np.ndarray) -> np.ndarray:
        """p(θ_l), cos θ_l = l_dir · w, per light (spec/shading.md, "Eye pass")."""
        unit = self._light_dirs / np.linalg.norm(self._light_dirs, axis=1, keepdims=True)
        phases = np.zeros(MAX_LIGHTS, dtype="f4")
        phases[: len(unit)] = phase(unit @ towards_eye, self._params)
        return phases

    def release(self) -> None:
        for program, vao in self._draws.values():
            vao.release()
            program.release()
        for buffer in self._buffers:
            buffer.release()
        if self._indices is not None:
            self._indices.release()


def bare_billboards(ctx: moderngl.Context, cloud: Cloud, fbo: moderngl.Framebuffer,
                    viewport: tuple[int, int, int, int], direction: np.ndarray,
                    up: np.ndarray) -> None:
    """The same billboards, unsorted, constant colour: the fill-rate floor of a bake."""
    eye = EyePass(ctx, cloud, [], np.zeros((0, len(cloud), 3)), ModelParams(), bare=True)
    try:
        eye.render(fbo, viewport, direction, up)
    finally:
        eye.release()
