"""The shade layer composed over its input, and Points stages written and read back."""

from __future__ import annotations

import numpy as np
import pytest
from pxr import Sdf, Usd, UsdGeom, UsdLux

from cloudbake.scene import Cloud, Light
from cloudbake.tolerances import TOL
from cloudbake.usd import read_stage, write_points_stage, write_shade_layer
from tests.stages import new_stage


def make_input(tmp_path) -> str:
    """A Z-up stage of two clouds (one nested) and two lights, written by hand with pxr."""
    path = tmp_path / "in" / "clouds.usda"
    path.parent.mkdir()
    stage = new_stage(path, "Z")
    for prim_path, n in [("/World/a", 3), ("/World/group/b", 5)]:
        points = UsdGeom.Points.Define(stage, prim_path)
        points.GetPointsAttr().Set([(float(i), 0.0, 0.0) for i in range(n)])
        points.GetWidthsAttr().Set([1.0])
    UsdLux.DistantLight.Define(stage, "/World/key").CreateIntensityAttr(1.0)
    UsdLux.DistantLight.Define(stage, "/World/fill").CreateIntensityAttr(0.5)
    stage.Save()
    return str(path)


def shade_values(scene):
    rng = np.random.default_rng(7)
    lit, color, opacity = {}, {}, {}
    for cloud in scene.clouds:
        n = len(cloud)
        lit[cloud.path] = rng.uniform(0.0, 1.0, (len(scene.lights), n, 3)).astype(np.float32)
        color[cloud.path] = rng.uniform(0.0, 1.0, (n, 3)).astype(np.float32)
        opacity[cloud.path] = rng.uniform(0.0, 1.0, n).astype(np.float32)
    return lit, color, opacity


def test_shade_layer_composes_over_the_input(tmp_path):
    source = make_input(tmp_path)
    scene = read_stage(source)
    lit, color, opacity = shade_values(scene)
    layer_path = tmp_path / "out" / "particles.usda"
    layer_path.parent.mkdir()
    write_shade_layer(layer_path, scene, lit, color, opacity)

    # A session stage: the shade layer as the stronger sublayer over the input.
    root = Sdf.Layer.CreateAnonymous(".usda")
    root.subLayerPaths.append(str(layer_path))
    root.subLayerPaths.append(source)
    stage = Usd.Stage.Open(root)
    for cloud in scene.clouds:
        api = UsdGeom.PrimvarsAPI(stage.GetPrimAtPath(cloud.path))
        assert stage.GetPrimAtPath(cloud.path).IsA(UsdGeom.Points)  # the input's def survives
        for k, light in enumerate(scene.lights):
            primvar = api.GetPrimvar(f"cloudbake:lit:{light.name}")
            assert primvar.GetTypeName() == Sdf.ValueTypeNames.Color3fArray
            assert primvar.GetInterpolation() == UsdGeom.Tokens.vertex
            np.testing.assert_array_equal(np.array(primvar.Get()), lit[cloud.path][k])
        display = api.GetPrimvar("displayColor")
        assert display.GetInterpolation() == UsdGeom.Tokens.vertex
        np.testing.assert_array_equal(np.array(display.Get()), color[cloud.path])
        alpha = api.GetPrimvar("displayOpacity")
        assert alpha.GetTypeName() == Sdf.ValueTypeNames.FloatArray
        np.testing.assert_array_equal(np.array(alpha.Get()), opacity[cloud.path])


def test_shade_layer_is_overs_only_deterministic_and_relocatable(tmp_path):
    source = make_input(tmp_path)
    scene = read_stage(source)
    values = shade_values(scene)
    first, second = tmp_path / "one.usda", tmp_path / "two.usda"
    write_shade_layer(first, scene, *values)
    write_shade_layer(second, scene, *values)
    text = first.read_text()
    assert first.read_bytes() == second.read_bytes()
    assert str(tmp_path) not in text and "doc" not in text
    layer = Sdf.Layer.FindOrOpen(str(first))
    specs = []
    layer.Traverse(Sdf.Path.absoluteRootPath, specs.append)
    prims = [layer.GetPrimAtPath(p) for p in specs if p.IsPrimPath()]
    assert prims and all(spec.specifier == Sdf.SpecifierOver for spec in prims)
    assert {spec.path.pathString for spec in prims} >= {"/World/a", "/World/group/b"}


def test_shade_layer_rejects_wrong_shapes(tmp_path):
    scene = read_stage(make_input(tmp_path))
    lit, color, opacity = shade_values(scene)
    lit["/World/a"] = lit["/World/a"][:1]  # one light missing
    with pytest.raises(ValueError, match="lit"):
        write_shade_layer(tmp_path / "x.usda", scene, lit, color, opacity)


def sample_clouds(offset=0.0):
    rng = np.random.default_rng(3)
    n = 6
    plain = Cloud.from_arrays(
        "plain", rng.normal(size=(n, 3)) * 50 + offset, rng.uniform(1, 5, n), path="/World/plain"
    )
    rich = Cloud.from_arrays(
        "rich",
        rng.normal(size=(n, 3)) * 20 + offset,
        rng.uniform(1, 5, n),
        path="/World/sub/rich",
        opacity=rng.uniform(0.2, 1.0, n),
        tint=[0.9, 0.8, 0.7],
        albedo=rng.uniform(0.5, 1.0, n),
        density=2.0,
    )
    d = np.array([0.2, -0.9, 0.4])
    lights = [
        Light("key", "/World/key", d / np.linalg.norm(d), np.array([3.0, 2.0, 1.0])),
        Light("top", "", np.array([0.0, -1.0, 0.0]), np.array([0.5, 0.5, 0.5])),
        Light("back", "/World/back", np.array([0.0, 0.0, 1.0]), np.array([1.0, 1.0, 1.0])),
    ]
    return [plain, rich], lights


@pytest.mark.parametrize(("up_axis", "mpu", "offset"), [("Y", 1.0, 0.0), ("Z", 0.01, 1e5)])
def test_points_stage_round_trip(tmp_path, up_axis, mpu, offset):
    clouds, lights = sample_clouds(offset)
    path = tmp_path / "gen.usda"
    write_points_stage(path, clouds, lights, up_axis=up_axis, meters_per_unit=mpu)
    scene = read_stage(path)
    assert (scene.up_axis, scene.meters_per_unit) == (up_axis, mpu)
    assert [c.path for c in scene.clouds] == [c.path for c in clouds]
    for got, want in zip(scene.clouds, clouds, strict=True):
        # float32 points relative to a float64 centre: ~1e-7 of the cloud size, not of 1e5.
        np.testing.assert_allclose(got.positions, want.positions, rtol=0, atol=TOL.points_m)
        for field in ("radii", "opacity", "tint", "albedo", "density"):
            np.testing.assert_allclose(getattr(got, field), getattr(want, field), rtol=TOL.float32)
    read = {light.name: light for light in scene.lights}
    assert sorted(read) == ["back", "key", "top"]
    for want in lights:
        # quatf orientation: float32 components.
        np.testing.assert_allclose(read[want.name].direction, want.direction, atol=TOL.float32)
        np.testing.assert_allclose(read[want.name].color, want.color, rtol=TOL.float32)
    assert read["top"].path == "/Lights/top"


def test_points_stage_writes_primvars_only_when_not_default(tmp_path):
    clouds, lights = sample_clouds()
    path = tmp_path / "gen.usda"
    write_points_stage(path, clouds, lights)
    stage = Usd.Stage.Open(str(path))
    plain = UsdGeom.PrimvarsAPI(stage.GetPrimAtPath("/World/plain"))
    rich = UsdGeom.PrimvarsAPI(stage.GetPrimAtPath("/World/sub/rich"))
    assert [p.GetPrimvarName() for p in plain.GetPrimvarsWithAuthoredValues()] == []
    authored = {
        str(p.GetPrimvarName()): p.GetInterpolation() for p in rich.GetPrimvarsWithAuthoredValues()
    }
    assert authored == {
        "displayOpacity": "vertex",
        "displayColor": "constant",
        "cloudbake:albedo": "vertex",
        "cloudbake:density": "constant",
    }
    assert UsdGeom.Points(stage.GetPrimAtPath("/World/plain")).GetWidthsAttr().Get() is not None


def test_points_stage_is_deterministic(tmp_path):
    clouds, lights = sample_clouds(1e5)
    write_points_stage(tmp_path / "a.usda", clouds, lights, up_axis="Z")
    write_points_stage(tmp_path / "b.usda", clouds, lights, up_axis="Z")
    assert (tmp_path / "a.usda").read_bytes() == (tmp_path / "b.usda").read_bytes()
    assert str(tmp_path) not in (tmp_path / "a.usda").read_text()


def test_a_layer_that_cannot_be_written_is_one_clear_error(tmp_path):
    """On a full disk USD raises its write errors as text (Tf.ErrorException): they become
    one CloudbakeError naming the file and the system's reason. A 16 KiB tmpfs (root only;
    else skipped, saying why)."""
    import subprocess

    from cloudbake.errors import CloudbakeError

    disk = tmp_path / "disk"
    disk.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=16k", "tmpfs", str(disk)],
                             capture_output=True, text=True)
    if mounted.returncode:
        pytest.skip(f"a full disk needs a tmpfs mount (root): {mounted.stderr.strip()}")
    try:
        cloud = Cloud.from_arrays("c", np.random.default_rng(2).random((4000, 3)), 0.1)
        with pytest.raises(CloudbakeError, match="cannot write the USD layer .*No space left"):
            write_points_stage(disk / "big.usda", [cloud], [])
    finally:
        subprocess.run(["umount", "-l", str(disk)], check=True)
