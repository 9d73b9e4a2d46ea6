"""A frame's six-way basis and its six unit lights (Unity's convention, see the package)."""

from __future__ import annotations

import numpy as np

from cloudbake.views.camera import view_basis

#: The six maps in channel order: positive R, G, B then negative R, G, B ("+x": lit from the
#: right, the light arriving from +x).
AXES = ("+x", "+y", "+z", "-x", "-y", "-z")


def sixway_basis(direction: np.ndarray, up: np.ndarray) -> np.ndarray:
    """(3, 3) rows x = right, y = up, z = back of the frame seen from `direction` (cloud →
    viewer): the camera's own right and up, and back = −direction, away from the camera."""
    right, true_up, towards_viewer = view_basis(direction, up)
    return np.stack([right, true_up, -towards_viewer])


def axis_light_directions(basis: np.ndarray) -> np.ndarray:
    """(6, 3) the direction each of the six lights travels, in AXES order: the light that
    arrives from +x travels along −x."""
    basis = np.asarray(basis, dtype=np.float64)
    return np.concatenate([-basis, basis])


def towards_light(basis: np.ndarray, light_direction: np.ndarray) -> np.ndarray:
    """d of the six-way formula: the unit direction towards a light that travels along
    `light_direction`, in the frame's basis."""
    travel = np.asarray(light_direction, dtype=np.float64)
    return np.asarray(basis, dtype=np.float64) @ (-travel / np.linalg.norm(travel))
