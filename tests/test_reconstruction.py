"""The reconstruction error a bake with a depth map measures (cloudbake/reconstruction.py): on
a lattice of every other pixel, the same pixels as the whole image's, and the same figures
within a per cent of every pixel's."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.atlas.runtime import reconstruct
from cloudbake.config import BakeOptions
from cloudbake.gl.context import shared_context
from cloudbake.plan import plan_cloud
from cloudbake.reconstruction import SAMPLE_EVERY, reconstruction_error
from cloudbake.records import cloud_manifest
from cloudbake.scene import Scene, default_sun
from cloudbake.shading.frames import render_atlas_and_half
from cloudbake.shading.model import ModelParams
from cloudbake.shading.shade import shade
from tests.clouds import cumulus_cloud, random_directions


@pytest.fixture(scope="module")
def baked():
    ctx = shared_context()
    cloud, lights, params = cumulus_cloud(2000, seed=3), [default_sun()], ModelParams()
    shaded = shade(ctx, cloud, lights, params)
    options = BakeOptions(frames=8, tile=128)
    plan = plan_cloud(cloud, options)
    atlas, _, depth = render_atlas_and_half(ctx, cloud, lights, shaded.lit, params,
                                            plan.layout, plan.atlas, half=False, depth=True)
    manifest = cloud_manifest(cloud, plan, Scene(source="test", clouds=[cloud], lights=lights),
                              options)
    return cloud, lights, params, shaded, plan, atlas, depth, manifest


@pytest.mark.parametrize("with_depth", [False, True], ids=["plain", "parallax"])
def test_every_other_pixel_is_the_whole_image_on_a_lattice(baked, with_depth):
    *_, atlas, depth, manifest = baked
    for direction in random_directions(4, seed=8):
        kwargs = {"depth": depth} if with_depth else {}
        whole = reconstruct(atlas, manifest, direction, **kwargs)
        for every in (2, 3):
            part = reconstruct(atlas, manifest, direction, every=every, **kwargs)
            np.testing.assert_array_equal(part, whole[::every, ::every])


def test_the_lattice_measures_what_every_pixel_measures(ctx, baked):
    cloud, lights, params, shaded, plan, atlas, depth, manifest = baked
    every_pixel = reconstruction_error(ctx, cloud, lights, shaded.eye_lit, params, plan.layout,
                                       atlas, depth, manifest, every=1)
    lattice = reconstruction_error(ctx, cloud, lights, shaded.eye_lit, params, plan.layout,
                                   atlas, depth, manifest)
    assert (every_pixel["pixel_stride"], lattice["pixel_stride"]) == (1, SAMPLE_EVERY) == (1, 2)
    for key in ("rel_rms", "alpha_rel_rms", "parallax_rel_rms", "parallax_alpha_rel_rms"):
        assert lattice[key] == pytest.approx(every_pixel[key], rel=0.01), key
    # and parallax does what it is for on this cloud, by either measure
    assert lattice["parallax_alpha_rel_rms"] < 0.8 * lattice["alpha_rel_rms"]
