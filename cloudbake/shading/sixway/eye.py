"""The six-way eye pass: the colour eye pass's billboards, sort, camera and kernel, with six
unit lights per frame written through two render targets (positive, negative) at once."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import moderngl
import numpy as np

from cloudbake.gl.shaders import load_shader
from cloudbake.scene import Cloud, default_sun
from cloudbake.shading.colors import display_opacity, lit_colors
from cloudbake.shading.eye_pass import back_to_front
from cloudbake.shading.model import ModelParams
from cloudbake.views.camera import Camera

Viewport = tuple[int, int, int, int]
#: Two triangles per particle over its 4 vertices, as the colour eye pass draws its quads.
_QUAD_INDICES = np.array([0, 1, 2, 2, 1, 3], dtype="u4")


def unit_scatter(cloud: Cloud, params: ModelParams) -> np.ndarray:
    """(n,) L_k / I_k under a unit grey light, untinted: the model's a·τ·γ/(4π) (colors.py)."""
    untinted = replace(cloud, tint=np.ones_like(cloud.tint))
    unit = replace(default_sun(), color=np.ones(3))
    return lit_colors(untinted, [unit], np.ones((1, len(cloud))), params)[0, :, 0]


class SixWayEyePass:
    """Draws frames of one cloud's six-way maps from each frame's I_k of its six lights."""

    def __init__(self, ctx: moderngl.Context, cloud: Cloud, params: ModelParams):
        self.ctx = ctx
        self.n = len(cloud)
        self.centre, self.radius = cloud.bounding_sphere()
        self._relative = cloud.positions - self.centre
        self.program = ctx.program(vertex_shader=load_shader(__file__, "sixway.vert.glsl"),
                                   fragment_shader=load_shader(__file__, "sixway.frag.glsl"))
        self.opacity = display_opacity(cloud, params)
        #: L_k·a / I_k: what a particle's premultiplied colour is per unit of transmittance
        self.scatter = unit_scatter(cloud, params) * self.opacity
        packed = np.concatenate([self._relative, cloud.radii[:, None]], axis=1).astype("f4")
        self._lit = np.zeros((self.n, 2, 4), dtype="f4")
        self._lit[:, :, 3] = self.opacity[:, None]
        self._buffers = [ctx.buffer(packed.tobytes() or bytes(16)),
                         ctx.buffer(reserve=max(32 * self.n, 32)),
                         ctx.buffer(reserve=max(4 * self.n, 4))]
        quads = np.arange(self.n, dtype="u4")[:, None] * 4 + _QUAD_INDICES
        self._indices = ctx.buffer(quads.tobytes() or bytes(4))
        self.vao = ctx.vertex_array(self.program, [], index_buffer=self._indices,
                                    index_element_size=4)

    def _set(self, name: str, value) -> None:
        if name in self.program:  # else optimised away
            self.program[name].write(value)

    def draw(self, camera: Camera, targets: Sequence[tuple[moderngl.Framebuffer, Viewport]],
             transmittance: np.ndarray, phases: np.ndarray) -> None:
        """One frame through `camera` into each (two-attachment framebuffer, viewport).

        transmittance: (6, n) I_k of each light (AXES order); phases: (6,) p(θ) of each light
        for this camera (orthographic: one value per frame).
        """
        lit = (np.asarray(transmittance, dtype=np.float64) * self.scatter
               * np.asarray(phases, dtype=np.float64)[:, None])  # (6, n), premultiplied
        self._lit[:, :, :3] = lit.T.reshape(self.n, 2, 3)
        if self.n:
            self._buffers[1].write(self._lit.tobytes())
            self._buffers[2].write(back_to_front(camera.sort_depth(self._relative))
                                   .astype("u4").tobytes())
        self._set("view_projection", camera.view_projection.T.astype("f4").tobytes())
        self._set("right", camera.right.astype("f4").tobytes())
        self._set("up", camera.up.astype("f4").tobytes())
        for fbo, viewport in targets:
            self._draw_into(fbo, viewport)

    def _draw_into(self, fbo: moderngl.Framebuffer, viewport: Viewport) -> None:
        ctx = self.ctx
        fbo.use()
        fbo.viewport = viewport
        fbo.scissor = viewport
        ctx.enable(moderngl.BLEND)
        ctx.disable(moderngl.DEPTH_TEST)
        ctx.blend_func = moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA
        for binding, buffer in enumerate(self._buffers):
            buffer.bind_to_storage_buffer(binding)
        self.vao.render(moderngl.TRIANGLES, vertices=6 * self.n)
        fbo.scissor = (0, 0, *fbo.size)

    def release(self) -> None:
        self.vao.release()
        for buffer in (*self._buffers, self._indices):
            buffer.release()
        self.program.release()
