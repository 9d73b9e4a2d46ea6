"""The sweep's error measures and its Pareto front, on hand-made points and scaled images."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.bench.errors import pareto_front, radiance_errors, relative_rms
from cloudbake.tolerances import TOL


def test_pareto_front_of_hand_made_points():
    times = [1.0, 2.0, 3.0, 4.0, 2.0, 5.0, None, 0.5]
    errors = [5.0, 3.0, 4.0, 1.0, 3.5, 1.0, 0.1, float("nan")]
    # (3, 4) is beaten by (2, 3); (2, 3.5) by (2, 3); (5, 1) by (4, 1); None and NaN ignored.
    assert pareto_front(times, errors) == [0, 1, 3]
    assert pareto_front([1.0, 1.0], [2.0, 2.0]) == [0]  # equal points: one stands for both
    assert pareto_front([], []) == []


def test_radiance_errors_of_scaled_references():
    rng = np.random.default_rng(0)
    p1, p2 = rng.uniform(0.1, 1.0, (2, 5, 5, 4))
    same = radiance_errors([2.0 * p1, 2.0 * p2], [p1, p2])
    assert same["radiance_rel_rms"] == pytest.approx(1.0)  # 2P − P = P
    assert same["exposure_scale"] == pytest.approx(0.5)
    assert same["radiance_rel_rms_scaled"] == pytest.approx(0.0, abs=TOL.float64)
    # Views off by 2× and 4×: s = (2 + 4) / (2² + 4²) = 0.3, errors |0.6 − 1|, |1.2 − 1|.
    apart = radiance_errors([2.0 * p1, 4.0 * p2], [p1, p2])
    assert apart["exposure_scale"] == pytest.approx(0.3)
    assert apart["radiance_rel_rms_scaled"] == pytest.approx(np.sqrt((0.4**2 + 0.2**2) / 2))
    assert apart["radiance_rel_rms_view_scaled"] == pytest.approx(0.0, abs=TOL.float64)
    assert apart["radiance_rel_rms"] == pytest.approx(np.sqrt((1.0 + 9.0) / 2))


def test_relative_rms_is_the_norm_of_the_difference_over_the_reference():
    reference = np.array([3.0, 4.0])  # ‖R‖ = 5
    assert relative_rms(reference + np.array([0.0, 1.0]), reference) == pytest.approx(0.2)
    assert relative_rms(reference, reference) == 0.0
