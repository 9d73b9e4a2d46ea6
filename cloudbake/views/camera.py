"""Orthographic cameras fitted to a bounding sphere (README, "`bake` options")."""

from __future__ import annotations

import numpy as np

from cloudbake.tolerances import CAMERA_MARGIN, UP_FALLBACK_DEG

WORLD_UP = np.array([0.0, 1.0, 0.0])
#: Used as "up" when the view direction is (almost) ±WORLD_UP: -Z, so a frame seen from
#: straight above has world -Z at its top, as if the viewer had tilted up from the south.
FALLBACK_UP = np.array([0.0, 0.0, -1.0])


def frame_up(direction: np.ndarray) -> np.ndarray:
    """World up projected onto the view plane of `direction` (unit, cloud → viewer)."""
    d = np.asarray(direction, dtype=np.float64)
    d = d / np.linalg.norm(d)
    reference = WORLD_UP
    if abs(float(d @ WORLD_UP)) > np.cos(np.radians(UP_FALLBACK_DEG)):
        reference = FALLBACK_UP
    up = reference - (reference @ d) * d
    return up / np.linalg.norm(up)


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b of two 3-vectors: np.cross's products and differences, bit for bit, without its
    general-axes set-up (a frame builds several cameras; np.cross costs 30× this)."""
    a1, a2, a3 = (float(v) for v in a)
    b1, b2, b3 = (float(v) for v in b)
    return np.array([a2 * b3 - a3 * b2, a3 * b1 - a1 * b3, a1 * b2 - a2 * b1])


def view_basis(direction: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Rows: right, up, back (= direction) of a camera looking along -direction."""
    back = np.asarray(direction, dtype=np.float64)
    back = back / np.linalg.norm(back)
    right = cross3(up, back)
    right /= np.linalg.norm(right)
    true_up = cross3(back, right)
    return np.stack([right, true_up, back])


def ortho_view_projection(
    direction: np.ndarray,
    up: np.ndarray,
    centre: np.ndarray,
    radius: float,
    margin: float = CAMERA_MARGIN,
) -> np.ndarray:
    """4×4 (row-major, float64) world → clip matrix of an orthographic camera.

    The camera sits at centre + direction·(radius + margin·radius) looking at the centre; its
    view volume is the sphere's bounding box, so the sphere exactly fills the image's width
    and height. Clip z runs from -1 (the viewer's side of the sphere) to +1 (the far side).
    """
    basis = view_basis(direction, up)
    half = float(radius)
    dist = half * (1.0 + margin)
    view = np.eye(4)
    view[:3, :3] = basis
    eye = np.asarray(centre, dtype=np.float64) + basis[2] * dist
    view[:3, 3] = -basis @ eye
    near, far = dist - half, dist + half
    proj = np.zeros((4, 4))
    proj[0, 0] = 1.0 / half
    proj[1, 1] = 1.0 / half
    proj[2, 2] = -2.0 / (far - near)
    proj[2, 3] = -(far + near) / (far - near)
    proj[3, 3] = 1.0
    return proj @ view


def perspective_view_projection(eye: np.ndarray, target: np.ndarray, up: np.ndarray,
                                fov_y_deg: float, aspect: float, near: float,
                                far: float) -> np.ndarray:
    """4×4 (row-major, float64) world → clip matrix of a pinhole camera at `eye` facing `target`.

    The OpenGL perspective (gluPerspective): clip z runs from -1 at `near` to +1 at `far`.
    """
    eye = np.asarray(eye, dtype=np.float64)
    return _perspective(eye, view_basis(eye - np.asarray(target, dtype=np.float64), up),
                        fov_y_deg, aspect, near, far)


def _perspective(eye: np.ndarray, basis: np.ndarray, fov_y_deg: float, aspect: float,
                 near: float, far: float) -> np.ndarray:
    view = np.eye(4)
    view[:3, :3] = basis
    view[:3, 3] = -basis @ eye
    f = 1.0 / np.tan(np.radians(fov_y_deg) / 2.0)
    proj = np.zeros((4, 4))
    proj[0, 0] = f / aspect
    proj[1, 1] = f
    proj[2, 2] = (far + near) / (near - far)
    proj[2, 3] = 2.0 * far * near / (near - far)
    proj[3, 2] = -1.0
    return proj @ view


class Camera:
    """What a render needs of a camera: world → clip, the billboards' axes and a sort depth.

    `eye` is None for an orthographic camera (every particle seen along -back); sort_depth
    ascends from the farthest particle to the nearest, the order to blend them back to front.
    """

    def __init__(self, view_projection: np.ndarray, basis: np.ndarray,
                 eye: np.ndarray | None = None):
        self.view_projection = np.asarray(view_projection, dtype=np.float64)
        self.right, self.up, self.back = (np.asarray(v, dtype=np.float64) for v in basis)
        self.eye = None if eye is None else np.asarray(eye, dtype=np.float64)

    @classmethod
    def fitted(cls, direction: np.ndarray, up: np.ndarray, centre: np.ndarray,
               radius: float) -> Camera:
        """The orthographic camera of ortho_view_projection: the sphere fills the image."""
        basis = view_basis(direction, up)
        return cls(ortho_view_projection(basis[2], basis[1], centre, radius), basis)

    @classmethod
    def perspective(cls, eye: np.ndarray, target: np.ndarray, up: np.ndarray,
                    fov_y_deg: float, aspect: float = 1.0, near: float = 0.1,
                    far: float = 1e4) -> Camera:
        """A pinhole camera (perspective_view_projection); billboards face its image plane."""
        eye = np.asarray(eye, dtype=np.float64)
        basis = view_basis(eye - np.asarray(target, dtype=np.float64), up)
        return cls(_perspective(eye, basis, fov_y_deg, aspect, near, far), basis, eye)

    def sort_depth(self, points: np.ndarray) -> np.ndarray:
        """(n,) distance along `back` (towards the viewer): ascending is back to front."""
        if self.eye is None:
            return points @ self.back
        return (points - self.eye) @ self.back
