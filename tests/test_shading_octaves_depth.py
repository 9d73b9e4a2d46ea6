"""--model octaves' depth weights: octaves i ≥ 1 scaled by 1 − T_k^β, T_k the cloud's
transmittance along the light through particle k (shading/light/through.py; README, "Multiple
scattering by octaves")."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.errors import CloudbakeError
from cloudbake.reference.light_pass import light_pass_oracle, through_transmittance_oracle
from cloudbake.scene import Cloud, default_sun
from cloudbake.shading.colors import lit_colors
from cloudbake.shading.light.dispatch import octave_light_passes
from cloudbake.shading.light.through import through_transmittance
from cloudbake.shading.model import MODELS, ModelParams
from cloudbake.shading.octaves import depth_weights, octave_buffer
from cloudbake.shading.shade import shade
from cloudbake.tolerances import TOL
from tests.clouds import cumulus_cloud, octaves

SUN = default_sun()


@pytest.mark.parametrize("beta", [0.5, 2.0])
def test_the_depth_weight_is_one_minus_t_to_the_beta(beta):
    t = np.array([0.0, 1e-12, 0.25, 0.9, 1.0])
    weights = depth_weights(t, octaves(2, octave_depth=beta))
    np.testing.assert_allclose(weights, 1.0 - t ** beta, rtol=1e-12, atol=1e-15)
    assert depth_weights(t, octaves(2, octave_depth=None)).tolist() == [1.0] * 5


def test_octaves_vanish_as_the_optical_depth_goes_to_zero(ctx):
    """Octave 1's share of what a particle scatters falls with the cloud's density, as
    multiple scattering does (∝ depth for a thin cloud), and equals aⁱ·(1 − T^β)·(I_1/I_0)·…
    exactly: the rows the eye pass sums."""
    base = cumulus_cloud(200, seed=5, size=50.0)
    shares = []
    # Opacity scale 1 − e^(−τ·density) with τ = 80: ~8e-4 … 1 (buffer.particle_opacity).
    for density in (1e-5, 1e-4, 1e-3, 1e-2, 1.0):
        cloud = Cloud.from_arrays("c", base.positions, base.radii,
                                  density=np.full(len(base), density))
        params = octaves(2)
        shaded = shade(ctx, cloud, [SUN], params)
        first, second = shaded.eye_lit[0, :, 0], shaded.eye_lit[1, :, 0]
        shares.append(float(second.sum() / first.sum()))
        through = through_transmittance(ctx, cloud, SUN, params)
        i1 = light_pass_oracle(cloud, SUN, params, octave=1)
        expected = 0.5 * (1.0 - through) * lit_colors(cloud, [SUN], i1[None], params)[0, :, 0]
        np.testing.assert_allclose(second, expected, rtol=TOL.light_pass_rtol, atol=1e-12)
    assert shares == sorted(shares) and shares[0] < 0.01 * shares[-1]
    # Unweighted (β unset) the thinnest cloud's octave 1 is still a·I_1/I_0 ≈ a of octave 0.
    thin = Cloud.from_arrays("c", base.positions, base.radii, density=np.full(len(base), 1e-5))
    plain = shade(ctx, thin, [SUN], octaves(2, octave_depth=None)).eye_lit
    assert plain[1, :, 0].sum() / plain[0, :, 0].sum() == pytest.approx(0.5, rel=1e-3)


def test_one_octave_ignores_the_depth_weight(ctx):
    cloud = cumulus_cloud(150, seed=6, size=40.0)
    a = shade(ctx, cloud, [SUN], octaves(1)).eye_lit
    b = shade(ctx, cloud, [SUN], octaves(1, octave_depth=None)).eye_lit
    assert np.array_equal(a, b)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_a_bad_depth_scale_is_an_error(bad):
    with pytest.raises(CloudbakeError, match="β"):
        octaves(2, octave_depth=bad)


def test_the_fitted_model_records_its_depth_scale():
    assert MODELS["octaves"]["octave_depth"] > 0
    assert ModelParams.named("octaves").to_dict()["octave_depth"] == MODELS["octaves"][
        "octave_depth"]
    assert "octave_depth" not in ModelParams.named("harris").to_dict()


def test_octaves_above_the_first_use_a_coarser_light_buffer():
    assert [octave_buffer(octaves(3, light_buffer=256), i) for i in range(3)] == [256, 64, 64]
    assert octave_buffer(octaves(3, light_buffer=32), 1) == 16  # never below 16 …
    assert octave_buffer(octaves(3, light_buffer=8), 1) == 8  # … nor above L
    assert octave_buffer(ModelParams.named("harris", light_buffer=256), 1) == 256


@pytest.mark.parametrize("density", [1e-6, 1e-3, 1.0, 1e4])
@pytest.mark.parametrize("case", ["cumulus", "stack", "far"])
def test_depth_weights_stay_finite_and_in_range(ctx, density, case):
    """The stability suite's cases, very thin to very thick: weights in [0, 1], finite rows."""
    if case == "stack":
        positions, radii = np.zeros((40, 3)), np.full(40, 1.0)
    else:
        base = cumulus_cloud(200, seed=2, size=50.0)
        positions = base.positions + (1e5 if case == "far" else 0.0)
        radii = base.radii
    cloud = Cloud.from_arrays(case, positions, radii, density=np.full(len(radii), density))
    params = octaves(3)
    through = through_transmittance(ctx, cloud, SUN, params)
    assert np.isfinite(through).all() and through.min() >= 0.0 and through.max() <= 1.0
    weights = depth_weights(through, params)
    assert weights.min() >= 0.0 and weights.max() <= 1.0
    shaded = shade(ctx, cloud, [SUN], params)
    assert np.isfinite(shaded.eye_lit).all() and shaded.eye_lit.min() >= 0.0


@pytest.mark.parametrize("k", [2, 3, 6])
def test_the_through_channel_of_the_shared_passes_equals_the_draw(ctx, k):
    """Where the octaves share exact 4-channel passes, T_k is one more channel (exponent 1,
    colour 0) read back after the pass: the same T_k as the splat draw and the oracle, and the
    octaves' I_k bit for bit those without it."""
    cloud = cumulus_cloud(200, seed=3, size=40.0)
    params = octaves(k)
    values, trips, through = octave_light_passes(ctx, cloud, SUN, params, through=True)
    np.testing.assert_allclose(through, through_transmittance(ctx, cloud, SUN, params),
                               rtol=TOL.light_pass_rtol, atol=1e-6)
    np.testing.assert_allclose(through, through_transmittance_oracle(cloud, SUN, params),
                               rtol=TOL.light_pass_rtol, atol=1e-6)
    plain, plain_trips, none = octave_light_passes(ctx, cloud, SUN, params)
    assert none is None and np.array_equal(values, plain)
    assert trips == 1 + -(-k // 4) + 1  # octave 0, the shared passes, T's read-back
    assert through.min() < 0.5


@pytest.mark.parametrize("method", ["readback", "slices"])
def test_every_light_pass_method_gets_the_depth_weights(ctx, method):
    """The non-exact methods take T_k from the splat draw: the rows agree with the exact
    method's shared passes (readback exactly, to float rounding; slices approximately)."""
    cloud = cumulus_cloud(120, seed=8, size=40.0)
    params = octaves(3)
    exact = shade(ctx, cloud, [SUN], params).eye_lit
    other = shade(ctx, cloud, [SUN], params, method=method).eye_lit
    if method == "readback":
        np.testing.assert_allclose(other, exact, rtol=TOL.light_pass_rtol, atol=1e-9)
    else:
        assert np.isfinite(other).all() and other[1:].sum() > 0.5 * exact[1:].sum()


def test_a_bad_depth_scale_in_bake_toml_is_an_error(tmp_path):
    from click.testing import CliRunner
    from cloudbake.cli.main import cli

    config = tmp_path / "bake.toml"
    config.write_text('[model]\nmodel = "octaves"\noctave_depth = 0.0\n')
    result = CliRunner().invoke(cli, ["bake", "examples/cumulus.usda", "-o",
                                      str(tmp_path / "out"), "--config", str(config)])
    assert result.exit_code == 1
    assert "octave_depth" in result.output and "Traceback" not in result.output
    assert not (tmp_path / "out").exists()
