"""The eye pass: one impostor frame of the shaded cloud (Harris & Lastra 2001, the eye pass).

Particles are uploaded once (positions relative to the bounding-sphere centre, so a cloud far
from the origin keeps its float32 precision, colours premultiplied by the splat's peak opacity);
each frame uploads only its back-to-front order and, through an orthographic camera, one phase
value per light. Each particle is one point sprite covering its billboard, where the camera is
orthographic and the sprite within GL's point-size limit; indexed quads otherwise. Through a
perspective camera (`Camera.eye` set: `cloudbake fly`) the quads' EYE_PHASE variant takes each
particle's own phase (shading/eye_phase.py).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import moderngl
import numpy as np

from cloudbake.errors import CloudbakeError
from cloudbake.gl.shaders import build_program, shader_source
from cloudbake.scene import Cloud, Light
from cloudbake.shading.colors import display_opacity
from cloudbake.shading.eye_phase import PHASE_KINDS, phase_kind, row_directions, row_terms
from cloudbake.shading.model import ModelParams
from cloudbake.shading.octaves import octave_count, row_phases
from cloudbake.views.camera import Camera

MAX_LIGHTS = 8
Viewport = tuple[int, int, int, int]
#: Two triangles per particle over its 4 vertices (4k … 4k + 3, the corners of a strip).
_QUAD_INDICES = np.array([0, 1, 2, 2, 1, 3], dtype="u4")
#: Pixels a sprite is made wider than its billboard: llvmpipe snaps a sprite's edges to its
#: 1/256 px grid; the texels this may add lie outside the disk, where the kernel is 0.
POINT_MARGIN_PX = 1.0 / 32.0


def _program(ctx: moderngl.Context, fragment: str, *, instanced: bool = False,
             points: bool = False, extra: dict | None = None) -> moderngl.Program:
    # The bare floor: one instance of a 4-vertex strip per particle.
    defines = {"INSTANCED": 1} if instanced else {"POINTS": 1} if points else {}
    defines = {**defines, **(extra or {})}
    vertex = shader_source(__file__, "eye_pass.vert.glsl", defines)
    return build_program(ctx, vertex_shader=vertex,
                       fragment_shader=shader_source(__file__, fragment, defines))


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

    #: Extra #defines of the eye pass's shaders (SIXWAY: shading/sixway/eye.py's variant).
    defines: dict = {}

    def __init__(self, ctx: moderngl.Context, cloud: Cloud, lights: list[Light],
                 lit: np.ndarray, params: ModelParams, *, bare: bool = False,
                 depth: bool = False):
        octaves = octave_count(params)
        if len(lights) * octaves > MAX_LIGHTS:
            many = f"{len(lights)}" + (f" (× {octaves} octaves)" if octaves > 1 else "")
            raise CloudbakeError(f"at most {MAX_LIGHTS} lights are supported, the stage has "
                                 f"{many}", prim=cloud.path)
        # The phase's checks (a known name, HG g in (-1, 1)) before any GL object is made.
        self._phase_kind = phase_kind(params) if lights and not bare else PHASE_KINDS["isotropic"]
        self.ctx = ctx
        self.n = len(cloud)
        self.centre, self.radius = cloud.bounding_sphere()
        relative = cloud.positions - self.centre  # float64, then float32 for the GPU
        self._depth_basis = relative
        self._largest_radius = float(cloud.radii.max(initial=0.0))
        self._max_point_px = float(ctx.info["GL_POINT_SIZE_RANGE"][1])
        packed = np.concatenate([relative, cloud.radii[:, None]], axis=1).astype("f4")
        opacity = display_opacity(cloud, params)
        # Premultiplied by the peak opacity a = v0·w: the fragment scales all four by the kernel.
        ambient = np.concatenate([params.ambient * cloud.tint * opacity[:, None],
                                  opacity[:, None]], axis=1)
        # One row per light, K per light for --model octaves (`lit`: ShadeResult.eye_lit).
        n_lights = 0 if bare else len(lights) * octaves
        if not bare and np.shape(lit)[0] != n_lights:
            raise ValueError(f"the eye pass of {len(lights)} light(s) × {octaves} octave(s) "
                             f"needs {n_lights} lit rows, got {np.shape(lit)[0]} "
                             "(pass ShadeResult.eye_lit)")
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
        self._row_uniforms = {"row_dir": row_directions(self._light_dirs, params),
                              "row_term": row_terms(params, len(self._light_dirs))}
        self.bare = bare
        if depth:  # a second attachment: the opacity-weighted depth (atlas/depth.py)
            self.defines = {**self.defines, "DEPTH": 1}
        self._indices = None
        self._draws: dict[str, tuple[moderngl.Program, moderngl.VertexArray]] = {}
        if bare:  # the bare floor: an instanced quad per particle
            self.program = _program(ctx, "bare.frag.glsl", instanced=True)
            self._add_draw("bare", self.program, ctx.vertex_array(self.program, []))
        else:
            self.program = _program(ctx, "eye_pass.frag.glsl", points=True,
                                    extra=self.defines)
            self._add_draw("points", self.program, ctx.vertex_array(self.program, []))

    def _add_draw(self, kind: str, program: moderngl.Program, vao: moderngl.VertexArray) -> None:
        self._draws[kind] = (program, vao)
        self._set(program, "n_particles", self.n)
        self._set(program, "n_lights", self._n_lights)

    def _quad_draw(self, kind: str) -> tuple[moderngl.Program, moderngl.VertexArray]:
        """Indexed quads (4 vertices per particle), made the first time a frame needs them;
        kind "perspective": their EYE_PHASE variant (each particle's own phase)."""
        if kind not in self._draws:
            extra = dict(self.defines)
            if kind == "perspective":
                extra.update(EYE_PHASE=self._phase_kind, EYE_PHASE_ROWS=self._n_lights)
            program = _program(self.ctx, "eye_pass.frag.glsl", extra=extra)
            if self._indices is None:
                quads = np.arange(self.n, dtype="u4")[:, None] * 4 + _QUAD_INDICES
                self._indices = (self.ctx.buffer(quads.tobytes()) if self.n
                                 else self.ctx.buffer(reserve=4))
            self._add_draw(kind, program, self.ctx.vertex_array(
                program, [], index_buffer=self._indices, index_element_size=4))
            if kind == "perspective":
                for name, rows in self._row_uniforms.items():
                    if name in program:  # as long as the rows the shader reads (≤ 8)
                        self._set(program, name, rows[: program[name].array_length].tobytes())
        return self._draws[kind]

    def _frame_draw(self, camera: Camera, viewport: Viewport) -> tuple[str, float]:
        """Which draw this camera and viewport take, and the viewport's pixels per world unit
        (for sprites: an orthographic camera with square pixels, every sprite under GL's limit;
        "perspective" quads for a perspective camera).
        """
        if self.bare:
            return "bare", 0.0
        if camera.eye is not None:
            return "perspective", 0.0
        matrix = camera.view_projection
        per_unit_x = float(np.linalg.norm(matrix[0, :3])) * viewport[2] / 2.0
        per_unit_y = float(np.linalg.norm(matrix[1, :3])) * viewport[3] / 2.0
        sprite = 2.0 * self._largest_radius * per_unit_x + POINT_MARGIN_PX
        sprites = (camera.eye is None and math.isclose(per_unit_x, per_unit_y, rel_tol=1e-9)
                   and sprite <= self._max_point_px)
        return ("points" if sprites else "quads"), per_unit_x

    @staticmethod
    def _set(program: moderngl.Program, name: str, value) -> None:
        if name not in program:
            return  # optimised away (e.g. in the bare variant)
        if isinstance(value, bytes):
            program[name].write(value)
        else:
            program[name].value = value

    def render(self, target, viewport: tuple[int, int, int, int], direction: np.ndarray,
               up: np.ndarray) -> None:
        """Draw the cloud seen from `direction` (cloud → viewer) into `viewport` of `target`,
        through the orthographic camera fitted to its bounding sphere (an impostor frame)."""
        self.draw(Camera.fitted(direction, up, np.zeros(3), self.radius), [(target, viewport)])

    def draw(self, camera: Camera, targets: Sequence[tuple[object, Viewport]]) -> None:
        """Draw the cloud through `camera` into each (FloatTarget or framebuffer, viewport).

        The camera is in the cloud's frame: world coordinates minus the bounding-sphere centre
        (`self.centre`). Particles are sorted once, for every target. The phase of each light
        is taken at the camera's axis through an orthographic camera (exact: every particle is
        seen along -back), and at each particle's own direction to `camera.eye` through a
        perspective one (shading/eye_phase.py).
        """
        if self.sort:
            self.order.write(back_to_front(camera.sort_depth(self._depth_basis))
                             .astype("u4").tobytes())
        phases = (self._frame_phases(camera.back).tobytes()
                  if len(self._light_dirs) and camera.eye is None else None)
        for target, viewport in targets:
            kind, pixels_per_unit = self._frame_draw(camera, viewport)
            program, vao = (self._quad_draw(kind) if kind in ("quads", "perspective")
                            else self._draws[kind])
            self._set(program, "view_projection", camera.view_projection.T.astype("f4").tobytes())
            self._set(program, "right", tuple(float(v) for v in camera.right))
            self._set(program, "up", tuple(float(v) for v in camera.up))
            self._set(program, "towards_viewer", tuple(float(v) for v in camera.back))
            self._set(program, "inv_radius", 1.0 / self.radius if self.radius > 0 else 0.0)
            if phases is not None:
                self._set(program, "phases", phases)
            if kind == "perspective":
                self._set(program, "eye", tuple(float(v) for v in camera.eye))
            if kind == "points":
                self._set(program, "viewport_size", (float(viewport[2]), float(viewport[3])))
                self._set(program, "viewport_origin", (float(viewport[0]), float(viewport[1])))
                self._set(program, "pixels_per_unit", pixels_per_unit)
                self._set(program, "point_margin", POINT_MARGIN_PX)
            self._draw_into(getattr(target, "fbo", target), viewport, kind, vao)

    def _draw_into(self, fbo: moderngl.Framebuffer, viewport: Viewport, kind: str,
                   vao: moderngl.VertexArray) -> None:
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
        elif kind in ("quads", "perspective"):
            vao.render(moderngl.TRIANGLES, vertices=6 * self.n)
        else:
            ctx.enable(moderngl.PROGRAM_POINT_SIZE)
            vao.render(moderngl.POINTS, vertices=self.n)
            ctx.disable(moderngl.PROGRAM_POINT_SIZE)
        fbo.scissor = (0, 0, *fbo.size)

    def _frame_phases(self, towards_eye: np.ndarray) -> np.ndarray:
        """p(θ_l), cos θ_l = l_dir · w, per light (Harris & Lastra 2001, the eye pass)."""
        unit = self._light_dirs / np.linalg.norm(self._light_dirs, axis=1, keepdims=True)
        phases = np.zeros(MAX_LIGHTS, dtype="f4")
        rows = row_phases(unit @ towards_eye, self._params)
        phases[: len(rows)] = rows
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
