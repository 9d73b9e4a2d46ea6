"""fly/objects.py: an object inside a cloud splits it: back half, object, front half (runtime
spec), the object read from USD as a box at its centre."""

from __future__ import annotations

import numpy as np
import pytest
from pxr import Gf, Usd, UsdGeom

from cloudbake.fly.render import FlyRenderer
from cloudbake.generate import sun
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.tolerances import TOL
from cloudbake.usd.objects import read_objects
from tests.clouds import cumulus_cloud
from tests.fly_views import HEIGHT, WIDTH, view

CENTRE_Z = -400.0


def _aircraft(tmp_path, z):
    stage = Usd.Stage.CreateNew(str(tmp_path / "objects.usda"))
    UsdGeom.SetStageUpAxis(stage, "Y")
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    cube = UsdGeom.Cube.Define(stage, "/World/Aircraft")
    cube.GetSizeAttr().Set(12.0)
    cube.AddTranslateOp().Set(Gf.Vec3d(0.0, 0.0, z))
    cube.GetDisplayColorAttr().Set([(1.0, 0.0, 0.0)])
    stage.GetRootLayer().Save()
    return read_objects(str(tmp_path / "objects.usda"))


def _renderer(ctx, objects):
    cloud = cumulus_cloud(300, seed=2, size=100.0)
    cloud.positions += np.array([0.0, 0.0, CENTRE_Z]) - cloud.bounding_sphere()[0]
    lit = shade(ctx, cloud, [sun()], ModelParams()).lit
    return FlyRenderer(ctx, [cloud], [sun()], [lit], ModelParams(), WIDTH, HEIGHT, 0.125,
                       objects)


def test_reads_a_cube_as_a_box_at_its_centre(tmp_path):
    (obj,) = _aircraft(tmp_path, CENTRE_Z)
    assert np.allclose(obj.position, [0, 0, CENTRE_Z]) and obj.triangles.shape == (12, 3, 3)
    assert np.allclose(obj.triangles.reshape(-1, 3).max(axis=0), [6, 6, CENTRE_Z + 6])


@pytest.mark.parametrize("mode", ["dynamic", "direct"])
def test_an_object_inside_splits_and_shows_through_the_front_half(ctx, tmp_path, mode):
    renderer = _renderer(ctx, _aircraft(tmp_path, CENTRE_Z))
    alone = _renderer(ctx, [])
    try:
        v = view((0.0, 0.0, 0.0))
        stats = renderer.render(v, mode)
        split = renderer.read()
        alone.render(v, mode)
        cloud_only = alone.read()
        renderer.render(v, "direct")
        reference = renderer.read()
    finally:
        renderer.release()
        alone.release()
    assert stats.split_impostors == 1
    middle = split[HEIGHT // 2, WIDTH // 2]
    # Opaque behind the front half, and redder than the cloud alone: seen through it.
    assert middle[3] == pytest.approx(1.0, abs=TOL.float32)
    assert middle[0] - middle[2] > cloud_only[HEIGHT // 2, WIDTH // 2, 0] - \
        cloud_only[HEIGHT // 2, WIDTH // 2, 2] + 0.05
    # The front half still covers the object: it is not drawn over the whole cloud.
    assert middle[0] < 0.95 * (0.25 + 1.0)
    assert float(np.sqrt(np.mean((split - reference) ** 2))) < 0.01
