"""The first-person camera of one frame: where it is, where it looks, its near plane.

SkyWorks's camera (simgear clouds3d `camera.hpp`) keeps the near-plane extents wL, wR, wB, wT;
the impostor rules below read its half-width, half-height and the radius r_cam of the sphere
about the eye through the near plane's corners.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from cloudbake.views.camera import Camera, view_basis

#: Pitch is clamped this far from ±90° (README, "Flying through the clouds").
MAX_PITCH_DEG = 89.9


@dataclass(frozen=True)
class FlyView:
    """A pinhole camera at `eye` looking along `forward` (baked space, Y up, metres)."""

    eye: np.ndarray
    forward: np.ndarray
    up: np.ndarray
    fov_y_deg: float
    width: int
    height: int
    near: float
    far: float

    @property
    def aspect(self) -> float:
        return self.width / self.height

    @property
    def half_height(self) -> float:
        """Half the near plane's height (SkyWorks wT)."""
        return self.near * math.tan(math.radians(self.fov_y_deg) / 2.0)

    @property
    def half_width(self) -> float:
        """Half the near plane's width (SkyWorks wR)."""
        return self.half_height * self.aspect

    @property
    def maxdim(self) -> float:
        """The near plane's larger side, in world units (SkyWorks rMaxdim)."""
        return 2.0 * max(self.half_width, self.half_height)

    @property
    def camera_radius(self) -> float:
        """r_cam = sqrt(wR² + near²), wR the near plane's half-diagonal
        (README, "Flying through the clouds")."""
        half_diagonal = math.hypot(self.half_width, self.half_height)
        return math.sqrt(half_diagonal ** 2 + self.near ** 2)

    @property
    def screen(self) -> int:
        """max(width, height) in pixels: the resolution rule's `screen`."""
        return max(self.width, self.height)

    @functools.cached_property
    def _basis(self) -> np.ndarray:
        return view_basis(-np.asarray(self.forward, dtype=np.float64), self.up)

    def basis(self) -> np.ndarray:
        """Rows right, up, back (back = −forward); computed once per view."""
        return self._basis

    @functools.cached_property
    def to_eye(self) -> np.ndarray:
        """The view's world → clip matrix for positions relative to the eye (what the quads,
        the objects and the atlas draw with); computed once per view."""
        return self.camera(origin=self.eye).view_projection

    def camera(self, origin: np.ndarray | None = None, far: float | None = None) -> Camera:
        """The eye pass's perspective Camera; `origin` is subtracted from the eye (a cloud's
        frame), `far` overrides the far plane (a screen impostor's near + 3R)."""
        eye = np.asarray(self.eye, dtype=np.float64)
        if origin is not None:
            eye = eye - origin
        return Camera.perspective(eye, eye + np.asarray(self.forward, dtype=np.float64),
                                  self.basis()[1], self.fov_y_deg, self.aspect, self.near,
                                  self.far if far is None else far)


def yaw_pitch_forward(yaw_deg: float, pitch_deg: float) -> np.ndarray:
    """First-person view direction: yaw about +Y (0 looks along −Z), then pitch about the
    camera's right axis, clamped to ±89.9° (README, "Flying through the clouds")."""
    pitch = math.radians(max(-MAX_PITCH_DEG, min(MAX_PITCH_DEG, pitch_deg)))
    yaw = math.radians(yaw_deg)
    return np.array([-math.sin(yaw) * math.cos(pitch), math.sin(pitch),
                     -math.cos(yaw) * math.cos(pitch)])


def spheres_visible(view: FlyView, centres: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """(n,) bool: False where a sphere lies wholly outside one of the frustum's six planes."""
    right, up, back = view.basis()
    rel = np.asarray(centres, dtype=np.float64).reshape(-1, 3) - view.eye
    x, y, z = rel @ right, rel @ up, -(rel @ back)  # z: depth ahead
    r = np.asarray(radii, dtype=np.float64)
    inside = (z + r >= view.near) & (z - r <= view.far)
    tan_y = math.tan(math.radians(view.fov_y_deg) / 2.0)
    for slope, lateral in ((tan_y * view.aspect, x), (tan_y, y)):
        # Distance from the side plane |lateral| = slope·z, whose unit normal is (1, −slope)/√.
        inside &= (np.abs(lateral) - slope * z) / math.sqrt(1.0 + slope * slope) <= r
    return inside


def sphere_visible(view: FlyView, centre: np.ndarray, radius: float) -> bool:
    """spheres_visible for one sphere."""
    return bool(spheres_visible(view, centre, np.array([radius]))[0])
