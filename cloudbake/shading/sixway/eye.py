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
from cloudbake.shading.eye_pass import _QUAD_INDICES, Viewport, back_to_front
from cloudbake.shading.model import ModelParams
from cloudbake.views.camera import Camera


def unit_scatter(cloud: Cloud, params: ModelParams) -> np.ndarray:
    """(n,) L_k / I_k under a unit grey light, untinted: the model's a·τ·γ/(4π) (colors.py)."""
    untinted = replace(cloud, tint=np.ones_like(cloud.tint))
    unit = replace(default_sun(), color=np.ones(3))
    return lit_colors(untinted, [unit], np.ones((1, len(cloud))), params)[0, :, 0]


class SixWayEyePass:
    """Draws frames of one cloud's six-way maps; its transmittance rows are set by a route."""

    def __init__(self, ctx: moderngl.Context, cloud: Cloud, params: ModelParams, rows: int):
        self.ctx = ctx
        self.n = len(cloud)
        self.centre, self.radius = cloud.bounding_sphere()
        self._relative = cloud.positions - self.centre
        self.program = ctx.program(vertex_shader=load_shader(__file__, "sixway.vert.glsl"),
                                   fragment_shader=load_shader(__file__, "sixway.frag.glsl"))
        packed = np.concatenate([self._relative, cloud.radii[:, None]], axis=1).astype("f4")
        opacity = display_opacity(cloud, params)
        scatter = np.zeros((self.n, 4))
        scatter[:, 0] = unit_scatter(cloud, params) * opacity
        scatter[:, 1] = opacity
        size = max(4 * self.n, 4)
        self._buffers = [ctx.buffer(packed.tobytes() or bytes(4)),
                         ctx.buffer(scatter.astype("f4").tobytes() or bytes(16)),
                         ctx.buffer(reserve=size * max(rows, 1)), ctx.buffer(reserve=size)]
        self.rows = rows
        quads = np.arange(self.n, dtype="u4")[:, None] * 4 + _QUAD_INDICES
        self._indices = ctx.buffer(quads.tobytes() or bytes(4))
        self.vao = ctx.vertex_array(self.program, [], index_buffer=self._indices,
                                    index_element_size=4)
        self._set("n_particles", self.n)

    def _set(self, name: str, value) -> None:
        if name not in self.program:
            return  # optimised away
        if isinstance(value, bytes):
            self.program[name].write(value)
        else:
            self.program[name].value = value

    def set_transmittance(self, values: np.ndarray) -> None:
        """(rows, n) I_k of each precomputed light direction (row-major upload)."""
        values = np.asarray(values, dtype="f4").reshape(self.rows, self.n)
        if self.n:
            self._buffers[2].write(values.tobytes())

    def draw(self, camera: Camera, targets: Sequence[tuple[moderngl.Framebuffer, Viewport]],
             rows: np.ndarray, weights: np.ndarray, phases: np.ndarray) -> None:
        """One frame through `camera` into each (two-attachment framebuffer, viewport).

        rows, weights: (6, 3) the transmittance rows of each light (AXES order) and their
        weights; phases: (6,) p(θ) of each light for this camera.
        """
        self._buffers[3].write(back_to_front(camera.sort_depth(self._relative))
                               .astype("u4").tobytes() or bytes(4))
        self._set("view_projection", camera.view_projection.T.astype("f4").tobytes())
        self._set("right", tuple(float(v) for v in camera.right))
        self._set("up", tuple(float(v) for v in camera.up))
        self._set("rows", np.asarray(rows, dtype="i4").reshape(6, 3).tobytes())
        self._set("weights", np.asarray(weights, dtype="f4").reshape(6, 3).tobytes())
        self._set("phases", np.asarray(phases, dtype="f4").reshape(6).tobytes())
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
