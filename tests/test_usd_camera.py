"""Which camera a flight follows and at which time codes (the views themselves, lens, axes and
units: tests/test_fly_camera.py)."""

from __future__ import annotations

import pytest
from pxr import Gf, Usd, UsdGeom

from cloudbake.errors import CloudbakeError
from cloudbake.usd.camera import find_camera, frame_times
from tests.stages import new_stage


@pytest.fixture
def stage(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    UsdGeom.Xform.Define(stage, "/World")
    UsdGeom.Camera.Define(stage, "/World/first")
    UsdGeom.Camera.Define(stage, "/World/second")
    return stage


def test_the_named_camera_or_else_the_first(stage):
    assert find_camera(stage, "s.usda", "/World/second").GetPath() == "/World/second"
    assert find_camera(stage, "s.usda", None).GetPath() == "/World/first"


@pytest.mark.parametrize("path", ["/World", "/World/nothing", "World/first"])
def test_a_path_that_is_not_a_camera_is_refused_naming_it(stage, path):
    with pytest.raises(CloudbakeError, match="no UsdGeom.Camera at this path") as caught:
        find_camera(stage, "s.usda", path)
    assert (caught.value.file, caught.value.prim) == ("s.usda", path)


def test_no_camera_at_all_is_none(tmp_path):
    assert find_camera(new_stage(tmp_path / "empty.usda"), "empty.usda", None) is None


def test_frames_span_every_sample_of_the_camera_its_parents_and_the_objects(stage):
    camera = stage.GetPrimAtPath("/World/second")
    op = UsdGeom.Xformable(stage.GetPrimAtPath("/World")).AddTranslateOp()
    op.Set(Gf.Vec3d(0, 0, 0), 2.0)
    op.Set(Gf.Vec3d(0, 0, 1), 6.0)
    UsdGeom.Camera(camera).GetFocalLengthAttr().Set(35.0, 4.0)
    assert frame_times(stage, camera, None) == [2.0, 3.0, 4.0, 5.0, 6.0]  # one per time code
    assert frame_times(stage, camera, 3) == [2.0, 4.0, 6.0]  # evenly, ends included
    assert frame_times(stage, camera, 1) == [2.0]
    assert frame_times(stage, camera, 2, also=[10.0]) == [2.0, 10.0]


def test_a_still_camera_flies_at_the_default_time(stage):
    camera = stage.GetPrimAtPath("/World/first")
    for frames, count in ((None, 1), (3, 3)):
        times = frame_times(stage, camera, frames)
        assert len(times) == count
        assert all(Usd.TimeCode(t).IsDefault() for t in times)  # the default time code (NaN)
