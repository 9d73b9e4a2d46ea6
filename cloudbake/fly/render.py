"""The runtime's frame: every cloud drawn direct (the reference), through its dynamic impostor
or from its baked atlas, back to front among the opaque objects, into one float RGBA target
(README, "Flying through the clouds").

Each cloud is drawn by the bake's eye pass (or its atlas). Every camera here is a perspective
one, so each particle takes its own phase, towards the (capture) eye (shading/eye_phase.py).
Clouds and the objects outside them are drawn in one back-to-front order, here, for every mode
(the eye pass blends without a depth test); a mode (modes.py, dynamic.py) draws one cloud, a
split one as its back half, the objects it contains, then its front half.
"""

from __future__ import annotations

import moderngl
import numpy as np

from cloudbake.fly.atlas import AtlasDrawer
from cloudbake.fly.dynamic import IMPOSTOR_DTYPE, DynamicMode
from cloudbake.fly.layer import CloudLayer
from cloudbake.fly.modes import AtlasMode, CloudMode, DirectMode, FrameStats
from cloudbake.fly.pool import TexturePool
from cloudbake.fly.schedule import CloudBounds
from cloudbake.fly.view import FlyView
from cloudbake.gl.target import FloatTarget
from cloudbake.scene import Cloud, Light
from cloudbake.shading.model import ModelParams
from cloudbake.usd.objects import SceneObject

MODES = ("dynamic", "direct", "atlas")


class FlyRenderer:
    """The cloud layer of one flight and its modes; `render` draws a frame in any of them."""

    def __init__(self, ctx: moderngl.Context, clouds: list[Cloud], lights: list[Light],
                 lits: list[np.ndarray], params: ModelParams, width: int, height: int,
                 tolerance_deg: float, objects: list[SceneObject] | None = None,
                 atlas: AtlasDrawer | None = None, *, impostor_dtype: str = IMPOSTOR_DTYPE,
                 mipmaps: bool = False):
        self.ctx = ctx
        self.layer = CloudLayer(ctx, clouds, lights, lits, params, width, height, objects)
        self.dynamic = DynamicMode(self.layer, tolerance_deg, impostor_dtype=impostor_dtype,
                                   mipmaps=mipmaps)
        self.modes: dict[str, CloudMode] = {"dynamic": self.dynamic,
                                            "direct": DirectMode(self.layer)}
        if atlas is not None:
            self.modes["atlas"] = AtlasMode(self.layer, atlas)

    @property
    def bounds(self) -> list[CloudBounds]:
        return self.layer.bounds

    @property
    def target(self) -> FloatTarget:
        return self.layer.target

    @property
    def fbo(self) -> moderngl.Framebuffer:
        return self.layer.fbo

    @property
    def pool(self) -> TexturePool[FloatTarget]:
        """The dynamic impostors' texture pool."""
        return self.dynamic.pool

    @property
    def textures(self) -> list[dict[str, FloatTarget]]:
        """Each cloud's dynamic impostor textures, by half ("back", "front")."""
        return self.dynamic.textures

    @property
    def texture_bytes_per_texel(self) -> float:
        return self.dynamic.texture_bytes_per_texel

    def move_objects(self, objects: list[SceneObject]) -> None:
        """This frame's objects (CloudLayer.move_objects)."""
        self.layer.move_objects(objects)

    def render(self, view: FlyView, mode: str) -> FrameStats:
        """Clear the layer, let `mode` update, then draw its clouds and the objects outside
        them farthest first."""
        if mode not in self.modes:
            raise ValueError(f"no {mode!r} mode here (the renderer was made without an atlas)"
                             if mode in MODES else f"unknown mode {mode!r}")
        drawer = self.modes[mode]
        self.layer.clear()
        frame = drawer.update(view)
        for kind, index in self.layer.painter_order(view, frame.clouds):
            if kind == "object":
                self.layer.draw_objects(view, [index])
            else:
                drawer.draw(view, index)
        return frame.stats

    def read(self) -> np.ndarray:
        """The frame, premultiplied RGBA, (height, width, 4) float32, top row first."""
        return self.target.read()

    def release(self) -> None:
        for drawer in self.modes.values():
            drawer.release()
        self.layer.release()
