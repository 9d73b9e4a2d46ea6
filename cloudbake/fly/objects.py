"""Opaque objects among the clouds, and the particles of a cloud split around one (runtime
spec, "Split impostors": the particles behind the object's depth along the view direction go
into the back image, the rest into the front)."""

from __future__ import annotations

import moderngl
import numpy as np

from cloudbake.fly.quads import camera_vertex_shader
from cloudbake.gl.shaders import build_program, load_shader
from cloudbake.scene import Cloud, Light
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.usd.objects import SceneObject


class ObjectDrawer:
    """Each object's triangles in its own buffer, drawn with the depth test on. `objects` may be
    replaced by the same prims moved or reshaped (FlyRenderer.move_objects): the buffers stay,
    growing only for a frame with more triangles than any before, and an object's normals are
    recomputed when its triangles change."""

    def __init__(self, ctx: moderngl.Context, objects: list[SceneObject], light: Light):
        self.ctx = ctx
        self.objects = objects
        self.program = build_program(ctx, vertex_shader=camera_vertex_shader("normal", "vec3"),
                                   fragment_shader=load_shader(__file__, "object.frag.glsl"))
        self.program["towards_light"].value = tuple(float(v) for v in -light.direction)
        peak = max(float(np.max(light.color)), 1e-9)
        self.program["light_colour"].value = tuple(float(v) for v in light.color / peak)
        self._parts = []
        for obj in objects:
            buffer = ctx.buffer(reserve=max(obj.triangles.size, 9) * 2 * 4)
            vao = ctx.vertex_array(self.program, [(buffer, "3f 3f", "position", "normal")])
            self._parts.append((buffer, vao))
        self._normals: list[tuple[np.ndarray, np.ndarray] | None] = [None] * len(objects)

    def _normals_of(self, index: int, triangles: np.ndarray) -> np.ndarray:
        held = self._normals[index]
        if held is not None and held[0] is triangles:
            return held[1]
        normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
        normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
        normals = np.repeat(normals[:, None], 3, axis=1)
        self._normals[index] = (triangles, normals)
        return normals

    def draw(self, fbo: moderngl.Framebuffer, indices: list[int], eye: np.ndarray,
             view_projection: np.ndarray) -> None:
        """Objects `indices` through `view_projection` (a camera at the origin = `eye`)."""
        indices = [i for i in indices if self.objects[i].visible]
        if not indices:
            return
        fbo.use()
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.ctx.disable(moderngl.BLEND)
        self.program["view_projection"].write(view_projection.T.astype("f4").tobytes())
        for index in indices:
            obj, (buffer, vao) = self.objects[index], self._parts[index]
            relative = obj.triangles - eye  # float32 keeps its precision near the eye
            data = np.concatenate([relative, self._normals_of(index, obj.triangles)],
                                  axis=2).astype("f4").tobytes()
            if len(data) > buffer.size:
                buffer.orphan(len(data))
            buffer.write(data)
            self.program["albedo"].value = tuple(float(v) for v in obj.color)
            vao.render(moderngl.TRIANGLES, vertices=3 * len(obj.triangles))
        self.ctx.disable(moderngl.DEPTH_TEST)

    def release(self) -> None:
        for buffer, vao in self._parts:
            vao.release()
            buffer.release()
        self.program.release()


def split_passes(ctx: moderngl.Context, cloud: Cloud, lit: np.ndarray, lights: list[Light],
                 params: ModelParams, point: np.ndarray,
                 forward: np.ndarray) -> tuple[EyePass | None, EyePass | None]:
    """Eye passes of the particles behind `point` along `forward` and of the rest."""
    behind = (cloud.positions - point) @ forward > 0.0
    return tuple(_subset_pass(ctx, cloud, lit, lights, params, mask)
                 for mask in (behind, ~behind))


def _subset_pass(ctx, cloud: Cloud, lit: np.ndarray, lights, params, mask) -> EyePass | None:
    if not np.any(mask):
        return None
    part = Cloud(cloud.name, cloud.path, cloud.positions[mask], cloud.radii[mask],
                 cloud.opacity[mask], cloud.tint[mask], cloud.albedo[mask], cloud.density[mask])
    return EyePass(ctx, part, lights, np.asarray(lit)[:, mask], params)
