"""The runtime's frame: every cloud drawn direct (the reference) or through its dynamic
impostor, back to front among the opaque objects, into one float RGBA target (README,
"Flying through the clouds").

Each cloud is drawn by the bake's eye pass. So that the only difference between the two
modes is the impostor, a cloud's particles face the eye → centre axis in both (the capture
camera's image plane); a screen impostor and the direct drawing of the cloud around the eye
face the view's image plane. Every camera here is a perspective one, so each particle takes
its own phase, towards the (capture) eye (shading/eye_phase.py). Clouds and the objects outside
them are drawn in one back-to-front order (the eye pass blends without a depth test); a split
cloud draws its back half, the objects it contains, then its front half.
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl
import numpy as np

from cloudbake.fly.atlas import AtlasDrawer
from cloudbake.fly.impostor import is_screen_impostor
from cloudbake.fly.objects import ObjectDrawer, split_passes
from cloudbake.fly.pool import TexturePool
from cloudbake.fly.quads import QuadDrawer, capture_basis, fitted_fov_deg, quad_corners
from cloudbake.fly.schedule import CloudBounds, CloudStep, Schedule
from cloudbake.fly.view import FlyView
from cloudbake.gl.context import release_framebuffer
from cloudbake.gl.target import FloatTarget
from cloudbake.scene import Cloud, Light
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.usd.objects import SceneObject
from cloudbake.views.camera import Camera

MODES = ("dynamic", "direct", "atlas")
HALVES = ("back", "front")
#: Impostor texels: 8-bit premultiplied RGBA, sampled GL_LINEAR and clamped to the edge, as
#: SkyWorks's dynamic textures (SkyDynamicTextureManager::CreateDynamicTexture: GL_RGBA8, no
#: mipmaps). `mipmaps=True` rebuilds levels after each capture: measured slower and farther
#: from direct (README, "cloudbake bench --flight").
IMPOSTOR_DTYPE = "f1"
BYTES_PER_TEXEL = {"f1": 4, "f2": 8, "f4": 16}


@dataclass(frozen=True)
class FrameStats:
    """One row of flight.csv, less its frame number, time and seconds."""

    updates: int
    screen_impostors: int
    split_impostors: int
    culled: int
    texels_rendered: int


def cloud_bounds(cloud: Cloud) -> CloudBounds:
    centre, radius = cloud.bounding_sphere()
    lo = (cloud.positions - cloud.radii[:, None]).min(axis=0)
    hi = (cloud.positions + cloud.radii[:, None]).max(axis=0)
    return CloudBounds(centre, radius, lo, hi)


def facing_camera(view: FlyView, bounds: CloudBounds, origin: np.ndarray) -> Camera:
    """The current camera in the frame at `origin`, its billboards facing the eye → centre
    axis (the view's image plane when the cloud is a screen impostor)."""
    camera = view.camera(origin=origin)
    distance = float(np.linalg.norm(bounds.centre - view.eye))
    if distance == 0.0 or is_screen_impostor(view, distance, bounds.radius):
        return camera
    basis = capture_basis(view.eye, bounds.centre, view.basis()[1])
    return Camera(camera.view_projection, basis, view.eye - origin)


class FlyRenderer:
    """Eye passes, impostor textures, objects and the frame target of one flight."""

    def __init__(self, ctx: moderngl.Context, clouds: list[Cloud], lights: list[Light],
                 lits: list[np.ndarray], params: ModelParams, width: int, height: int,
                 tolerance_deg: float, objects: list[SceneObject] | None = None,
                 atlas: AtlasDrawer | None = None, *, impostor_dtype: str = IMPOSTOR_DTYPE,
                 mipmaps: bool = False):
        self.ctx = ctx
        self.clouds, self.lits, self.lights, self.params = clouds, lits, lights, params
        self.passes = [EyePass(ctx, c, lights, lit, params)
                       for c, lit in zip(clouds, lits, strict=True)]
        self.bounds = [cloud_bounds(c) for c in clouds]
        self.schedule = Schedule(self.bounds, tolerance_deg)
        self.impostor_dtype, self.mipmaps = impostor_dtype, mipmaps
        self.pool: TexturePool[FloatTarget] = TexturePool(self._new_texture, FloatTarget.release)
        self.textures: list[dict[str, FloatTarget]] = [{} for _ in clouds]
        self.capture_up: dict[int, np.ndarray] = {}  #: the capture camera's up, per cloud
        self.target = FloatTarget(ctx, width, height)
        self.objects = list(objects or [])
        # A depth buffer only for objects: clearing one costs more than the colour (llvmpipe).
        self._depth = ctx.depth_renderbuffer((width, height)) if self.objects else None
        self.fbo = (ctx.framebuffer([self.target.texture], self._depth) if self.objects
                    else self.target.fbo)
        self.quads = QuadDrawer(ctx)
        self._place_objects()
        self.object_drawer = ObjectDrawer(ctx, self.objects, lights[0])
        self.atlas = atlas

    def move_objects(self, objects: list[SceneObject]) -> None:
        """This frame's objects: the prims given at construction, in their order, moved,
        reshaped or hidden (usd/objects.py ObjectTrack). A hidden one is neither drawn nor
        splits a cloud."""
        if [o.path for o in objects] != [o.path for o in self.objects]:
            raise ValueError("move_objects takes the objects the renderer was made with")
        self.objects = list(objects)
        self._place_objects()
        self.object_drawer.objects = self.objects

    def _place_objects(self) -> None:
        self._positions = np.array([o.position for o in self.objects]).reshape(-1, 3)
        self._shown = np.array([o.visible for o in self.objects], dtype=bool)

    def render(self, view: FlyView, mode: str) -> FrameStats:
        self.fbo.use()
        self.fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)  # (no depth attached: colour only)
        if mode == "atlas":
            return self._atlas(view)
        return self._direct(view) if mode == "direct" else self._dynamic(view)

    def read(self) -> np.ndarray:
        """The frame, premultiplied RGBA, (height, width, 4) float32, top row first."""
        return self.target.read()

    def _contained(self, index: int) -> list[int]:
        b = self.bounds[index]
        inside = np.all((self._positions >= b.box_lo) & (self._positions <= b.box_hi), axis=1)
        inside &= self._shown
        return [int(k) for k in np.flatnonzero(inside)]

    def _painter_order(self, view: FlyView, clouds: list[int]) -> list[tuple[str, int]]:
        """Clouds and the objects in none of them, farthest first."""
        held = {k for i in clouds for k in self._contained(i)}
        items = [("cloud", i, self.bounds[i].centre) for i in clouds]
        items += [("object", k, self._positions[k]) for k in range(len(self.objects))
                  if k not in held and self._shown[k]]
        items.sort(key=lambda t: (-float(np.linalg.norm(t[2] - view.eye)), t[0], t[1]))
        return [(kind, index) for kind, index, _ in items]

    def _draw_objects(self, view: FlyView, indices: list[int]) -> None:
        self.object_drawer.draw(self.fbo, indices, view.eye, view.to_eye)

    def _direct(self, view: FlyView) -> FrameStats:
        seen = np.flatnonzero(self.schedule.visible(view)).tolist()
        viewport = (0, 0, *self.target.size)
        splits = 0
        for kind, i in self._painter_order(view, seen):
            if kind == "object":
                self._draw_objects(view, [i])
                continue
            b, held = self.bounds[i], self._contained(i)
            if not held:
                self.passes[i].draw(facing_camera(view, b, b.centre), [(self.fbo, viewport)])
                continue
            splits += 1
            halves = self._split(i, view, held)
            for half, objects in zip(halves, (held, []), strict=True):
                if half is not None:
                    half.draw(facing_camera(view, b, half.centre), [(self.fbo, viewport)])
                    half.release()
                self._draw_objects(view, objects)
        return FrameStats(len(seen), 0, splits, len(self.bounds) - len(seen), 0)

    def _atlas(self, view: FlyView) -> FrameStats:
        """Baked impostors: no update, no screen or split impostor (what an engine does)."""
        seen = np.flatnonzero(self.schedule.visible(view)).tolist()
        to_eye = view.to_eye
        for kind, i in self._painter_order(view, seen):
            if kind == "object":
                self._draw_objects(view, [i])
            else:
                self.atlas.draw(self.fbo, i, view.eye, to_eye)
                self._draw_objects(view, self._contained(i))
        return FrameStats(0, 0, 0, len(self.bounds) - len(seen), 0)

    def _split(self, index: int, view: FlyView, held: list[int]):
        distances = np.linalg.norm(self._positions[held] - view.eye, axis=1)
        point = self._positions[held[int(np.argmin(distances))]]
        return split_passes(self.ctx, self.clouds[index], self.lits[index], self.lights,
                            self.params, point, np.asarray(view.forward, dtype=float))

    def _dynamic(self, view: FlyView) -> FrameStats:
        steps = self.schedule.step(view, self._positions[self._shown])
        texels = 0
        for step in steps:
            if step.released:
                self._give_back(step.index)
            if step.visible and step.reason is not None:
                texels += self._capture(view, step)
        to_eye = view.to_eye
        by_index = {s.index: s for s in steps if s.visible}
        for kind, i in self._painter_order(view, list(by_index)):
            if kind == "object":
                self._draw_objects(view, [i])
            else:
                self._composite(view, by_index[i], to_eye)
        visible = list(by_index.values())
        return FrameStats(sum(s.reason is not None for s in visible),
                          sum(s.capture.screen for s in visible),
                          sum(s.split_point is not None for s in visible),
                          len(steps) - len(visible), texels)

    def _new_texture(self, size: int) -> FloatTarget:
        made = FloatTarget(self.ctx, size, dtype=self.impostor_dtype)
        made.texture.repeat_x = made.texture.repeat_y = False
        if self.mipmaps:  # allocates the levels; each capture rebuilds them
            made.texture.build_mipmaps()
            made.texture.filter = moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR
        return made

    @property
    def texture_bytes_per_texel(self) -> float:
        """Bytes a pool texel holds, its mipmap levels (a third more) included."""
        return BYTES_PER_TEXEL[self.impostor_dtype] * (4.0 / 3.0 if self.mipmaps else 1.0)

    def _texture(self, index: int, half: str, size: int) -> FloatTarget:
        held = self.textures[index].get(half)
        if held is not None and held.width != size:
            self.pool.check_in(self.textures[index].pop(half))
            held = None
        if held is None:
            held = self.textures[index][half] = self.pool.check_out(size)
        return held

    def _give_back(self, index: int, halves=HALVES) -> None:
        for half in halves:
            if half in self.textures[index]:
                self.pool.check_in(self.textures[index].pop(half))

    def _capture(self, view: FlyView, step: CloudStep) -> int:
        """Render the impostor of `step` into its pool texture(s) (SkyWorks Update)."""
        capture, b, size = step.capture, self.bounds[step.index], step.capture.size
        self.capture_up[step.index] = view.basis()[1]
        if step.split_point is None:
            self._give_back(step.index, ("front",))
            parts = [("back", self.passes[step.index])]
        else:
            halves = split_passes(self.ctx, self.clouds[step.index], self.lits[step.index],
                                  self.lights, self.params, step.split_point,
                                  np.asarray(view.forward, dtype=float))
            parts = list(zip(HALVES, halves, strict=True))
        for half, eye_pass in parts:
            texture = self._texture(step.index, half, size)
            texture.clear()
            if eye_pass is not None:
                eye_pass.draw(self._capture_camera(view, capture, b, eye_pass.centre),
                              [(texture, (0, 0, size, size))])
                if eye_pass is not self.passes[step.index]:
                    eye_pass.release()
            if self.mipmaps:  # after every capture, a cleared half's too (stale levels)
                texture.texture.build_mipmaps()
        return size * size * len(parts)

    def _capture_camera(self, view: FlyView, capture, b: CloudBounds,
                        origin: np.ndarray) -> Camera:
        if capture.screen:  # the current camera, far plane near + 3R (README)
            return view.camera(origin=origin, far=view.near + 3.0 * b.radius)
        distance = float(np.linalg.norm(b.centre - capture.eye))
        return Camera.perspective(capture.eye - origin, b.centre - origin, view.basis()[1],
                                  fitted_fov_deg(distance, b.radius), 1.0,
                                  max(distance - b.radius, 1e-3 * b.radius),
                                  distance + b.radius)

    def _composite(self, view: FlyView, step: CloudStep, to_eye: np.ndarray) -> None:
        b, images = self.bounds[step.index], self.textures[step.index]
        held = self._contained(step.index) if step.split_point is not None else []
        for half, objects in zip(HALVES, (held, []), strict=True):
            if half not in images:
                pass
            elif step.capture.screen:
                self.quads.draw_screen(self.fbo, images[half].texture)
            else:
                distance = float(np.linalg.norm(b.centre - step.capture.eye))
                basis = capture_basis(step.capture.eye, b.centre, self.capture_up[step.index])
                corners = quad_corners(b.centre - view.eye, basis, distance, b.radius)
                self.quads.draw(self.fbo, images[half].texture, corners, to_eye)
            self._draw_objects(view, objects)

    def release(self) -> None:
        for index in range(len(self.textures)):
            self._give_back(index)
        self.pool.release()
        for eye_pass in self.passes:
            eye_pass.release()
        self.quads.release()
        self.object_drawer.release()
        if self.atlas is not None:
            self.atlas.release()
        if self._depth is not None:
            release_framebuffer(self.ctx, self.fbo, self._depth)
        self.target.release()
