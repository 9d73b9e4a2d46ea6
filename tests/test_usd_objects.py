"""The objects the runtime draws among the clouds, read from real stages: boxes for any Gprim,
fanned triangles for a Mesh, baked space, visibility, and what is animated and when.

(Objects splitting clouds in flight: tests/test_fly_animated_objects.py.)
"""

from __future__ import annotations

import numpy as np
import pytest
from pxr import Gf, UsdGeom

from cloudbake.usd.objects import ObjectTrack, read_objects, varying_times
from tests.stages import add_points, new_stage


def _save(stage) -> str:
    stage.Save()
    return stage.GetRootLayer().realPath


def test_a_cube_is_its_world_box_and_clouds_are_not_objects(tmp_path):
    stage = new_stage(tmp_path / "s.usda", up_axis="Y", meters_per_unit=1.0)
    cube = UsdGeom.Cube.Define(stage, "/World/box")
    cube.CreateSizeAttr(2.0)
    cube.AddTranslateOp().Set(Gf.Vec3d(10.0, 0.0, 0.0))
    cube.CreateDisplayColorAttr([(1.0, 0.0, 0.0)])
    add_points(stage, "/World/cloud")
    (box,) = read_objects(_save(stage))
    assert box.path == "/World/box" and box.visible
    np.testing.assert_allclose(box.position, [10.0, 0.0, 0.0])
    assert box.triangles.shape == (12, 3, 3)
    np.testing.assert_allclose(box.triangles.min(axis=(0, 1)), [9.0, -1.0, -1.0])
    np.testing.assert_allclose(box.triangles.max(axis=(0, 1)), [11.0, 1.0, 1.0])
    assert box.color.tolist() == [1.0, 0.0, 0.0]


def test_a_mesh_is_fanned_into_triangles_in_baked_space(tmp_path):
    stage = new_stage(tmp_path / "s.usda", up_axis="Z", meters_per_unit=0.01)
    mesh = UsdGeom.Mesh.Define(stage, "/quad")
    mesh.CreatePointsAttr([(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0)])  # cm, z up
    mesh.CreateFaceVertexCountsAttr([4])
    mesh.CreateFaceVertexIndicesAttr([0, 1, 2, 3])
    (quad,) = read_objects(_save(stage))
    # Z up, cm → Y up, m: (x, y, z) → (x, z, −y) / 100; the fan is (0, 1, 2), (0, 2, 3).
    expected = np.array([[[0, 0, 0], [1, 0, 0], [1, 0, -1]], [[0, 0, 0], [1, 0, -1], [0, 0, -1]]])
    np.testing.assert_allclose(quad.triangles, expected, atol=1e-12)
    np.testing.assert_allclose(quad.position, [0.5, 0.0, -0.5], atol=1e-12)
    np.testing.assert_allclose(quad.color, [0.6, 0.6, 0.62])  # no displayColor: grey


def test_an_invisible_object_is_not_read(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    UsdGeom.Sphere.Define(stage, "/ghost").CreateVisibilityAttr(UsdGeom.Tokens.invisible)
    assert read_objects(_save(stage)) == []


def test_what_varies_and_when(tmp_path):
    stage = new_stage(tmp_path / "s.usda")
    still = UsdGeom.Cube.Define(stage, "/still")
    parent = UsdGeom.Xform.Define(stage, "/moving")
    op = parent.AddTranslateOp()
    op.Set(Gf.Vec3d(0, 0, 0), 1.0)
    op.Set(Gf.Vec3d(5, 0, 0), 4.0)
    child = UsdGeom.Cube.Define(stage, "/moving/child")
    child.CreateSizeAttr().Set(1.0, 2.0)
    child.GetSizeAttr().Set(3.0, 6.0)
    assert varying_times(still.GetPrim()) is None
    assert varying_times(child.GetPrim()) == [1.0, 2.0, 4.0, 6.0]


@pytest.mark.parametrize("hide_at", [None, 3.0])
def test_the_track_reads_still_objects_once_and_animated_ones_per_frame(tmp_path, hide_at):
    stage = new_stage(tmp_path / "s.usda", up_axis="Y", meters_per_unit=1.0)
    UsdGeom.Cube.Define(stage, "/still")
    mover = UsdGeom.Cube.Define(stage, "/mover")
    op = mover.AddTranslateOp()
    op.Set(Gf.Vec3d(0, 0, 0), 1.0)
    op.Set(Gf.Vec3d(10, 0, 0), 3.0)
    if hide_at is not None:
        mover.CreateVisibilityAttr().Set(UsdGeom.Tokens.inherited, 1.0)
        mover.GetVisibilityAttr().Set(UsdGeom.Tokens.invisible, hide_at)
    track = ObjectTrack(_save(stage))
    assert track.animated and track.times == [1.0, 3.0]
    first, last = track.at(1.0), track.at(3.0)
    assert [o.path for o in first] == [o.path for o in last] == ["/still", "/mover"]
    assert first[0] is last[0]  # read once
    np.testing.assert_allclose(first[1].position, [0.0, 0.0, 0.0])
    if hide_at is None:
        np.testing.assert_allclose(last[1].position, [10.0, 0.0, 0.0])
    else:
        assert not last[1].visible and last[1].triangles.shape == (0, 3, 3)
