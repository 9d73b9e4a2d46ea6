"""The float64 light-pass oracle itself, on what the paper's recurrence implies by hand:
the nearest particle to the light reads the cleared buffer (I0 = 1), a particle whose read
patch no earlier splat reaches also reads 1, one behind a dense one reads less, and the
result follows the particles, not their order in the file."""

from __future__ import annotations

import numpy as np

from cloudbake.reference.light_pass import light_pass_oracle, through_transmittance_oracle
from cloudbake.scene import Cloud, Light
from cloudbake.shading.model import ModelParams

DOWN = Light("down", "", np.array([0.0, -1.0, 0.0]), np.ones(3))
PARAMS = ModelParams(light_buffer=32)


def test_the_particle_nearest_the_light_and_one_off_to_the_side_read_the_full_light():
    # A column of three under the light, and one far to the side at the bottom.
    cloud = Cloud.from_arrays("c", [[0, 0, 0], [0, -0.5, 0], [0, -1.0, 0], [20, -1.0, 0]], 1.0,
                              density=4.0)
    lit = light_pass_oracle(cloud, DOWN, PARAMS)
    assert lit[0] == 1.0 and lit[3] == 1.0
    assert 0.0 < lit[2] < lit[1] < 1.0  # deeper in the column, more shadow


def test_without_attenuation_every_particle_sees_i0():
    cloud = Cloud.from_arrays("c", [[0, 0, 0], [0, -0.5, 0]], 1.0)
    no_shadow = ModelParams(light_buffer=32, attenuation=False)
    np.testing.assert_array_equal(light_pass_oracle(cloud, DOWN, no_shadow), [1.0, 1.0])


def test_the_result_is_in_the_clouds_own_order():
    rng = np.random.default_rng(5)
    positions = rng.normal(size=(40, 3))
    lit = light_pass_oracle(Cloud.from_arrays("c", positions, 0.4), DOWN, PARAMS)
    order = rng.permutation(40)
    shuffled = light_pass_oracle(Cloud.from_arrays("c", positions[order], 0.4), DOWN, PARAMS)
    np.testing.assert_allclose(shuffled, lit[order], rtol=1e-12)


def test_through_transmittance_counts_every_splat_whatever_its_side():
    # T_k is the product over all splats: its own counts, and one beyond it (below) too.
    params = ModelParams.named("octaves")
    alone = Cloud.from_arrays("c", [[0, 0, 0]], 1.0, density=4.0)
    column = Cloud.from_arrays("c", [[0, 0, 0], [0, -0.5, 0]], 1.0, density=4.0)
    t_alone = through_transmittance_oracle(alone, DOWN, params)
    t_column = through_transmittance_oracle(column, DOWN, params)
    assert 0.0 < t_alone[0] < 1.0  # its own splat
    assert t_column[0] < t_alone[0]  # and the one below it
