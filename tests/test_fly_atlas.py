"""fly/atlas.py (`--mode atlas`): a baked cloud drawn by GL against atlas/runtime.py's numpy
reconstruction of the same view, and a `--bake` folder refused before any work."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from cloudbake.atlas.images import read_image
from cloudbake.atlas.runtime import reconstruct
from cloudbake.errors import CloudbakeError
from cloudbake.fly.atlas import AtlasDrawer, check_baked
from cloudbake.generate import sun
from cloudbake.gl.target import FloatTarget
from cloudbake.tolerances import TOL
from tests.clouds import cumulus_cloud


@pytest.fixture(scope="module")
def baked(tmp_path_factory):
    from cloudbake.bake import bake_stage
    from cloudbake.config import BakeOptions
    from cloudbake.usd.write import write_points_stage

    folder = tmp_path_factory.mktemp("fly_atlas")
    cloud = cumulus_cloud(200, seed=3, size=100.0)
    write_points_stage(folder / "cloud.usda", [cloud], [sun()])
    options = replace(BakeOptions(), frames=4, tile=32, format=("exr",),
                      maps=())  # the plain blend (tests/test_depth_runtimes.py: parallax)
    bake_stage(str(folder / "cloud.usda"), str(folder / "bake"), options)
    return folder / "bake", cloud


def _projection_filling(centre: np.ndarray, basis: np.ndarray, radius: float) -> np.ndarray:
    """Eye-relative positions → clip, sending the square 2R across through `centre` in the
    plane of basis rows 0 and 1 onto the whole viewport (x, y in [-1, 1], z = 0)."""
    m = np.zeros((4, 4))
    m[0, :3], m[0, 3] = basis[0] / radius, -basis[0] @ centre / radius
    m[1, :3], m[1, 3] = basis[1] / radius, -basis[1] @ centre / radius
    m[3, 3] = 1.0
    return m


@pytest.mark.parametrize("offset", [(300.0, 200.0, 900.0), (-700.0, 400.0, -250.0)])
def test_a_baked_cloud_draws_as_the_runtime_reconstructs_it(ctx, baked, offset):
    folder, cloud = baked
    manifest = json.loads((folder / cloud.name / "atlas.json").read_text())
    drawer = AtlasDrawer(ctx, folder, [cloud])
    one = drawer.baked[0]
    eye = one.centre + np.array(offset)
    rects, weights, basis, _ = one.blend(eye)
    content = int(rects[0][2])
    target = FloatTarget(ctx, content)
    try:
        target.clear()
        drawer.draw(target.fbo, 0, eye, _projection_filling(one.centre - eye, basis, one.radius))
        got = target.read()
    finally:
        target.release()
        drawer.release()
    direction = (eye - one.centre) / np.linalg.norm(eye - one.centre)
    # The drawer uploads the EXR as half floats: the oracle blends the same stored values.
    atlas = read_image(folder / cloud.name / "atlas.exr").astype(np.float16).astype(np.float64)
    expected = reconstruct(atlas, manifest, direction)
    assert got[..., 3].max() > 0.3  # the cloud is in the picture
    assert np.sqrt(np.mean((got - expected) ** 2)) < TOL.view_rms
    assert weights.sum() == pytest.approx(1.0, abs=TOL.float64)


def test_a_bake_folder_without_a_cloud_is_refused_naming_it(baked, tmp_path):
    folder, cloud = baked
    check_baked(folder, [cloud])  # the real bake passes
    with pytest.raises(CloudbakeError) as error:
        check_baked(tmp_path, [cloud])
    assert str(tmp_path / cloud.name) in str(error.value)
    assert "atlas.json and atlas.exr" in str(error.value)
