"""`--supersample K` (README, "`bake` options"): render at K× and box-filter down;
the manifest says what was used."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.atlas.images import read_image
from cloudbake.config import BakeOptions
from cloudbake.errors import CloudbakeError
from cloudbake.generate import generate
from cloudbake.plan import plan_cloud
from cloudbake.scene import Scene
from cloudbake.shading.frames import render_atlas
from cloudbake.shading.shade import shade
from cloudbake.tolerances import TOL
from tests.convergence import ConvergenceCheck

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
#: 2 × 2 frames of 32 px (24 px content): small enough to render at 4× in a blink.
SMALL = BakeOptions(frames=2, tile=32, gutter=4)


def _scene() -> Scene:
    clouds, lights = generate("cumulus", 5, 300)
    return Scene(source="generated", clouds=clouds, lights=lights)


def _render(ctx, scene: Scene, options: BakeOptions, shaded=None, atlas_factor: int = 1):
    """The atlas render_atlas returns; `atlas_factor` renders the plan's atlas scaled up."""
    cloud = scene.clouds[0]
    shaded = shaded or shade(ctx, cloud, scene.lights, options.model)
    plan = plan_cloud(cloud, options)
    if atlas_factor > 1:
        plan = replace(plan, atlas=plan.atlas.scaled(atlas_factor))
    return render_atlas(ctx, cloud, scene.lights, shaded.lit, options.model, plan.layout,
                        plan.atlas, options.supersample), plan


def _box_mean(image: np.ndarray, k: int) -> np.ndarray:
    """The K × K box filter as a sum of K² strided sub-images (independent of downsample)."""
    total = np.zeros((image.shape[0] // k, image.shape[1] // k, 4))
    for i in range(k):
        for j in range(k):
            total += image[i::k, j::k]
    return total / (k * k)


def test_the_downsample_is_a_box_filter_of_a_k_times_render(ctx):
    scene = _scene()
    shaded = shade(ctx, scene.clouds[0], scene.lights, SMALL.model)
    plain, _ = _render(ctx, scene, SMALL, shaded)
    for k in (2, 3):
        options = replace(SMALL, supersample=k)
        filtered, plan = _render(ctx, scene, options, shaded)
        big, _ = _render(ctx, scene, SMALL, shaded, atlas_factor=k)
        assert filtered.shape == (plan.atlas.height, plan.atlas.width, 4) == plain.shape
        assert big.shape == (k * plan.atlas.height, k * plan.atlas.width, 4)
        assert np.allclose(filtered, _box_mean(big, k), atol=TOL.float32, rtol=0)
        # It did render something finer:
        assert not np.allclose(filtered, plain, atol=TOL.visibly_different)


@pytest.mark.parametrize("k", [1, 2, 4])
def test_alpha_stays_in_range(ctx, k):
    image, _ = _render(ctx, _scene(), replace(SMALL, supersample=k))
    assert np.isfinite(image).all()
    assert image[..., 3].min() >= 0.0 and image[..., 3].max() <= 1.0 + TOL.float32
    assert image[..., 3].max() > 0.5  # the cloud is there
    assert np.all(image[..., :3] >= 0.0)


def test_error_against_a_fine_reference_falls_from_k1_to_k2(ctx):
    scene = _scene()
    shaded = shade(ctx, scene.clouds[0], scene.lights, SMALL.model)
    reference, _ = _render(ctx, scene, replace(SMALL, supersample=4), shaded)
    rms, images = {}, {"reference_k4": reference}
    for k in (1, 2):
        images[f"k{k}"], _ = _render(ctx, scene, replace(SMALL, supersample=k), shaded)
        rms[k] = float(np.sqrt(np.mean((images[f"k{k}"].astype(np.float64) - reference) ** 2)))
    print(f"RMS premultiplied RGBA against the K=4 render: K=1 {rms[1]:.5f}, K=2 {rms[2]:.5f}")
    ConvergenceCheck("supersampling", ratio=0.75).check(rms, images)


def test_manifest_and_report_record_k(tmp_path):
    out = tmp_path / "out"
    result = CliRunner().invoke(cli, ["bake", str(EXAMPLES / "cumulus.usda"), "-o", str(out),
                                      "--frames", "2", "--tile", "32", "--supersample", "2",
                                      "-q"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    manifest = json.loads((out / "cumulus" / "atlas.json").read_text())
    report = json.loads((out / "report.json").read_text())
    assert manifest["cloudbake"]["tile"]["supersample"] == 2
    assert report["settings"]["supersample"] == 2
    alpha = read_image(out / "cumulus" / "atlas.exr")[..., 3]
    assert alpha.min() >= 0.0 and alpha.max() <= 1.0


@pytest.mark.parametrize("k", [0, -1, 2.5, True])
def test_k_must_be_a_whole_number_of_at_least_one(k):
    cloud = _scene().clouds[0]
    with pytest.raises(CloudbakeError, match="--supersample must be a whole number"):
        plan_cloud(cloud, replace(SMALL, supersample=k))


def test_k_times_the_atlas_over_max_atlas_is_an_error():
    cloud = _scene().clouds[0]
    options = BakeOptions(frames=4, tile=64, max_atlas=256)
    assert plan_cloud(cloud, options).atlas.width == 256  # fits without supersampling
    with pytest.raises(CloudbakeError) as caught:
        plan_cloud(cloud, replace(options, supersample=2))
    message = str(caught.value)
    for text in ("--supersample 2", "512×512", "--max-atlas 256", cloud.path):
        assert text in message, text


def test_cli_rejects_k_out_of_the_schema_range(tmp_path):
    result = CliRunner().invoke(cli, ["bake", str(EXAMPLES / "cumulus.usda"), "-o",
                                      str(tmp_path / "o"), "--supersample", "9"])
    assert result.exit_code == 2 and "Invalid value for '--supersample'" in result.stderr
    assert not (tmp_path / "o").exists()
