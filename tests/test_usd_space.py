"""Stage axes and units ↔ baked space (Y up, metres), against cases worked out by hand."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.usd.space import (
    AXES,
    direction_from_baked,
    direction_to_baked,
    from_baked,
    to_baked,
)


def test_a_z_up_centimetre_point_lands_where_the_gltf_convention_puts_it():
    # Z-up → Y-up turns −90° about X: (x, y, z) → (x, z, −y); 1 cm = 0.01 m.
    baked = to_baked(np.array([[1.0, 2.0, 3.0]]), "Z", 0.01)
    np.testing.assert_allclose(baked, [[0.01, 0.03, -0.02]], rtol=0, atol=1e-15)
    # Up is up, and the stage's +Y (north, away from a Z-up viewer) becomes −Z.
    np.testing.assert_allclose(to_baked(np.array([[0.0, 0.0, 1.0]]), "Z", 1.0), [[0, 1, 0]])
    np.testing.assert_allclose(to_baked(np.array([[0.0, 1.0, 0.0]]), "Z", 1.0), [[0, 0, -1]])


def test_y_up_metres_is_the_identity_in_float64():
    points = np.array([[1.5, -2.0, 3.25]], dtype=np.float32)
    baked = to_baked(points, "Y", 1.0)
    assert baked.dtype == np.float64
    np.testing.assert_array_equal(baked, points.astype(np.float64))


@pytest.mark.parametrize("up", ["Y", "Z"])
def test_both_frames_stay_right_handed(up):
    x, y, z = (to_baked(np.eye(3)[i : i + 1], up, 1.0)[0] for i in range(3))
    np.testing.assert_allclose(np.cross(x, y), z, atol=1e-15)
    assert np.linalg.det(AXES[up]) == pytest.approx(1.0)


@pytest.mark.parametrize(("up", "unit"), [("Y", 1.0), ("Z", 0.01), ("Z", 1000.0)])
def test_points_and_directions_round_trip(up, unit):
    rng = np.random.default_rng(3)
    points = rng.normal(size=(50, 3)) * 100.0
    np.testing.assert_allclose(from_baked(to_baked(points, up, unit), up, unit), points,
                               rtol=1e-12, atol=1e-12)
    direction = np.array([0.3, -4.0, 2.0])
    baked = direction_to_baked(direction, up)
    assert np.linalg.norm(baked) == pytest.approx(1.0)
    np.testing.assert_allclose(direction_from_baked(baked, up),
                               direction / np.linalg.norm(direction), atol=1e-15)


def test_directions_ignore_units_and_turn_like_points():
    direction = np.array([0.0, 0.0, -5.0])  # a Z-up sun straight down
    np.testing.assert_allclose(direction_to_baked(direction, "Z"), [0.0, -1.0, 0.0], atol=1e-15)
