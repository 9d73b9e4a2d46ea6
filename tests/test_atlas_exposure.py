"""Exposure of the 8-bit outputs (issue 17): with the defaults at most 1% of opaque texels of
atlas.png clip on the bundled examples; the EXR stays the exact linear bake; the factor is
recorded so an engine can undo it; a bake that still clips warns."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.atlas.exposure import choose_exposure, expose

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SMALL = ["--frames", "4", "--tile", "64"]


def _srgb_to_linear(code: np.ndarray) -> np.ndarray:
    """IEC 61966-2-1, written out here (not the writer's code)."""
    x = code / 255.0
    return np.where(x <= 0.04045, x / 12.92, ((x + 0.055) / 1.055) ** 2.4)


def _pixels(path: Path) -> np.ndarray:
    """As stored: OpenImageIO would premultiply a PNG's colour on read unless told not to."""
    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)
    image = oiio.ImageInput.open(str(path), config)
    assert image is not None, oiio.geterror()
    try:
        return image.read_image(format="uint8" if path.suffix == ".png" else "float")
    finally:
        image.close()


def clipped_share(png: Path) -> float:
    """Share of opaque texels (8-bit alpha ≥ 128) with a colour channel at 255."""
    rgba = _pixels(png)
    opaque = rgba[..., 3] >= 128
    return float(np.mean((rgba[opaque][:, :3] == 255).any(axis=1)))


def bake(out: Path, source: str, *options: str):
    result = CliRunner().invoke(cli, ["bake", str(EXAMPLES / source), "-o", str(out),
                                      *options])
    assert result.exit_code == 0, result.output
    return json.loads((out / "report.json").read_text()), result


@pytest.fixture(scope="module")
def default_bakes(tmp_path_factory):
    root = tmp_path_factory.mktemp("defaults")
    return {name: (root / name, bake(root / name, f"{name}.usda", "-q")[0])
            for name in ("cumulus", "two_lights")}


@pytest.mark.slow  # heavy: the bundled examples baked at the default settings
@pytest.mark.parametrize("name", ["cumulus", "two_lights"])
def test_the_bundled_examples_clip_at_most_one_percent(default_bakes, name):
    out, report = default_bakes[name]
    for cloud in report["clouds"]:
        assert clipped_share(out / cloud["name"] / "atlas.png") <= 0.01, cloud["name"]
        assert cloud["glb_clipped_components"] <= 0.01 * 4 * cloud["particles"]
        preview = _pixels(out / cloud["name"] / "preview.png")
        white = (preview[..., :3] >= 250).all(axis=-1)
        assert white.mean() < 0.01, "the preview's views are flat white"


@pytest.mark.slow  # heavy: the bundled examples baked at the default settings
def test_two_lights_needed_an_exposure_and_one_light_did_not(default_bakes):
    assert default_bakes["cumulus"][1]["clouds"][0]["exposure"]["factor"] == 1.0
    assert all(c["exposure"]["factor"] < 0.9 for c in default_bakes["two_lights"][1]["clouds"])


def test_exr_is_unscaled_and_png_is_the_exr_times_the_factor(tmp_path):
    auto, _ = bake(tmp_path / "auto", "two_lights.usda", *SMALL, "-q")
    plain, result = bake(tmp_path / "one", "two_lights.usda", *SMALL, "--exposure", "1")
    for cloud, same in zip(auto["clouds"], plain["clouds"], strict=True):
        name, factor = cloud["name"], cloud["exposure"]["factor"]
        exr = (tmp_path / "auto" / name / "atlas.exr").read_bytes()
        assert exr == (tmp_path / "one" / name / "atlas.exr").read_bytes()
        manifest = json.loads((tmp_path / "auto" / name / "atlas.json").read_text())
        assert manifest["cloudbake"]["exposure"]["factor"] == factor
        assert manifest["cloudbake"]["schema_version"] == 2
        assert same["exposure"] == {"factor": 1.0, "rule": "given",
                                    "clipped_share": same["exposure"]["clipped_share"]}
        linear = _pixels(tmp_path / "auto" / name / "atlas.exr")
        png = _pixels(tmp_path / "auto" / name / "atlas.png")
        solid = linear[..., 3] > 0.9
        straight = linear[solid][:, :3] / linear[solid][:, 3:4] * factor
        decoded = _srgb_to_linear(png[solid][:, :3].astype(np.float64))
        unclipped = (png[solid][:, :3] < 255).all(axis=1)
        # One 8-bit step of sRGB is at most 0.0088 in linear (at the top of the range).
        assert np.abs(decoded - straight)[unclipped].max() < 0.01
    assert "clip at exposure 1" in result.stderr and "warning" in result.stderr


def test_auto_clips_at_most_one_percent_and_never_brightens():
    rng = np.random.default_rng(4)
    alpha = rng.uniform(0.5, 1.0, (64, 64, 1)).astype(np.float32)
    straight = rng.uniform(0.0, 3.0, (64, 64, 3)).astype(np.float32)
    image = np.concatenate([straight * alpha, alpha], axis=-1)
    exposure = choose_exposure(image, np.zeros((1, 3)))
    shown = expose(image, exposure.factor)
    peak = (shown[..., :3] / shown[..., 3:]).max(axis=-1)
    codes = np.rint(255 * np.where(peak <= 0.0031308, 12.92 * peak,
                                   1.055 * np.clip(peak, 0, None) ** (1 / 2.4) - 0.055))
    assert 0.0 < np.mean(codes >= 255) <= 0.01
    assert np.array_equal(shown[..., 3], image[..., 3])  # alpha untouched
    dim = np.concatenate([straight * 0.2 * alpha, alpha], axis=-1)
    assert choose_exposure(dim, np.zeros((1, 3))).factor == 1.0
    assert expose(dim, 1.0) is dim


def test_auto_also_keeps_the_gltf_colours_in_range():
    image = np.zeros((4, 4, 4), dtype=np.float32)
    colours = np.linspace(0.0, 2.0, 300).reshape(100, 3)
    factor = choose_exposure(image, colours).factor
    assert np.mean(colours * factor > 1.0) <= 0.01 and factor < 0.51


def test_a_generated_two_light_stratus_no_longer_clips(tmp_path):
    stage = tmp_path / "stratus.usda"
    result = CliRunner().invoke(cli, ["generate", "stratus", "-o", str(stage), "--lights", "2",
                                      "--particles", "1500"])
    assert result.exit_code == 0, result.output
    out = tmp_path / "o"
    assert CliRunner().invoke(cli, ["bake", str(stage), "-o", str(out), "-q",
                                    *SMALL]).exit_code == 0
    report = json.loads((out / "report.json").read_text())
    for cloud in report["clouds"]:
        assert clipped_share(out / cloud["name"] / "atlas.png") <= 0.01
        assert cloud["exposure"]["factor"] < 1.0
    plain = CliRunner().invoke(cli, ["bake", str(stage), "-o", str(tmp_path / "p"), *SMALL,
                                     "--exposure", "1"])
    assert "warning" in plain.stderr  # as it was: most of it clips, and now it says so
