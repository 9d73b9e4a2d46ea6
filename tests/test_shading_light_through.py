"""The transmittance through the whole cloud along the light (shading/light/through.py), the
octaves' depth weights' T_k, against the float64 texel-by-texel oracle."""

from __future__ import annotations

import numpy as np

from cloudbake.reference.light_pass import light_pass_oracle, through_transmittance_oracle
from cloudbake.scene import Cloud, default_sun
from cloudbake.shading.light.through import through_transmittance
from cloudbake.shading.octaves import octave_buffer
from cloudbake.tolerances import TOL
from tests.clouds import cumulus_cloud, octaves

SUN = default_sun()


def test_the_through_transmittance_is_the_product_of_every_splat():
    """GL (one instanced draw) against the float64 texel-by-texel oracle; every splat counts,
    including the particle's own and those beyond it from the light."""
    import cloudbake.gl.context as context

    ctx = context.shared_context()
    cloud = cumulus_cloud(200, seed=3, size=40.0)
    params = octaves(2)
    expected = through_transmittance_oracle(cloud, SUN, params)
    got = through_transmittance(ctx, cloud, SUN, params)
    np.testing.assert_allclose(got, expected, rtol=TOL.light_pass_rtol, atol=1e-6)
    assert expected.max() < 1.0 and expected.min() < 0.5  # a cloud with depth
    # The particle nearest the light sees its whole line of cloud: less than its I_k of pure
    # extinction (f = 0) in the same (coarse) buffer, which is 1 (nothing before it).
    assert octave_buffer(params, 1) == 16 == octave_buffer(octaves(2, light_buffer=16), 0)
    pure = light_pass_oracle(cloud, SUN, octaves(2, octave_forward=0.0, light_buffer=16))
    nearest = int(np.argmax(pure))
    assert pure[nearest] == 1.0 and expected[nearest] < 1.0
    assert np.all(expected <= pure + 1e-12)  # the whole line holds at least the part before k


def test_one_particle_of_radius_zero_has_no_depth(ctx):
    cloud = Cloud.from_arrays("dot", [[0.0, 0.0, 0.0]], 0.0)
    assert through_transmittance(ctx, cloud, SUN, octaves(2)).tolist() == [1.0]
    assert through_transmittance(ctx, Cloud.from_arrays("none", np.zeros((0, 3)), 1.0), SUN,
                                 octaves(2)).shape == (0,)
