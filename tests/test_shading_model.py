"""`--model`: the paper's model unchanged, and the calibrated one with its fitted constants."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.config import resolve_options
from cloudbake.shading.model import MODELS, ModelParams


def test_harris_is_the_papers_constants():
    assert ModelParams.named("harris") == ModelParams()
    paper = ModelParams()
    assert (paper.extinction, paper.albedo, paper.solid_angle, paper.splat_peak,
            paper.ambient, paper.phase) == (80.0, 0.9, 0.09, 0.4, 0.3, "rayleigh")


def test_calibrated_sets_its_constants_and_the_user_still_wins():
    fitted = resolve_options(overrides={"model": {"model": "calibrated"}}).model
    assert fitted.model == "calibrated" and fitted.phase == "henyey-greenstein"
    assert fitted != ModelParams()  # (its constants are the fit's: see the path-tracer test)
    tuned = resolve_options({"model": {"model": "calibrated", "g": 0.5}}).model
    assert tuned.g == 0.5 and tuned.albedo == MODELS["calibrated"]["albedo"]


def test_unknown_model_is_a_clear_error(tmp_path):
    result = CliRunner().invoke(cli, ["bake", "x.usda", "-o", str(tmp_path / "o"),
                                      "--model", "mie"])
    assert result.exit_code == 2 and "mie" in result.output


def test_the_manifest_records_the_model(tmp_path):
    stage = tmp_path / "c.usda"
    runner = CliRunner()
    assert runner.invoke(cli, ["generate", "cumulus", "-o", str(stage), "--particles",
                               "200"]).exit_code == 0
    result = runner.invoke(cli, ["bake", str(stage), "-o", str(tmp_path / "out"), "--model",
                                 "calibrated", "--frames", "2", "--tile", "32", "--quiet"])
    assert result.exit_code == 0, result.output
    manifest = json.loads((tmp_path / "out" / "cumulus" / "atlas.json").read_text())
    model = manifest["cloudbake"]["model"]
    assert model["model"] == "calibrated" and model["g"] == MODELS["calibrated"]["g"]


def test_calibrated_is_closer_to_the_path_tracer_than_the_paper(ctx):
    """Against the cached Mitsuba references (benchmarks/render_references.py), the fitted
    constants must beat the paper's by a wide margin; the cache is not in the repository."""
    from cloudbake.bench import calibrate
    from cloudbake.reference.cache import DEFAULT_CACHE

    try:
        cloud, lights, views = calibrate.references(DEFAULT_CACHE, render_missing=False)
    except FileNotFoundError as exc:
        pytest.skip(f"path-traced references not cached ({exc}); render them with "
                    "benchmarks/render_references.py (needs the `reference` extra)")
    paper = calibrate.evaluate(ctx, cloud, lights, views, ModelParams())
    fitted = calibrate.evaluate(ctx, cloud, lights, views, ModelParams.named("calibrated"))
    assert np.isfinite(fitted) and fitted < 0.5 and fitted < paper / 10


def test_calibrated_casts_no_shadow_because_its_forward_factor_saturates(ctx):
    """Why `--model calibrated` lights every particle of a cloud with I = 1 (issue 14): its HG
    g = 0.8 has p(0) = (1 + g)/(1 − g)² = 45, so the light pass's splat colour factor
    p(0)·albedo·τ·γ/(4π) = 2.3 is capped at 1 (buffer.MAX_FORWARD_FACTOR), and with colour
    1·I_k the recurrence dst = I_k·s + (1 − s)·dst keeps a buffer of 1 at 1: each puff passes
    on all the light it takes. A property of the fitted constants, not a fault of the pass:
    the same cloud with the factor just under 1 casts shadows, and the oracle agrees."""
    from cloudbake.bench.radiance import with_albedo
    from cloudbake.generate import generate
    from cloudbake.reference.light_pass import light_pass_oracle
    from cloudbake.shading.light.dispatch import light_pass

    params = ModelParams.named("calibrated", light_buffer=64)
    clouds, lights = generate("cumulus", 0, 300)
    cloud = with_albedo(clouds[0], params.albedo)
    g = params.g
    factor = (1 + g) / (1 - g) ** 2 * params.albedo * 80.0 * 0.09 / (4 * np.pi)
    assert factor > 2.0
    lit = light_pass(ctx, cloud, lights[0], params).transmittance
    np.testing.assert_allclose(lit, 1.0, rtol=0, atol=1e-6)
    np.testing.assert_allclose(light_pass_oracle(cloud, lights[0], params), 1.0, atol=1e-12)
    below = ModelParams.named("calibrated", light_buffer=64, albedo=params.albedo * 0.9 / factor)
    shadowed = light_pass(ctx, with_albedo(clouds[0], below.albedo), lights[0], below)
    assert shadowed.transmittance.min() < 0.95
