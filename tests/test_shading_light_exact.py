"""The GPU light passes against the float64 oracle (README, "Benchmarks")."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cloudbake.reference.light_pass import light_pass_oracle
from cloudbake.scene import Cloud, Light, default_sun
from cloudbake.shading.light.dispatch import light_pass
from cloudbake.shading.model import ModelParams
from cloudbake.tolerances import TOL
from tests.clouds import cumulus_cloud


def assert_matches_oracle(ctx, cloud: Cloud, light: Light, params: ModelParams, method: str):
    expected = light_pass_oracle(cloud, light, params)
    result = light_pass(ctx, cloud, light, params, method)
    assert result.transmittance.shape == (len(cloud),)
    assert np.all(np.isfinite(result.transmittance))
    np.testing.assert_allclose(result.transmittance, expected, rtol=TOL.light_pass_rtol, atol=0)
    return result


@st.composite
def random_scene(draw):
    n = draw(st.integers(1, 40))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    scale = draw(st.sampled_from([0.01, 1.0, 300.0]))
    positions = rng.uniform(-1, 1, (n, 3)) * scale * np.array([1.0, 0.3, 1.0])
    radii = rng.uniform(0.05, 0.6, n) * scale
    cloud = Cloud.from_arrays(
        "random",
        positions,
        radii,
        opacity=rng.uniform(0.2, 1.0, n),
        albedo=rng.uniform(0.3, 1.0, n),
        density=rng.uniform(0.01, 2.0, n),
    )
    direction = rng.normal(size=3)
    light = Light("l", "", direction / np.linalg.norm(direction), np.ones(3))
    params = ModelParams(
        light_buffer=draw(st.sampled_from([16, 32, 64])),
        phase=draw(st.sampled_from(["rayleigh", "isotropic"])),
    )
    return cloud, light, params


FIXTURE_OK = [HealthCheck.function_scoped_fixture]  # the GL context is the same in every example


@settings(max_examples=30, deadline=None, suppress_health_check=FIXTURE_OK)
@given(random_scene())
def test_exact_matches_oracle_on_random_clouds(ctx, scene):
    assert_matches_oracle(ctx, *scene, "exact")


@settings(max_examples=10, deadline=None, suppress_health_check=FIXTURE_OK)
@given(random_scene())
def test_readback_matches_oracle_on_random_clouds(ctx, scene):
    assert_matches_oracle(ctx, *scene, "readback")


def dense_cloud() -> Cloud:
    rng = np.random.default_rng(1)
    n = 400
    radii = rng.uniform(0.8, 1.5, n)
    return Cloud.from_arrays("dense", rng.normal(size=(n, 3)), radii, density=3.0, albedo=0.3)


def sparse_cloud() -> Cloud:
    # Far apart and far smaller than a texel (the sub-texel splat rule is exercised).
    rng = np.random.default_rng(2)
    n = 300
    return Cloud.from_arrays("sparse", rng.uniform(-500, 500, (n, 3)), rng.uniform(0.05, 2.0, n))


def test_exact_and_readback_match_oracle_on_a_dense_cloud(ctx):
    params = ModelParams(light_buffer=96)
    for method in ("exact", "readback"):
        result = assert_matches_oracle(ctx, dense_cloud(), default_sun(), params, method)
    assert result.transmittance.min() < 0.05  # it really is dense


def test_exact_and_readback_match_oracle_on_a_sparse_cloud(ctx):
    params = ModelParams(light_buffer=128)
    for method in ("exact", "readback"):
        assert_matches_oracle(ctx, sparse_cloud(), default_sun(), params, method)


def test_a_cloud_far_from_the_origin_matches_the_oracle_and_the_cloud_at_the_origin(ctx):
    params = ModelParams(light_buffer=64)
    near = cumulus_cloud(300, seed=3, size=100.0)
    far = Cloud.from_arrays("far", near.positions + np.array([1e5, -3e4, 1e5]), near.radii)
    result = assert_matches_oracle(ctx, far, default_sun(), params, "exact")
    at_origin = light_pass(ctx, near, default_sun(), params).transmittance
    np.testing.assert_allclose(result.transmittance, at_origin, rtol=TOL.light_pass_rtol, atol=0)


def test_exact_needs_far_fewer_round_trips_than_particles(ctx):
    cloud = cumulus_cloud(3000, seed=4)
    params = ModelParams(light_buffer=128)
    result = assert_matches_oracle(ctx, cloud, default_sun(), params, "exact")
    assert result.round_trips < len(cloud) / 5
    assert light_pass(ctx, cloud, default_sun(), params, "readback").round_trips == len(cloud)


def test_without_attenuation_every_particle_sees_the_full_light(ctx):
    params = ModelParams(attenuation=False)
    result = light_pass(ctx, dense_cloud(), default_sun(), params)
    assert result.round_trips == 0
    assert np.all(result.transmittance == 1.0)
    assert np.all(light_pass_oracle(dense_cloud(), default_sun(), params) == 1.0)


def test_slices_is_approximate_in_range_and_exact_with_one_particle_per_slice(ctx):
    cloud = cumulus_cloud(200, seed=5, size=100.0)
    params = ModelParams(light_buffer=64)
    exact = light_pass(ctx, cloud, default_sun(), params).transmittance
    coarse = light_pass(ctx, cloud, default_sun(), params, "slices", slices=4)
    assert coarse.round_trips == 4
    assert np.all((coarse.transmittance > 0) & (coarse.transmittance <= 1.0 + TOL.float32))
    fine = light_pass(ctx, cloud, default_sun(), params, "slices", slices=len(cloud))
    np.testing.assert_allclose(fine.transmittance, exact, rtol=TOL.light_pass_rtol, atol=0)


def test_the_same_input_gives_bit_identical_transmittances(ctx):
    cloud = cumulus_cloud(500, seed=6, size=100.0)
    params = ModelParams(light_buffer=64)
    for method in ("exact", "readback", "slices"):
        first = light_pass(ctx, cloud, default_sun(), params, method).transmittance
        second = light_pass(ctx, cloud, default_sun(), params, method).transmittance
        assert first.tobytes() == second.tobytes(), method
