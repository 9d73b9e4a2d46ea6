"""The references' splat (Harris & Lastra 2001): the profile's shape and the peak opacity."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.reference.kernel import PEAK_OPACITY_CAP, peak_opacity, splat_profile
from cloudbake.scene import Cloud
from cloudbake.shading.model import ModelParams


def test_the_profile_is_the_smooth_cubic_inside_the_disc_and_zero_outside():
    f = np.array([0.0, 0.25, 0.5, 1.0, 1.5])
    # s(f) = 2f³ − 3f² + 1 by hand: 1, 0.84375, 0.5, 0, (outside) 0
    np.testing.assert_allclose(splat_profile(f), [1.0, 0.84375, 0.5, 0.0, 0.0], atol=1e-15)
    grid = np.linspace(0.0, 1.0, 1001)
    values = splat_profile(grid)
    assert np.all(np.diff(values) <= 0.0)  # falls monotonically to the rim
    h = 1e-6  # flat at the centre and at the rim: s'(0) = s'(1) = 0
    assert abs(splat_profile(h) - 1.0) < 1e-11 and splat_profile(1.0 - h) < 1e-11


def test_a_unit_density_particle_peaks_at_v0_times_its_opacity():
    cloud = Cloud.from_arrays("c", np.zeros((3, 3)), 1.0, opacity=[1.0, 0.5, 0.0])
    params = ModelParams()
    np.testing.assert_allclose(peak_opacity(cloud, params), params.splat_peak * cloud.opacity,
                               rtol=1e-14)


def test_density_thickens_by_the_extinction_ratio_and_tends_to_the_tau_zero_limit():
    cloud = Cloud.from_arrays("c", np.zeros((2, 3)), 1.0, density=[0.5, 2.0])
    tau = 3.0
    w = (1.0 - np.exp(-tau * cloud.density)) / (1.0 - np.exp(-tau))
    params = ModelParams(extinction=tau, splat_peak=0.4)
    np.testing.assert_allclose(peak_opacity(cloud, params), 0.4 * w, rtol=1e-13)
    tiny = peak_opacity(cloud, ModelParams(extinction=1e-9, splat_peak=0.4))
    limit = peak_opacity(cloud, ModelParams(extinction=0.0, splat_peak=0.4))
    np.testing.assert_allclose(tiny, limit, rtol=1e-8)
    np.testing.assert_allclose(limit, 0.4 * cloud.density)


def test_the_peak_is_capped_below_one():
    cloud = Cloud.from_arrays("c", np.zeros((1, 3)), 1.0, opacity=5.0)
    assert peak_opacity(cloud, ModelParams(splat_peak=1.0))[0] == pytest.approx(PEAK_OPACITY_CAP)
