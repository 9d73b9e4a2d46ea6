"""What the page may fetch from a bake folder, checked before any server starts.

(The same refusals through `cloudbake view`: tests/test_view_cli.py.)
"""

from __future__ import annotations

import json
import math

import pytest

from cloudbake.errors import CloudbakeError
from cloudbake.view.bake_folder import read_bake_folder, scene_description
from tests.view_page import tiny_bake


@pytest.fixture(scope="module")
def bakes(tmp_path_factory):
    root = tmp_path_factory.mktemp("folders")
    return {"field": tiny_bake(root / "field", "field", particles=3, frames=2),
            "packed": tiny_bake(root / "packed", "field", particles=3, frames=2, pack=True)}


def test_one_atlas_per_cloud_folder_each_with_its_image(bakes):
    bake = read_bake_folder(bakes["field"])
    clouds = sorted(p.name for p in bakes["field"].iterdir() if (p / "atlas.json").is_file())
    assert [a.clouds for a in bake.atlases] == [(name,) for name in clouds]
    assert [a.manifest for a in bake.atlases] == [f"{name}/atlas.json" for name in clouds]
    assert all(a.image.endswith("/atlas.png") and a.sixway is None for a in bake.atlases)
    assert not bake.relightable()
    assert all(a.depth == f"{name}/depth.exr" for a, name in zip(bake.atlases, clouds, strict=True))
    assert bake.files() == sorted(f"{n}/{f}" for n in clouds  # the depth map is on by default
                                  for f in ("atlas.json", "atlas.png", "depth.exr"))


def test_a_packed_bake_is_one_atlas_of_every_cloud(bakes):
    bake = read_bake_folder(bakes["packed"])
    (atlas,) = bake.atlases
    assert (atlas.manifest, atlas.image) == ("atlas.json", "atlas.png")
    assert len(atlas.clouds) > 1


def test_the_scene_points_the_page_under_bake(bakes):
    scene = scene_description(read_bake_folder(bakes["packed"]), sky_size=64)
    assert scene["atlases"][0]["manifest"] == "bake/atlas.json"
    assert scene["sky"] == {"url": "sky.rgba", "size": 64}
    assert -1.0 <= scene["up_fallback_cos"] <= 1.0 and math.isfinite(scene["up_fallback_cos"])
    json.dumps(scene)  # served as /scene.json


def test_a_missing_image_is_named_with_its_cloud(bakes, tmp_path):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(bakes["field"], copy)
    image = sorted(copy.glob("*/atlas.png"))[0]
    image.unlink()
    with pytest.raises(CloudbakeError, match="lists atlas.png, which is missing") as caught:
        read_bake_folder(copy)
    assert caught.value.file == str(image) and caught.value.prim


def test_not_a_folder_and_not_a_bake(tmp_path):
    with pytest.raises(CloudbakeError, match="not a folder"):
        read_bake_folder(tmp_path / "nowhere")
    with pytest.raises(CloudbakeError, match="not a bake folder: no atlas.json"):
        read_bake_folder(tmp_path)
    (tmp_path / "atlas.json").write_text("{ not json")
    with pytest.raises(CloudbakeError, match="cannot read the manifest"):
        read_bake_folder(tmp_path)
    (tmp_path / "atlas.json").write_text("{}")
    with pytest.raises(CloudbakeError, match="manifest fails its schema at"):
        read_bake_folder(tmp_path)
