"""The eye pass: one impostor frame of the shaded cloud (spec/shading.md, "Eye pass").

Particles are uploaded once (positions relative to the bounding-sphere centre, so a cloud far
from the origin keeps its float32 precision); each frame uploads only its back-to-front order.
"""

from __future__ import annotations

import moderngl
import numpy as np

from cloudbake.errors import CloudbakeError
from cloudbake.gl.context import load_shader
from cloudbake.scene import Cloud, Light
from cloudbake.shading.colors import display_opacity
from cloudbake.shading.model import ModelParams
from cloudbake.views.camera import ortho_view_projection, view_basis

MAX_LIGHTS = 8
_PHASE_KIND = {"rayleigh": 0, "isotropic": 1, "henyey-greenstein": 2}


def _program(ctx: moderngl.Context, fragment: str) -> moderngl.Program:
    return ctx.program(vertex_shader=load_shader(__file__, "eye_pass.vert.glsl"),
                       fragment_shader=load_shader(__file__, fragment))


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
        self.program = _program(ctx, "bare.frag.glsl" if bare else "eye_pass.frag.glsl")
        packed = np.concatenate([relative, cloud.radii[:, None]], axis=1).astype("f4")
        ambient = np.concatenate([params.ambient * cloud.tint,
                                  display_opacity(cloud, params)[:, None]], axis=1)
        n_lights = 0 if bare else len(lights)
        lit4 = np.zeros((max(n_lights, 1), self.n, 4), dtype="f4")
        lit4[:n_lights, :, :3] = lit[:n_lights]
        self._buffers = [ctx.buffer(packed.tobytes()), ctx.buffer(ambient.astype("f4").tobytes()),
                         ctx.buffer(lit4.tobytes()), ctx.buffer(reserve=max(4 * self.n, 4))]
        self.order = self._buffers[3]
        self.sort = not bare
        self.order.write(np.arange(self.n, dtype="u4").tobytes())
        dirs = np.zeros((MAX_LIGHTS, 3), dtype="f4")
        for i, light in enumerate(lights):
            dirs[i] = light.direction
        self._set("n_particles", self.n)
        self._set("n_lights", n_lights)
        self._set("light_dirs", dirs.tobytes())
        self._set("phase_kind", _PHASE_KIND[params.phase])
        self._set("hg_g", float(params.g))
        self.vao = ctx.vertex_array(self.program, [])

    def _set(self, name: str, value) -> None:
        if name not in self.program:
            return  # optimised away (e.g. in the bare variant)
        if isinstance(value, bytes):
            self.program[name].write(value)
        else:
            self.program[name].value = value

    def render(self, fbo: moderngl.Framebuffer, viewport: tuple[int, int, int, int],
               direction: np.ndarray, up: np.ndarray) -> None:
        """Draw the cloud seen from `direction` (cloud → viewer) into `viewport` of `fbo`."""
        basis = view_basis(direction, up)
        if self.sort:
            # Back to front: ascending distance along the direction towards the viewer.
            depth = self._depth_basis @ basis[2]
            self.order.write(np.argsort(depth, kind="stable").astype("u4").tobytes())
        matrix = ortho_view_projection(basis[2], basis[1], np.zeros(3), self.radius)
        self._set("view_projection", matrix.T.astype("f4").tobytes())
        self._set("right", tuple(float(v) for v in basis[0]))
        self._set("up", tuple(float(v) for v in basis[1]))
        self._set("towards_eye", tuple(float(v) for v in basis[2]))
        ctx = self.ctx
        fbo.use()
        fbo.viewport = viewport
        fbo.scissor = viewport
        ctx.enable(moderngl.BLEND)
        ctx.disable(moderngl.DEPTH_TEST)
        ctx.blend_func = moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA
        for binding, buffer in enumerate(self._buffers):
            buffer.bind_to_storage_buffer(binding)
        self.vao.render(moderngl.TRIANGLE_STRIP, vertices=4, instances=self.n)
        fbo.scissor = (0, 0, *fbo.size)

    def release(self) -> None:
        self.vao.release()
        for buffer in self._buffers:
            buffer.release()
        self.program.release()


def bare_billboards(ctx: moderngl.Context, cloud: Cloud, fbo: moderngl.Framebuffer,
                    viewport: tuple[int, int, int, int], direction: np.ndarray,
                    up: np.ndarray) -> None:
    """The same billboards, unsorted, constant colour: the fill-rate floor of a bake."""
    eye = EyePass(ctx, cloud, [], np.zeros((0, len(cloud), 3)), ModelParams(), bare=True)
    try:
        eye.render(fbo, viewport, direction, up)
    finally:
        eye.release()
