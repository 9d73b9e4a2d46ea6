"""`bake --texture`: the files a bake writes beside the atlas, what the manifest and report say
of them, and the user's errors (README, "Engine textures")."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.schemas import validate
from cloudbake.textures.formats import TEXTURE_NAMES
from tests.texture_readers import decode_blocks, read_dds

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SMALL = ["--frames", "4", "--tile", "64"]
ROOT = Path(__file__).resolve().parent.parent


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


@pytest.fixture(scope="module")
def textured(tmp_path_factory):
    out = tmp_path_factory.mktemp("bake") / "out"
    result = run("bake", EXAMPLES / "cumulus.usda", "-o", out, *SMALL, "--maps", "six-way",
                 "--texture", "dds-bc7", "--texture", "ktx2-bc7", "--texture", "ktx2-astc")
    assert result.exit_code == 0, result.output
    return out


def test_files_manifest_and_report(textured):
    folder = textured / "cumulus"
    manifest = json.loads((folder / "atlas.json").read_text())
    report = json.loads((textured / "report.json").read_text())
    validate(manifest, "manifest", source="atlas.json")
    validate(report, "report", source="report.json")
    section = manifest["cloudbake"]["textures"]
    names = {f"{stem}{suffix}" for stem in ("atlas", "sixway_positive", "sixway_negative")
             for suffix in (".dds", ".ktx2", ".astc.ktx2")}
    assert set(section["files"]) == names
    assert all((folder / name).is_file() for name in names)
    assert section["files"]["atlas.dds"]["color_space"] == "sRGB"
    assert section["files"]["sixway_positive.ktx2"]["color_space"] == "linear"
    assert section["alpha"] == "premultiplied" and section["clean_levels"] == 5  # 64 px: 4×4 at 4
    entry = report["clouds"][0]
    facts = entry["textures"]
    assert facts["clean_levels"] == section["clean_levels"]
    for stem, bleed in facts["bleed"].items():
        assert bleed[: section["clean_levels"]] == [0.0] * section["clean_levels"], stem
    engine, png_clean = facts["png_engine_mips_bleed"], section["png_clean_levels"]
    assert engine[:png_clean] == [0.0] * png_clean and engine[png_clean] > 0.0
    for name, fact in facts["files"].items():
        assert fact["bytes"] == (folder / name).stat().st_size
        assert fact["gpu_bytes"] == section["files"][name]["gpu_bytes"]
    # VRAM: each written format, the three images (atlas and the two six-way maps) together.
    vram = entry["vram"]
    assert set(vram) == {"png", "exr", "dds-bc7", "ktx2-bc7", "ktx2-astc"}
    assert vram["dds-bc7"] == sum(f["gpu_bytes"] for n, f in facts["files"].items()
                                  if n.endswith(".dds"))
    w, h = entry["atlas"]["w"], entry["atlas"]["h"]
    assert vram["png"] == 3 * sum(4 * max(1, w >> m) * max(1, h >> m) for m in range(9))
    assert report["vram"]["bytes"] == vram  # one cloud


def test_textured_dds_matches_the_png(textured):
    """The DDS's level 0, decoded by OpenImageIO, is atlas.png's picture (premultiplied)."""
    import numpy as np

    from cloudbake.atlas.images import read_image, srgb_decode, srgb_encode

    levels, _ = read_dds(textured / "cumulus" / "atlas.dds")
    png = read_image(textured / "cumulus" / "atlas.png")  # straight sRGB
    premultiplied = srgb_encode(srgb_decode(png[..., :3]) * png[..., 3:])
    dds = levels[0].astype(np.float64) / 255.0
    err = dds[..., :3] - premultiplied
    alpha = dds[..., 3] - png[..., 3]
    # BC7 of a 64-px tile's speckled alpha: RMS 0.02 (34 dB); a misread file: over 0.1.
    assert np.sqrt(np.mean(err**2)) < 0.01 and np.sqrt(np.mean(alpha**2)) < 0.03


def test_bytes_are_deterministic(textured, tmp_path):
    again = tmp_path / "again"
    result = run("bake", EXAMPLES / "cumulus.usda", "-o", again, *SMALL, "--maps", "six-way",
                 "--texture", "dds-bc7", "--texture", "ktx2-bc7", "--texture", "ktx2-astc")
    assert result.exit_code == 0, result.output
    for path in (textured / "cumulus").iterdir():
        if path.suffix in (".dds", ".ktx2", ".json"):
            assert path.read_bytes() == (again / "cumulus" / path.name).read_bytes(), path.name


def test_unknown_texture_is_a_usage_error_listing_the_names(tmp_path):
    result = CliRunner().invoke(cli, ["bake", str(EXAMPLES / "cumulus.usda"), "-o",
                                      str(tmp_path / "o"), "--texture", "dds-bc1"])
    assert result.exit_code == 2
    assert all(name in result.output for name in TEXTURE_NAMES)
    assert not (tmp_path / "o").exists()


def test_odd_tile_is_refused_before_anything_is_written(tmp_path):
    result = run("bake", EXAMPLES / "cumulus.usda", "-o", tmp_path / "o", "--frames", "4",
                 "--tile", "66", "--texture", "ktx2-bc7")
    assert result.exit_code == 1
    lines = [line for line in result.output.splitlines()
             if line.strip() and "warning: --tile 66 is not a power of two" not in line]
    assert len(lines) == 1 and "multiple of 4" in lines[0] and "/World/cumulus" in lines[0]
    assert "Traceback" not in result.output and not (tmp_path / "o").exists()


def test_missing_encoder_names_the_package(tmp_path):
    """The encoder's module made unimportable (sys.modules[name] = None) in a real run."""
    code = ("import sys; sys.modules['astc_encoder'] = None; "
            "from cloudbake.cli.main import run; run()")
    result = subprocess.run(
        [sys.executable, "-c", code, "bake", str(EXAMPLES / "cumulus.usda"), "-o",
         str(tmp_path / "o"), *SMALL, "--texture", "ktx2-astc"],
        capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert result.returncode == 1
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "pip install astc-encoder-py" in lines[0], result.stderr
    assert not (tmp_path / "o").exists()


def test_texture_in_the_config_file(tmp_path):
    config = tmp_path / "bake.toml"
    config.write_text('[bake]\ntexture = ["ktx2-bc7"]\nframes = 4\ntile = 32\n')
    out = tmp_path / "o"
    result = run("bake", EXAMPLES / "cumulus.usda", "-o", out, "--config", config)
    assert result.exit_code == 0, result.output
    assert (out / "cumulus" / "atlas.ktx2").is_file()
    report = json.loads((out / "report.json").read_text())
    assert report["settings"]["texture"] == ["ktx2-bc7"]


def test_default_bake_reports_no_textures(tmp_path):
    out = tmp_path / "o"
    assert run("bake", EXAMPLES / "cumulus.usda", "-o", out, *SMALL).exit_code == 0
    report = json.loads((out / "report.json").read_text())
    assert "texture" not in report["settings"] and "textures" not in report["clouds"][0]
    assert set(report["clouds"][0]["vram"]) == {"png", "exr"}
    assert "textures" not in json.loads((out / "cumulus" / "atlas.json").read_text())["cloudbake"]
    assert not list((out / "cumulus").glob("*.dds")) and not list((out / "cumulus").glob("*.ktx2"))


def test_decoded_bc7_of_the_bake(textured):
    """The KTX2's blocks at the offsets its level index gives, decoded independently, are
    the DDS's (the two containers hold the same encoded levels)."""
    from cloudbake.textures.ktx2 import read_levels

    ktx = read_levels((textured / "cumulus" / "atlas.ktx2").read_bytes())
    levels, _ = read_dds(textured / "cumulus" / "atlas.dds")
    h, w = levels[0].shape[:2]
    assert (decode_blocks("bc7", ktx[0], w, h) == levels[0]).all()
