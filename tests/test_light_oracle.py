"""bench/light_oracle.py: the octaves model's rows with the path tracer's medium's own
transmittances, checked on one isolated puff, whose light is known in closed form."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.bench.light_oracle import single_scattering, voxel_rows
from cloudbake.reference.density import voxelize
from cloudbake.reference.kernel import peak_opacity
from cloudbake.scene import Cloud, Light
from cloudbake.shading.colors import lit_colors
from cloudbake.shading.model import ModelParams


@pytest.mark.parametrize("peak", [0.3, 0.9])
def test_an_isolated_puffs_rows_are_its_own_half_chord(peak):
    # Light reaches a lone puff's centre through half its centre chord: T = √(1 − a); the
    # whole chord through it is 1 − a, which sets the octaves' depth weights 1 − (1 − a)^β.
    params = ModelParams.named("octaves", splat_peak=peak)
    cloud = Cloud.from_arrays("one", [[0.0, 0.0, 0.0]], [1.0])
    light = Light(name="sun", path="", direction=np.array([0.3, -0.9, 0.3]) / np.sqrt(0.99),
                  color=np.ones(3))
    grid = voxelize(cloud, params, 64)
    a = float(peak_opacity(cloud, params)[0])
    half = -0.5 * np.log1p(-a)
    rows = voxel_rows(cloud, light, params, grid)
    b, f, beta = params.octave_extinction, params.octave_forward, params.octave_depth
    assert rows.shape == (params.octaves, 1, 3)
    for i in range(params.octaves):
        t = np.exp(-(1.0 - f) * b**i * half)
        weight = 1.0 if i == 0 else params.octave_contribution**i * (1.0 - (1.0 - a) ** beta)
        want = weight * lit_colors(cloud, [light], np.array([[t]]), params)[0]
        np.testing.assert_allclose(rows[i], want, rtol=0.01)  # the grid's one-voxel blur
    single = voxel_rows(cloud, light, single_scattering(params), grid)
    np.testing.assert_allclose(single[0], lit_colors(cloud, [light], np.array(
        [[np.sqrt(1.0 - a)]]), params)[0], rtol=0.01)

