"""--model octaves: its light passes, eye pass, limits and options (README, "Multiple
scattering by octaves")."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner
from cloudbake.cli.main import cli

from cloudbake.errors import CloudbakeError
from cloudbake.gl.target import FloatTarget
from cloudbake.reference.eye_pass import eye_pass_oracle
from cloudbake.reference.light_pass import light_pass_oracle
from cloudbake.scene import Cloud, Light, default_sun
from cloudbake.shading.eye_pass import EyePass
from cloudbake.shading.light.dispatch import SHARED_FROM, light_pass, octave_light_passes
from cloudbake.shading.model import ModelParams
from cloudbake.shading.octaves import octave_phase
from cloudbake.shading.shade import shade
from cloudbake.tolerances import TOL
from cloudbake.views.camera import frame_up
from tests.clouds import cumulus_cloud

SUN = default_sun()
RIM = Light("rim", "", np.array([0.6, 0.0, 0.8]), np.array([0.5, 0.4, 0.3]))
# Harris's forward factor (octave_forward None) and no depth weights (octave_depth None,
# tests/test_shading_octaves_depth.py) unless a test sets them.
OCTAVES = dict(octave_contribution=0.45, octave_extinction=0.55, octave_eccentricity=0.4,
               octave_forward=None, octave_depth=None)


def octaves(k: int, **more) -> ModelParams:
    return ModelParams.named("octaves", octaves=k, light_buffer=64, **{**OCTAVES, **more})


def render(ctx, cloud: Cloud, lights: list[Light], params: ModelParams, direction,
           size: int = 64) -> tuple[np.ndarray, object]:
    shaded = shade(ctx, cloud, lights, params)
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    with FloatTarget(ctx, size) as target:
        target.clear()
        eye = EyePass(ctx, cloud, lights, shaded.eye_lit, params)
        eye.render(target, (0, 0, size, size), d, frame_up(d))
        image = target.read(bottom_up=True).astype(np.float64)
        eye.release()
    return image, shaded


@pytest.mark.parametrize("octave", [1, 2, 3])
@pytest.mark.parametrize("method", ["exact", "readback"])
def test_each_octave_is_an_exact_light_pass_of_its_thinned_splats(ctx, octave, method):
    """Octave i's I_k equal the sequential recurrence with opacity 1 − (1 − s)^(bⁱ)."""
    base = cumulus_cloud(150, seed=3, size=40.0)
    # p(0)·scatter < 1 for every octave (a larger one is capped at 1: no shadow at all).
    cloud = Cloud.from_arrays("c", base.positions, base.radii, albedo=0.3)
    params = octaves(4, phase="henyey-greenstein", g=0.3)
    expected = light_pass_oracle(cloud, SUN, params, octave=octave)
    got = light_pass(ctx, cloud, SUN, params, method, octave=octave).transmittance
    np.testing.assert_allclose(got, expected, rtol=TOL.light_pass_rtol, atol=0)
    assert expected.min() < 0.9  # there are shadows to get right
    # With the same splat colour (isotropic), thinner splats let more light through.
    isotropic = octaves(4, phase="isotropic")
    assert (light_pass_oracle(cloud, SUN, isotropic, octave=octave).mean()
            > light_pass_oracle(cloud, SUN, isotropic).mean())


@pytest.mark.parametrize("forward", [0.0, 0.8])
def test_the_forward_factor_sets_every_octaves_splat_colour(ctx, forward):
    cloud = cumulus_cloud(150, seed=4, size=40.0)
    params = octaves(3, phase="henyey-greenstein", g=0.85, octave_forward=forward)
    for octave in range(3):
        expected = light_pass_oracle(cloud, SUN, params, octave=octave)
        got = light_pass(ctx, cloud, SUN, params, octave=octave).transmittance
        np.testing.assert_allclose(got, expected, rtol=TOL.light_pass_rtol, atol=0)
        assert expected.min() < 0.99  # f < 1: the light pass casts shadows (capped p(0): none)
    # f = 0 is pure extinction: darker than keeping 80 % of what each splat takes.
    if forward == 0.0:
        brighter = octaves(3, phase="henyey-greenstein", g=0.85, octave_forward=0.8)
        assert (light_pass_oracle(cloud, SUN, params).mean()
                < light_pass_oracle(cloud, SUN, brighter).mean())


def test_one_octave_is_the_single_scattering_model(ctx):
    """K = 1 renders exactly what the Harris–Lastra model does with the same parameters."""
    cloud = cumulus_cloud(200, seed=5, size=50.0)
    single = ModelParams(phase="henyey-greenstein", g=0.7, albedo=0.3, ambient=0.2,
                         light_buffer=64)
    one = octaves(1, phase="henyey-greenstein", g=0.7, albedo=0.3, ambient=0.2)
    for direction in ([0.3, 0.2, 0.9], [0.0, -1.0, 0.1]):
        a, shaded_a = render(ctx, cloud, [SUN, RIM], single, direction)
        b, shaded_b = render(ctx, cloud, [SUN, RIM], one, direction)
        assert np.array_equal(a, b)
        assert np.array_equal(shaded_a.lit, shaded_b.lit)
    assert a[..., 3].max() > 0.5


def test_the_eye_pass_sums_the_octaves_with_their_phases(ctx):
    """GL against the numpy eye-pass oracle: K rows per light, octave i with phase p_i."""
    cloud = cumulus_cloud(200, seed=7, size=50.0)
    params = octaves(3, phase="henyey-greenstein", g=0.6, albedo=0.2)
    d = np.array([0.3, 0.2, 0.9]) / np.linalg.norm([0.3, 0.2, 0.9])
    image, shaded = render(ctx, cloud, [SUN, RIM], params, d, size=96)
    assert shaded.eye_lit.shape == (6, len(cloud), 3)
    expected = eye_pass_oracle(cloud, shaded.eye_lit, params, d, frame_up(d), 96,
                               lights=[SUN, RIM])
    np.testing.assert_allclose(image, expected, rtol=TOL.eye_pass_rtol, atol=TOL.eye_pass_atol)
    # The octaves add light: K = 3 is brighter than K = 1 everywhere it is covered.
    single, _ = render(ctx, cloud, [SUN, RIM], octaves(1, phase="henyey-greenstein", g=0.6,
                                                       albedo=0.2), d, size=96)
    covered = expected[..., 3] > 0.05
    assert np.all(image[covered, :3] > single[covered, :3])


def test_octave_phases_grow_isotropic():
    params = octaves(4, phase="henyey-greenstein", g=0.8)
    forward = [float(octave_phase(1.0, params, i)) for i in range(4)]
    assert forward == sorted(forward, reverse=True) and forward[0] > 20 * forward[3] / 5
    rayleigh = octaves(4)  # the model's own phase replaced by rayleigh below
    blend = ModelParams.named("octaves", phase="rayleigh", octaves=4, **OCTAVES)
    assert float(octave_phase(1.0, blend, 3)) == pytest.approx(
        0.4 ** 3 * 1.5 + (1.0 - 0.4 ** 3))
    assert rayleigh.octaves == 4


@pytest.mark.parametrize("bad", [dict(octave_contribution=0.6, octave_extinction=0.5),
                                 dict(octaves=0), dict(octave_eccentricity=1.5),
                                 dict(octave_extinction=0.0)])
def test_invalid_octave_constants_are_an_error(bad):
    with pytest.raises(CloudbakeError):
        ModelParams.named("octaves", **bad)


def test_octaves_are_an_option_of_the_octaves_model_only():
    with pytest.raises(CloudbakeError, match="octaves model"):
        ModelParams.named("harris", octaves=3)
    assert "octaves" not in ModelParams.named("harris").to_dict()
    assert ModelParams.named("octaves").to_dict()["octaves"] >= 1


def test_cli_rejects_a_greater_than_b(tmp_path):
    config = tmp_path / "bake.toml"
    config.write_text('[model]\nmodel = "octaves"\noctave_contribution = 0.9\n'
                      'octave_extinction = 0.5\n')
    result = CliRunner().invoke(cli, ["bake", "examples/cumulus.usda", "-o",
                                      str(tmp_path / "out"), "--config", str(config)])
    assert result.exit_code == 1
    assert "a ≤ b" in result.output and "Traceback" not in result.output
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("density", [1e-4, 1e-2, 1.0, 1e2, 1e4])
def test_optical_depth_thin_to_thick_stays_finite_and_bounded(ctx, density):
    rng = np.random.default_rng(1)
    cloud = Cloud.from_arrays("d", rng.normal(size=(400, 3)) * 0.5, 0.2,
                              density=np.full(400, density))
    params = octaves(4, phase="isotropic")
    image, shaded = render(ctx, cloud, [SUN], params, [0.3, -0.9, 0.2])
    assert np.isfinite(image).all() and np.isfinite(shaded.eye_lit).all()
    # Every octave's light buffer is a blend of values ≤ 1 (colour factor ≤ 1): I_k ≤ I0.
    for octave in range(4):
        values = light_pass(ctx, cloud, SUN, params, octave=octave).transmittance
        assert 0.0 <= values.min() and values.max() <= 1.0 + TOL.float32
    assert 0.0 <= image[..., 3].min() and image[..., 3].max() <= 1.0 + TOL.float32


def test_zero_particles_shade_to_nothing(ctx):
    shaded = shade(ctx, Cloud.from_arrays("empty", np.zeros((0, 3)), 1.0), [SUN, RIM],
                   octaves(3))
    assert shaded.eye_lit.shape == (6, 0, 3) and shaded.lit.shape == (2, 0, 3)


@pytest.mark.parametrize("case", ["stack", "line", "one", "far", "grazing"])
def test_the_stability_cases_stay_finite(ctx, case):
    light = SUN
    if case == "stack":
        cloud = Cloud.from_arrays("stack", np.zeros((50, 3)), 1.0)
    elif case == "line":
        cloud = Cloud.from_arrays("line", np.outer(np.linspace(0, 5, 60), -SUN.direction), 0.3)
    elif case == "one":
        cloud = Cloud.from_arrays("one", [[0.0, 0.0, 0.0]], 1.0)
    elif case == "far":
        cloud = cumulus_cloud(200, seed=2, size=50.0)
        cloud = Cloud.from_arrays("far", cloud.positions + 1e5, cloud.radii)
    else:
        cloud = cumulus_cloud(200, seed=2, size=50.0)
        light = Light("g", "", np.array([1.0, -1e-6, 0.0]), np.ones(3))
    image, shaded = render(ctx, cloud, [light], octaves(4, phase="henyey-greenstein", g=0.9),
                           [0.2, 0.3, 0.9])
    assert np.isfinite(image).all() and np.isfinite(shaded.eye_lit).all()
    assert 0.0 <= image[..., 3].min() and image[..., 3].max() <= 1.0 + TOL.float32
    assert shaded.transmittance.max() <= 1.0 + TOL.float32


@pytest.mark.parametrize("k", [3, 5, 9])
def test_octaves_sharing_a_light_buffer_equal_their_own_passes(ctx, k):
    """Octaves 1 … K−1 four per 4-channel pass (K − 1 ≥ SHARED_FROM, f set): bit for bit
    their own passes; octave 0 has its own."""
    cloud = cumulus_cloud(300, seed=9, size=60.0)
    params = octaves(k, phase="henyey-greenstein", g=0.85, octave_forward=0.6)
    assert k - 1 >= SHARED_FROM
    shared, round_trips, _ = octave_light_passes(ctx, cloud, SUN, params)
    assert round_trips == 1 + -(-(k - 1) // 4)  # octave 0, then one pass per four octaves
    for octave in range(k):
        own = light_pass(ctx, cloud, SUN, params, octave=octave).transmittance
        assert np.array_equal(shared[octave], own)
    last = light_pass_oracle(cloud, SUN, params, octave=k - 1)
    np.testing.assert_allclose(shared[k - 1], last, rtol=TOL.light_pass_rtol, atol=0)
    assert shared[0].min() < shared[k - 1].min()  # thinner octaves reach deeper
