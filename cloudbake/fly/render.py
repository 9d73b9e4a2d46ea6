"""The runtime's frame: every cloud drawn direct (the reference) or through its dynamic
impostor, back to front, into one float RGBA target (runtime spec, "Drawing").

Each cloud is drawn by the bake's eye pass. So that the only difference between the two
modes is the impostor, a cloud's particles face the eye → centre axis in both (the capture
camera's image plane) and take the phase there; a screen impostor and the direct drawing of
the cloud around the eye face the view's image plane.
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl
import numpy as np

from cloudbake.fly.impostor import Capture, is_screen_impostor
from cloudbake.fly.pool import TexturePool
from cloudbake.fly.quads import QuadDrawer, capture_basis, fitted_fov_deg, quad_corners
from cloudbake.fly.schedule import CloudBounds, CloudStep, Schedule
from cloudbake.fly.view import FlyView, sphere_visible
from cloudbake.gl.target import FloatTarget
from cloudbake.scene import Cloud, Light
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.views.camera import Camera

MODES = ("dynamic", "direct")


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


def facing_camera(view: FlyView, centre: np.ndarray, radius: float) -> Camera:
    """The current camera in the cloud's frame, its billboards facing the eye → centre axis
    (the view's image plane when the cloud is a screen impostor)."""
    camera = view.camera(origin=centre)
    distance = float(np.linalg.norm(centre - view.eye))
    if is_screen_impostor(view, distance, radius) if distance > 0 else True:
        return camera
    basis = capture_basis(view.eye, centre, view.basis()[1])
    return Camera(camera.view_projection, basis, view.eye - centre)


class FlyRenderer:
    """Eye passes, impostor textures and the frame target of one flight."""

    def __init__(self, ctx: moderngl.Context, clouds: list[Cloud], lights: list[Light],
                 lits: list[np.ndarray], params: ModelParams, width: int, height: int,
                 tolerance_deg: float):
        self.ctx = ctx
        self.passes = [EyePass(ctx, c, lights, lit, params)
                       for c, lit in zip(clouds, lits, strict=True)]
        self.bounds = [cloud_bounds(c) for c in clouds]
        self.schedule = Schedule(self.bounds, tolerance_deg)
        self.pool: TexturePool[FloatTarget] = TexturePool(lambda s: FloatTarget(ctx, s),
                                                          FloatTarget.release)
        self.textures: list[FloatTarget | None] = [None] * len(clouds)
        self.capture_up: dict[int, np.ndarray] = {}  #: the capture camera's up, per cloud
        self.target = FloatTarget(ctx, width, height)
        self.quads = QuadDrawer(ctx)

    def render(self, view: FlyView, mode: str) -> FrameStats:
        self.target.clear()
        return self._direct(view) if mode == "direct" else self._dynamic(view)

    def read(self) -> np.ndarray:
        """The frame, premultiplied RGBA, (height, width, 4) float32, top row first."""
        return self.target.read()

    def _direct(self, view: FlyView) -> FrameStats:
        seen = [i for i, b in enumerate(self.bounds) if sphere_visible(view, b.centre, b.radius)]
        seen.sort(key=lambda i: (-float(np.linalg.norm(self.bounds[i].centre - view.eye)), i))
        viewport = (0, 0, *self.target.size)
        for i in seen:
            b = self.bounds[i]
            self.passes[i].draw(facing_camera(view, b.centre, b.radius),
                                [(self.target, viewport)])
        return FrameStats(len(seen), 0, 0, len(self.bounds) - len(seen), 0)

    def _dynamic(self, view: FlyView) -> FrameStats:
        steps = self.schedule.step(view)
        texels = 0
        for step in steps:
            if step.released:
                self._give_back(step.index)
            if step.visible and step.reason is not None:
                texels += self._capture(view, step)
        to_eye = view.camera(origin=view.eye).view_projection
        for step in (s for s in steps if s.visible):
            self._composite(view, step, to_eye)
        visible = [s for s in steps if s.visible]
        return FrameStats(sum(s.reason is not None for s in visible),
                          sum(s.capture.screen for s in visible),
                          sum(s.split_point is not None for s in visible),
                          len(steps) - len(visible), texels)

    def _texture(self, index: int, size: int) -> FloatTarget:
        held = self.textures[index]
        if held is not None and held.width != size:
            self.pool.check_in(held)
            held = None
        if held is None:
            held = self.textures[index] = self.pool.check_out(size)
        return held

    def _give_back(self, index: int) -> None:
        if self.textures[index] is not None:
            self.pool.check_in(self.textures[index])
            self.textures[index] = None

    def _capture(self, view: FlyView, step: CloudStep) -> int:
        """Render the impostor of `step` into its pool texture (SkyWorks Update)."""
        capture: Capture = step.capture
        b = self.bounds[step.index]
        texture = self._texture(step.index, capture.size)
        texture.clear()
        if capture.screen:  # the current camera, far plane near + 3R (runtime spec)
            camera = view.camera(origin=b.centre, far=view.near + 3.0 * b.radius)
        else:
            distance = float(np.linalg.norm(b.centre - capture.eye))
            camera = Camera.perspective(capture.eye - b.centre, np.zeros(3), view.basis()[1],
                                        fitted_fov_deg(distance, b.radius), 1.0,
                                        max(distance - b.radius, 1e-3 * b.radius),
                                        distance + b.radius)
        self.passes[step.index].draw(camera, [(texture, (0, 0, capture.size, capture.size))])
        self.capture_up[step.index] = view.basis()[1]
        return capture.size * capture.size

    def _composite(self, view: FlyView, step: CloudStep, to_eye: np.ndarray) -> None:
        texture = self.textures[step.index]
        if step.capture.screen:
            self.quads.draw_screen(self.target.fbo, texture.texture)
            return
        b = self.bounds[step.index]
        distance = float(np.linalg.norm(b.centre - step.capture.eye))
        basis = capture_basis(step.capture.eye, b.centre, self.capture_up[step.index])
        corners = quad_corners(b.centre - view.eye, basis, distance, b.radius)
        self.quads.draw(self.target.fbo, texture.texture, corners, to_eye)

    def release(self) -> None:
        for index in range(len(self.textures)):
            self._give_back(index)
        self.pool.release()
        for eye_pass in self.passes:
            eye_pass.release()
        self.quads.release()
        self.target.release()
