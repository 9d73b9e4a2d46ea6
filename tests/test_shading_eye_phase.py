"""The per-row phase terms the perspective eye pass evaluates in its vertex shader.

Each row's terms must give back octaves.octave_phase: p_i = s_i·p + (1 − s_i), with HG's
g_i = g·cⁱ; checked here by evaluating the HG formula with the terms, in numpy.
"""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.errors import CloudbakeError
from cloudbake.shading.eye_phase import PHASE_KINDS, phase_kind, row_directions, row_terms
from cloudbake.shading.model import ModelParams
from cloudbake.shading.octaves import octave_phase


@pytest.mark.parametrize("name", sorted(PHASE_KINDS))
def test_each_phase_has_its_define(name):
    g = 0.5 if name == "henyey-greenstein" else 0.0
    assert phase_kind(ModelParams(phase=name, g=g)) == PHASE_KINDS[name]


def test_an_unknown_phase_is_the_users_error():
    with pytest.raises(CloudbakeError):
        phase_kind(ModelParams(phase="mie"))


def test_one_row_per_light_for_a_single_octave_model():
    terms = row_terms(ModelParams(), n_lights=2)
    assert terms.shape == (2, 4) and terms.dtype == np.float32
    np.testing.assert_array_equal(terms[:, 3], [1.0, 1.0])  # octave 0 is p itself


@pytest.mark.parametrize("phase", ["henyey-greenstein", "rayleigh"])
def test_octave_rows_rebuild_the_octave_phase(phase):
    params = ModelParams.named("octaves", octaves=3, phase=phase,
                               g=0.6 if phase == "henyey-greenstein" else 0.0)
    terms = row_terms(params, n_lights=1).astype(np.float64)
    cos = np.linspace(-1.0, 1.0, 9)
    for octave, (one_minus, one_plus, two_g, s) in enumerate(terms):
        if phase == "henyey-greenstein":  # 4π·HG with g_i, as the shader evaluates it
            p = one_minus / (one_plus - two_g * cos) ** 1.5
        else:  # p_i = s_i·p + (1 − s_i), p the octave-0 phase
            p = s * octave_phase(cos, params, 0) + (1.0 - s)
        np.testing.assert_allclose(p, octave_phase(cos, params, octave), rtol=1e-6)


def test_row_directions_are_unit_and_repeat_per_octave():
    params = ModelParams.named("octaves", octaves=2)
    rows = row_directions(np.array([[0.0, -2.0, 0.0], [3.0, 0.0, 4.0]]), params)
    np.testing.assert_allclose(rows, [[0, -1, 0], [0, -1, 0], [0.6, 0, 0.8], [0.6, 0, 0.8]],
                               atol=1e-7)
