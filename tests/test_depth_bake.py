"""`bake --maps depth`: depth.exr and depth.png beside the colour atlas, declared in the
manifest, tiled like it, packed with it; the colour atlas byte for byte that of a bake without
depth (README, "Depth maps and parallax")."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.atlas.depth import decode_png
from cloudbake.atlas.images import read_image
from cloudbake.atlas.manifest import unpack_manifest
from cloudbake.tolerances import TOL

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
SMALL = ["--frames", "3", "--tile", "32", "-q"]


def _bake(out: Path, *extra: str) -> Path:
    result = CliRunner().invoke(cli, ["bake", str(EXAMPLES / "cumulus.usda"), "-o", str(out),
                                      *SMALL, *extra], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return out


@pytest.fixture(scope="module")
def bakes(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("depth")
    return {"plain": _bake(root / "plain", "--maps", "none"),
            "depth": _bake(root / "depth", "--maps", "depth")}


def test_depth_files_are_written_declared_and_agree(bakes, validate_outputs):
    validate_outputs(bakes["depth"])
    folder = bakes["depth"] / "cumulus"
    manifest = json.loads((folder / "atlas.json").read_text())
    section = manifest["cloudbake"]["maps"]["depth"]
    assert set(section["images"]) == {"depth.exr", "depth.png"}
    assert section["units"] == "bounding radii" and section["range"] == [-1.0, 1.0]
    assert "towards the viewer" in section["direction"]
    exr, png = read_image(folder / "depth.exr"), read_image(folder / "depth.png")
    assert exr.shape[:2] == png.shape[:2] == read_image(folder / "atlas.exr").shape[:2]
    assert exr.shape[2] == png.shape[2] == 1
    assert np.isfinite(exr).all() and np.abs(exr).max() <= 1.0
    assert np.abs(exr).max() > 0.1  # depth, not a flat plane
    # The PNG's codes are the half depths' to a code step (2/65535) plus half rounding.
    np.testing.assert_allclose(decode_png(png), exr, atol=2.0 / 65535.0 + TOL.half_float)


def test_depth_changes_nothing_else(bakes):
    for name in ("atlas.png", "atlas.exr", "preview.png", "particles.glb"):
        assert (bakes["plain"] / "cumulus" / name).read_bytes() == \
            (bakes["depth"] / "cumulus" / name).read_bytes(), name
    plain = {p.name for p in (bakes["plain"] / "cumulus").iterdir()}
    assert {p.name for p in (bakes["depth"] / "cumulus").iterdir()} - plain == \
        {"depth.exr", "depth.png"}
    assert "maps" not in json.loads((bakes["plain"] / "cumulus" / "atlas.json").read_text()
                                    )["cloudbake"]


def test_depth_is_on_by_default_and_none_turns_it_off(bakes, tmp_path):
    """A bake without --maps is the --maps depth bake, byte for byte; --maps none (or maps =
    [] in the config) is the bake from before depth maps."""
    default = _bake(tmp_path / "default")
    files = sorted(p.name for p in (bakes["depth"] / "cumulus").iterdir())
    assert sorted(p.name for p in (default / "cumulus").iterdir()) == files
    for name in files:
        assert (default / "cumulus" / name).read_bytes() == \
            (bakes["depth"] / "cumulus" / name).read_bytes(), name
    config = tmp_path / "none.toml"
    config.write_text("[bake]\nmaps = []\n")
    from_config = _bake(tmp_path / "config", "--config", str(config))
    assert sorted(p.name for p in (from_config / "cumulus").iterdir()) == \
        sorted(p.name for p in (bakes["plain"] / "cumulus").iterdir())


def test_depth_is_deterministic(bakes, tmp_path):
    again = _bake(tmp_path / "again", "--maps", "depth")
    for name in ("depth.exr", "depth.png"):
        assert (again / "cumulus" / name).read_bytes() == \
            (bakes["depth"] / "cumulus" / name).read_bytes()


def test_packed_depth_holds_each_clouds_depth_in_its_region(tmp_path, validate_outputs):
    stage = EXAMPLES / "two_lights.usda"
    runner = CliRunner()
    out = tmp_path / "packed"
    result = runner.invoke(cli, ["bake", str(stage), "-o", str(out), *SMALL, "--pack",
                                 "--maps", "depth"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    report = validate_outputs(out)
    packed = read_image(out / "depth.exr")
    alone = tmp_path / "alone"
    result = runner.invoke(cli, ["bake", str(stage), "-o", str(alone), *SMALL, "--maps",
                                 "depth"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    manifest = json.loads((out / "atlas.json").read_text())
    for cloud in report["clouds"]:
        r = cloud["region"]
        own = read_image(alone / cloud["name"] / "depth.exr")
        np.testing.assert_array_equal(packed[r["y"]:r["y"] + r["h"], r["x"]:r["x"] + r["w"]],
                                      own)
    for cloud in report["clouds"]:  # each cloud's manifest, unpacked, declares its depth
        assert "depth" in unpack_manifest(manifest, cloud["name"])["cloudbake"]["maps"]


def test_report_gives_the_measured_reconstruction_error(bakes):
    report = json.loads((bakes["depth"] / "report.json").read_text())
    measured = report["clouds"][0]["reconstruction"]
    assert measured["views"] >= 8
    # At 3 × 3 frames parallax cuts the error against the direct renders.
    assert 0.0 < measured["parallax_rel_rms"] < measured["rel_rms"]
    assert 0.0 < measured["parallax_alpha_rel_rms"] < measured["alpha_rel_rms"]
    plain = json.loads((bakes["plain"] / "report.json").read_text())
    assert "reconstruction" not in plain["clouds"][0]  # a bake without depth measures nothing
