"""shade(): one light pass per light against the float64 oracle, and the octaves' lobes."""

from __future__ import annotations

import numpy as np

from cloudbake.reference.light_pass import light_pass_oracle
from cloudbake.scene import Light
from cloudbake.shading.colors import lit_colors
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.tolerances import TOL
from tests.clouds import cumulus_cloud

LIGHTS = [Light("a", "", np.array([0.0, -1.0, 0.0]), np.array([1.0, 0.9, 0.8])),
          Light("b", "", np.array([0.6, -0.8, 0.0]), np.array([0.2, 0.2, 0.4]))]


def test_each_lights_row_is_that_lights_own_pass(ctx):
    cloud = cumulus_cloud(100, seed=6, size=100.0)
    params = ModelParams(light_buffer=64)
    result = shade(ctx, cloud, LIGHTS, params)
    assert result.transmittance.shape == (2, 100) and len(result.round_trips) == 2
    for row, light in zip(result.transmittance, LIGHTS, strict=True):
        np.testing.assert_allclose(row, light_pass_oracle(cloud, light, params),
                                   rtol=TOL.light_pass_rtol, atol=TOL.light_pass_rtol)
    np.testing.assert_array_equal(result.lit, lit_colors(cloud, LIGHTS, result.transmittance,
                                                         params))
    assert result.eye_lit is result.lit and result.lobes is None


def test_no_light_is_an_empty_pass(ctx):
    cloud = cumulus_cloud(10, seed=1)
    result = shade(ctx, cloud, [], ModelParams())
    assert result.transmittance.shape == (0, 10) and result.round_trips == []


def test_the_octaves_lit_colour_is_the_sum_of_its_lobes(ctx):
    cloud = cumulus_cloud(80, seed=2, size=100.0)
    params = ModelParams.named("octaves", octaves=3)
    result = shade(ctx, cloud, LIGHTS[:1], params)
    assert result.lobes.shape == (3, 80, 3) and result.eye_lit is result.lobes
    np.testing.assert_allclose(result.lit[0], result.lobes.sum(axis=0), rtol=1e-6)
    # octave 0 is the plain light pass at the model's own buffer
    np.testing.assert_allclose(result.transmittance[0],
                               light_pass_oracle(cloud, LIGHTS[0], params),
                               rtol=TOL.light_pass_rtol, atol=TOL.light_pass_rtol)
