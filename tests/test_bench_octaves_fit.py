"""The octave fit's numpy step: it recovers (K, a, ambient) of references built from its basis."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.bench.octaves_fit import K_MAX, best_weights, medium_constants, octave_params


def _basis(seed: int = 0) -> np.ndarray:
    """(K_MAX + 1, views, h, w, 3) positive images: U, then O_0 … O_3."""
    return np.random.default_rng(seed).uniform(0.0, 1.0, (K_MAX + 1, 3, 4, 5, 3))


def _refs(basis: np.ndarray, k: int, a: float, ambient: float) -> np.ndarray:
    return ambient * basis[0] + sum(a**i * basis[1 + i] for i in range(k))


def test_references_made_of_the_basis_are_fitted_exactly():
    basis = _basis()
    best = best_weights(basis, _refs(basis, k=2, a=0.35, ambient=0.2), b=0.6)
    assert (best["octaves"], best["octave_contribution"]) == (2, 0.35)
    assert best["ambient"] == pytest.approx(0.2, abs=1e-12)
    assert best["error"] == pytest.approx(0.0, abs=1e-12)
    assert set(best["per_k"]) == set(range(1, K_MAX + 1))
    assert best["per_k"][2][0] == pytest.approx(0.0, abs=1e-12)
    assert all(best["per_k"][k][0] > 1e-3 for k in (1, 3, 4))


def test_a_never_exceeds_b_and_the_ambient_is_never_negative():
    basis = _basis(1)
    best = best_weights(basis, _refs(basis, k=3, a=0.8, ambient=0.0), b=0.5)
    assert best["octave_contribution"] <= 0.5 and best["error"] > 0.0
    darker = best_weights(basis, 0.5 * basis[1], b=1.0)  # wants a negative ambient
    assert darker["ambient"] == 0.0


def test_octave_zero_is_the_references_medium():
    # a_m = albedo / (τ·γ): 0.9 / 7.2 with the model's τ and γ (the docstring's figures)
    constants = medium_constants({"g": 0.3, "albedo": 0.9})
    assert constants == {"g": 0.3, "albedo": 0.125}


def test_the_fitted_model_has_every_octave_and_a_equal_to_b():
    params = octave_params(octave_extinction=0.4, octave_eccentricity=0.5, octave_forward=0.6,
                           octave_depth=1.0)
    assert (params.octaves, params.octave_contribution, params.ambient) == (K_MAX, 0.4, 0.0)
