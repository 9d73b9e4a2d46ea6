"""usd/camera.py for fly: a UsdGeom.Camera's samples, lens, up axis and units (the
generated paths: test_fly_path.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pxr import Gf, Usd, UsdGeom

from cloudbake.errors import CloudbakeError
from cloudbake.usd.camera import camera_views


def _stage(path, up="Z", mpu=0.01):
    stage = Usd.Stage.CreateNew(str(path))
    UsdGeom.SetStageUpAxis(stage, up)
    UsdGeom.SetStageMetersPerUnit(stage, mpu)
    UsdGeom.Xform.Define(stage, "/World")
    cam = UsdGeom.Camera.Define(stage, "/World/Cam")
    translate = cam.AddTranslateOp()
    translate.Set(Gf.Vec3d(100.0, 200.0, 300.0), 1.0)
    translate.Set(Gf.Vec3d(500.0, 200.0, 300.0), 5.0)
    cam.AddRotateXOp().Set(90.0)  # the usual Z-up camera: looks along stage +Y, up stage +Z
    cam.GetFocalLengthAttr().Set(50.0)
    cam.GetVerticalApertureAttr().Set(24.0)
    cam.GetClippingRangeAttr().Set(Gf.Vec2f(10.0, 1e5))
    stage.GetRootLayer().Save()
    return str(path)


def test_usd_camera_samples_lens_axes_and_units(tmp_path):
    path, times, views = camera_views(_stage(tmp_path / "c.usda"), None, None, 160, 90)
    assert path == "/World/Cam" and times == [1.0, 2.0, 3.0, 4.0, 5.0]
    # Z-up → Y-up is (x, y, z) → (x, z, −y); centimetres → metres.
    assert np.allclose(views[0].eye, [1.0, 3.0, -2.0])
    assert np.allclose(views[2].eye, [3.0, 3.0, -2.0])  # halfway: linear interpolation
    assert np.allclose(views[0].forward, [0, 0, -1]) and np.allclose(views[0].up, [0, 1, 0])
    assert views[0].fov_y_deg == pytest.approx(math.degrees(2 * math.atan(12.0 / 50.0)))
    assert views[0].near == pytest.approx(0.1) and views[0].far == pytest.approx(1000.0)


def test_frames_option_resamples_evenly(tmp_path):
    _, times, views = camera_views(_stage(tmp_path / "c.usda", up="Y", mpu=1.0), None, 3,
                                   160, 90)
    assert times == [1.0, 3.0, 5.0]
    assert np.allclose(views[1].eye, [300.0, 200.0, 300.0])  # Y up, metres: unchanged
    assert np.allclose(views[1].forward, [0, 1, 0])  # rotateX 90 in a Y-up stage looks up


def test_a_named_prim_that_is_not_a_camera_is_an_error(tmp_path):
    with pytest.raises(CloudbakeError, match="/World.*no UsdGeom.Camera"):
        camera_views(_stage(tmp_path / "c.usda"), "/World", None, 160, 90)
