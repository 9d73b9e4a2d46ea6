"""Conversion between a stage's axes and units and cloudbake's baked space (Y up, metres)."""

from __future__ import annotations

import numpy as np

#: v_baked = AXES[up] @ v_stage. Z-up → Y-up is a −90° turn about X: (x, y, z) → (x, z, −y),
#: the same convention as glTF exporters; both frames stay right-handed.
AXES = {
    "Y": np.eye(3),
    "Z": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]),
}


def to_baked(points: np.ndarray, up_axis: str, meters_per_unit: float) -> np.ndarray:
    """Stage-space points (n, 3) → baked space (Y up, metres), float64."""
    return (np.asarray(points, dtype=np.float64) @ AXES[up_axis].T) * meters_per_unit


def from_baked(points: np.ndarray, up_axis: str, meters_per_unit: float) -> np.ndarray:
    """Baked-space points (n, 3) → a stage with `up_axis` and `meters_per_unit`, float64."""
    return (np.asarray(points, dtype=np.float64) @ AXES[up_axis]) / meters_per_unit


def direction_to_baked(direction: np.ndarray, up_axis: str) -> np.ndarray:
    """A stage-space direction → a unit direction in baked space (units do not apply)."""
    d = AXES[up_axis] @ np.asarray(direction, dtype=np.float64)
    return d / np.linalg.norm(d)


def direction_from_baked(direction: np.ndarray, up_axis: str) -> np.ndarray:
    """A baked-space direction → a unit direction in a stage with `up_axis`."""
    d = AXES[up_axis].T @ np.asarray(direction, dtype=np.float64)
    return d / np.linalg.norm(d)
