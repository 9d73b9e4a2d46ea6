"""The bake's writers: which files each writes for a cloud, from which of its arrays.

Files are read back with OpenImageIO itself (EXR values) or compared byte for byte with the
format writer called directly on the array the writer should have chosen (PNG, glb): what is
checked here is the routing (exposure, packing, formats, the half read-back), not the encoders,
which have their own tests.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
import pytest

from cloudbake.atlas.exposure import Exposure
from cloudbake.atlas.images import write_png
from cloudbake.atlas.layout import AtlasLayout
from cloudbake.atlas.pack import Packing
from cloudbake.config import BakeOptions
from cloudbake.export.gltf import write_glb
from cloudbake.scene import Cloud
from cloudbake.views.layouts import make_layout
from cloudbake.write_queue import WriteQueue
from cloudbake.writers import (
    CLOUD_WRITERS,
    EARLY_WRITERS,
    LATE_WRITERS,
    CloudResult,
    PackedAtlas,
    merged_facts,
    submit_cloud,
    with_exposure,
    write_report,
    writes_own_exr,
)
from tests.clouds import synthetic_manifest

ATLAS = AtlasLayout(3, 3, cell=16, gutter=2)


def _exr(path: Path) -> np.ndarray:
    image = oiio.ImageInput.open(str(path))
    try:
        return image.read_image(format="half")
    finally:
        image.close()


def _result(folder: Path, seed: int = 0, name: str = "c", **changes) -> CloudResult:
    rng = np.random.default_rng(seed)
    folder.mkdir(parents=True, exist_ok=True)
    alpha = rng.uniform(0.0, 1.0, (ATLAS.height, ATLAS.width, 1)).astype(np.float32)
    image = np.concatenate([rng.uniform(0.0, 1.0, alpha.shape[:2] + (3,)) * alpha, alpha],
                           axis=-1).astype(np.float32)
    n = 20
    cloud = Cloud.from_arrays(name, rng.normal(size=(n, 3)), 0.3, path=f"/{name}")
    result = CloudResult(cloud=cloud, folder=folder, image=image,
                         manifest=synthetic_manifest(make_layout("hemi-octahedral", 3), ATLAS),
                         lit=rng.uniform(0, 1, (1, n, 3)), colour=rng.uniform(0.2, 1.6, (n, 3)),
                         opacity=rng.uniform(0, 1, n))
    return replace(result, **changes)


def _run_all(result: CloudResult, options: BakeOptions) -> dict:
    facts: dict = {}
    for writer in CLOUD_WRITERS:
        facts.update(writer(result, options))
    return facts


def _files(folder: Path) -> set[str]:
    return {p.name for p in folder.iterdir()}


def test_an_unpacked_cloud_gets_every_file_each_from_its_own_array(tmp_path):
    exposure = Exposure(factor=0.5, rule="auto", clipped_texels=0.0012345678,
                        clipped_components=0.0)
    result = with_exposure(_result(tmp_path / "c"), exposure)
    facts = _run_all(result, BakeOptions())
    assert _files(result.folder) == {"atlas.png", "atlas.exr", "atlas.json", "particles.glb",
                                     "preview.png"}
    assert facts["exposure"] == {"factor": 0.5, "rule": "auto", "clipped_share": 0.001235}
    # The EXR is the exact linear bake; the PNG and the glb colours are at the exposure.
    np.testing.assert_array_equal(_exr(result.folder / "atlas.exr"),
                                  result.image.astype(np.float16))
    shown = result.image.copy()
    shown[..., :3] *= 0.5
    write_png(tmp_path / "expected.png", shown)
    assert (result.folder / "atlas.png").read_bytes() == (tmp_path / "expected.png").read_bytes()
    clipped = write_glb(tmp_path / "expected.glb", result.cloud.positions,
                        np.concatenate([result.colour * 0.5, result.opacity[:, None]], axis=1),
                        result.cloud.radii, name="c")
    assert (result.folder / "particles.glb").read_bytes() == (
        tmp_path / "expected.glb").read_bytes()
    assert facts["glb_clipped_components"] == clipped
    manifest = json.loads((result.folder / "atlas.json").read_text())
    assert manifest["meta"]["size"] == {"w": ATLAS.width, "h": ATLAS.height}


def test_the_half_read_back_is_written_as_it_is(tmp_path):
    result = _result(tmp_path / "c")
    half = (result.image * 0.25).astype(np.float16)  # unlike the image: the EXR must take it
    _run_all(replace(result, half=half), BakeOptions(format=("exr",)))
    np.testing.assert_array_equal(_exr(result.folder / "atlas.exr"), half)
    assert "atlas.png" not in _files(result.folder)


def test_a_packed_cloud_keeps_only_its_own_files(tmp_path):
    result = _result(tmp_path / "c", packed=True)
    facts = _run_all(result, BakeOptions())
    assert _files(result.folder) == {"particles.glb", "preview.png"}
    assert set(facts) == {"glb_clipped_components"}  # no exposure: none was chosen


@pytest.mark.parametrize(("formats", "packed", "own"), [
    (("png", "exr"), False, True), (("exr",), False, True), (("png",), False, False),
    (("png", "exr"), True, False)])
def test_writes_own_exr(formats, packed, own):
    assert writes_own_exr(BakeOptions(format=formats), packed) is own


def test_png_only_writes_no_exr(tmp_path):
    result = _result(tmp_path / "c")
    _run_all(result, BakeOptions(format=("png",)))
    assert {"atlas.png", "atlas.json"} <= _files(result.folder)
    assert "atlas.exr" not in _files(result.folder)


def test_early_and_late_writers_split_the_cloud_writers():
    assert set(EARLY_WRITERS) | set(LATE_WRITERS) == set(CLOUD_WRITERS)
    assert not set(EARLY_WRITERS) & set(LATE_WRITERS)


def test_the_queue_gives_the_facts_of_running_each_writer_in_turn(tmp_path):
    exposure = Exposure(factor=0.75, rule="given", clipped_texels=0.0, clipped_components=0.0)
    alone = _run_all(with_exposure(_result(tmp_path / "a"), exposure), BakeOptions())
    queued = with_exposure(_result(tmp_path / "b"), exposure)
    with WriteQueue(workers=2) as writes:
        jobs = submit_cloud(queued, BakeOptions(), writes)
    assert merged_facts(jobs) == alone
    for name in _files(tmp_path / "a"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name


def test_a_packed_atlas_holds_each_region_at_its_clouds_own_exposure(tmp_path):
    w, h = ATLAS.width, ATLAS.height
    packing = Packing(width=2 * w, height=h, regions={"/a": (0, 0, w, h), "/b": (w, 0, w, h)})
    first = _result(tmp_path / "a", seed=1, name="a", packed=True)
    second = with_exposure(_result(tmp_path / "b", seed=2, name="b", packed=True),
                           Exposure(0.5, "auto", 0.0, 0.0))
    packed = PackedAtlas(packing)
    assert packed.add(first) == {"x": 0, "y": 0, "w": w, "h": h}
    assert packed.add(second) == {"x": w, "y": 0, "w": w, "h": h}
    packed.write(tmp_path, BakeOptions())
    assert {"atlas.json", "atlas.png", "atlas.exr"} <= _files(tmp_path)
    np.testing.assert_array_equal(_exr(tmp_path / "atlas.exr"), np.concatenate(
        [first.image, second.image], axis=1).astype(np.float16))
    shown = np.concatenate([first.image, second.image], axis=1)
    shown[:, w:, :3] *= 0.5
    write_png(tmp_path / "expected.png", shown)
    assert (tmp_path / "atlas.png").read_bytes() == (tmp_path / "expected.png").read_bytes()
    manifest = json.loads((tmp_path / "atlas.json").read_text())
    assert manifest["meta"]["size"] == {"w": 2 * w, "h": h}


def test_the_report_lists_every_file_and_itself(tmp_path):
    (tmp_path / "c").mkdir()
    (tmp_path / "c" / "atlas.png").write_bytes(b"x")
    (tmp_path / "particles.usda").write_text("#usda 1.0\n")
    report = write_report(tmp_path, {"clouds": []})
    assert report["outputs"] == ["c/atlas.png", "particles.usda", "report.json"]
    assert json.loads((tmp_path / "report.json").read_text()) == report
