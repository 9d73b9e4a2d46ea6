"""fly/schedule.py: culling, splitting and texture release, frame by frame (no GL)."""

from __future__ import annotations

import numpy as np

from cloudbake.fly import impostor
from cloudbake.fly.schedule import CULL_RELEASE_FRAMES, Schedule
from tests.fly_views import bounds, view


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
