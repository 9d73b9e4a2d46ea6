"""The reconstruction error a bake with a depth map measures (cloudbake/reconstruction.py): on
a lattice of every other pixel, the same pixels as the whole image's, and the same figures
within a per cent of every pixel's; its blends, made on the GL (atlas/gl_runtime.py), those
of the numpy runtime (atlas/runtime.reconstruct) to float32's rounding."""

from __future__ import annotations

import numpy as np
import pytest

from cloudbake.atlas.gl_runtime import blended_views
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
    atlas, _, maps = render_atlas_and_half(ctx, cloud, lights, shaded.lit, params,
                                           plan.layout, plan.atlas, half=False, spread=True)
    # The depth map of a bake with spread is the depth map of a bake without (test_spread).
    depth, spread = (np.ascontiguousarray(maps[..., i]) for i in (0, 1))
    manifest = cloud_manifest(cloud, plan, Scene(source="test", clouds=[cloud], lights=lights),
                              options)
    return cloud, lights, params, shaded, plan, atlas, depth, manifest, spread


@pytest.mark.parametrize("with_depth", [False, True], ids=["plain", "parallax"])
def test_every_other_pixel_is_the_whole_image_on_a_lattice(baked, with_depth):
    *_, atlas, depth, manifest, _ = baked
    for direction in random_directions(4, seed=8):
        kwargs = {"depth": depth} if with_depth else {}
        whole = reconstruct(atlas, manifest, direction, **kwargs)
        for every in (2, 3):
            part = reconstruct(atlas, manifest, direction, every=every, **kwargs)
            np.testing.assert_array_equal(part, whole[::every, ::every])


def test_the_lattice_measures_what_every_pixel_measures(ctx, baked):
    cloud, lights, params, shaded, plan, atlas, depth, manifest, _ = baked
    every_pixel = reconstruction_error(ctx, cloud, lights, shaded.eye_lit, params, plan.layout,
                                       atlas, depth, manifest, every=1)
    lattice = reconstruction_error(ctx, cloud, lights, shaded.eye_lit, params, plan.layout,
                                   atlas, depth, manifest)
    assert (every_pixel["pixel_stride"], lattice["pixel_stride"]) == (1, SAMPLE_EVERY) == (1, 2)
    for key in ("rel_rms", "alpha_rel_rms", "parallax_rel_rms", "parallax_alpha_rel_rms"):
        assert lattice[key] == pytest.approx(every_pixel[key], rel=0.01), key
    # and parallax does what it is for on this cloud, by either measure
    assert lattice["parallax_alpha_rel_rms"] < 0.8 * lattice["alpha_rel_rms"]


@pytest.mark.parametrize("every", [1, 2, 3])
def test_the_gl_blends_are_the_numpy_runtimes(ctx, baked, every):
    *_, atlas, depth, manifest, spread = baked
    directions = np.concatenate([random_directions(5, seed=12),
                                 [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]])  # a pole, the rim
    blends = blended_views(ctx, atlas, manifest, directions, depth, spread, every)
    without = blended_views(ctx, atlas, manifest, directions, depth, None, every)
    assert sorted(blends) == ["parallax", "plain", "volumetric"]
    assert sorted(without) == ["parallax", "plain"]
    for mode, kwargs in (("plain", {}), ("parallax", {"depth": depth}),
                         ("volumetric", {"depth": depth, "spread": spread})):
        numpy_runtime = np.stack([reconstruct(atlas, manifest, d, every=every, **kwargs)
                                  for d in directions])
        assert blends[mode].shape == numpy_runtime.shape, mode
        diff = blends[mode].astype(np.float64) - numpy_runtime
        assert np.sqrt(np.mean(diff * diff)) < 1e-5, mode  # float32's rounding, not a method
        assert np.abs(diff).max() < 1e-3, mode
        if mode in without:  # the spread map changes only the volumetric blend
            np.testing.assert_array_equal(without[mode], blends[mode])
    # and each blend is its own: the three differ by far more than the rounding
    for a, b in (("plain", "parallax"), ("parallax", "volumetric")):
        assert np.sqrt(np.mean((blends[a] - blends[b]) ** 2)) > 1e-3, (a, b)
