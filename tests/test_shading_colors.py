"""Lit and display colours from transmittances (cloudbake/shading/colors.py, shade.py)."""

from __future__ import annotations

import math

import numpy as np

from cloudbake.scene import Cloud, Light
from cloudbake.shading.colors import display_colors, display_opacity, lit_colors
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade

RED = Light("red", "", np.array([0.0, -1.0, 0.0]), np.array([2.0, 0.0, 0.0]))
BLUE = Light("blue", "", np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 0.5]))


def cloud() -> Cloud:
    return Cloud.from_arrays("c", [[0, 0, 0], [0, -1, 0]], 1.0, albedo=[0.9, 0.5],
                             tint=[[1, 1, 1], [0.5, 1, 0.25]], opacity=[1.0, 0.5])


def test_lit_colors_are_scatter_times_transmittance_times_tint_times_light():
    t = np.array([[1.0, 0.25], [0.5, 1.0]])
    lit = lit_colors(cloud(), [RED, BLUE], t, ModelParams())
    s = 80 * 0.09 / (4 * math.pi)
    np.testing.assert_allclose(lit[0, 1], 0.5 * s * 0.25 * np.array([0.5, 1, 0.25]) * [2, 0, 0])
    np.testing.assert_allclose(lit[1, 0], 0.9 * s * 0.5 * np.array([0, 0, 0.5]))
    display = display_colors(cloud(), lit, ModelParams())
    np.testing.assert_allclose(display, 0.3 * cloud().tint + lit.sum(axis=0))
    np.testing.assert_allclose(display_opacity(cloud(), ModelParams()), [0.4, 0.2])


def test_shade_runs_one_light_pass_per_light(ctx):
    result = shade(ctx, cloud(), [RED, BLUE], ModelParams(light_buffer=32))
    assert result.transmittance.shape == (2, 2) and result.lit.shape == (2, 2, 3)
    assert result.transmittance[0, 0] == 1.0  # the top particle faces the red light
    assert result.transmittance[0, 1] < 1.0  # and shadows the one below it
    assert len(result.round_trips) == len(result.seconds) == 2
    np.testing.assert_allclose(
        result.lit, lit_colors(cloud(), [RED, BLUE], result.transmittance, ModelParams())
    )
