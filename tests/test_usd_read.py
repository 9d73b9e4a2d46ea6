"""What read_stage finds: file formats, composition, widths, primvars, purpose, lights, names."""

from __future__ import annotations

import json

import numpy as np
import pytest
from pxr import Gf, Sdf, Usd, UsdGeom, UsdLux, UsdUtils

from cloudbake.scene import default_sun
from cloudbake.tolerances import TOL
from cloudbake.usd import describe, read_stage
from tests import stages
from tests.stages import POINTS, add_points


def new_stage(path, mpu: float = 1.0) -> Usd.Stage:
    return stages.new_stage(path, "Y", mpu)


def test_constant_widths_are_diameters(tmp_path):
    stage = new_stage(tmp_path / "s.usda", mpu=0.5)
    add_points(stage, "/c", widths=[3.0]).SetWidthsInterpolation(UsdGeom.Tokens.constant)
    stage.Save()
    cloud = read_stage(tmp_path / "s.usda").clouds[0]
    np.testing.assert_array_equal(cloud.radii, [0.75, 0.75, 0.75])  # 3 units · 0.5 m / 2


def test_vertex_widths(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    add_points(stage, "/c", widths=[1.0, 2.0, 4.0])
    stage.Save()
    np.testing.assert_array_equal(read_stage(tmp_path / "s.usda").clouds[0].radii, [0.5, 1, 2])


def test_missing_widths_use_the_default_radius_and_say_so(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    add_points(stage, "/c")
    stage.Save()
    scene = read_stage(tmp_path / "s.usda", default_radius=0.25)
    np.testing.assert_array_equal(scene.clouds[0].radii, [0.25] * 3)
    assert any("/c" in note and "default radius" in note for note in scene.notes)


def test_primvars_constant_and_vertex(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    prim = add_points(stage, "/c", widths=[1.0])
    api = UsdGeom.PrimvarsAPI(prim)
    api.CreatePrimvar("displayOpacity", Sdf.ValueTypeNames.FloatArray, "vertex").Set(
        [0.1, 0.2, 0.3]
    )
    api.CreatePrimvar("displayColor", Sdf.ValueTypeNames.Color3fArray, "constant").Set(
        [(0.5, 0.25, 1.0)]
    )
    albedo = api.CreatePrimvar("cloudbake:albedo", Sdf.ValueTypeNames.FloatArray, "vertex")
    albedo.Set([0.5, 0.75])
    albedo.SetIndices([1, 0, 1])  # indexed primvars are flattened
    api.CreatePrimvar("cloudbake:density", Sdf.ValueTypeNames.DoubleArray, "constant").Set([2.0])
    stage.Save()
    scene = read_stage(tmp_path / "s.usda")
    cloud = scene.clouds[0]
    np.testing.assert_allclose(cloud.opacity, [0.1, 0.2, 0.3], rtol=TOL.float32_storage)
    np.testing.assert_array_equal(cloud.tint, [[0.5, 0.25, 1.0]] * 3)
    np.testing.assert_array_equal(cloud.albedo, [0.75, 0.5, 0.75])
    np.testing.assert_array_equal(cloud.density, [2.0] * 3)
    assert describe(scene)["clouds"][0]["primvars"] == [
        "displayOpacity",
        "displayColor",
        "cloudbake:albedo",
        "cloudbake:density",
    ]


def test_absent_primvars_leave_defaults(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    add_points(stage, "/c", widths=[1.0])
    stage.Save()
    scene = read_stage(tmp_path / "s.usda")
    cloud = scene.clouds[0]
    assert (cloud.opacity == 1).all() and (cloud.tint == 1).all() and (cloud.density == 1).all()
    assert describe(scene)["clouds"][0]["primvars"] == []


def test_guide_proxy_invisible_inactive_are_skipped_with_reasons(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    add_points(stage, "/World/render", widths=[1.0])
    guide = add_points(stage, "/World/guide", widths=[1.0])
    UsdGeom.Imageable(guide).CreatePurposeAttr(UsdGeom.Tokens.guide)
    group = UsdGeom.Xform.Define(stage, "/World/proxies")
    group.CreatePurposeAttr(UsdGeom.Tokens.proxy)
    add_points(stage, "/World/proxies/inherits", widths=[1.0])
    hidden = add_points(stage, "/World/hidden", widths=[1.0])
    hidden.CreateVisibilityAttr(UsdGeom.Tokens.invisible)
    add_points(stage, "/World/off", widths=[1.0]).GetPrim().SetActive(False)
    stage.Save()
    scene = read_stage(tmp_path / "s.usda")
    assert [cloud.path for cloud in scene.clouds] == ["/World/render"]
    why = dict(scene.skipped)
    assert "guide" in why["/World/guide"]
    assert "proxy" in why["/World/proxies/inherits"]
    assert why["/World/hidden"] == "invisible"
    assert why["/World/off"] == "inactive"


def test_prim_selection(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    add_points(stage, "/A/one", widths=[1.0])
    add_points(stage, "/A/two", widths=[1.0])
    add_points(stage, "/B/three", widths=[1.0])
    stage.Save()
    path = tmp_path / "s.usda"
    assert [c.path for c in read_stage(path).clouds] == ["/A/one", "/A/two", "/B/three"]
    assert [c.path for c in read_stage(path, prims=["/B", "/A/one"]).clouds] == [
        "/A/one",
        "/B/three",
    ]
    assert [c.path for c in read_stage(path, prims=["/A", "/A/two"]).clouds] == ["/A/one", "/A/two"]


def test_cloud_and_light_names_are_file_safe_and_unique(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    for path in ["/A/puff", "/B/puff", "/C/Puff", "/D/CON"]:
        add_points(stage, path, widths=[1.0])
    for path in ["/A/sun", "/B/sun"]:
        UsdLux.DistantLight.Define(stage, path).CreateIntensityAttr(1.0)
    stage.Save()
    scene = read_stage(tmp_path / "s.usda")
    names = [cloud.name for cloud in scene.clouds]
    assert names == ["puff", "puff_2", "Puff_3", "CON_"]
    assert len({name.lower() for name in names}) == len(names)
    assert [light.name for light in scene.lights] == ["sun", "sun_2"]


def test_two_distant_lights_with_exposure(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    add_points(stage, "/c", widths=[1.0])
    key = UsdLux.DistantLight.Define(stage, "/key")
    key.CreateColorAttr(Gf.Vec3f(1.0, 0.5, 0.25))
    key.CreateIntensityAttr(3.0)
    key.CreateExposureAttr(2.0)
    key.AddRotateXOp().Set(-90.0)  # −Z turned to point down (−Y)
    fill = UsdLux.DistantLight.Define(stage, "/fill")
    fill.CreateIntensityAttr(0.5)
    fill.CreateExposureAttr(-1.0)
    stage.Save()
    scene = read_stage(tmp_path / "s.usda")
    lights = {light.name: light for light in scene.lights}
    np.testing.assert_allclose(lights["key"].color, [12.0, 6.0, 3.0], rtol=TOL.float32)
    np.testing.assert_allclose(lights["key"].direction, [0.0, -1.0, 0.0], atol=TOL.float32_storage)
    np.testing.assert_allclose(lights["fill"].color, [0.25, 0.25, 0.25], rtol=TOL.float32)
    np.testing.assert_allclose(lights["fill"].direction, [0.0, 0.0, -1.0], atol=TOL.float64)
    assert not scene.default_light


def test_no_light_gives_the_default_sun_and_says_so(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    add_points(stage, "/c", widths=[1.0])
    stage.Save()
    scene = read_stage(tmp_path / "s.usda")
    assert scene.default_light
    np.testing.assert_array_equal(scene.lights[0].direction, default_sun().direction)
    assert any("default sun" in note for note in scene.notes)


def test_usdc_reads_like_usda(tmp_path):
    stage = new_stage(tmp_path / "s.usda", mpu=0.01)
    add_points(stage, "/c", widths=[1.0, 2.0, 3.0])
    stage.Save()
    stage.GetRootLayer().Export(str(tmp_path / "s.usdc"))
    assert Sdf.Layer.FindOrOpen(str(tmp_path / "s.usdc")).GetFileFormat().formatId == "usdc"
    a, b = read_stage(tmp_path / "s.usda"), read_stage(tmp_path / "s.usdc")
    np.testing.assert_array_equal(a.clouds[0].positions, b.clouds[0].positions)
    np.testing.assert_array_equal(a.clouds[0].radii, b.clouds[0].radii)
    assert b.meters_per_unit == 0.01


def test_usdz_package(tmp_path):
    stage = new_stage(tmp_path / "s.usdc")
    add_points(stage, "/c", widths=[1.0])
    stage.Save()
    assert UsdUtils.CreateNewUsdzPackage(
        Sdf.AssetPath(str(tmp_path / "s.usdc")), str(tmp_path / "s.usdz")
    )
    scene = read_stage(tmp_path / "s.usdz")
    np.testing.assert_array_equal(scene.clouds[0].positions, POINTS)


def asset_layer(tmp_path) -> str:
    stage = new_stage(tmp_path / "asset.usda")
    cloud = add_points(stage, "/Cloud", widths=[1.0])
    stage.SetDefaultPrim(cloud.GetPrim())
    stage.Save()
    return "./asset.usda"


@pytest.mark.parametrize("arc", ["reference", "payload", "sublayer"])
def test_composed_stages(tmp_path, arc):
    relative = asset_layer(tmp_path)
    stage = new_stage(tmp_path / "shot.usda")
    if arc == "sublayer":
        stage.GetRootLayer().subLayerPaths.append(relative)
        expected_path, offset = "/Cloud", np.zeros(3)
    else:
        world = UsdGeom.Xform.Define(stage, "/World")
        world.AddTranslateOp().Set(Gf.Vec3d(10.0, 0.0, 0.0))
        held = stage.DefinePrim("/World/held")  # typeless: the Points type comes through the arc
        if arc == "reference":
            held.GetReferences().AddReference(relative)
        else:
            held.GetPayloads().AddPayload(relative)
        expected_path, offset = "/World/held", np.array([10.0, 0.0, 0.0])
    stage.Save()
    scene = read_stage(tmp_path / "shot.usda")
    assert [cloud.path for cloud in scene.clouds] == [expected_path]
    np.testing.assert_array_equal(scene.clouds[0].positions, np.array(POINTS) + offset)


def test_unauthored_stage_metadata_uses_usd_fallbacks(tmp_path):
    stage = Usd.Stage.CreateNew(str(tmp_path / "s.usda"))
    add_points(stage, "/c", widths=[100.0])
    stage.Save()
    scene = read_stage(tmp_path / "s.usda")
    assert (scene.up_axis, scene.meters_per_unit) == ("Y", 0.01)
    np.testing.assert_allclose(scene.clouds[0].radii, 0.5)
    assert any("metersPerUnit not authored" in note for note in scene.notes)


def test_describe_is_json_and_lists_what_was_found_and_skipped(tmp_path):
    stage = new_stage(tmp_path / "s.usda", mpu=0.01)
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    add_points(stage, "/World/cloud", points=[(0, 0, 0), (100, 0, 300)], widths=[20.0, 40.0])
    guide = add_points(stage, "/World/guide", widths=[1.0])
    guide.CreatePurposeAttr(UsdGeom.Tokens.guide)
    UsdLux.DistantLight.Define(stage, "/World/sun").CreateIntensityAttr(2.0)
    stage.Save()
    summary = json.loads(json.dumps(describe(read_stage(tmp_path / "s.usda"))))
    (cloud,) = summary["clouds"]
    assert cloud["path"] == "/World/cloud" and cloud["count"] == 2
    # Baked space: source z 300 cm → y 3 m; source y 0 → z 0; widths 20, 40 cm → radii 0.1, 0.2 m.
    np.testing.assert_allclose(cloud["bounds"]["min"], [-0.1, -0.1, -0.2])
    np.testing.assert_allclose(cloud["bounds"]["max"], [1.2, 3.2, 0.2])
    np.testing.assert_allclose([cloud["radius"]["min"], cloud["radius"]["max"]], [0.1, 0.2])
    assert summary["source_up_axis"] == "Z" and summary["source_meters_per_unit"] == 0.01
    assert summary["lights"][0]["path"] == "/World/sun" and not summary["default_light"]
    assert summary["skipped"] == [{"path": "/World/guide", "why": summary["skipped"][0]["why"]}]
    assert "guide" in summary["skipped"][0]["why"]
    assert summary["time"] == "default"


def test_primvars_widths_win_over_widths_and_time_samples_are_read(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    prim = add_points(stage, "/c")
    prim.GetWidthsAttr().Set([9.0])
    widths = UsdGeom.PrimvarsAPI(prim).CreatePrimvar(
        "widths", Sdf.ValueTypeNames.FloatArray, "vertex"
    )
    widths.Set([2.0, 2.0, 2.0], 1.0)
    widths.Set([4.0, 4.0, 4.0], 3.0)
    stage.Save()
    np.testing.assert_array_equal(
        read_stage(tmp_path / "s.usda", time=2.0).clouds[0].radii, [1.5] * 3
    )
    scene = read_stage(tmp_path / "s.usda")  # primvars:widths has only samples: first sample
    assert scene.time == 1.0
    np.testing.assert_array_equal(scene.clouds[0].radii, [1.0] * 3)


def test_unauthored_intensity_and_colour_temperature(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    add_points(stage, "/c", widths=[1.0])
    light = UsdLux.DistantLight.Define(stage, "/warm")
    light.CreateEnableColorTemperatureAttr(True)
    light.CreateColorTemperatureAttr(3000.0)
    stage.Save()
    scene = read_stage(tmp_path / "s.usda")
    expected = np.array(UsdLux.BlackbodyTemperatureAsRgb(3000.0))
    np.testing.assert_allclose(scene.lights[0].color, expected, rtol=TOL.float32)
    assert expected[0] > expected[2]  # 3000 K is reddish
    assert any("/warm" in note and "intensity not authored" in note for note in scene.notes)


def test_points_inside_instances_are_read_as_instance_proxies(tmp_path):
    asset = new_stage(tmp_path / "asset.usda")
    UsdGeom.Xform.Define(asset, "/Asset")
    add_points(asset, "/Asset/puff", widths=[1.0])
    asset.SetDefaultPrim(asset.GetPrimAtPath("/Asset"))
    asset.Save()
    stage = new_stage(tmp_path / "shot.usda")
    for name, x in [("i1", 0.0), ("i2", 100.0)]:
        holder = UsdGeom.Xform.Define(stage, f"/World/{name}")
        holder.AddTranslateOp().Set(Gf.Vec3d(x, 0.0, 0.0))
        holder.GetPrim().GetReferences().AddReference("./asset.usda")
        holder.GetPrim().SetInstanceable(True)
    stage.Save()
    scene = read_stage(tmp_path / "shot.usda")
    assert [(c.path, c.name) for c in scene.clouds] == [
        ("/World/i1/puff", "puff"),
        ("/World/i2/puff", "puff_2"),
    ]
    np.testing.assert_array_equal(scene.clouds[1].positions, np.array(POINTS) + [100.0, 0, 0])
