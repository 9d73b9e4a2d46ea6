"""The eye pass: what each impostor frame renders (spec/shading.md, "Eye pass").

One instanced draw of camera-facing billboards per call, sorted back to front on the CPU.
"""

from __future__ import annotations

from collections.abc import Sequence

import moderngl
import numpy as np

from cloudbake.gl.context import check_error, load_shader
from cloudbake.scene import Cloud, Light
from cloudbake.shading.colors import display_opacity
from cloudbake.shading.gl_programs import cached
from cloudbake.shading.model import ModelParams
from cloudbake.shading.phase import phase
from cloudbake.views.camera import ortho_view_projection, view_basis

Viewport = tuple[int, int, int, int]


def _program(ctx: moderngl.Context, name: str) -> moderngl.Program:
    return cached(
        ctx,
        name,
        lambda: ctx.program(
            vertex_shader=load_shader(__file__, f"{name}.vert.glsl"),
            fragment_shader=load_shader(__file__, f"{name}.frag.glsl"),
        ),
    )


def _particle_block(cloud: Cloud) -> tuple[bytes, float]:
    """(centre − C, R_k) as float32 vec4s, and R: positions leave float64 relative to C."""
    if len(cloud) == 0:
        return b"", 1.0
    centre, radius = cloud.bounding_sphere()
    block = np.empty((len(cloud), 4), dtype=np.float32)
    block[:, :3] = cloud.positions - centre
    block[:, 3] = cloud.radii
    return block.tobytes(), max(float(radius), np.finfo(np.float32).tiny)


def _draw_state(ctx: moderngl.Context, fbo: moderngl.Framebuffer, viewport: Viewport) -> None:
    fbo.use()
    ctx.viewport = viewport
    ctx.scissor = viewport
    ctx.disable(moderngl.DEPTH_TEST)
    ctx.enable(moderngl.BLEND)
    ctx.blend_func = moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA


def _set_camera(program: moderngl.Program, direction, up, radius: float) -> np.ndarray:
    """Upload the orthographic camera; returns the unit view direction."""
    w = np.asarray(direction, dtype=np.float64)
    w = w / np.linalg.norm(w)
    basis = view_basis(w, up)
    matrix = ortho_view_projection(w, up, np.zeros(3), radius)
    program["u_view_projection"].write(matrix.T.astype("f4").tobytes())  # GLSL is column-major
    program["u_right"].value = tuple(basis[0])
    program["u_up"].value = tuple(basis[1])
    return w


class EyePass:
    """A shaded cloud ready to be drawn from many directions.

    Per call the CPU sorts (one stable argsort), forms C_k for this view (p(θ_l) is one number
    per light: the camera is orthographic) and uploads one (n, 8) float32 instance array.
    """

    def __init__(
        self,
        ctx: moderngl.Context,
        cloud: Cloud,
        lights: Sequence[Light],
        lit: np.ndarray,
        params: ModelParams,
    ) -> None:
        self.ctx = ctx
        self.params = params
        self.count = len(cloud)
        dirs = np.array([lt.direction for lt in lights], dtype=np.float64).reshape(-1, 3)
        self.light_dirs = dirs / np.linalg.norm(dirs, axis=1, keepdims=True)
        block, self.radius = _particle_block(cloud)
        self._relative = cloud.positions - (cloud.bounding_sphere()[0] if self.count else 0.0)
        # Instance rows: centre − C, R_k, ambient·tint (the lit terms are added per view), v0·w_k.
        self._rows = np.empty((self.count, 8), dtype=np.float32)
        self._rows[:, :4] = np.frombuffer(block, dtype=np.float32).reshape(-1, 4)
        self._ambient = params.ambient * cloud.tint
        self._rows[:, 7] = display_opacity(cloud, params)
        self._lit = np.asarray(lit, dtype=np.float64).reshape(len(lights), self.count, 3)
        self.program = _program(ctx, "eye_pass")
        self._instances = ctx.buffer(reserve=max(self._rows.nbytes, 32), dynamic=True)
        self.vao = ctx.vertex_array(
            self.program, [(self._instances, "4f 4f/i", "in_particle", "in_colour")]
        )

    def render(
        self, fbo: moderngl.Framebuffer, viewport: Viewport, direction: np.ndarray, up: np.ndarray
    ) -> None:
        """Composite the cloud seen from `direction` (unit, cloud → viewer) into `viewport`.

        The caller clears the framebuffer (RGBA float) to 0; the result is premultiplied linear
        radiance with alpha = 1 − Π(1 − s).
        """
        if self.count == 0:
            return
        w = _set_camera(self.program, direction, up, self.radius)
        # C_k = ambient·tint + Σ_l L_k,l · p(θ_l), cos θ_l = dot(l_dir, w).
        colour = self._ambient.copy()
        for lit, p in zip(self._lit, phase(self.light_dirs @ w, self.params), strict=True):
            colour += p * lit
        self._rows[:, 4:7] = colour
        # Farthest from the viewer first: ascending dot(c_k − C, w), ties by index.
        order = np.argsort(self._relative @ w, kind="stable")
        self._instances.write(self._rows[order].tobytes())
        _draw_state(self.ctx, fbo, viewport)
        self.vao.render(moderngl.TRIANGLE_STRIP, vertices=4, instances=self.count)
        self.ctx.scissor = None
        check_error(self.ctx, "the eye pass")

    def release(self) -> None:
        """Free the device objects."""
        for obj in (self.vao, self._instances):
            obj.release()


class BareBillboards:
    """The same billboards with a constant colour and no sorting: the bake's fill-rate floor."""

    def __init__(self, ctx: moderngl.Context, cloud: Cloud) -> None:
        self.ctx = ctx
        self.count = len(cloud)
        block, self.radius = _particle_block(cloud)
        self.program = _program(ctx, "bare_billboards")
        self.buffer = ctx.buffer(block or b"\0" * 16)
        self.vao = ctx.vertex_array(self.program, [(self.buffer, "4f/i", "in_particle")])

    def render(
        self, fbo: moderngl.Framebuffer, viewport: Viewport, direction: np.ndarray, up: np.ndarray
    ) -> None:
        if self.count == 0:
            return
        _set_camera(self.program, direction, up, self.radius)
        _draw_state(self.ctx, fbo, viewport)
        self.vao.render(moderngl.TRIANGLE_STRIP, vertices=4, instances=self.count)
        self.ctx.scissor = None
        check_error(self.ctx, "the bare billboards")

    def release(self) -> None:
        for obj in (self.vao, self.buffer):
            obj.release()


def bare_billboards(
    ctx: moderngl.Context,
    cloud: Cloud,
    fbo: moderngl.Framebuffer,
    viewport: Viewport,
    direction: np.ndarray,
    up: np.ndarray,
) -> None:
    """Draw `cloud` once as bare billboards (use BareBillboards to time many frames)."""
    bare = BareBillboards(ctx, cloud)
    try:
        bare.render(fbo, viewport, direction, up)
    finally:
        bare.release()
