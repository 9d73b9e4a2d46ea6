"""The six-way maps of every frame: the atlas's size, the negative map's alpha empty,
supersampled as the box filter of the bigger render, and a render over the GL's limit refused.

(The maps' values against plain bakes lit along each axis: tests/test_atlas_relight.py.)
"""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.atlas.layout import AtlasLayout
from cloudbake.atlas.sixway import NEGATIVE, POSITIVE
from cloudbake.errors import CloudbakeError
from cloudbake.shading.model import ModelParams
from cloudbake.shading.sixway.render import render_sixway
from cloudbake.views.layouts import make_layout
from tests.clouds import cumulus_cloud

CLOUD = cumulus_cloud(40, seed=12, size=100.0)
PARAMS = ModelParams(light_buffer=32)
LAYOUT = make_layout("hemi-octahedral", 2)
ATLAS = AtlasLayout(2, 2, cell=16, gutter=2)


def test_two_finite_maps_of_the_atlas_size_and_no_emissive_mask(ctx):
    maps = render_sixway(ctx, CLOUD, PARAMS, LAYOUT, ATLAS, route="exact")
    assert set(maps) == {POSITIVE, NEGATIVE}
    for image in maps.values():
        assert image.shape == (ATLAS.height, ATLAS.width, 4) and np.all(np.isfinite(image))
        assert image[..., :3].min() >= 0.0
    assert maps[POSITIVE][..., 3].max() > 0.1  # the cloud's opacity
    assert not maps[NEGATIVE][..., 3].any()


def test_a_supersampled_map_is_the_box_filter_of_the_bigger_render(ctx):
    big = render_sixway(ctx, CLOUD, PARAMS, LAYOUT, ATLAS.scaled(2), route="exact")
    small = render_sixway(ctx, CLOUD, PARAMS, LAYOUT, ATLAS, route="exact", supersample=2)
    for name in (POSITIVE, NEGATIVE):
        boxed = big[name].reshape(ATLAS.height, 2, ATLAS.width, 2, 4).astype(np.float64)
        np.testing.assert_allclose(small[name], boxed.mean(axis=(1, 3)), rtol=0, atol=1e-6)


def test_a_render_over_the_gl_texture_limit_is_refused_naming_the_cloud(ctx):
    limit = int(ctx.info["GL_MAX_TEXTURE_SIZE"])
    with pytest.raises(CloudbakeError, match=rf"six-way render is over this OpenGL's {limit}"):
        render_sixway(ctx, CLOUD, PARAMS, LAYOUT, AtlasLayout(2, 2, cell=limit, gutter=2))
