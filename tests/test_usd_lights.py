"""UsdLux.DistantLights → baked-space lights: radiance, direction, names, and refusals.

The oracles are UsdLux's documented inputs (colour × intensity × 2^exposure; a DistantLight
shines along its local −Z) applied by hand to the values authored here.
"""

from __future__ import annotations

import numpy as np
import pytest
from pxr import Gf, Usd, UsdGeom, UsdLux

from cloudbake.errors import CloudbakeError
from cloudbake.usd.lights import light_direction, light_radiance, read_lights
from tests.stages import new_stage


def _read(stage: Usd.Stage, up_axis: str = "Y"):
    prims = [p for p in stage.Traverse() if p.IsA(UsdLux.DistantLight)]
    return read_lights(prims, UsdGeom.XformCache(), Usd.TimeCode.Default(), up_axis, "s.usda")


def test_radiance_is_colour_times_intensity_times_two_to_the_exposure(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    light = UsdLux.DistantLight.Define(stage, "/key")
    light.CreateColorAttr(Gf.Vec3f(1.0, 0.5, 0.25))
    light.CreateIntensityAttr(3.0)
    light.CreateExposureAttr(-1.0)
    radiance, unauthored = light_radiance(light, Usd.TimeCode.Default())
    np.testing.assert_allclose(radiance, [1.5, 0.75, 0.375])
    assert not unauthored


def test_an_unauthored_intensity_is_one_not_usds_fifty_thousand(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    UsdLux.DistantLight.Define(stage, "/sun")
    lights, notes = _read(stage)
    np.testing.assert_allclose(lights[0].color, [1.0, 1.0, 1.0])
    assert notes == ["/sun: inputs:intensity not authored: 1 used"]


def test_colour_temperature_multiplies_by_the_blackbody_colour(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    light = UsdLux.DistantLight.Define(stage, "/warm")
    light.CreateIntensityAttr(2.0)
    light.CreateEnableColorTemperatureAttr(True)
    light.CreateColorTemperatureAttr(3000.0)
    radiance, _ = light_radiance(light, Usd.TimeCode.Default())
    expected = 2.0 * np.asarray(UsdLux.BlackbodyTemperatureAsRgb(3000.0))
    np.testing.assert_allclose(radiance, expected, rtol=1e-6)
    assert radiance[0] > radiance[2]  # warm: more red than blue


def test_a_light_travels_along_its_local_minus_z():
    np.testing.assert_array_equal(light_direction(np.eye(4)), [0.0, 0.0, -1.0])
    tilted = np.array(Gf.Matrix4d().SetRotate(Gf.Rotation(Gf.Vec3d(1, 0, 0), -90.0)))
    np.testing.assert_allclose(light_direction(tilted), [0.0, -1.0, 0.0], atol=1e-15)  # down


def test_a_z_up_stages_light_turns_into_baked_space(tmp_path):
    stage = new_stage(tmp_path / "s.usda", up_axis="Z")
    UsdLux.DistantLight.Define(stage, "/sun").CreateIntensityAttr(1.0)  # shines along −Z: down
    (light,), _ = _read(stage, up_axis="Z")
    np.testing.assert_allclose(light.direction, [0.0, -1.0, 0.0], atol=1e-15)


def test_names_are_unique_and_paths_kept_in_stage_order(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    for path in ("/a/sun", "/b/sun", "/c/Sun"):
        UsdLux.DistantLight.Define(stage, path).CreateIntensityAttr(1.0)
    lights, notes = _read(stage)
    assert [(light.name, light.path) for light in lights] == [
        ("sun", "/a/sun"), ("sun_2", "/b/sun"), ("Sun_3", "/c/Sun")]  # unique ignoring case
    assert notes == []


def test_a_zero_scaled_light_has_no_direction_and_is_refused(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    light = UsdLux.DistantLight.Define(stage, "/flat")
    UsdGeom.Xformable(light).AddScaleOp().Set(Gf.Vec3f(1.0, 1.0, 0.0))
    with pytest.raises(CloudbakeError, match=r"^s.usda: /flat: the light's transform has no "):
        _read(stage)


def test_a_non_finite_intensity_is_refused(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    UsdLux.DistantLight.Define(stage, "/hot").CreateIntensityAttr(float("inf"))
    with pytest.raises(CloudbakeError, match="colour × intensity is not finite"):
        _read(stage)
