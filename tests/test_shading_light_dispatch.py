"""Light pass on cases worked out by hand from Harris & Lastra 2001 (no oracle code involved)."""

from __future__ import annotations

import math

import numpy as np

from cloudbake.scene import Cloud, Light
from cloudbake.shading.colors import lit_colors
from cloudbake.shading.light.dispatch import light_pass
from cloudbake.shading.model import ModelParams
from cloudbake.tolerances import TOL

DOWN = Light("down", "", np.array([0.0, -1.0, 0.0]), np.array([1.0, 0.8, 0.6]))


def test_one_particle_sees_the_full_light_and_stores_scatter_times_colour(ctx):
    params = ModelParams(light_buffer=32)
    cloud = Cloud.from_arrays("one", [[3.0, -2.0, 7.0]], [1.5], albedo=0.7)
    result = light_pass(ctx, cloud, DOWN, params)
    assert result.transmittance.tolist() == [1.0]
    lit = lit_colors(cloud, [DOWN], result.transmittance[None, :], params)
    scatter = 0.7 * 80.0 * 0.09 / (4.0 * math.pi)
    np.testing.assert_allclose(lit[0, 0], scatter * np.array([1.0, 0.8, 0.6]), rtol=TOL.float64)


def test_second_of_two_in_a_row_matches_the_blend_formula(ctx):
    # A above B on the vertical axis; the light travels down. Bounding sphere: centre (0, 5, 0),
    # R = 6, so both project onto the buffer's centre, texel (16, 16)'s corner, for L = 32.
    size = 32
    params = ModelParams(light_buffer=size)
    cloud = Cloud.from_arrays("pair", [[0.0, 10.0, 0.0], [0.0, 0.0, 0.0]], [1.0, 1.0])
    radius, t = 6.0, 12.0 / size
    centre_texel = size / 2
    # B's depth from the sphere's top is 11; its patch has side sqrt(0.09)·11 = 3.3 world units.
    half = 0.5 * math.sqrt(0.09) * 11.0 / t
    centres = np.arange(size) + 0.5
    inside = centres[(centres >= centre_texel - half) & (centres < centre_texel + half)]
    assert inside.size == 8  # texels 12..19 along each axis, as worked out by hand
    r = np.hypot(inside[None, :] - centre_texel, inside[:, None] - centre_texel) * t  # world
    f = r / 1.0  # A's radius is 1 (well above a texel)
    s = np.where(f < 1, 0.4 * (2 * f**3 - 3 * f**2 + 1), 0.0)
    colour_a = 1.5 * 0.9 * 80.0 * 0.09 / (4.0 * math.pi) * 1.0  # p(0)·scatter·I_A, I_A = 1
    expected_b = float(np.mean(colour_a * s + (1.0 - s) * 1.0))
    assert radius == cloud.bounding_sphere()[1]
    for method in ("exact", "readback"):
        result = light_pass(ctx, cloud, DOWN, params, method)
        assert result.transmittance[0] == 1.0
        assert math.isclose(result.transmittance[1], expected_b,
                            rel_tol=TOL.light_pass_rtol), method
    assert expected_b < 1.0


def test_a_particle_behind_a_deepening_stack_falls_monotonically_towards_zero(ctx):
    params = ModelParams(light_buffer=64, phase="isotropic")
    depth = 60
    positions = np.zeros((depth, 3))
    # A column along the light, nearest first; the puffs are wide (radius 10) next to the read
    # patches (side ≤ sqrt(γ)·(2R) ≈ 7), so every patch sees the stack's full, even shadow.
    positions[:, 1] = -np.arange(depth) * 0.05
    cloud = Cloud.from_arrays("stack", positions, 10.0, albedo=0.2)
    result = light_pass(ctx, cloud, DOWN, params)
    seen = result.transmittance  # original order is already nearest to the light first
    assert seen[0] == 1.0
    assert np.all(np.diff(seen) < 0), seen
    assert seen[-1] < 0.01
