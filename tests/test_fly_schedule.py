"""Culling, splitting, texture release and the texture pool of the runtime (no GL)."""

from __future__ import annotations

import numpy as np

from cloudbake.fly import impostor
from cloudbake.fly.pool import IDLE_LIMIT, TexturePool
from cloudbake.fly.schedule import CULL_RELEASE_FRAMES, Schedule
from cloudbake.fly.view import sphere_visible, yaw_pitch_forward
from tests.fly_views import bounds, view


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


def test_a_cloud_behind_the_camera_is_culled_and_released_after_100_frames():
    schedule = Schedule([bounds((0.0, 0.0, -100.0), 10.0)])
    assert schedule.step(view((0, 0, 0)))[0].reason == impostor.NO_IMAGE
    behind = view((0, 0, 0), forward=(0.0, 0.0, 1.0))
    steps = [schedule.step(behind)[0] for _ in range(CULL_RELEASE_FRAMES + 1)]
    assert not any(s.visible for s in steps)
    assert [s.released for s in steps] == [False] * CULL_RELEASE_FRAMES + [True]
    assert schedule.step(view((0, 0, 0)))[0].reason == impostor.NO_IMAGE


def test_clouds_come_back_to_front():
    schedule = Schedule([bounds((0, 0, -50.0), 5.0), bounds((0, 0, -200.0), 5.0),
                         bounds((3, 0, -100.0), 5.0)])
    assert [s.index for s in schedule.step(view((0, 0, 0)))] == [1, 2, 0]


def test_an_object_inside_splits_the_cloud_and_every_move_renders_it():
    schedule = Schedule([bounds((0, 0, -100.0), 10.0)], tolerance_deg=90.0)
    aircraft = np.array([[1.0, 0.0, -100.0], [50.0, 0.0, 0.0]])  # one inside, one outside
    steps = [schedule.step(view((0.001 * i, 0, 0)), aircraft)[0] for i in range(4)]
    assert steps[0].reason == impostor.NO_IMAGE and steps[0].capture.split
    assert [s.reason for s in steps[1:]] == [impostor.SPLIT] * 3
    assert np.array_equal(steps[2].split_point, aircraft[0])
    still = schedule.step(view((0.003, 0, 0)), aircraft)[0]
    assert still.reason is None  # the eye did not move
    whole = schedule.step(view((0.003, 0, 0)), aircraft[1:])[0]
    assert whole.reason == impostor.SPLIT and not whole.capture.split  # object left: re-render


def test_pool_reuses_by_size_and_keeps_at_most_32_idle():
    freed = []
    pool = TexturePool(lambda size: object(), freed.append)
    textures = [pool.check_out(64) for _ in range(IDLE_LIMIT + 3)]
    assert pool.made == IDLE_LIMIT + 3
    for texture in textures:
        pool.check_in(texture)
    assert pool.idle(64) == IDLE_LIMIT and len(freed) == 3
    again = pool.check_out(64)
    assert pool.made == IDLE_LIMIT + 3 and again in textures  # reused, not made
    pool.check_out(128)
    assert pool.made == IDLE_LIMIT + 4  # another size is another pool
    assert pool.texels == (IDLE_LIMIT) * 64 * 64 + 128 * 128


def test_yaw_pitch_convention():
    assert np.allclose(yaw_pitch_forward(0, 0), [0, 0, -1])
    assert np.allclose(yaw_pitch_forward(90, 0), [-1, 0, 0])  # yaw +90° about +Y turns left
    assert yaw_pitch_forward(0, 120)[1] == np.sin(np.radians(89.9))  # clamped
