"""The sliced light pass: patch means by summed-area table, and what slicing may cost.

Oracles: numpy's own mean over each patch; and the pass's definition, under which a particle
only ever misses shadow (of the earlier particles of its own slice), so it is never darker than
in the exact pass, and with one particle per slice it is the exact pass.
"""

from __future__ import annotations

import numpy as np

from cloudbake.scene import Cloud, Light
from cloudbake.shading.light.dispatch import light_pass
from cloudbake.shading.light.slices import patch_means
from cloudbake.shading.model import ModelParams
from cloudbake.tolerances import TOL
from tests.clouds import cumulus_cloud

SUN = Light("sun", "", np.array([0.3, -0.9, 0.2]) / np.linalg.norm([0.3, -0.9, 0.2]), np.ones(3))


def test_patch_means_are_numpys_means():
    rng = np.random.default_rng(7)
    buffer = rng.uniform(0.0, 1.0, (32, 40)).astype(np.float32)
    x0, y0 = rng.integers(0, 30, 50), rng.integers(0, 22, 50)
    patches = np.column_stack([x0, x0 + rng.integers(1, 10, 50), y0, y0 + rng.integers(1, 10, 50)])
    expected = [buffer[b:d, a:c].astype(np.float64).mean() for a, c, b, d in patches]
    np.testing.assert_allclose(patch_means(buffer, patches), expected, rtol=1e-12)


def test_slicing_only_ever_brightens_and_one_particle_per_slice_is_exact(ctx):
    cloud = cumulus_cloud(120, seed=3, size=100.0)
    params = ModelParams(light_buffer=64)
    exact = light_pass(ctx, cloud, SUN, params, "exact").transmittance
    coarse = light_pass(ctx, cloud, SUN, params, "slices", slices=4)
    assert coarse.round_trips == 4
    assert np.all(coarse.transmittance >= exact - TOL.light_pass_rtol)
    assert coarse.transmittance.mean() > exact.mean()  # some shadow really was missed
    fine = light_pass(ctx, cloud, SUN, params, "slices", slices=len(cloud)).transmittance
    np.testing.assert_allclose(fine, exact, rtol=TOL.light_pass_rtol, atol=TOL.light_pass_rtol)


def test_a_single_slice_sees_the_empty_buffer_everywhere(ctx):
    cloud = Cloud.from_arrays("column", [[0.0, 0.0, 0.0], [0.0, -1.0, 0.0]], 1.0)
    result = light_pass(ctx, cloud, Light("down", "", np.array([0.0, -1.0, 0.0]), np.ones(3)),
                        ModelParams(light_buffer=32), "slices", slices=1)
    np.testing.assert_array_equal(result.transmittance, [1.0, 1.0])
