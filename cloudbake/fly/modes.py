"""How a mode draws the clouds of a frame, behind one interface: `update` once a frame (cull,
capture), then `draw` per cloud in the renderer's back-to-front order (render.py). `direct`
draws every particle (the reference), `atlas` the baked atlases; `dynamic` (dynamic.py) the
dynamic impostors.

So that the only difference between direct and dynamic is the impostor, a cloud's particles
face the eye → centre axis in both (the capture camera's image plane); a screen impostor and
the direct drawing of the cloud around the eye face the view's image plane.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from cloudbake.fly.atlas import AtlasDrawer
from cloudbake.fly.impostor import is_screen_impostor
from cloudbake.fly.layer import CloudLayer
from cloudbake.fly.quads import capture_basis
from cloudbake.fly.schedule import CloudBounds
from cloudbake.fly.view import FlyView
from cloudbake.views.camera import Camera


@dataclass(frozen=True)
class FrameStats:
    """One row of flight.csv, less its frame number, time and seconds."""

    updates: int
    screen_impostors: int
    split_impostors: int
    culled: int
    texels_rendered: int


@dataclass(frozen=True)
class ModeFrame:
    """What a mode's update decided: the clouds to draw this frame and the frame's figures."""

    clouds: list[int]
    stats: FrameStats


class CloudMode(Protocol):
    """A way of drawing clouds; its GL resources are prepared when it is made."""

    def update(self, view: FlyView) -> ModeFrame:
        """Advance one frame: which clouds are drawn (any impostor captured first)."""

    def draw(self, view: FlyView, index: int) -> None:
        """Draw cloud `index` of this frame, with the objects inside it, into the layer."""

    def release(self) -> None:
        """Free what the mode made (the layer's own resources are the layer's)."""


def facing_camera(view: FlyView, bounds: CloudBounds, origin: np.ndarray) -> Camera:
    """The current camera in the frame at `origin`, its billboards facing the eye → centre
    axis (the view's image plane when the cloud is a screen impostor)."""
    camera = view.camera(origin=origin)
    distance = float(np.linalg.norm(bounds.centre - view.eye))
    if distance == 0.0 or is_screen_impostor(view, distance, bounds.radius):
        return camera
    basis = capture_basis(view.eye, bounds.centre, view.basis()[1])
    return Camera(camera.view_projection, basis, view.eye - origin)


class DirectMode:
    """Every particle of every visible cloud each frame; a cloud holding objects is split at
    the nearest one: back half, the objects, front half."""

    def __init__(self, layer: CloudLayer):
        self.layer = layer

    def update(self, view: FlyView) -> ModeFrame:
        seen = self.layer.visible(view)
        splits = sum(bool(self.layer.contained(i)) for i in seen)
        return ModeFrame(seen, FrameStats(len(seen), 0, splits, len(self.layer.bounds) - len(seen),
                                          0))

    def draw(self, view: FlyView, index: int) -> None:
        layer = self.layer
        b, held = layer.bounds[index], layer.contained(index)
        target = [(layer.fbo, layer.viewport)]
        if not held:
            layer.passes[index].draw(facing_camera(view, b, b.centre), target)
            return
        distances = np.linalg.norm(layer.positions[held] - view.eye, axis=1)
        halves = layer.split(index, layer.positions[held[int(np.argmin(distances))]], view)
        for half, objects in zip(halves, (held, []), strict=True):
            if half is not None:
                half.draw(facing_camera(view, b, half.centre), target)
                half.release()
            layer.draw_objects(view, objects)

    def release(self) -> None:
        pass  # draws with the layer's eye passes


class AtlasMode:
    """Baked impostors: no update, no screen or split impostor (what an engine does)."""

    def __init__(self, layer: CloudLayer, atlas: AtlasDrawer):
        self.layer, self.atlas = layer, atlas

    def update(self, view: FlyView) -> ModeFrame:
        seen = self.layer.visible(view)
        return ModeFrame(seen, FrameStats(0, 0, 0, len(self.layer.bounds) - len(seen), 0))

    def draw(self, view: FlyView, index: int) -> None:
        self.atlas.draw(self.layer.fbo, index, view.eye, view.to_eye)
        self.layer.draw_objects(view, self.layer.contained(index))

    def release(self) -> None:
        self.atlas.release()
