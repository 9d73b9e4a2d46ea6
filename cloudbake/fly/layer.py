"""The cloud layer every mode draws into: the clouds with their eye passes and bounds, the
opaque objects among them, and the float RGBA frame target (README, "Flying through the
clouds"). Each mode (modes.py, dynamic.py) draws a cloud through it; the renderer
(render.py) orders clouds and objects back to front.
"""

from __future__ import annotations

import moderngl
import numpy as np

from cloudbake.fly.objects import ObjectDrawer, split_passes
from cloudbake.fly.schedule import CloudBounds
from cloudbake.fly.view import FlyView, spheres_visible
from cloudbake.gl.context import release_framebuffer
from cloudbake.gl.target import FloatTarget
from cloudbake.scene import Cloud, Light
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.usd.objects import SceneObject


def cloud_bounds(cloud: Cloud) -> CloudBounds:
    centre, radius = cloud.bounding_sphere()
    lo = (cloud.positions - cloud.radii[:, None]).min(axis=0)
    hi = (cloud.positions + cloud.radii[:, None]).max(axis=0)
    return CloudBounds(centre, radius, lo, hi)


def eye_lits(ctx: moderngl.Context, clouds: list[Cloud], lights: list[Light],
             params: ModelParams) -> list[np.ndarray]:
    """Each cloud's light pass as its eye pass sums it (ShadeResult.eye_lit: one row per
    light, K per light for --model octaves), what `fly` and `bench --flight` draw from."""
    return [shade(ctx, cloud, lights, params).eye_lit for cloud in clouds]


class CloudLayer:
    """Eye passes, bounds, objects and the frame target of one flight."""

    def __init__(self, ctx: moderngl.Context, clouds: list[Cloud], lights: list[Light],
                 lits: list[np.ndarray], params: ModelParams, width: int, height: int,
                 objects: list[SceneObject] | None = None):
        self.ctx = ctx
        self.clouds, self.lits, self.lights, self.params = clouds, lits, lights, params
        self.passes = [EyePass(ctx, c, lights, lit, params)
                       for c, lit in zip(clouds, lits, strict=True)]
        self.bounds = [cloud_bounds(c) for c in clouds]
        self._centres = np.array([b.centre for b in self.bounds], dtype=np.float64).reshape(-1, 3)
        self._radii = np.array([b.radius for b in self.bounds], dtype=np.float64)
        self.target = FloatTarget(ctx, width, height)
        self.objects = list(objects or [])
        # A depth buffer only for objects: clearing one costs more than the colour (llvmpipe).
        self._depth = ctx.depth_renderbuffer((width, height)) if self.objects else None
        self.fbo = (ctx.framebuffer([self.target.texture], self._depth) if self.objects
                    else self.target.fbo)
        self.viewport = (0, 0, *self.target.size)
        self._place_objects()
        self.object_drawer = ObjectDrawer(ctx, self.objects, lights[0])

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
        self.positions = np.array([o.position for o in self.objects]).reshape(-1, 3)
        self.shown = np.array([o.visible for o in self.objects], dtype=bool)

    def clear(self) -> None:
        self.fbo.use()
        self.fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)  # (no depth attached: colour only)

    def visible(self, view: FlyView) -> list[int]:
        """The clouds whose bounding spheres meet the view's frustum, in index order."""
        return np.flatnonzero(spheres_visible(view, self._centres, self._radii)).tolist()

    def contained(self, index: int) -> list[int]:
        """The shown objects whose positions are inside cloud `index`'s box."""
        b = self.bounds[index]
        inside = np.all((self.positions >= b.box_lo) & (self.positions <= b.box_hi), axis=1)
        inside &= self.shown
        return [int(k) for k in np.flatnonzero(inside)]

    def painter_order(self, view: FlyView, clouds: list[int]) -> list[tuple[str, int]]:
        """Clouds and the shown objects in none of them, farthest first."""
        held = {k for i in clouds for k in self.contained(i)}
        items = [("cloud", i, self.bounds[i].centre) for i in clouds]
        items += [("object", k, self.positions[k]) for k in range(len(self.objects))
                  if k not in held and self.shown[k]]
        items.sort(key=lambda t: (-float(np.linalg.norm(t[2] - view.eye)), t[0], t[1]))
        return [(kind, index) for kind, index, _ in items]

    def draw_objects(self, view: FlyView, indices: list[int]) -> None:
        self.object_drawer.draw(self.fbo, indices, view.eye, view.to_eye)

    def split(self, index: int, point: np.ndarray,
              view: FlyView) -> tuple[EyePass | None, EyePass | None]:
        """Cloud `index`'s particles behind and before `point` along the view direction
        (runtime spec, "Split impostors"); the caller releases them."""
        return split_passes(self.ctx, self.clouds[index], self.lits[index], self.lights,
                            self.params, point, np.asarray(view.forward, dtype=float))

    def release(self) -> None:
        for eye_pass in self.passes:
            eye_pass.release()
        self.object_drawer.release()
        if self._depth is not None:
            release_framebuffer(self.ctx, self.fbo, self._depth)
        self.target.release()
