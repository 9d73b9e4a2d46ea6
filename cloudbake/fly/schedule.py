"""One frame's decisions for every cloud: culled, split, re-rendered (and why) or reused.

The order is SkyWorks's `SkySceneManager::_ResolveVisibility` (simgear clouds3d): cull each
cloud against the frustum (a culled cloud counts towards releasing its textures), mark the
clouds that contain an object as split at the nearest such object, then test each visible
impostor with the rules of impostor.py. The rules run over every cloud at once (numpy), so a
field of hundreds of clouds costs a frame little. GL-free; the renderer acts on the returned
steps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cloudbake.fly.impostor import DEFAULT_TOLERANCE_DEG, Capture, Captures, capture, update_reasons
from cloudbake.fly.view import FlyView, spheres_visible

#: A cloud culled on more than this many frames gives its textures back
#: (SKYCLOUD_CULL_RELEASE_COUNT; the count is reset only by the release, as in SkyWorks).
CULL_RELEASE_FRAMES = 100


@dataclass(frozen=True)
class CloudBounds:
    """A cloud as the runtime sees it: bounding sphere and world bounding box."""

    centre: np.ndarray
    radius: float
    box_lo: np.ndarray
    box_hi: np.ndarray


@dataclass(frozen=True)
class CloudStep:
    """What happens to cloud `index` this frame."""

    index: int
    visible: bool
    reason: str | None  #: why it is re-rendered; None when culled or reused
    capture: Capture | None  #: the impostor's state after this frame
    split_point: np.ndarray | None  #: the nearest contained object's position, when split
    released: bool  #: its textures go back to the pool this frame
    distance: float


class Schedule:
    """The per-cloud state SkyWorks keeps between frames, advanced one frame at a time."""

    def __init__(self, clouds: list[CloudBounds],
                 tolerance_deg: float = DEFAULT_TOLERANCE_DEG):
        self.clouds = clouds
        self.tolerance_deg = float(tolerance_deg)
        self.state = Captures(len(clouds))
        self.culled_frames = np.zeros(len(clouds), dtype=np.int64)
        self._centres = np.array([c.centre for c in clouds], dtype=np.float64).reshape(-1, 3)
        self._radii = np.array([c.radius for c in clouds], dtype=np.float64)
        self._lo = np.array([c.box_lo for c in clouds], dtype=np.float64).reshape(-1, 3)
        self._hi = np.array([c.box_hi for c in clouds], dtype=np.float64).reshape(-1, 3)

    def visible(self, view: FlyView) -> np.ndarray:
        """(n,) bool: the clouds whose bounding spheres meet the view's frustum."""
        return spheres_visible(view, self._centres, self._radii)

    def step(self, view: FlyView, objects: np.ndarray | None = None) -> list[CloudStep]:
        """Advance one frame; visible steps come back to front by distance, then the culled."""
        objects = np.zeros((0, 3)) if objects is None else np.asarray(objects, dtype=float)
        eye = np.asarray(view.eye, dtype=np.float64)
        distances = np.linalg.norm(self._centres - eye, axis=1)
        seen = self.visible(view)
        shown = np.flatnonzero(seen)
        points = self._split_points(shown, objects.reshape(-1, 3), eye)
        reasons = update_reasons(self.state, shown, view, self._centres[shown],
                                 self._radii[shown], self.tolerance_deg,
                                 split=np.array([p is not None for p in points], dtype=bool))
        visible = []
        for index, reason, point in zip(shown.tolist(), reasons, points, strict=True):
            if reason is not None:
                cloud = self.clouds[index]
                self.state.set(index, capture(view, cloud.centre, cloud.radius,
                                              split=point is not None))
            visible.append(CloudStep(index, True, reason, self.state.stored[index], point,
                                     False, float(distances[index])))
        visible.sort(key=lambda s: (-s.distance, s.index))
        return visible + self._cull(np.flatnonzero(~seen), distances)

    def _cull(self, indices: np.ndarray, distances: np.ndarray) -> list[CloudStep]:
        self.culled_frames[indices] += 1
        steps = []
        for index in indices.tolist():
            released = bool(self.culled_frames[index] > CULL_RELEASE_FRAMES
                            and self.state.stored[index] is not None)
            if released:
                self.state.set(index, None)
                self.culled_frames[index] = 0
            steps.append(CloudStep(index, False, None, self.state.stored[index], None,
                                   released, float(distances[index])))
        return steps

    def _split_points(self, indices: np.ndarray, objects: np.ndarray,
                      eye: np.ndarray) -> list[np.ndarray | None]:
        """For each cloud `indices`, the nearest object whose position is inside the cloud's
        box (README, "Flying through the clouds"), or None."""
        if not len(objects):
            return [None] * len(indices)
        inside = np.all((objects[None] >= self._lo[indices, None])
                        & (objects[None] <= self._hi[indices, None]), axis=2)  # (clouds, objects)
        nearest = np.linalg.norm(objects - eye, axis=1)
        return [objects[np.flatnonzero(row)[np.argmin(nearest[row])]] if row.any() else None
                for row in inside]
