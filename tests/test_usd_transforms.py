"""World positions, radii and light directions through full transform stacks, checked against
matrices composed here in numpy (column vectors), not through pxr's transform code."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pxr import Gf, Usd, UsdGeom, UsdLux

from cloudbake.tolerances import TOL
from cloudbake.usd import read_stage
from tests.stages import new_stage

LOCAL = np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 20.0, 0.0], [3.0, -4.0, 50.0]])
Z_TO_Y = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def translate(t) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = t
    return m


def scale(s) -> np.ndarray:
    return np.diag([*s, 1.0])


def rotate(axis: int, degrees: float) -> np.ndarray:
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    m = np.eye(4)
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def rotate_xyz(angles) -> np.ndarray:
    """USD rotateXYZ: about X first, then Y, then Z."""
    return rotate(2, angles[2]) @ rotate(1, angles[1]) @ rotate(0, angles[0])


def quaternion(w, x, y, z) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]
    return m


def apply(m: np.ndarray, points: np.ndarray) -> np.ndarray:
    return points @ m[:3, :3].T + m[:3, 3]


ORIENT = tuple(np.array([0.8, 0.2, -0.3, 0.4]) / math.sqrt(0.93))  # USD expects unit quaternions
MATRIX = np.array(  # a column-vector matrix: shear, rotation and translation
    [[0.0, -1.5, 0.2, 7.0], [1.5, 0.0, 0.0, -2.0], [0.0, 0.3, 1.5, 4.0], [0.0, 0.0, 0.0, 1.0]]
)


#: Double-precision ops, so the only float32 values are the (exactly representable) points.
DOUBLE = UsdGeom.XformOp.PrecisionDouble


def build_nested(stage: Usd.Stage) -> dict[str, np.ndarray]:
    """Nested Xforms with every op kind; returns the expected stage-space world matrices."""
    world = UsdGeom.Xform.Define(stage, "/World")
    world.AddTranslateOp().Set(Gf.Vec3d(1000.0, -200.0, 30.0))
    world.AddRotateXYZOp(DOUBLE).Set(Gf.Vec3d(10.0, 20.0, 30.0))
    world.AddScaleOp(DOUBLE).Set(Gf.Vec3d(2.0, 2.0, 2.0))
    m_world = translate([1000.0, -200.0, 30.0]) @ rotate_xyz([10.0, 20.0, 30.0]) @ scale([2.0] * 3)

    group = UsdGeom.Xform.Define(stage, "/World/group")
    group.AddOrientOp(DOUBLE).Set(Gf.Quatd(float(ORIENT[0]), Gf.Vec3d(*map(float, ORIENT[1:]))))
    group.AddTransformOp().Set(Gf.Matrix4d(MATRIX.T.tolist()))  # USD stores row-vector matrices
    group.AddRotateZOp(DOUBLE).Set(-45.0)
    m_group = m_world @ quaternion(*ORIENT) @ MATRIX @ rotate(2, -45.0)

    cloud = UsdGeom.Points.Define(stage, "/World/group/cloud")
    cloud.AddTranslateOp().Set(Gf.Vec3d(5.0, 6.0, 7.0))
    cloud.AddScaleOp(DOUBLE).Set(Gf.Vec3d(3.0, 3.0, 3.0))
    cloud.GetPointsAttr().Set(LOCAL.tolist())
    cloud.GetWidthsAttr().Set([2.0] * len(LOCAL))
    m_cloud = m_group @ translate([5.0, 6.0, 7.0]) @ scale([3.0] * 3)

    reset = UsdGeom.Points.Define(stage, "/World/group/reset")
    reset.SetResetXformStack(True)
    reset.AddTranslateOp().Set(Gf.Vec3d(-50.0, 0.0, 0.0))
    reset.GetPointsAttr().Set(LOCAL.tolist())
    m_reset = translate([-50.0, 0.0, 0.0])

    sun = UsdLux.DistantLight.Define(stage, "/World/group/sun")
    sun.AddRotateXOp(DOUBLE).Set(-60.0)
    m_sun = m_group @ rotate(0, -60.0)
    return {"cloud": m_cloud, "reset": m_reset, "sun": m_sun}


@pytest.fixture
def zup_cm(tmp_path):
    path = tmp_path / "zup_cm.usda"
    stage = new_stage(path, "Z", 0.01)
    expected = build_nested(stage)
    stage.Save()
    return path, expected


def test_nested_transforms_in_a_z_up_centimetre_stage(zup_cm):
    path, expected = zup_cm
    scene = read_stage(path)
    assert (scene.up_axis, scene.meters_per_unit) == ("Z", 0.01)
    clouds = {cloud.name: cloud for cloud in scene.clouds}
    for name in ("cloud", "reset"):
        world = apply(expected[name], LOCAL)
        baked = world @ Z_TO_Y.T * 0.01
        np.testing.assert_allclose(clouds[name].positions, baked, rtol=TOL.float64_far,
                                   atol=TOL.float64_far)


def test_radii_follow_the_world_scale_and_units(zup_cm):
    path, expected = zup_cm
    scene = read_stage(path)
    cloud = next(c for c in scene.clouds if c.name == "cloud")
    scale_factor = abs(np.linalg.det(expected["cloud"][:3, :3])) ** (1 / 3)
    np.testing.assert_allclose(cloud.radii, 1.0 * scale_factor * 0.01, rtol=TOL.float64_far)
    # MATRIX shears, so the scale is not uniform and the reader says what it did.
    assert any("non-uniform scale" in note and "/World/group/cloud" in note for note in scene.notes)


def test_light_direction_is_local_minus_z_in_world_then_y_up(zup_cm):
    path, expected = zup_cm
    scene = read_stage(path)
    (light,) = scene.lights
    d = expected["sun"][:3, :3] @ np.array([0.0, 0.0, -1.0])
    d = Z_TO_Y @ (d / np.linalg.norm(d))
    np.testing.assert_allclose(light.direction, d, atol=TOL.float64)
    assert light.path == "/World/group/sun" and not scene.default_light


def test_up_axis_conversion_keeps_handedness(zup_cm):
    path, _ = zup_cm
    cloud = next(c for c in read_stage(path).clouds if c.name == "reset")
    # Source +Z (up) must come out as baked +Y, source +Y as baked −Z.
    origin, x_axis, y_axis = cloud.positions[0], cloud.positions[1], cloud.positions[2]
    np.testing.assert_allclose(x_axis - origin, [0.1, 0.0, 0.0], atol=TOL.float64)
    np.testing.assert_allclose(y_axis - origin, [0.0, 0.0, -0.2], atol=TOL.float64)
    np.testing.assert_allclose(cloud.positions[3] - origin, [0.03, 0.5, 0.04], atol=TOL.float64)


def timed_stage(path, with_default: bool) -> None:
    stage = new_stage(path, "Y", 1.0)
    xform = UsdGeom.Xform.Define(stage, "/World")
    op = xform.AddTranslateOp()
    op.Set(Gf.Vec3d(0.0, 0.0, 0.0), 2.0)
    op.Set(Gf.Vec3d(100.0, 0.0, 0.0), 6.0)
    points = UsdGeom.Points.Define(stage, "/World/cloud").GetPointsAttr()
    points.Set([(0.0, 0.0, 0.0), (0.0, 10.0, 0.0)], 2.0)
    points.Set([(0.0, 0.0, 0.0), (0.0, 30.0, 0.0)], 6.0)
    if with_default:
        points.Set([(7.0, 7.0, 7.0), (8.0, 8.0, 8.0)])
        op.Set(Gf.Vec3d(0.0, 0.0, 0.0))
    stage.Save()


@pytest.mark.parametrize(
    ("time", "x", "y"), [(2.0, 0.0, 10.0), (6.0, 100.0, 30.0), (3.0, 25.0, 15.0)]
)
def test_time_sampled_points_and_transforms(tmp_path, time, x, y):
    path = tmp_path / "timed.usda"
    timed_stage(path, with_default=False)
    scene = read_stage(path, time=time)
    # USD interpolates time samples linearly (held before the first, after the last).
    np.testing.assert_allclose(scene.clouds[0].positions, [[x, 0.0, 0.0], [x, y, 0.0]])
    assert scene.time == time


def test_no_time_falls_back_to_the_first_sample(tmp_path):
    path = tmp_path / "timed.usda"
    timed_stage(path, with_default=False)
    scene = read_stage(path)
    assert scene.time == 2.0
    np.testing.assert_allclose(scene.clouds[0].positions, [[0.0, 0.0, 0.0], [0.0, 10.0, 0.0]])
    assert any("first time sample" in note for note in scene.notes)


def test_no_time_reads_authored_default_values(tmp_path):
    path = tmp_path / "timed.usda"
    timed_stage(path, with_default=True)
    scene = read_stage(path)
    assert scene.time is None
    np.testing.assert_allclose(scene.clouds[0].positions, [[7.0, 7.0, 7.0], [8.0, 8.0, 8.0]])


def test_far_from_origin_keeps_float64_precision(tmp_path):
    path = tmp_path / "far.usda"
    stage = new_stage(path, meters_per_unit=1.0)
    points = UsdGeom.Points.Define(stage, "/far")
    points.AddTranslateOp().Set(Gf.Vec3d(123456.789, 0.0, -98765.4321))
    points.GetPointsAttr().Set([(0.0, 0.0, 0.0), (0.001, 0.0, 0.0)])
    stage.Save()
    cloud = read_stage(path).clouds[0]
    np.testing.assert_allclose(
        cloud.positions[1] - cloud.positions[0], [0.001, 0.0, 0.0], rtol=TOL.float32
    )
    assert cloud.positions[0, 0] == 123456.789
