"""`--pack`: every cloud's frames in one atlas and one manifest (README, "Output"), checked
against each cloud's own unpacked bake of the same options."""

from __future__ import annotations

import json
import shutil
import subprocess
from itertools import combinations
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.atlas.images import read_image
from cloudbake.atlas.manifest import unpack_manifest
from cloudbake.atlas.runtime import reconstruct
from cloudbake.config import resolve_options
from cloudbake.schemas import validation_errors
from tests.clouds import random_directions, rect_inside, rects_overlap
from tests.node_tools import PIXI_SCRIPT, need_node_package

ROOT = Path(__file__).resolve().parent.parent
TWO_LIGHTS = ROOT / "examples" / "two_lights.usda"
#: At 4000 m on a 216 px screen the west cloud (radius 528 m) needs 49 px, more than a 64 px
#: cell's 48 px of content, and the east one (491 m) 46 px: the two clouds get different tiles.
OPTIONS = ["--frames", "3", "--near-distance", "4000", "--screen-height", "216"]
CLOUDS = ("cumulus_west", "cumulus_east")


def _bake(out: Path, *extra: str) -> Path:
    result = CliRunner().invoke(cli, ["bake", str(TWO_LIGHTS), "-o", str(out), "-q", *OPTIONS,
                                      *extra], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return out


@pytest.fixture(scope="module")
def bakes(tmp_path_factory):
    """(packed, unpacked) bakes of the two-cloud example with the same options."""
    root = tmp_path_factory.mktemp("pack")
    return _bake(root / "packed", "--pack"), _bake(root / "unpacked")


def _json(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


def _files(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*") if p.is_file()}


def test_one_atlas_one_manifest_and_per_cloud_particles(bakes):
    packed, _ = bakes
    report, manifest = _json(packed / "report.json"), _json(packed / "atlas.json")
    assert validation_errors(report, "report") == []
    assert validation_errors(manifest, "manifest") == []
    expected = {"report.json", "particles.usda", "atlas.json", "atlas.png", "atlas.exr",
                "depth.png", "depth.exr"}  # the depth map: on by default, packed as the atlas
    expected |= {f"{c}/{f}" for c in CLOUDS for f in ("particles.glb", "preview.png")}
    assert _files(packed) == expected == set(report["outputs"])
    assert report["settings"]["pack"] is True and report["packing"]["clouds"] == 2
    size = manifest["meta"]["size"]
    assert report["packing"]["atlas"] == size
    for name in ("atlas.exr", "atlas.png"):
        assert read_image(packed / name).shape == (size["h"], size["w"], 4)
    entries = manifest["cloudbake"]["clouds"]
    assert [e["cloud"]["name"] for e in entries] == [c["name"] for c in report["clouds"]]
    assert [e["tile"]["cell"] for e in entries] == [128, 64]  # the options make them differ
    keys = [f["name"] for e in entries for f in e["frames"]]
    assert len(keys) == len(set(keys)) == len(manifest["frames"]) == 2 * 9
    assert set(keys) == set(manifest["frames"])
    for entry, cloud in zip(entries, report["clouds"], strict=True):
        assert all(k.startswith(cloud["name"] + "/frame_r") for k in
                   (f["name"] for f in entry["frames"]))
        assert entry["region"] == cloud["region"]
        assert {"w": entry["region"]["w"], "h": entry["region"]["h"]} == cloud["atlas"]


def test_regions_are_disjoint_aligned_and_hold_their_frames(bakes):
    manifest = _json(bakes[0] / "atlas.json")
    size = manifest["meta"]["size"]
    whole = {"x": 0, "y": 0, **size}
    entries = manifest["cloudbake"]["clouds"]
    for entry in entries:
        region, cell = entry["region"], entry["tile"]["cell"]
        assert rect_inside(region, whole)
        assert region["x"] % cell == 0 and region["y"] % cell == 0  # mip texels stay in cells
        for frame in entry["frames"]:
            assert rect_inside(manifest["frames"][frame["name"]]["frame"], region)
        coarsest = 2 ** (entry["tile"]["mip_levels"] - 1)
        assert size["w"] % coarsest == 0 and size["h"] % coarsest == 0
    for a, b in combinations(entries, 2):
        assert not rects_overlap(a["region"], b["region"])


def _crop(image: np.ndarray, region: dict) -> np.ndarray:
    return image[region["y"] : region["y"] + region["h"], region["x"] : region["x"] + region["w"]]


def test_each_cloud_is_its_own_unpacked_bake(bakes):
    packed, unpacked = bakes
    manifest = _json(packed / "atlas.json")
    exr, png = read_image(packed / "atlas.exr"), read_image(packed / "atlas.png")
    views = random_directions(10, seed=11)
    for entry in manifest["cloudbake"]["clouds"]:
        name, region = entry["cloud"]["name"], entry["region"]
        own = _json(unpacked / name / "atlas.json")
        assert unpack_manifest(manifest, name) == own
        own_exr = read_image(unpacked / name / "atlas.exr")
        assert np.array_equal(_crop(exr, region), own_exr)
        own_png, cropped = read_image(unpacked / name / "atlas.png"), _crop(png, region)
        assert np.array_equal(cropped[..., 3], own_png[..., 3])
        filled = own_png[..., 3] > 0  # straight colour under zero alpha is dilation fill
        assert np.array_equal(cropped[filled], own_png[filled])
        for d in views:
            assert np.array_equal(reconstruct(exr, manifest, d, cloud=name),
                                  reconstruct(own_exr, own, d))
        for f in ("preview.png", "particles.glb"):
            assert (packed / name / f).read_bytes() == (unpacked / name / f).read_bytes(), f
    assert (packed / "particles.usda").read_bytes() == (unpacked / "particles.usda").read_bytes()


def test_packed_bake_is_byte_identical(bakes, tmp_path):
    first = bakes[0]
    second = _bake(tmp_path / "again", "--pack")
    assert _files(first) == _files(second)
    for f in sorted(_files(first)):
        assert (first / f).read_bytes() == (second / f).read_bytes(), f


def test_reconstruct_asks_which_cloud_of_a_packed_manifest(bakes):
    manifest = _json(bakes[0] / "atlas.json")
    exr = read_image(bakes[0] / "atlas.exr")
    with pytest.raises(ValueError, match="cumulus_west, cumulus_east"):
        reconstruct(exr, manifest, np.array([0.0, 1.0, 0.0]))
    with pytest.raises(ValueError, match="no cloud 'nimbus'"):
        reconstruct(exr, manifest, np.array([0.0, 1.0, 0.0]), cloud="nimbus")
    by_prim = reconstruct(exr, manifest, np.array([0.0, 1.0, 0.0]), cloud="/World/cumulus_east")
    by_name = reconstruct(exr, manifest, np.array([0.0, 1.0, 0.0]), cloud="cumulus_east")
    assert np.array_equal(by_prim, by_name) and by_name.shape == (48, 48, 4)


@pytest.mark.slow  # a Node checker (PixiJS)
def test_pixi_reads_the_packed_manifest(bakes, tmp_path):
    node, modules = need_node_package("pixi.js/lib/index.mjs", "the PixiJS loader")
    (tmp_path / "load.mjs").write_text(PIXI_SCRIPT)
    result = subprocess.run([node, str(tmp_path / "load.mjs"), str(modules),
                             str(bakes[0] / "atlas.json")],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    parsed = json.loads(result.stdout.strip().splitlines()[-1])
    manifest = _json(bakes[0] / "atlas.json")
    assert parsed["count"] == len(manifest["frames"]) == 18
    for name, record in manifest["frames"].items():
        r = record["frame"]
        assert parsed["rects"][name] == [r["x"], r["y"], r["w"], r["h"]], name


def test_inspect_shows_the_packed_choices(bakes):
    from cloudbake import api

    options = resolve_options(None, {"bake": {"frames": 3, "pack": True},
                                     "view": {"near_distance": 4000.0, "screen_height": 216}})
    report = api.inspect(str(TWO_LIGHTS), options)
    manifest = _json(bakes[0] / "atlas.json")
    assert report["packing"]["atlas"] == manifest["meta"]["size"]
    assert [p["region"] for p in report["plans"]] == [
        c["region"] for c in manifest["cloudbake"]["clouds"]]


def test_both_bakes_meet_the_output_fixture(bakes, validate_outputs):
    report = validate_outputs(bakes[1])
    assert [c["name"] for c in report["clouds"]] == list(CLOUDS) and "packing" not in report
    assert validate_outputs(bakes[0])["packing"]["clouds"] == 2


def test_the_schema_tells_packed_and_single_frame_keys_apart(bakes):
    packed = _json(bakes[0] / "atlas.json")
    single = _json(bakes[1] / "cumulus_west" / "atlas.json")
    assert validation_errors(packed, "manifest") == validation_errors(single, "manifest") == []
    key = next(iter(packed["frames"]))
    bare = dict(packed, frames={**packed["frames"], key.split("/")[1]: packed["frames"][key]})
    prefixed = dict(single, frames={"c/" + k: v for k, v in single["frames"].items()})
    no_region = json.loads(json.dumps(packed))
    del no_region["cloudbake"]["clouds"][0]["region"]
    mixed = json.loads(json.dumps(packed))
    mixed["cloudbake"]["cloud"] = single["cloudbake"]["cloud"]
    for broken in (bare, prefixed, no_region, mixed):
        assert validation_errors(broken, "manifest") != []


def test_one_cloud_packed_needs_no_cloud_name(tmp_path):
    out = tmp_path / "out"
    result = CliRunner().invoke(cli, ["bake", str(ROOT / "examples" / "cumulus.usda"), "-o",
                                      str(out), "--frames", "2", "--tile", "32", "--pack", "-q"])
    assert result.exit_code == 0, result.output
    manifest = _json(out / "atlas.json")
    assert validation_errors(manifest, "manifest") == []
    assert [c["cloud"]["name"] for c in manifest["cloudbake"]["clouds"]] == ["cumulus"]
    view = reconstruct(read_image(out / "atlas.exr"), manifest, np.array([0.0, 1.0, 0.0]))
    assert view.shape == (16, 16, 4) and view[..., 3].max() > 0.1


def test_compare_checks_a_packed_bake_atlas_and_every_preview(bakes, tmp_path):
    """`cloudbake compare` on two packed bakes: the top-level atlas and each cloud's preview."""
    from cloudbake.atlas.images import write_exr
    from cloudbake.compare import Thresholds, compare_bakes
    from cloudbake.compare.bakes import PACKED

    packed, _ = bakes
    new = tmp_path / "new"
    shutil.copytree(packed, new)
    same = compare_bakes(packed, new, Thresholds())
    assert same.passed and [c.name for c in same.clouds] == [PACKED]
    compared = {image.name for image in same.clouds[0].images}
    assert compared == {f"{PACKED}/{n}" for n in ("atlas.exr", "atlas.png", "depth.exr",
                                                   "depth.png",
                                                   *(f"{c}/preview.png" for c in CLOUDS))}
    atlas = read_image(new / "atlas.exr")
    atlas[3, 3] += 0.5  # one texel well over hardfail
    write_exr(new / "atlas.exr", atlas)
    (new / CLOUDS[1] / "preview.png").unlink()
    failed = compare_bakes(packed, new, Thresholds())
    verdicts = {image.name: image for image in failed.clouds[0].images}
    assert not failed.passed
    assert not verdicts[f"{PACKED}/atlas.exr"].passed
    assert not verdicts[f"{PACKED}/{CLOUDS[1]}/preview.png"].passed
    assert verdicts[f"{PACKED}/{CLOUDS[0]}/preview.png"].passed



def test_inspect_pack_flag_and_the_bake_summary_name_the_packed_atlas(bakes):
    manifest = _json(bakes[0] / "atlas.json")
    size = f"{manifest['meta']['size']['w']}×{manifest['meta']['size']['h']}"
    shown = CliRunner().invoke(cli, ["inspect", str(TWO_LIGHTS), *OPTIONS, "--pack"])
    assert shown.exit_code == 0, shown.output
    assert f"packed: one {size} atlas" in shown.output
    for entry in manifest["cloudbake"]["clouds"]:
        assert f"packed at x {entry['region']['x']}, y {entry['region']['y']}" in shown.output
    from cloudbake.reporting import format_bake_report

    report = dict(_json(bakes[0] / "report.json"), output=str(bakes[0]))
    assert f"packed into one {size} atlas" in format_bake_report(report)


def test_the_bake_summary_says_which_clouds_were_halved(tmp_path):
    result = CliRunner().invoke(cli, ["bake", str(TWO_LIGHTS), "-o", str(tmp_path / "o"),
                                      "--pack", "--frames", "3", "--max-atlas", "384",
                                      "--near-distance", "4000", "--screen-height", "216"])
    assert result.exit_code == 0, result.output
    assert "halved to fit the pack (the largest clouds keep their tiles): cumulus_west " \
           "(tile 64 px)" in result.stdout
