"""SkyWorks's re-render rules against independent geometry worked out in each test."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cloudbake.fly import impostor
from cloudbake.fly.schedule import Schedule
from cloudbake.tolerances import TOL
from tests.fly_views import HEIGHT, WIDTH, bounds, view

CENTRE, RADIUS, D0 = np.array([0.0, 0.0, -100.0]), 10.0, 100.0


def _reasons(eyes, forwards=None, tolerance=0.125):
    schedule = Schedule([bounds(CENTRE, RADIUS)], tolerance)
    forwards = forwards or [(0.0, 0.0, -1.0)] * len(eyes)
    return [schedule.step(view(e, f))[0].reason for e, f in zip(eyes, forwards, strict=True)]


def test_still_camera_renders_once():
    reasons = _reasons([(0.0, 0.0, 0.0)] * 20)
    assert reasons[0] == impostor.NO_IMAGE
    assert reasons[1:] == [None] * 19


def test_pure_rotation_never_renders_again():
    yaws = np.radians(np.linspace(-20.0, 20.0, 30))  # the cloud stays in the 60° frustum
    forwards = [(math.sin(a), 0.1 * math.cos(a), -math.cos(a)) for a in yaws]
    reasons = _reasons([(0.0, 0.0, 0.0)] * 30, forwards)
    assert reasons[0] == impostor.NO_IMAGE and reasons[1:] == [None] * 29


def _parallax_deg(x: float) -> float:
    """Captured at the origin looking at the centre: the near and far points are (0,0,−90)
    and (0,0,−110); from (x,0,0) they are seen at atan(90/x) and atan(110/x) off the x axis."""
    return math.degrees(math.atan2(x, D0 - RADIUS) - math.atan2(x, D0 + RADIUS))


@pytest.mark.parametrize("tolerance", [0.125, 0.5])
def test_sideways_move_renders_when_the_parallax_crosses_the_tolerance(tolerance):
    xs = np.arange(0, 400) * 0.02
    first = next(i for i, x in enumerate(xs) if _parallax_deg(x) >= tolerance)
    # Not a coin toss at the edge:
    assert abs(_parallax_deg(xs[first]) - tolerance) > TOL.float64_far
    reasons = _reasons([(x, 0.0, 0.0) for x in xs], tolerance=tolerance)
    assert reasons[0] == impostor.NO_IMAGE
    assert reasons[1:first] == [None] * (first - 1)
    assert reasons[first] == impostor.TRANSLATION


def _on_screen_size(d: float) -> int:
    """The sphere's angular diameter in pixels (2·screen·R/d), rounded up to a power of two."""
    pixels = int(2 * max(WIDTH, HEIGHT) * RADIUS / d)
    return 2 ** math.ceil(math.log2(pixels))


def test_approaching_renders_on_resolution_growth_only():
    ds = np.linspace(100.0, 40.0, 61)  # 2·160·10/40 = 80 < 160: no screen/2 case yet
    reasons = _reasons([(0.0, 0.0, CENTRE[2] + d) for d in ds])
    sizes = [_on_screen_size(d) for d in ds]
    grows = [i for i in range(1, len(ds)) if sizes[i] > max(sizes[:i])]
    assert grows, "the path must cross a power of two"
    assert [i for i, r in enumerate(reasons) if r] == [0, *grows]
    assert all(reasons[i] == impostor.RESOLUTION for i in grows)


def test_receding_never_renders_again():
    ds = np.linspace(20.0, 300.0, 50)
    reasons = _reasons([(0.0, 0.0, CENTRE[2] + d) for d in ds])
    assert reasons[1:] == [None] * 49


def test_required_size_close_cases_by_hand():
    v = view((0.0, 0.0, 0.0), fov=60.0, near=2.0)
    half_h = 2.0 * math.tan(math.radians(30.0))
    r_cam = math.sqrt(half_h ** 2 * (1 + (WIDTH / HEIGHT) ** 2) + 4.0)
    assert v.camera_radius == pytest.approx(r_cam)
    # d − R/2 < r_cam → 160/8 = 20 → 32; d − R < r_cam → 40 → 64; n > screen → 80 → 128.
    assert impostor.required_size(v, r_cam + 0.4 * RADIUS, RADIUS) == 32
    assert impostor.required_size(v, r_cam + 0.9 * RADIUS, RADIUS) == 64
    assert impostor.required_size(v, 15.0, RADIUS) == 128  # 2·160·10/15 = 213 > 160
    assert impostor.required_size(v, 100.0, RADIUS) == 32  # 32 exactly: no rounding up


def test_inside_a_cloud_is_a_screen_impostor_every_frame():
    eyes = [CENTRE + (0.1 * i, 0.0, 0.0) for i in range(5)]
    schedule = Schedule([bounds(CENTRE, RADIUS)])
    steps = [schedule.step(view(e))[0] for e in eyes]
    assert [s.reason for s in steps] == [impostor.NO_IMAGE] + [impostor.SCREEN] * 4
    assert all(s.capture.screen for s in steps)


def test_too_close_is_a_screen_impostor():
    v = view((0.0, 0.0, 0.0), near=2.0)
    # Outside the sphere but d − R ≤ r_cam: the near plane would cut the cloud.
    assert impostor.is_screen_impostor(v, RADIUS + 0.9 * v.camera_radius, RADIUS)
    assert not impostor.is_screen_impostor(v, RADIUS + 1.1 * v.camera_radius, RADIUS)


def test_backwards_when_the_eye_passes_the_far_point():
    schedule = Schedule([bounds(CENTRE, RADIUS)], tolerance_deg=90.0)  # no translation
    schedule.step(view((0.0, 0.0, 0.0)))
    # Beyond the cloud, looking back at it: nearer the far point (0,0,−110) than the near one.
    step = schedule.step(view((0.0, 0.0, -300.0), forward=(0.0, 0.0, 1.0)))[0]
    assert step.reason == impostor.BACKWARDS


def test_parallax_angle_is_not_the_view_angle():
    # From the capture eye moved 5 m along the capture axis, the view direction to the centre
    # is unchanged but the near and far points stay collinear: no parallax at all.
    angle = impostor.parallax_angle_deg(np.array([0, 0, -90.0]), np.array([0, 0, -110.0]),
                                        np.array([0, 0, -5.0]))
    assert angle == pytest.approx(0.0, abs=TOL.float64)


def test_power_of_two_rounds_up():
    assert [impostor.power_of_two_at_least(n) for n in (0, 1, 2, 3, 31, 32, 33)] == \
        [1, 1, 2, 4, 32, 32, 64]


def test_each_cloud_of_a_field_renders_at_its_own_parallax():
    """Four clouds ahead at different distances and radii, one Schedule (the rules run over
    every cloud at once): a sideways move re-renders each exactly when its own parallax, worked
    out here from its own near and far points, crosses the tolerance."""
    clouds = [(60.0, 5.0), (100.0, 10.0), (150.0, 30.0), (300.0, 20.0)]  # (distance, radius)
    schedule = Schedule([bounds((0.0, 0.0, -d), r) for d, r in clouds], 0.125)
    xs = np.arange(0, 1000) * 0.01
    reasons = {i: [] for i in range(len(clouds))}
    for x in xs:
        for step in schedule.step(view((x, 0.0, 0.0))):
            reasons[step.index].append(step.reason)
    for i, (d, r) in enumerate(clouds):
        parallax = [math.degrees(math.atan2(x, d - r) - math.atan2(x, d + r)) for x in xs]
        first = next(k for k, p in enumerate(parallax) if p >= 0.125)
        assert abs(parallax[first] - 0.125) > TOL.float64_far
        assert reasons[i][:first + 1] == [impostor.NO_IMAGE] + [None] * (first - 1) + [
            impostor.TRANSLATION], f"cloud {i} at {d} m"


def test_powers_of_two_are_exact_at_every_bit_length():
    n = np.array([2 ** k + e for k in range(1, 40) for e in (-1, 0, 1)], dtype=np.int64)
    expected = [1 << (int(v) - 1).bit_length() for v in n]
    assert impostor.powers_of_two_at_least(n).tolist() == expected
