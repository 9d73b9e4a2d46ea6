"""The calibration's numpy step: the ambient that best matches references made to need it."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.bench.calibrate import fit_ambient, view_error


def _views(seed: int):
    rng = np.random.default_rng(seed)
    unlit = [rng.uniform(0.1, 1.0, (4, 4, 4)) for _ in range(3)]
    lit = [rng.uniform(0.0, 1.0, (4, 4, 4)) for _ in range(3)]
    return unlit, lit


def test_references_built_with_an_ambient_give_it_back_with_no_error():
    unlit, lit = _views(1)
    refs = [0.3 * a + s for a, s in zip(unlit, lit, strict=True)]
    ambient, error = fit_ambient(unlit, lit, refs)
    assert ambient == pytest.approx(0.3, abs=1e-12) and error == pytest.approx(0.0, abs=1e-12)


def test_the_ambient_is_never_negative():
    unlit, lit = _views(2)
    refs = [0.5 * s for s in lit]  # darker than the lit images alone
    ambient, error = fit_ambient(unlit, lit, refs)
    assert ambient == 0.0 and error == pytest.approx(view_error(lit, refs))


def test_view_error_is_the_rms_of_each_views_relative_error():
    ref = [np.ones((2, 2, 3)), 2.0 * np.ones((2, 2, 3))]
    images = [1.1 * ref[0], ref[1] + 0.4]  # 10 % and 20 % off
    assert view_error(images, ref) == pytest.approx(np.sqrt((0.1**2 + 0.2**2) / 2))
    assert view_error(ref, ref) == 0.0
