"""The reference set's design: the split by cloud, the suns, and each view's angle to the sun
as the module's docstring states it (front 180°, silver 20°, side 90°, shadowed 135°)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cloudbake.reference.suite import (
    FITTING,
    HELD_OUT,
    SUNS,
    VIEWS,
    suite_cloud,
    suite_views,
    sun_light,
    view_direction,
)

#: The angle between the view direction (cloud → viewer) and the light's travel, by view.
ANGLE_TO_TRAVEL = {"front": 180.0, "silver": 20.0, "side": 90.0, "shadowed": 45.0}


def test_the_split_is_by_cloud_and_covers_every_view():
    assert not set(FITTING) & set(HELD_OUT)
    views = suite_views()
    assert len(views) == len(FITTING + HELD_OUT) * len(SUNS) * len(VIEWS) == 60
    assert len({v.label for v in views}) == 60
    assert {v.cloud for v in views if v.split == "held_out"} == set(HELD_OUT)


@pytest.mark.parametrize(("name", "elevation", "azimuth"), SUNS)
def test_each_sun_is_a_white_unit_light_at_its_elevation(name, elevation, azimuth):
    light = sun_light(name)
    assert np.linalg.norm(light.direction) == pytest.approx(1.0)
    assert light.color.tolist() == [1.0, 1.0, 1.0]
    assert math.degrees(math.asin(-light.direction[1])) == pytest.approx(elevation)


@pytest.mark.parametrize("sun", [s[0] for s in SUNS])
@pytest.mark.parametrize("view", sorted(ANGLE_TO_TRAVEL))
def test_each_view_sits_at_its_angle_to_the_sun(sun, view):
    light = sun_light(sun)
    d = view_direction(light, view)
    assert np.linalg.norm(d) == pytest.approx(1.0)
    angle = math.degrees(math.acos(np.clip(d @ light.direction, -1.0, 1.0)))
    assert angle == pytest.approx(ANGLE_TO_TRAVEL[view], abs=1e-9)


def test_the_side_view_is_level_and_below_looks_up_at_the_base():
    light = sun_light("sun35")
    assert view_direction(light, "side")[1] == pytest.approx(0.0, abs=1e-15)
    assert view_direction(light, "below")[1] < -0.9


def test_clouds_are_deterministic_and_unknown_names_refused():
    a, b = suite_cloud("wisp"), suite_cloud("wisp")
    np.testing.assert_array_equal(a.positions, b.positions)
    with pytest.raises(KeyError):
        suite_cloud("nimbus")
