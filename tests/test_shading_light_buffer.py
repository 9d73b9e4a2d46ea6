"""Light-buffer geometry (cloudbake/shading/light/buffer.py) against its definitions."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from cloudbake.scene import Cloud, Light
from cloudbake.shading.light.buffer import (
    light_geometry,
    particle_opacity,
    read_patches,
    splat_footprint,
)
from cloudbake.shading.model import ModelParams
from cloudbake.tolerances import TOL


@settings(max_examples=200, deadline=None)
@given(
    x=st.floats(-3, 40),
    y=st.floats(-3, 40),
    depth=st.floats(0, 40),
    texel=st.floats(0.05, 3),
    size=st.integers(1, 37),
)
def test_a_read_patch_is_the_texels_whose_centres_lie_in_its_square(x, y, depth, texel, size):
    side = max(texel, math.sqrt(0.09) * depth) / texel  # in texels
    x0, x1, y0, y1 = (int(v[0]) for v in read_patches(
        np.array([x]), np.array([y]), np.array([depth]), texel, size, 0.09))
    assert 0 <= x0 < x1 <= size and 0 <= y0 < y1 <= size
    centres = np.arange(size) + 0.5
    in_x = np.flatnonzero((centres >= x - side / 2) & (centres < x + side / 2))
    in_y = np.flatnonzero((centres >= y - side / 2) & (centres < y + side / 2))
    if in_x.size and in_y.size:
        assert (x0, x1, y0, y1) == (in_x[0], in_x[-1] + 1, in_y[0], in_y[-1] + 1)
    else:  # nothing inside (off the buffer): the single texel holding the projection
        assert x1 - x0 == 1 and y1 - y0 == 1
        assert x0 == min(max(math.floor(x), 0), size - 1)


def test_depth_runs_from_the_light_facing_side_and_order_is_nearest_first():
    light = Light("l", "", np.array([0.0, 0.0, -1.0]), np.ones(3))
    cloud = Cloud.from_arrays("c", [[0, 0, 0], [0, 0, 5], [0, 0, -5], [0, 0, 5]], 1.0)
    geom = light_geometry(cloud, light, ModelParams(light_buffer=8))
    # Sphere centre (0, 0, 0), R = 6; the light comes from +z, so z = 5 is nearest.
    np.testing.assert_allclose(geom.depth, [6.0, 1.0, 11.0, 1.0])
    assert geom.order.tolist() == [1, 3, 0, 2]  # ties by index
    np.testing.assert_allclose(geom.x, 4.0)
    np.testing.assert_allclose(geom.y, 4.0)


def test_particle_opacity_scales_with_extinction_of_the_density():
    cloud = Cloud.from_arrays("c", np.zeros((3, 3)), 1.0, opacity=[1.0, 0.5, 1.0],
                              density=[1.0, 1.0, 0.01])
    w = particle_opacity(cloud, ModelParams())
    assert w[0] == 1.0 and w[1] == 0.5
    assert math.isclose(w[2], (1 - math.exp(-0.8)) / (1 - math.exp(-80)), rel_tol=TOL.float64)


def test_sub_texel_particles_keep_their_integrated_opacity():
    radii = np.array([0.1, 0.5, 2.0, 7.0])
    rho, weight = splat_footprint(radii, 1.0, np.ones(4))
    np.testing.assert_allclose(rho, [1.0, 1.0, 2.0, 7.0])
    np.testing.assert_allclose(weight * rho**2, radii**2)
