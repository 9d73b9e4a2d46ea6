"""`bake --maps six-way`: the two maps' files beside the colour atlas, declared in the manifest,
tiled like it, packed with it; a bake without --maps unchanged (README, "Relightable frames")."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.atlas.images import read_image
from cloudbake.atlas.manifest import unpack_manifest
from cloudbake.schemas import validation_errors
from cloudbake.tolerances import TOL

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
#: Small bakes; the exact route is the cheaper one at 3 × 3 frames (54 light passes, not 81).
SMALL = ["--frames", "3", "--tile", "32", "--maps", "six-way", "--maps-method", "exact", "-q"]
MAP_FILES = {f"sixway_{s}.{f}" for s in ("positive", "negative") for f in ("png", "exr")}


def _bake(out: Path, stage: str = "cumulus.usda", *extra) -> Path:
    result = CliRunner().invoke(cli, ["bake", str(EXAMPLES / stage), "-o", str(out), *SMALL,
                                      *extra], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return out


def _json(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def six_way(tmp_path_factory) -> Path:
    return _bake(tmp_path_factory.mktemp("sixway") / "out")


def test_both_maps_are_written_and_declared(six_way, validate_outputs):
    report = validate_outputs(six_way)
    folder = six_way / "cumulus"
    assert MAP_FILES <= {p.name for p in folder.iterdir()}
    manifest = _json(folder / "atlas.json")
    maps = manifest["cloudbake"]["maps"]["six-way"]
    assert set(maps["images"]) == MAP_FILES
    assert maps["method"] == "exact" and maps["value_scale"] == 1.0
    assert maps["images"]["sixway_positive.png"] == {"alpha": "straight",
                                                     "color_space": "linear", "bits": 16}
    assert report["settings"]["maps"] == ["six-way"]
    assert report["clouds"][0]["sixway_png_clipped_values"] == 0


def test_the_maps_are_tiled_like_the_colour_atlas(six_way):
    folder = six_way / "cumulus"
    atlas = read_image(folder / "atlas.exr")
    positive = read_image(folder / "sixway_positive.exr")
    negative = read_image(folder / "sixway_negative.exr")
    assert positive.shape == negative.shape == atlas.shape
    assert np.array_equal(positive[..., 3], atlas[..., 3])  # the same opacity, texel for texel
    assert not negative[..., 3].any()
    empty = atlas[..., 3] == 0
    assert not positive[empty].any() and not negative[empty].any()
    assert (positive[~empty][:, :3] > 0).any() and (negative[~empty][:, :3] > 0).any()


def test_png_maps_are_linear_16_bit_straight(six_way):
    folder = six_way / "cumulus"
    exr = {s: read_image(folder / f"sixway_{s}.exr") for s in ("positive", "negative")}
    alpha = exr["positive"][..., 3]
    solid = alpha > 0.25
    for side in ("positive", "negative"):
        png = read_image(folder / f"sixway_{side}.png")
        # 16-bit codes:
        assert np.allclose(png * 65535.0, np.rint(png * 65535.0), atol=TOL.png16_code)
        straight = exr[side][..., :3] / np.where(solid, alpha, 1.0)[..., None]
        # Half-float EXR (11 bits) against 16-bit codes of the float32 values: 1e-3 relative.
        assert np.allclose(png[solid][:, :3], straight[solid], rtol=TOL.half_float_rtol,
                           atol=TOL.half_float_atol)
    assert np.allclose(read_image(folder / "sixway_positive.png")[..., 3], alpha,
                       atol=TOL.half_float)
    assert not read_image(folder / "sixway_negative.png")[..., 3].any()


@pytest.mark.slow  # heavy: two six-way bakes of two clouds, packed and alone
def test_packed_maps_hold_each_clouds_own(tmp_path):
    packed = _bake(tmp_path / "packed", "two_lights.usda", "--pack")
    alone = _bake(tmp_path / "alone", "two_lights.usda")
    manifest = _json(packed / "atlas.json")
    assert validation_errors(manifest, "manifest") == []
    assert MAP_FILES <= {p.name for p in packed.iterdir()}
    for name in ("sixway_positive", "sixway_negative"):
        whole = read_image(packed / f"{name}.exr")
        for cloud in ("cumulus_west", "cumulus_east"):
            region = unpack_manifest(manifest, cloud)
            entry = next(c for c in manifest["cloudbake"]["clouds"]
                         if c["cloud"]["name"] == cloud)
            x, y = entry["region"]["x"], entry["region"]["y"]
            w, h = region["meta"]["size"]["w"], region["meta"]["size"]["h"]
            own = read_image(alone / cloud / f"{name}.exr")
            assert np.array_equal(whole[y : y + h, x : x + w], own)
            assert "maps" in entry


def test_without_maps_nothing_changes(tmp_path):
    out = tmp_path / "plain"
    result = CliRunner().invoke(cli, ["bake", str(EXAMPLES / "cumulus.usda"), "-o", str(out),
                                      "--frames", "3", "--tile", "32", "--maps", "none", "-q"])
    assert result.exit_code == 0, result.output
    assert not MAP_FILES & {p.name for p in (out / "cumulus").iterdir()}
    report = _json(out / "report.json")
    assert "maps" not in report["settings"] and "maps_method" not in report["settings"]
    assert "maps" not in _json(out / "cumulus" / "atlas.json")["cloudbake"]


def test_config_file_and_bad_value(tmp_path):
    config = tmp_path / "bake.toml"
    config.write_text('[bake]\nframes = 2\ntile = 32\nformat = ["exr"]\nmaps = ["six-way"]\n'
                      'maps_method = "exact"\n')
    out = tmp_path / "o"
    result = CliRunner().invoke(cli, ["bake", str(EXAMPLES / "cumulus.usda"), "-o", str(out),
                                      "--config", str(config), "-q"])
    assert result.exit_code == 0, result.output
    files = {p.name for p in (out / "cumulus").iterdir()}
    assert {"sixway_positive.exr", "sixway_negative.exr"} <= files
    assert not {"sixway_positive.png", "sixway_negative.png"} & files
    result = CliRunner().invoke(cli, ["bake", str(EXAMPLES / "cumulus.usda"), "-o",
                                      str(tmp_path / "bad"), "--maps", "five-way"])
    assert result.exit_code == 2 and "--maps" in result.stderr  # a usage error
    assert not (tmp_path / "bad").exists()
    config.write_text('[bake]\nmaps = ["five-way"]\n')  # in the file: bad input, one line
    result = CliRunner().invoke(cli, ["bake", str(EXAMPLES / "cumulus.usda"), "-o",
                                      str(tmp_path / "bad"), "--config", str(config)])
    assert result.exit_code == 1 and "maps" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and not (tmp_path / "bad").exists()
