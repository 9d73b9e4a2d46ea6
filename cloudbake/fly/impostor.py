"""SkyWorks's dynamic-impostor rules, in its order (README, "Flying through the clouds").

Source: FlightGear simgear, `simgear/scene/sky/clouds3d/SkyRenderableInstanceCloud.cpp`
(`Update`, which captures and stores the near and far points, and `IsImpostorValid`, whose
tests run in the order kept here) and `SkyRenderableInstanceCloud.hpp`
(`_GetRequiredLogResolution`). Plain float64 maths, no GL.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cloudbake.fly.view import FlyView

#: SkyWorks's default translation tolerance, degrees (s_rErrorToleranceAngle).
DEFAULT_TOLERANCE_DEG = 0.125

# Why an impostor is re-rendered this frame, in the order IsImpostorValid tests them.
NO_IMAGE = "no image"
SCREEN = "screen"
SPLIT = "split"
BACKWARDS = "backwards"
TRANSLATION = "translation"
RESOLUTION = "resolution"


@dataclass(frozen=True)
class Capture:
    """What an impostor stores when it is rendered: the eye, the near and far points on the
    capture axis (d − R and d + R from the eye), its texture size and kind."""

    eye: np.ndarray
    near_point: np.ndarray
    far_point: np.ndarray
    size: int
    screen: bool
    split: bool


def screen_impostors(view: FlyView, distances: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """(n,) bool: not an ordinary impostor unless R·near/d < maxdim/2 and d − R > r_cam
    (README, "Flying through the clouds"); the clouds' distances d and radii R as arrays."""
    d, r = np.asarray(distances, dtype=np.float64), np.asarray(radii, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):  # d = 0: the eye at the centre
        ordinary = (r * view.near / d < 0.5 * view.maxdim) & (d - r > view.camera_radius)
    return ~ordinary


def is_screen_impostor(view: FlyView, distance: float, radius: float) -> bool:
    """screen_impostors for one cloud."""
    return bool(screen_impostors(view, np.array([distance]), np.array([radius]))[0])


def powers_of_two_at_least(n: np.ndarray) -> np.ndarray:
    """The smallest power of two ≥ each n (SkyGetLogBaseTwo rounds up); 1 for n ≤ 1. frexp
    gives n − 1's bit length exactly (no floating log)."""
    bits = np.frexp(np.maximum(np.asarray(n, dtype=np.int64) - 1, 0).astype(np.float64))[1]
    return np.left_shift(1, bits.astype(np.int64))


def power_of_two_at_least(n: int) -> int:
    """powers_of_two_at_least for one n."""
    return int(powers_of_two_at_least(np.array([n]))[0])


def required_sizes(view: FlyView, distances: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """(n,) the impostors' texture sizes in texels (_GetRequiredLogResolution)."""
    d, r = np.asarray(distances, dtype=np.float64), np.asarray(radii, dtype=np.float64)
    screen = view.screen
    r_cam = view.camera_radius
    # SkyWorks truncates to int before the log; at the centre only the /8 case can apply.
    with np.errstate(divide="ignore", invalid="ignore"):
        n = np.where(d > 0.0, np.trunc(2 * screen * r / np.where(d > 0.0, d, 1.0)), screen)
    n = np.select([d - 0.5 * r < r_cam, d - r < r_cam, n > screen],
                  [screen // 8, screen // 4, screen // 2], n)
    return powers_of_two_at_least(n)


def required_size(view: FlyView, distance: float, radius: float) -> int:
    """required_sizes for one cloud."""
    return int(required_sizes(view, np.array([distance]), np.array([radius]))[0])


def capture(view: FlyView, centre: np.ndarray, radius: float, *, split: bool = False) -> Capture:
    """The state an impostor stores when rendered from `view` (Update)."""
    eye = np.asarray(view.eye, dtype=np.float64)
    offset = np.asarray(centre, dtype=np.float64) - eye
    distance = float(np.linalg.norm(offset))
    size = required_size(view, distance, radius)
    if distance == 0.0 or is_screen_impostor(view, distance, radius):
        zero = np.zeros(3)  # SkyWorks zeroes the points of a screen impostor
        return Capture(eye, zero, zero, size, True, split)
    axis = offset / distance
    return Capture(eye, eye + axis * (distance - radius), eye + axis * (distance + radius),
                   size, False, split)


def parallax_angles_deg(near_points: np.ndarray, far_points: np.ndarray,
                        eye: np.ndarray) -> np.ndarray:
    """(n,) angles between (near point − eye) and (far point − eye), degrees."""
    a = np.asarray(near_points, dtype=np.float64) - eye
    b = np.asarray(far_points, dtype=np.float64) - eye
    # atan2(|a×b|, a·b) keeps its precision at the small angles the tolerance lives at.
    cross = np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1], a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                      a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], axis=1)
    return np.degrees(np.arctan2(_norms(cross), np.einsum("ij,ij->i", a, b)))


def parallax_angle_deg(near_point: np.ndarray, far_point: np.ndarray, eye: np.ndarray) -> float:
    """parallax_angles_deg for one impostor."""
    return float(parallax_angles_deg(np.reshape(near_point, (1, 3)),
                                     np.reshape(far_point, (1, 3)), eye)[0])


def _norms(v: np.ndarray) -> np.ndarray:
    return np.sqrt(np.einsum("ij,ij->i", v, v))


class Captures:
    """What every impostor of a flight stores, as arrays (one row per cloud), so that a frame's
    rules run over all clouds at once; `stored[i]` is cloud i's Capture, None without an image."""

    def __init__(self, count: int):
        self.stored: list[Capture | None] = [None] * count
        self.has = np.zeros(count, dtype=bool)
        self.eye, self.near, self.far = (np.zeros((count, 3)) for _ in range(3))
        self.size = np.zeros(count, dtype=np.int64)
        self.screen, self.split = np.zeros(count, dtype=bool), np.zeros(count, dtype=bool)

    def set(self, index: int, stored: Capture | None) -> None:
        self.stored[index] = stored
        self.has[index] = stored is not None
        if stored is not None:
            self.eye[index], self.near[index], self.far[index] = (stored.eye, stored.near_point,
                                                                  stored.far_point)
            self.size[index], self.screen[index] = stored.size, stored.screen
            self.split[index] = stored.split


def update_reasons(stored: Captures, indices: np.ndarray, view: FlyView, centres: np.ndarray,
                   radii: np.ndarray, tolerance_deg: float = DEFAULT_TOLERANCE_DEG, *,
                   split: np.ndarray | None = None) -> list[str | None]:
    """Why each impostor `indices` (rows of `stored`; their centres and radii) must be
    re-rendered for `view`, or None while it is valid: the first rule that holds, in
    IsImpostorValid's order (README, "Flying through the clouds").

    `split` is this frame's state (SkyWorks sets it before the test); an impostor captured
    split and now whole, or the reverse, has no image of the right kind and is re-rendered.
    """
    indices = np.asarray(indices, dtype=np.int64)
    split = np.zeros(len(indices), dtype=bool) if split is None else np.asarray(split, bool)
    eye = np.asarray(view.eye, dtype=np.float64)
    near, far = stored.near[indices], stored.far[indices]
    distances = _norms(np.asarray(centres, dtype=np.float64) - eye)
    with np.errstate(invalid="ignore"):  # rows the earlier rules decide may be degenerate
        rules = [
            (~stored.has[indices], NO_IMAGE),
            (stored.screen[indices], SCREEN),
            (split != stored.split[indices], SPLIT),
            (np.all(stored.eye[indices] == eye, axis=1), None),  # turning the head: valid
            (split, SPLIT),
            (_norms(near - eye) > _norms(far - eye), BACKWARDS),
            (parallax_angles_deg(near, far, eye) >= tolerance_deg, TRANSLATION),
            (required_sizes(view, distances, radii) > stored.size[indices], RESOLUTION),
        ]
    reasons: list[str | None] = [None] * len(indices)
    decided = np.zeros(len(indices), dtype=bool)
    for holds, reason in rules:
        for k in np.flatnonzero(holds & ~decided):
            reasons[k] = reason
        decided |= holds
    return reasons
