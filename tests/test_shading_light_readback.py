"""The seed's per-particle light pass, kept as the baseline: one round trip per particle, the
float64 oracle's values, and the light buffer left as each splat rule says."""

from __future__ import annotations

import numpy as np

from cloudbake.reference.light_pass import light_pass_oracle
from cloudbake.scene import Light
from cloudbake.shading.light.dispatch import light_pass
from cloudbake.shading.light.readback import light_framebuffer, splat_draws
from cloudbake.shading.light.upload import sorted_particles
from cloudbake.shading.model import ModelParams
from cloudbake.tolerances import TOL
from tests.clouds import cumulus_cloud

LIGHT = Light("l", "", np.array([0.0, -0.8, -0.6]), np.ones(3))
PARAMS = ModelParams(light_buffer=32)


def test_the_readback_pass_is_the_oracle_at_one_round_trip_per_particle(ctx):
    cloud = cumulus_cloud(50, seed=10, size=100.0)
    result = light_pass(ctx, cloud, LIGHT, PARAMS, "readback")
    assert result.round_trips == 50
    np.testing.assert_allclose(result.transmittance, light_pass_oracle(cloud, LIGHT, PARAMS),
                               rtol=TOL.light_pass_rtol, atol=TOL.light_pass_rtol)


def test_the_light_buffer_starts_at_i0_and_a_dark_splat_only_darkens_it(ctx):
    fbo = light_framebuffer(ctx, 32)
    cleared = np.frombuffer(fbo.read(components=1, dtype="f4"), dtype="f4")
    np.testing.assert_array_equal(cleared, 1.0)
    particles = sorted_particles(cumulus_cloud(20, seed=2, size=100.0), LIGHT, PARAMS)
    with splat_draws(ctx, particles, "a test's splats") as draws:
        draws.splat(0, np.zeros(len(particles)))  # colour 0: dst = (1 − s)·dst
        after = np.frombuffer(draws.fbo.read(components=1, dtype="f4"), dtype="f4")
    assert after.min() < 1.0 and after.max() <= 1.0 and after.min() >= 0.0
