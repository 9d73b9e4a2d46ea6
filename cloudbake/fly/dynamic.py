"""`--mode dynamic`: SkyWorks's dynamic impostors. Each frame the schedule (schedule.py)
says which clouds are re-rendered into their pool textures (SkyWorks Update); each visible
cloud is then drawn as its texture on a quad through its centre facing the capture eye, or
over the whole screen for a screen impostor, its back half, contained objects and front
half for a split one (README, "Flying through the clouds").
"""

from __future__ import annotations

import moderngl
import numpy as np

from cloudbake.fly.impostor import Capture
from cloudbake.fly.layer import CloudLayer
from cloudbake.fly.modes import FrameStats, ModeFrame
from cloudbake.fly.pool import TexturePool
from cloudbake.fly.quads import QuadDrawer, capture_basis, fitted_fov_deg, quad_corners
from cloudbake.fly.schedule import CloudBounds, CloudStep, Schedule
from cloudbake.fly.view import FlyView
from cloudbake.gl.target import FloatTarget
from cloudbake.views.camera import Camera

HALVES = ("back", "front")
#: Impostor texels: 8-bit premultiplied RGBA, sampled GL_LINEAR and clamped to the edge, as
#: SkyWorks's dynamic textures (SkyDynamicTextureManager::CreateDynamicTexture: GL_RGBA8, no
#: mipmaps). `mipmaps=True` rebuilds levels after each capture: measured slower and farther
#: from direct (README, "cloudbake bench --flight").
IMPOSTOR_DTYPE = "f1"
BYTES_PER_TEXEL = {"f1": 4, "f2": 8, "f4": 16}


class DynamicMode:
    """The schedule, the texture pool and each cloud's impostor textures (per half)."""

    def __init__(self, layer: CloudLayer, tolerance_deg: float, *,
                 impostor_dtype: str = IMPOSTOR_DTYPE, mipmaps: bool = False):
        self.layer, self.ctx = layer, layer.ctx
        self.schedule = Schedule(layer.bounds, tolerance_deg)
        self.impostor_dtype, self.mipmaps = impostor_dtype, mipmaps
        self.pool: TexturePool[FloatTarget] = TexturePool(self._new_texture, FloatTarget.release)
        self.textures: list[dict[str, FloatTarget]] = [{} for _ in layer.bounds]
        self.capture_up: dict[int, np.ndarray] = {}  #: the capture camera's up, per cloud
        self.quads = QuadDrawer(self.ctx)
        self._steps: dict[int, CloudStep] = {}

    @property
    def texture_bytes_per_texel(self) -> float:
        """Bytes a pool texel holds, its mipmap levels (a third more) included."""
        return BYTES_PER_TEXEL[self.impostor_dtype] * (4.0 / 3.0 if self.mipmaps else 1.0)

    def update(self, view: FlyView) -> ModeFrame:
        layer = self.layer
        steps = self.schedule.step(view, layer.positions[layer.shown])
        texels = 0
        for step in steps:
            if step.released:
                self._give_back(step.index)
            if step.visible and step.reason is not None:
                texels += self._capture(view, step)
        self._steps = {s.index: s for s in steps if s.visible}
        visible = list(self._steps.values())
        return ModeFrame(list(self._steps), FrameStats(
            sum(s.reason is not None for s in visible), sum(s.capture.screen for s in visible),
            sum(s.split_point is not None for s in visible), len(steps) - len(visible), texels))

    def draw(self, view: FlyView, index: int) -> None:
        """The cloud's halves as last captured, its contained objects between them."""
        step, layer = self._steps[index], self.layer
        b, images = layer.bounds[index], self.textures[index]
        held = layer.contained(index) if step.split_point is not None else []
        for half, objects in zip(HALVES, (held, []), strict=True):
            if half not in images:
                pass
            elif step.capture.screen:
                self.quads.draw_screen(layer.fbo, [images[half].texture])
            else:
                distance = float(np.linalg.norm(b.centre - step.capture.eye))
                basis = capture_basis(step.capture.eye, b.centre, self.capture_up[index])
                corners = quad_corners(b.centre - view.eye, basis, distance, b.radius)
                self.quads.draw(layer.fbo, [images[half].texture], corners, view.to_eye)
            layer.draw_objects(view, objects)

    def _new_texture(self, size: int) -> FloatTarget:
        made = FloatTarget(self.ctx, size, dtype=self.impostor_dtype)
        made.texture.repeat_x = made.texture.repeat_y = False
        if self.mipmaps:  # allocates the levels; each capture rebuilds them
            made.texture.build_mipmaps()
            made.texture.filter = moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR
        return made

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
        layer, capture, size = self.layer, step.capture, step.capture.size
        b = layer.bounds[step.index]
        self.capture_up[step.index] = view.basis()[1]
        if step.split_point is None:
            self._give_back(step.index, ("front",))
            parts = [("back", layer.passes[step.index])]
        else:
            parts = list(zip(HALVES, layer.split(step.index, step.split_point, view),
                             strict=True))
        for half, eye_pass in parts:
            texture = self._texture(step.index, half, size)
            texture.clear()
            if eye_pass is not None:
                eye_pass.draw(_capture_camera(view, capture, b, eye_pass.centre),
                              [(texture, (0, 0, size, size))])
                if eye_pass is not layer.passes[step.index]:
                    eye_pass.release()
            if self.mipmaps:  # after every capture, a cleared half's too (stale levels)
                texture.texture.build_mipmaps()
        return size * size * len(parts)

    def release(self) -> None:
        for index in range(len(self.textures)):
            self._give_back(index)
        self.pool.release()
        self.quads.release()


def _capture_camera(view: FlyView, capture: Capture, b: CloudBounds,
                    origin: np.ndarray) -> Camera:
    if capture.screen:  # the current camera, far plane near + 3R (README)
        return view.camera(origin=origin, far=view.near + 3.0 * b.radius)
    distance = float(np.linalg.norm(b.centre - capture.eye))
    return Camera.perspective(capture.eye - origin, b.centre - origin, view.basis()[1],
                              fitted_fov_deg(distance, b.radius), 1.0,
                              max(distance - b.radius, 1e-3 * b.radius), distance + b.radius)
