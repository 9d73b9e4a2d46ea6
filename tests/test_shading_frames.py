"""Every frame of a layout into its tile: ups in each view plane, the supersampled atlas a box
filter of the bigger render, the GL's half read-back, and a render over the GL's limit refused."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.atlas.layout import AtlasLayout
from cloudbake.errors import CloudbakeError
from cloudbake.generate import sun
from cloudbake.shading.frames import frame_ups, render_atlas, render_atlas_and_half
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from cloudbake.views.layouts import make_layout
from tests.clouds import cumulus_cloud

LAYOUT = make_layout("hemi-octahedral", 3)
ATLAS = AtlasLayout(3, 3, cell=16, gutter=2)


@pytest.fixture
def scene(ctx):
    cloud = cumulus_cloud(150, seed=4, size=100.0)
    params = ModelParams(light_buffer=64)
    return cloud, [sun()], shade(ctx, cloud, [sun()], params).lit, params


@pytest.mark.parametrize("name", ["hemi-octahedral", "octahedral", "latlong"])
def test_each_frames_up_is_unit_and_in_its_view_plane(name):
    layout = make_layout(name, 5)
    ups, directions = frame_ups(layout), layout.frame_directions()
    assert ups.shape == directions.shape
    np.testing.assert_allclose(np.linalg.norm(ups, axis=2), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.sum(ups * directions, axis=2), 0.0, atol=1e-12)


def test_a_supersampled_atlas_is_the_box_filter_of_the_bigger_render(ctx, scene):
    cloud, lights, lit, params = scene
    big = render_atlas(ctx, cloud, lights, lit, params, LAYOUT, ATLAS.scaled(2))
    boxed = big.reshape(ATLAS.height, 2, ATLAS.width, 2, 4).astype(np.float64).mean(axis=(1, 3))
    small = render_atlas(ctx, cloud, lights, lit, params, LAYOUT, ATLAS, supersample=2)
    assert small.shape == (ATLAS.height, ATLAS.width, 4)
    np.testing.assert_allclose(small, boxed, rtol=0, atol=1e-6)
    assert small[..., 3].max() > 0.1  # the cloud is there


def test_the_half_read_back_is_the_atlas_in_float16(ctx, scene):
    cloud, lights, lit, params = scene
    image, half, no_depth = render_atlas_and_half(ctx, cloud, lights, lit, params, LAYOUT, ATLAS)
    assert half.dtype == np.float16 and no_depth is None  # no depth map unless asked
    np.testing.assert_array_equal(half, image.astype(np.float16))
    _, none, _ = render_atlas_and_half(ctx, cloud, lights, lit, params, LAYOUT, ATLAS,
                                       supersample=2)
    assert none is None  # numpy's box filter makes that atlas, not the GL


def test_a_render_over_the_gl_texture_limit_is_refused_naming_the_cloud(ctx, scene):
    cloud, lights, lit, params = scene
    limit = int(ctx.info["GL_MAX_TEXTURE_SIZE"])
    huge = AtlasLayout(3, 3, cell=limit, gutter=2)
    with pytest.raises(CloudbakeError, match=rf"over this OpenGL's {limit} px texture limit"):
        render_atlas(ctx, cloud, lights, lit, params, LAYOUT, huge)
