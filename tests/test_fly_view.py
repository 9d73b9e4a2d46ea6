"""fly/view.py: the first-person angles and the frustum culling against a sampled oracle."""

from __future__ import annotations

import numpy as np

from cloudbake.fly.view import sphere_visible, yaw_pitch_forward
from tests.fly_views import view


def _any_point_in_frustum(v, centre, radius, rng) -> bool:
    """Oracle: sample the ball and project each point through the GL camera's matrix."""
    points = rng.normal(size=(4000, 3))
    points *= (radius * rng.random(4000) ** (1 / 3) / np.linalg.norm(points, axis=1))[:, None]
    points = np.vstack([points + centre, centre])
    clip = np.c_[points, np.ones(len(points))] @ v.camera().view_projection.T
    w = clip[:, 3:]
    return bool(np.any((w[:, 0] > 0) & np.all(np.abs(clip[:, :3]) <= w, axis=1)))


def test_culling_never_hides_a_sphere_the_camera_sees():
    rng = np.random.default_rng(3)
    v = view((0.0, 0.0, 0.0), yaw_pitch_forward(30.0, 10.0), far=500.0)
    seen = culled = 0
    for _ in range(300):
        centre, radius = rng.uniform(-400, 400, 3), float(rng.uniform(1, 60))
        visible = sphere_visible(v, centre, radius)
        if _any_point_in_frustum(v, centre, radius, rng):
            assert visible, (centre, radius)
            seen += 1
        culled += not visible
    assert seen > 10 and culled > 100  # both sides of the test were exercised


def test_yaw_pitch_convention():
    assert np.allclose(yaw_pitch_forward(0, 0), [0, 0, -1])
    assert np.allclose(yaw_pitch_forward(90, 0), [-1, 0, 0])  # yaw +90° about +Y turns left
    assert yaw_pitch_forward(0, 120)[1] == np.sin(np.radians(89.9))  # clamped
