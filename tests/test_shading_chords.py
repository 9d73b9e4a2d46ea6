"""The octaves model lit by chords (shading/light/chords.py), judged by the path tracer's own
medium: the voxel grid of reference/density.py marched to the light (an independent oracle)."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.errors import CloudbakeError
from cloudbake.reference.density import voxelize
from cloudbake.reference.kernel import peak_opacity
from cloudbake.reference.transmittance import optical_depth_along
from cloudbake.scene import Cloud, Light
from cloudbake.shading.colors import lit_colors
from cloudbake.shading.light.chords import (
    chord_depths,
    gl_chord_depths,
    octave_transmittances,
)
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade

SCHEMAS = Path(__file__).resolve().parents[1] / "schemas"


def _heap(n: int = 40, seed: int = 4) -> Cloud:
    rng = np.random.default_rng(seed)
    return Cloud.from_arrays("heap", rng.normal(size=(n, 3)) * 0.8 + 5e4,
                             rng.uniform(0.5, 1.0, n),
                             opacity=np.where(rng.uniform(size=n) < 0.5, 0.6, 1.0))


def test_an_isolated_puff_is_lit_through_half_its_chord():
    params = ModelParams.named("octaves", splat_peak=0.9)
    cloud = Cloud.from_arrays("one", [[1.0, 2.0, 3.0]], [2.0])
    a = float(peak_opacity(cloud, params)[0])
    to_light, line = chord_depths(cloud, params, np.array([0.0, 0.6, 0.8]))
    np.testing.assert_allclose([to_light[0], line[0]], [-0.5 * np.log1p(-a), -np.log1p(-a)],
                               rtol=1e-12)


@pytest.mark.parametrize("towards", [[0.2, 0.9, -0.4], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
def test_chords_give_the_medium_s_optical_depths(towards):
    # Overlapping puffs of two peaks, 50 km from the origin: each centre's optical depth to the
    # light and along its whole line, against the grid marched there (its blur under 1 %).
    cloud = _heap()
    params = ModelParams.named("octaves", splat_peak=0.9)
    towards = np.asarray(towards) / np.linalg.norm(towards)
    grid = voxelize(cloud, params, 160)
    marched = optical_depth_along(grid, cloud.positions, towards)
    line = marched + optical_depth_along(grid, cloud.positions, -towards)
    summed, whole = chord_depths(cloud, params, towards)
    assert summed.max() > 3.0 and summed.min() < 0.6 * summed.max()
    np.testing.assert_allclose(whole, line, rtol=0.02, atol=0.01)
    np.testing.assert_allclose(summed, marched, rtol=0.02, atol=0.01)
    assert np.all(summed <= whole + 1e-12)


def test_the_octaves_take_their_share_of_the_optical_depth(ctx):
    cloud = _heap(seed=7)
    params = ModelParams.named("octaves", octave_light="chords")
    light = Light(name="sun", path="", direction=np.array([0.0, -1.0, 0.0]), color=np.ones(3))
    to_light, _ = chord_depths(cloud, params, np.array([0.0, 1.0, 0.0]))
    values, through = octave_transmittances(cloud, params, light.direction, params.octaves)
    b, f = params.octave_extinction, params.octave_forward
    for i in range(params.octaves):
        np.testing.assert_allclose(values[i], np.exp(-(1.0 - f) * b**i * to_light), rtol=1e-12)
    shaded = shade(ctx, cloud, [light], params)  # summed on the GL: float32
    np.testing.assert_allclose(shaded.transmittance[0], values[0], rtol=1e-5)
    np.testing.assert_allclose(shaded.eye_lit[0],
                               lit_colors(cloud, [light], values[:1], params)[0], rtol=1e-5)
    assert shaded.eye_lit.shape == (params.octaves, len(cloud), 3)
    assert np.isfinite(shaded.eye_lit).all() and through.max() <= 1.0
    unlit = octave_transmittances(cloud, ModelParams.named("octaves", octave_light="chords",
                                                           attenuation=False), light.direction, 3)
    assert np.all(unlit[0] == 1.0) and np.all(unlit[1] == 1.0)


def test_the_option_is_the_octaves_model_s_and_recorded():
    assert ModelParams.named("octaves", octave_light="chords").to_dict()["octave_light"] == \
        "chords"
    assert ModelParams.named("octaves").to_dict()["octave_light"] == "splats"
    assert "octave_light" not in ModelParams().to_dict()
    with pytest.raises(CloudbakeError, match="octaves model"):
        ModelParams(octave_light="chords")
    with pytest.raises(CloudbakeError, match="not one of"):
        ModelParams.named("octaves", octave_light="beams")
    schema = json.loads((SCHEMAS / "config.schema.json").read_text(encoding="utf-8"))
    model = schema["properties"]["model"] if "model" in schema["properties"] else None
    assert model is not None
    for value, ok in (("chords", True), ("beams", False)):
        errors = list(jsonschema.Draft202012Validator(model).iter_errors(
            {"octave_light": value}))
        assert (not errors) == ok, value


def test_a_cloud_of_many_peaks_shares_between_levels():
    # 60 distinct peaks: more than PEAK_LEVELS, so each pair's share is interpolated between
    # two tabulated peaks; still the medium's optical depths.
    rng = np.random.default_rng(12)
    n = 60
    cloud = Cloud.from_arrays("varied", rng.normal(size=(n, 3)) * 0.9, rng.uniform(0.5, 1.0, n),
                              opacity=rng.uniform(0.2, 1.0, n))
    params = ModelParams.named("octaves", splat_peak=0.9)
    assert len(np.unique(peak_opacity(cloud, params))) == n
    towards = np.array([0.5, 0.5, 0.70710678])
    grid = voxelize(cloud, params, 160)
    summed, _ = chord_depths(cloud, params, towards)
    np.testing.assert_allclose(summed, optical_depth_along(grid, cloud.positions, towards),
                               rtol=0.02, atol=0.01)


@pytest.mark.parametrize("case", ["empty", "one", "stacked", "points", "thin", "thick",
                                  "grazing"])
def test_the_stability_cases_stay_finite(ctx, case):
    rng = np.random.default_rng(3)
    positions, radii, density = rng.normal(size=(300, 3)) * 0.5, np.full(300, 0.2), None
    direction = np.array([0.3, -0.9, 0.2])
    if case == "empty":
        positions, radii = np.zeros((0, 3)), np.zeros(0)
    elif case == "one":
        positions, radii = positions[:1], radii[:1]
    elif case == "stacked":  # one point, many puffs: every pair at impact 0, t = 0
        positions = np.zeros((50, 3))
        radii = np.full(50, 0.3)
    elif case == "points":  # no puff has a radius: nothing is in anything's way
        radii = np.zeros(300)
    elif case in ("thin", "thick"):
        density = np.full(300, 1e-4 if case == "thin" else 1e4)
    else:  # a sun at 5° over a flat sheet
        positions[:, 1] *= 0.02
        direction = np.array([np.cos(np.radians(5.0)), -np.sin(np.radians(5.0)), 0.0])
    cloud = Cloud.from_arrays(case, positions, radii,
                              **({} if density is None else {"density": density}))
    light = Light(name="sun", path="", direction=direction / np.linalg.norm(direction),
                  color=np.ones(3))
    shaded = shade(ctx, cloud, [light], ModelParams.named("octaves", octave_light="chords"))
    assert np.isfinite(shaded.eye_lit).all()
    assert shaded.transmittance.size == 0 or (shaded.transmittance.min() >= 0.0
                                              and shaded.transmittance.max() <= 1.0)


def test_a_bake_lit_by_chords_says_so(tmp_path):
    config = tmp_path / "bake.toml"
    config.write_text('[model]\nmodel = "octaves"\noctave_light = "chords"\n')
    out = tmp_path / "out"
    result = CliRunner().invoke(cli, ["bake", "examples/cumulus.usda", "-o", str(out),
                                      "--config", str(config), "--frames", "4", "--tile", "32",
                                      "--maps", "none", "-q"])
    assert result.exit_code == 0, result.output
    manifest = json.loads(next(out.glob("*/atlas.json")).read_text(encoding="utf-8"))
    assert manifest["cloudbake"]["model"]["octave_light"] == "chords"
    bad = tmp_path / "bad.toml"
    bad.write_text('[model]\nmodel = "harris"\noctave_light = "chords"\n')
    result = CliRunner().invoke(cli, ["bake", "examples/cumulus.usda", "-o",
                                      str(tmp_path / "no"), "--config", str(bad)])
    assert result.exit_code == 1 and "octaves model" in result.output
    assert not (tmp_path / "no").exists()


@pytest.mark.parametrize("case", ["heap", "varied", "far"])
def test_the_gl_sums_are_the_hosts(ctx, case):
    # chords.comp.glsl against chord_depths (float32 against float64), for a cloud of two peaks,
    # one of more peaks than PEAK_LEVELS (interpolated between levels), and one 50 km out.
    rng = np.random.default_rng(21)
    if case == "varied":
        cloud = Cloud.from_arrays("varied", rng.normal(size=(80, 3)), rng.uniform(0.3, 1.0, 80),
                                  opacity=rng.uniform(0.1, 1.0, 80))
    else:
        cloud = _heap(n=120, seed=5)
        if case == "far":
            cloud = Cloud.from_arrays("far", cloud.positions + 5e4, cloud.radii,
                                      opacity=cloud.opacity)
    params = ModelParams.named("octaves", splat_peak=0.9, octave_light="chords")
    towards = np.array([0.3, 0.8, -0.52])
    host, host_line = chord_depths(cloud, params, towards)
    gl, gl_line = gl_chord_depths(ctx, cloud, params, towards)
    assert host.max() > 2.0
    np.testing.assert_allclose(gl, host, rtol=1e-4, atol=1e-5)
    np.testing.assert_allclose(gl_line, host_line, rtol=1e-4, atol=1e-5)


def test_a_cloud_too_crowded_for_one_invocation_is_summed_on_the_host(ctx, monkeypatch):
    import cloudbake.shading.light.chords as chords

    cloud = _heap(n=60, seed=6)
    params = ModelParams.named("octaves", octave_light="chords")
    towards = np.array([0.0, 1.0, 0.0])
    calls = []
    host = chords.chord_depths
    monkeypatch.setattr(chords, "chord_depths", lambda *a: calls.append(a) or host(*a))
    monkeypatch.setattr(chords, "GL_MAX_CANDIDATES", 10)
    summed = chords.gl_chord_depths(ctx, cloud, params, towards)
    assert len(calls) == 1
    np.testing.assert_array_equal(summed[0], host(cloud, params, towards)[0])
